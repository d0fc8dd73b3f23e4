//! `gridplan loadtest` end to end: the real binary starts its own server child (or loads one
//! given by `--url`), runs for a fraction of a second, and must report plans answered with
//! nothing but 2xx — or, under `--overload` with a one-worker, two-slot queue, nothing but 2xx
//! and 503 `overloaded`. No timing is asserted: CI machines vary too much.
//!
//! Run: `cargo test --release --test loadtest`.

use gridplan::config::ServeConfig;
use gridplan::http::AppState;
use serde_json::Value;
use std::process::Command;
use tokio::net::TcpListener;

/// Runs `gridplan loadtest --json` with `args` and returns its report and exit status.
fn loadtest(args: &[&str]) -> (Value, std::process::ExitStatus) {
    let output = Command::new(env!("CARGO_BIN_EXE_gridplan"))
        .arg("loadtest")
        .args(["--json", "--warmup", "0.1"])
        .args(args)
        .output()
        .expect("running gridplan loadtest");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let last = stdout.lines().last().unwrap_or_else(|| {
        panic!(
            "no report; stderr: {}",
            String::from_utf8_lossy(&output.stderr)
        )
    });
    let report = serde_json::from_str(last).unwrap_or_else(|e| panic!("{e}: {last}"));
    (report, output.status)
}

fn counts(level: &Value, field: &str) -> Vec<(String, u64)> {
    level[field]
        .as_object()
        .unwrap_or_else(|| panic!("no {field} in {level}"))
        .iter()
        .map(|(k, v)| (k.clone(), v.as_u64().unwrap()))
        .collect()
}

#[test]
fn a_short_run_on_a_child_server_answers_every_plan_with_2xx() {
    let (report, status) =
        loadtest(&["--connections", "1,2", "--duration", "0.3", "--pairs", "50"]);
    assert!(status.success(), "{report}");
    assert_eq!(report["passed"], true);
    assert_eq!(report["target"], "child");
    assert_eq!(report["map"]["width"], 100);
    let levels = report["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    for level in levels {
        let requests = level["requests"].as_u64().unwrap();
        assert!(requests > 0, "{level}");
        assert_eq!(level["ok"].as_u64(), Some(requests), "{level}");
        assert!(counts(level, "non_2xx").is_empty(), "{level}");
        assert!(counts(level, "io_errors").is_empty(), "{level}");
        // Every answer carried its search time, and the search is part of the latency.
        let search = level["search_us_mean"].as_f64().unwrap();
        assert!(search > 0.0, "{level}");
        let p50 = level["latency_ms"]["p50"].as_f64().unwrap();
        assert!(p50 > 0.0 && p50 <= level["latency_ms"]["max"].as_f64().unwrap());
        let outside = level["server_cpu_outside_search"].as_f64();
        assert!(outside.is_some_and(|s| s < 1.0), "{level}");
    }
    // The child's memory was read from /proc.
    assert!(report["server_memory_after_kib"]["peak_rss_kib"].as_u64() > Some(0));
}

#[test]
fn overload_is_shed_with_503_overloaded_and_nothing_else() {
    let (report, status) = loadtest(&[
        "--overload",
        "--map-size",
        "300",
        "--connections",
        "24",
        "--duration",
        "0.5",
        "--server-arg=--max-concurrent-plans=1",
        "--server-arg=--plan-queue=2",
    ]);
    assert!(status.success(), "{report}");
    assert_eq!(report["passed"], true);
    let level = &report["levels"][0];
    assert!(
        level["ok"].as_u64() > Some(0),
        "some plans are served: {level}"
    );
    let refused = counts(level, "non_2xx");
    assert_eq!(refused.len(), 1, "only one kind of refusal: {level}");
    assert_eq!(refused[0].0, "503 overloaded");
    assert!(refused[0].1 > 0);
    assert!(counts(level, "io_errors").is_empty(), "{level}");
}

#[test]
fn a_running_server_can_be_loaded_by_url() {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let listener = runtime.block_on(TcpListener::bind("127.0.0.1:0")).unwrap();
    let addr = listener.local_addr().unwrap();
    let state = AppState::new(ServeConfig {
        maps_dir: "no-such-folder".into(),
        ..ServeConfig::default()
    });
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = runtime.spawn(gridplan::server::run(listener, state, async move {
        let _ = stopped.await;
    }));
    let url = format!("http://{addr}");
    let (report, status) = loadtest(&[
        "--url",
        &url,
        "--connections",
        "2",
        "--duration",
        "0.3",
        "--pairs",
        "20",
        "--algorithm",
        "jps",
    ]);
    assert!(status.success(), "{report}");
    assert_eq!(report["target"], "url");
    assert_eq!(report["options"]["algorithm"], "jps");
    let level = &report["levels"][0];
    assert!(level["ok"].as_u64() > Some(0), "{level}");
    assert!(counts(level, "non_2xx").is_empty(), "{level}");
    // No child, so no server-side figures.
    assert!(level["server_cpu_us_per_request"].is_null());
    let _ = stop.send(());
    runtime.block_on(server).unwrap().unwrap();
}

#[test]
fn batch_clients_run_beside_the_single_plans_and_alone() {
    let (report, status) = loadtest(&[
        "--connections",
        "0,2",
        "--batch-clients",
        "1",
        "--duration",
        "0.3",
        "--pairs",
        "50",
    ]);
    assert!(status.success(), "{report}");
    assert_eq!(report["passed"], true);
    let levels = report["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    assert_eq!(levels[0]["requests"], 0, "no single plans at 0 connections");
    assert!(levels[1]["requests"].as_u64() > Some(0), "{}", levels[1]);
    for level in levels {
        let batch = &level["batch"];
        let batches = batch["batches"].as_u64().unwrap();
        assert!(batches > 0, "{level}");
        // Every item of every batch planned: the pool is 50 pairs with a path.
        assert_eq!(batch["plans"].as_u64(), Some(50 * batches), "{level}");
        assert!(batch["failures"].as_object().unwrap().is_empty(), "{level}");
    }
}
