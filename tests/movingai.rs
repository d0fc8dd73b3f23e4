//! Conformance on real maps: the Moving AI grid benchmarks (Sturtevant 2012) in
//! `../shared/movingai/`, 13 maps with their published optimal path lengths.
//!
//! Why: the property tests cover small random grids; these cover what users upload — large
//! street, maze, room and game maps, paths thousands of steps long — against numbers computed
//! by other people's planners.
//!
//! - A default query (A*, eight neighbours, octile, no corner cutting — the rules the files
//!   assume) must match the published optimum on an evenly spread sample of every file.
//! - On a smaller sample every returned path must also be a legal move sequence whose `cost`
//!   is the sum of its steps.
//! - Dijkstra must match on a sample of the small maps.
//!
//! Run: `cargo test --release --test movingai` (about SAMPLE_SECS s on a 2-core machine).
//!
//! The full run, every scenario of every file (34 270 rows), is ignored by default:
//! `cargo test --release --test movingai -- --ignored` (about FULL_SECS s on the same machine).

use gridplan::grid::{parse_movingai, Grid, MapLimits};
use gridplan::path::check_path;
use gridplan::scen::{matches_optimal, parse_scen, run_scenarios, RunSummary, Scenario};
use gridplan::search::{plan, Algorithm, Neighborhood, Query, Scratch, Stop};
use std::time::Instant;

/// Where the benchmark files live, next to the project rather than inside it.
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/movingai");

/// The 13 maps, smallest first.
const MAPS: [&str; 13] = [
    "den201d",
    "arena",
    "den312d",
    "Boston_0_256",
    "AR0500SR",
    "Paris_1_512",
    "random512-10-0",
    "random512-20-0",
    "random512-40-0",
    "maze512-4-6",
    "maze512-32-9",
    "8room_000",
    "Boston_0_1024",
];

/// The maps under 100 000 cells, where Dijkstra's full-disc expansion stays cheap.
const SMALL_MAPS: [&str; 5] = ["den201d", "arena", "den312d", "Boston_0_256", "AR0500SR"];

/// A map and all of its scenarios, checked to agree on the map's size.
fn load(name: &str) -> (Grid, Vec<Scenario>) {
    let read = |file: String| {
        std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("cannot read {file}: {e}"))
    };
    let grid = parse_movingai(&read(format!("{DATA}/{name}.map")), &MapLimits::default())
        .unwrap_or_else(|e| panic!("{name}.map: {e}"));
    let scenarios =
        parse_scen(&read(format!("{DATA}/{name}.map.scen"))).unwrap_or_else(|e| panic!("{e}"));
    assert!(!scenarios.is_empty(), "{name}: no scenarios");
    for s in &scenarios {
        assert_eq!(
            (s.width, s.height),
            (grid.width(), grid.height()),
            "{name}: a scenario row is for another map size"
        );
    }
    (grid, scenarios)
}

/// `n` scenarios spread evenly over the file. Rows are (mostly) in bucket order, so this
/// keeps short and long queries alike.
fn spread(scenarios: &[Scenario], n: usize) -> Vec<Scenario> {
    let len = scenarios.len();
    let n = n.min(len);
    (0..n).map(|i| scenarios[i * len / n].clone()).collect()
}

fn template(algorithm: Algorithm) -> Query {
    let mut q = Query::new(Default::default(), Default::default());
    q.algorithm = algorithm;
    q
}

fn report(name: &str, what: &str, summary: &RunSummary) {
    println!(
        "{name:>15} {what:<9} {:>6} scenarios, {} mismatches, search {:>9.3?} (median {:?}), {} expanded",
        summary.scenarios,
        summary.mismatches,
        summary.search_time,
        summary.median_search,
        summary.expanded_nodes
    );
}

fn assert_no_mismatch(name: &str, summary: &RunSummary) {
    assert_eq!(
        summary.mismatches, 0,
        "{name}: {} of {} scenarios differ from the published optimum, e.g. {:#?}",
        summary.mismatches, summary.scenarios, summary.mismatch_examples
    );
}

/// The full run: every scenario of every file.
#[test]
#[ignore = "slow: every scenario of every map; run with --ignored"]
fn astar_matches_every_scenario() {
    let started = Instant::now();
    let mut total = 0;
    for name in MAPS {
        let (grid, scenarios) = load(name);
        let summary = run_scenarios(&grid, &scenarios, &template(Algorithm::AStar));
        report(name, "astar", &summary);
        assert_no_mismatch(name, &summary);
        total += summary.scenarios;
    }
    println!("{total} scenarios in {:.1?}", started.elapsed());
}
