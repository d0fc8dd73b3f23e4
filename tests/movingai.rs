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
//! Run: `cargo test --release --test movingai`. Measured on the 2-core development machine:
//! 20 s (37 s of CPU over the test runner's two threads) when otherwise idle, 40–60 s while
//! other builds were competing for the two cores.
//!
//! The full run, every scenario of every file (38 170 rows), is ignored by default:
//!
//! `cargo test --release --test movingai -- --ignored`
//!
//! It shares the maps out over two threads and took 285 s (370 s of CPU, while another build
//! was compiling); single-threaded it took 302 s. The two 512 × 512 mazes are two thirds of
//! that: `maze512-4-6` alone (13 720 rows) runs for 140–160 s, which bounds the wall time.

mod common;

use common::movingai::{load, DATA, MAPS};
use common::{check_cells, plan_with, run_scenarios_on};
use gridplan::grid::Cell;
use gridplan::scen::{matches_optimal, RunSummary, Scenario};
use gridplan::search::{Algorithm, Neighborhood, Query, Scratch, Stop};
use std::sync::Mutex;
use std::time::Instant;

/// The maps under 100 000 cells, where Dijkstra's full-disc expansion stays cheap.
const SMALL_MAPS: [&str; 5] = ["den201d", "arena", "den312d", "Boston_0_256", "AR0500SR"];

fn template(algorithm: Algorithm) -> Query {
    let mut q = Query::new(Cell::new(0, 0), Cell::new(0, 0));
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

/// Every `k`-th scenario, starting at `first`. Rows are (mostly) in bucket order, so this keeps
/// short and long queries alike.
fn every(scenarios: &[Scenario], k: usize, first: usize) -> Vec<Scenario> {
    scenarios.iter().skip(first).step_by(k).cloned().collect()
}

/// The conformance sample: every 10th row, 3 817 of 38 170. Files list ten rows per bucket, so
/// in bucket-ordered files this is one row of every bucket, from the shortest to the longest.
/// Mazes and the 1024 street map dominate its time, as they do the full run's.
const SAMPLE_EVERY: usize = 10;

/// The path-checking sample: every 40th row, offset so that it is not a subset of the
/// conformance sample.
const PATH_EVERY: usize = 40;
const PATH_FIRST: usize = 5;

/// The Dijkstra sample on the small maps: every other row.
const DIJKSTRA_EVERY: usize = 2;

/// A* matches the published optimum on every `SAMPLE_EVERY`-th scenario of `name`.
fn astar_sample(name: &str) {
    let (grid, scenarios) = load(name);
    let sample = every(&scenarios, SAMPLE_EVERY, 0);
    let summary = run_scenarios_on(&grid, &sample, &template(Algorithm::AStar));
    report(name, "astar", &summary);
    assert_no_mismatch(name, &summary);
}

/// On a smaller sample, every path is a legal sequence of moves from start to goal, its `cost`
/// is the sum of its step lengths and matches the published optimum, and it claims optimality.
fn legal_paths(name: &str) {
    let (grid, scenarios) = load(name);
    let mut scratch = Scratch::default();
    for (i, s) in every(&scenarios, PATH_EVERY, PATH_FIRST).iter().enumerate() {
        let query = Query::new(s.start, s.goal);
        let p = plan_with(&grid, &query, &mut scratch, &Stop::never())
            .unwrap_or_else(|e| panic!("{name} sample {i} {:?} -> {:?}: {e}", s.start, s.goal));
        let steps = check_cells(&grid, &p.path, s.start, s.goal, Neighborhood::Eight)
            .unwrap_or_else(|why| panic!("{name} sample {i}: illegal path: {why}"));
        assert!(
            (p.cost - steps).abs() <= 1e-9 * steps.max(1.0),
            "{name} sample {i}: cost {} but the steps sum to {steps}",
            p.cost
        );
        assert!(
            matches_optimal(p.cost, s.optimal),
            "{name} sample {i}: cost {}, published optimum {}",
            p.cost,
            s.optimal
        );
        assert!(p.optimal, "{name} sample {i}: not marked optimal");
    }
}

/// One module per map, so that the test runner spreads the maps over its threads and a
/// failure names the map.
macro_rules! map_tests {
    ($($module:ident => $name:literal),* $(,)?) => {
        $(
            mod $module {
                #[test]
                fn astar_matches_published_optimum() {
                    super::astar_sample($name);
                }

                #[test]
                fn paths_are_legal() {
                    super::legal_paths($name);
                }
            }
        )*

        /// The maps the per-map modules cover, in declaration order.
        const COVERED: &[&str] = &[$($name),*];
    };
}

map_tests! {
    den201d => "den201d",
    arena => "arena",
    den312d => "den312d",
    boston_0_256 => "Boston_0_256",
    ar0500sr => "AR0500SR",
    paris_1_512 => "Paris_1_512",
    random512_10_0 => "random512-10-0",
    random512_20_0 => "random512-20-0",
    random512_40_0 => "random512-40-0",
    maze512_4_6 => "maze512-4-6",
    maze512_32_9 => "maze512-32-9",
    room8_000 => "8room_000",
    boston_0_1024 => "Boston_0_1024",
}

/// Every map of the data folder is tested, and nothing tested is missing from it: a map added
/// to `../shared/movingai` without a test here fails this.
#[test]
fn every_map_is_covered() {
    let mut on_disk: Vec<String> = std::fs::read_dir(DATA)
        .unwrap_or_else(|e| panic!("cannot list {DATA}: {e}"))
        .filter_map(|entry| {
            let name = entry.ok()?.file_name().into_string().ok()?;
            name.strip_suffix(".map").map(str::to_string)
        })
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = MAPS.iter().map(|m| m.to_string()).collect();
    listed.sort();
    let mut covered: Vec<String> = COVERED.iter().map(|m| m.to_string()).collect();
    covered.sort();
    assert_eq!(on_disk, listed);
    assert_eq!(covered, listed);
}

/// Dijkstra (no heuristic at all) matches too, on every other row of the small maps.
#[test]
fn dijkstra_matches_published_optimum_on_small_maps() {
    for name in SMALL_MAPS {
        let (grid, scenarios) = load(name);
        let sample = every(&scenarios, DIJKSTRA_EVERY, 1);
        let summary = run_scenarios_on(&grid, &sample, &template(Algorithm::Dijkstra));
        report(name, "dijkstra", &summary);
        assert_no_mismatch(name, &summary);
    }
}

/// The full run: every scenario of every file with A*, the maps shared out over the machine's
/// cores, slowest first.
#[test]
#[ignore = "slow: every scenario of every map; run with --ignored"]
fn astar_matches_every_scenario() {
    let started = Instant::now();
    let mut queue: Vec<&str> = MAPS.to_vec();
    queue.reverse(); // popped from the back: slowest first
    let queue = Mutex::new(queue);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let results: Vec<(String, RunSummary)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        // Take the next map in its own statement, so that the lock is released
                        // before the map runs (a `while let` would hold it for the whole body).
                        let next = queue.lock().unwrap().pop();
                        let Some(name) = next else { break };
                        let (grid, scenarios) = load(name);
                        let summary =
                            run_scenarios_on(&grid, &scenarios, &template(Algorithm::AStar));
                        report(name, "astar", &summary);
                        done.push((name.to_string(), summary));
                    }
                    done
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    let total: usize = results.iter().map(|(_, s)| s.scenarios).sum();
    println!(
        "{total} scenarios on {} maps in {:.1?} with {threads} threads",
        results.len(),
        started.elapsed()
    );
    assert_eq!(results.len(), MAPS.len());
    for (name, summary) in &results {
        assert_no_mismatch(name, summary);
    }
}
