//! `gridplan scen`: runs a Moving AI scenario file, our conformance and benchmark runner.

use crate::config::ScenArgs;
use crate::grid::{parse_movingai, MapLimits};
use crate::scen::{parse_scen, run_scenarios};
use crate::search::PreparedMap;
use std::path::Path;

/// Runs every scenario of `args.file` and prints a summary; with `--json` the last stdout line
/// is `{"scenarios", "mismatches", "search_time_s", "median_search_us", "expanded_nodes"}`.
///
/// Returns the number of mismatches of an optimal planner (0 for the others), so the caller can
/// exit non-zero on any.
pub fn run_scen(args: &ScenArgs) -> Result<usize, String> {
    let template = args.plan.template()?;
    let read =
        |path: &Path| std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()));
    let scenarios =
        parse_scen(&read(&args.file)?).map_err(|e| format!("{}: {e}", args.file.display()))?;
    let Some(first) = scenarios.first() else {
        return Err(format!("{}: no scenarios", args.file.display()));
    };
    let map_dir = match &args.map_dir {
        Some(dir) => dir.clone(),
        None => args.file.parent().unwrap_or(Path::new(".")).to_path_buf(),
    };
    // Scenario rows name the map with a folder of the original distribution; the file name is
    // what identifies it.
    let map_name = Path::new(&first.map_file)
        .file_name()
        .ok_or_else(|| format!("scenario names no map file: {:?}", first.map_file))?;
    let map_path = map_dir.join(map_name);
    let limits = MapLimits {
        max_cells: u64::MAX,
    };
    let grid = parse_movingai(&read(&map_path)?, &limits)
        .map_err(|e| format!("{}: {e}", map_path.display()))?;
    let map = if args.no_jump_table {
        PreparedMap::plain(grid)
    } else {
        PreparedMap::new(grid)
    };
    let jump_table_ms = map.jump_table_build_time().map(|t| t.as_secs_f64() * 1e3);
    let grid = map.grid();
    if let Some(s) = scenarios
        .iter()
        .find(|s| s.width != grid.width() || s.height != grid.height())
    {
        return Err(format!(
            "scenario expects a {} x {} map but {} is {} x {}",
            s.width,
            s.height,
            map_path.display(),
            grid.width(),
            grid.height()
        ));
    }
    let summary = run_scenarios(&map, &scenarios, &template);
    // A planner that does not promise optimal paths is measured, not judged: its mismatches
    // are expected, and the mean cost ratio says how far off it is.
    let judged = template.is_optimal();
    if judged {
        for line in &summary.mismatch_examples {
            eprintln!("mismatch: {line}");
        }
    }
    let search_time_s = summary.search_time.as_secs_f64();
    let median_search_us = summary.median_search.as_secs_f64() * 1e6;
    if args.json {
        super::print_line(
            &serde_json::json!({
                "scenarios": summary.scenarios,
                "mismatches": summary.mismatches,
                "search_time_s": search_time_s,
                "median_search_us": median_search_us,
                "expanded_nodes": summary.expanded_nodes,
                "mean_cost_ratio": summary.mean_cost_ratio,
                "optimal": judged,
                "jump_table_ms": jump_table_ms,
            })
            .to_string(),
        );
    } else {
        super::print_line(&format!(
            "{}: {} scenarios, {} mismatches, search time {search_time_s:.3} s (median {median_search_us:.1} µs), {} nodes expanded, mean cost / optimal {:.4}, jump table {}",
            args.file.display(),
            summary.scenarios,
            summary.mismatches,
            summary.expanded_nodes,
            summary.mean_cost_ratio,
            jump_table_ms.map_or("none".to_string(), |ms| format!("built in {ms:.1} ms"))
        ));
    }
    Ok(if judged { summary.mismatches } else { 0 })
}
