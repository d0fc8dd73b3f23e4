//! Moving AI scenario files (`.map.scen`) and the runner that checks planners against them.
//!
//! A scenario file starts with `version 1` and then has one row per problem with nine
//! tab-separated fields: bucket, map file, map width, map height, start x, start y, goal x,
//! goal y, and the optimal path length (8-connected, √2 diagonals, no corner cutting).

use crate::grid::Cell;
use crate::search::{plan, MapView, Query, Scratch, Stop};
use std::time::Duration;

/// One problem of a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Difficulty bucket (rows are grouped by optimal length / 4).
    pub bucket: u32,
    /// The map file named by the row (relative, as written).
    pub map_file: String,
    /// Map width the row expects.
    pub width: u32,
    /// Map height the row expects.
    pub height: u32,
    /// Start cell.
    pub start: Cell,
    /// Goal cell.
    pub goal: Cell,
    /// The published optimal path length.
    pub optimal: f64,
}

/// Parses a scenario file. Errors name the 1-based line.
pub fn parse_scen(text: &str) -> Result<Vec<Scenario>, String> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, first)) if first.trim().starts_with("version") => {}
        _ => return Err("line 1: expected `version 1`".into()),
    }
    let mut scenarios = Vec::new();
    for (i, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != 9 {
            return Err(format!(
                "line {}: expected 9 tab-separated fields, found {}",
                i + 1,
                fields.len()
            ));
        }
        let num = |k: usize| {
            fields[k]
                .trim()
                .parse::<u32>()
                .map_err(|_| format!("line {}: field {} is not a number", i + 1, k + 1))
        };
        scenarios.push(Scenario {
            bucket: num(0)?,
            map_file: fields[1].to_string(),
            width: num(2)?,
            height: num(3)?,
            start: Cell::new(num(4)?, num(5)?),
            goal: Cell::new(num(6)?, num(7)?),
            optimal: fields[8]
                .trim()
                .parse()
                .map_err(|_| format!("line {}: optimal length is not a number", i + 1))?,
        });
    }
    Ok(scenarios)
}

/// Whether `cost` matches the published `optimal` length: within 1e-4 · max(1, optimal), which
/// absorbs the files' printed precision (8 decimals in most, 5 in some).
pub fn matches_optimal(cost: f64, optimal: f64) -> bool {
    (cost - optimal).abs() <= 1e-4 * optimal.max(1.0)
}

/// The outcome of running scenarios.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunSummary {
    /// Scenarios run.
    pub scenarios: usize,
    /// Scenarios whose cost differs from the optimal column, or that found no path.
    pub mismatches: usize,
    /// The first few mismatches, as readable lines.
    pub mismatch_examples: Vec<String>,
    /// Time spent inside the planner, summed.
    pub search_time: Duration,
    /// Median time inside the planner per scenario.
    pub median_search: Duration,
    /// Expanded nodes, summed.
    pub expanded_nodes: u64,
    /// Mean of path cost / optimal length over the scenarios with a path and a positive optimal
    /// length: 1 for an optimal planner.
    pub mean_cost_ratio: f64,
}

/// Runs every scenario with the settings of `template` (its start and goal are replaced).
///
/// Only the planner is timed: parsing and setup are outside `search_time`.
pub fn run_scenarios<'a>(
    map: impl Into<MapView<'a>>,
    scenarios: &[Scenario],
    template: &Query,
) -> RunSummary {
    let map = map.into();
    let mut scratch = Scratch::default();
    let (mut ratio_sum, mut ratio_count) = (0.0, 0usize);
    let mut times = Vec::with_capacity(scenarios.len());
    let mut summary = RunSummary {
        scenarios: scenarios.len(),
        ..RunSummary::default()
    };
    for (i, s) in scenarios.iter().enumerate() {
        let query = Query {
            start: s.start,
            goal: s.goal,
            ..template.clone()
        };
        let (cost, stats) = match plan(map, &query, &mut scratch, &Stop::never()) {
            Ok(p) => (Some(p.cost), p.stats),
            Err(crate::search::PlanError::NoPath(stats)) => (None, stats),
            Err(e) => {
                summary.mismatches += 1;
                summary.mismatch_examples.push(format!("scenario {i}: {e}"));
                continue;
            }
        };
        times.push(stats.search_time);
        if let Some(c) = cost.filter(|_| s.optimal > 0.0) {
            ratio_sum += c / s.optimal;
            ratio_count += 1;
        }
        summary.search_time += stats.search_time;
        summary.expanded_nodes += stats.counts.expanded;
        if !cost.is_some_and(|c| matches_optimal(c, s.optimal)) {
            summary.mismatches += 1;
            if summary.mismatch_examples.len() < 10 {
                summary.mismatch_examples.push(format!(
                    "scenario {i}: {:?} -> {:?}: cost {:?}, optimal {}",
                    s.start, s.goal, cost, s.optimal
                ));
            }
        }
    }
    times.sort();
    summary.mean_cost_ratio = if ratio_count > 0 {
        ratio_sum / ratio_count as f64
    } else {
        1.0
    };
    summary.median_search = times.get(times.len() / 2).copied().unwrap_or_default();
    summary
}
