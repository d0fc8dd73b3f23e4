//! `gridplan plan` and `gridplan scen` end to end: the real binary with the option flags it
//! shares with `POST /plan`, its JSON, and its refusals.

use gridplan::grid::{parse_movingai, Cell, MapLimits};
use gridplan::search::{plan, Query, Scratch, Stop};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const MAP: &str = "maps/random-50x50.map";

fn gridplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gridplan"))
        .args(args)
        .output()
        .expect("running gridplan")
}

/// `gridplan plan` on the sample map from corner to corner; its JSON answer.
fn plan_json(flags: &[&str]) -> Value {
    let mut args = vec!["plan", MAP, "--start", "0,0", "--goal", "49,49"];
    args.extend_from_slice(flags);
    let output = gridplan(&args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{args:?}: {stderr}");
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| panic!("{e}: {stderr}"))
}

fn stderr_of_failure(args: &[&str]) -> String {
    let output = gridplan(args);
    assert_eq!(output.status.code(), Some(2), "{args:?} should fail");
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn plan_prints_the_keys_of_the_api_answer() {
    let astar = plan_json(&[]);
    assert_eq!(astar["algorithm"], "astar");
    assert_eq!(astar["optimal"], true);
    assert_eq!(astar["path"][0], serde_json::json!({"x": 0, "y": 0}));
    assert_eq!(astar["path"].as_array().unwrap().last().unwrap()["x"], 49);
    for key in ["path_cost", "path_nodes", "expanded_nodes", "total_time_us"] {
        assert!(astar["stats"][key].is_number(), "{key}: {astar}");
    }
    assert!(astar.get("waypoints").is_none() && astar.get("smoothed").is_none());

    // The balanced preset runs jps, which finds a path as short as A*'s, then smooths it.
    let balanced = plan_json(&["--algorithm", "improved_astar", "--preset", "balanced"]);
    assert_eq!(balanced["algorithm"], "jps");
    assert_eq!(balanced["optimal"], true);
    let cost = |v: &Value| v["stats"]["path_cost"].as_f64().unwrap();
    assert!((cost(&balanced) - cost(&astar)).abs() < 1e-9);
    assert!(balanced["smoothed"].is_array() && balanced["stats"]["smoothed_length"].is_number());
}

#[test]
fn plan_flags_override_the_preset() {
    let paper = plan_json(&["--algorithm", "improved_astar"]);
    assert_eq!(paper["optimal"], false);
    assert!(paper["stats"]["meeting_node"].is_object(), "{paper}");
    // Every element of the paper switched off again is a plain, optimal search.
    let off = plan_json(&[
        "--algorithm",
        "improved_astar",
        "--neighborhood",
        "8",
        "--corner-rule",
        "no_cut",
        "--heuristic",
        "octile",
        "--heuristic-weight",
        "1",
        "--turn-penalty",
        "none",
        "--bidirectional=false",
        "--smoothing",
        "none",
    ]);
    assert_eq!(off["algorithm"], "improved_astar");
    assert_eq!(off["optimal"], true);
    assert!(off["stats"].get("meeting_node").is_none(), "{off}");
    let astar = plan_json(&[]);
    assert_eq!(off["stats"]["path_cost"], astar["stats"]["path_cost"]);
}

#[test]
fn plan_refuses_what_the_api_refuses() {
    let base = ["plan", MAP, "--start", "0,0", "--goal", "49,49"];
    let with = |extra: &[&'static str]| {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        stderr_of_failure(&args)
    };
    let message = with(&["--algorithm", "jps", "--neighborhood", "4"]);
    assert!(message.contains("jps"), "{message}");
    let message = with(&["--preset", "paper"]);
    assert!(message.contains("improved_astar"), "{message}");
    let message = with(&["--meeting", "optimal"]);
    assert!(message.contains("bidirectional"), "{message}");
    let message = with(&["--adaptive-formula", "exp_l_over_p_plus_v"]);
    assert!(message.contains("adaptive"), "{message}");
    let message = with(&["--heuristic-weight", "-1"]);
    assert!(message.contains("non-negative"), "{message}");
    // Unknown names are clap's usage errors, which list the core's names.
    let message = with(&["--algorithm", "bfs"]);
    assert!(message.contains("improved_astar"), "{message}");
    let message = with(&["--neighborhood", "6"]);
    assert!(message.contains("16-8"), "{message}");
}

/// A scenario file for the sample map with every tenth free cell pair on a diagonal, with the
/// optimal lengths of plain A*; returns its path.
fn write_scen(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(MAP).unwrap();
    let limits = MapLimits {
        max_cells: u64::MAX,
    };
    let grid = parse_movingai(&text, &limits).unwrap();
    std::fs::write(dir.join("random-50x50.map"), &text).unwrap();
    let mut scen = String::from("version 1\n");
    let mut scratch = Scratch::default();
    for i in (0..50).step_by(10) {
        let (start, goal) = (Cell::new(i, 0), Cell::new(49 - i, 49));
        let query = Query::new(start, goal);
        if let Ok(found) = plan(&grid, &query, &mut scratch, &Stop::never()) {
            scen.push_str(&format!(
                "0\trandom-50x50.map\t50\t50\t{}\t{}\t{}\t{}\t{:.8}\n",
                start.x, start.y, goal.x, goal.y, found.cost
            ));
        }
    }
    let path = dir.join("random-50x50.map.scen");
    std::fs::write(&path, scen).unwrap();
    path
}

#[test]
fn scen_takes_the_same_flags() {
    let dir = std::env::temp_dir().join(format!("gridplan-cli-scen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scen = write_scen(&dir);
    let scen = scen.to_str().unwrap();
    let summary = |flags: &[&str]| -> Value {
        let mut args = vec!["scen", scen, "--json"];
        args.extend_from_slice(flags);
        let output = gridplan(&args);
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(
            output.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        serde_json::from_str(stdout.lines().last().unwrap()).unwrap()
    };
    let jps = summary(&["--algorithm", "jps"]);
    assert!(jps["scenarios"].as_u64() > Some(0), "{jps}");
    assert_eq!(jps["mismatches"], 0);
    assert_eq!(jps["optimal"], true);
    // The paper's preset is measured, not judged.
    let paper = summary(&["--algorithm", "improved_astar"]);
    assert_eq!(paper["optimal"], false);
    let message =
        stderr_of_failure(&["scen", scen, "--algorithm", "jps", "--corner-rule", "paper"]);
    assert!(message.contains("jps"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A reader that goes away (`gridplan plan … | head -c1`) ends the command quietly with success,
/// as Unix tools do, not with a panic on the broken pipe (exit 101).
#[test]
fn plan_exits_quietly_when_the_reader_goes_away() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_gridplan"))
        .args(["plan", MAP, "--start", "0,0", "--goal", "49,49"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("running gridplan");
    // Close the pipe's only reader before the plan is printed: the write fails with EPIPE.
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("waiting for gridplan");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "nothing on stderr: {stderr}");
}
