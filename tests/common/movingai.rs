//! The Moving AI grid benchmarks (Sturtevant 2012) in `../shared/movingai/`: the list of the 13
//! maps and their loader, written once for the tests and the benchmark.
//!
//! The benchmark compiles this file on its own (`#[path = "../common/movingai.rs"]`), so it
//! uses nothing else of the harness.
#![allow(dead_code)] // each user takes a part

use gridplan::grid::{parse_movingai, Grid, MapLimits};
use gridplan::scen::{parse_scen, Scenario};

/// Where the benchmark files live, next to the project rather than inside it.
pub const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/movingai");

/// The 13 maps, slowest first by their measured full-run time, so that a run that shares the
/// maps out over threads starts on the two mazes (two thirds of all search time) instead of
/// finding them last.
pub const MAPS: [&str; 13] = [
    "maze512-4-6",
    "maze512-32-9",
    "Boston_0_1024",
    "random512-40-0",
    "8room_000",
    "random512-20-0",
    "Paris_1_512",
    "random512-10-0",
    "Boston_0_256",
    "AR0500SR",
    "den312d",
    "arena",
    "den201d",
];

/// Map `name` and all of its scenarios, checked to agree on the map's size.
pub fn load(name: &str) -> (Grid, Vec<Scenario>) {
    let read = |file: String| {
        std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("cannot read {file}: {e}"))
    };
    let grid = parse_movingai(&read(format!("{DATA}/{name}.map")), &MapLimits::default())
        .unwrap_or_else(|e| panic!("{name}.map: {e}"));
    let scenarios = parse_scen(&read(format!("{DATA}/{name}.map.scen")))
        .unwrap_or_else(|e| panic!("{name}.map.scen: {e}"));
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

/// `n` of `scenarios` spread evenly over the file (all of them when there are fewer): rows come
/// in bucket order, so every difficulty bucket is represented.
pub fn spread(scenarios: &[Scenario], n: usize) -> Vec<Scenario> {
    let n = n.min(scenarios.len());
    (0..n)
        .map(|i| scenarios[i * scenarios.len() / n].clone())
        .collect()
}
