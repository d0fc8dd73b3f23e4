//! Benchmark: our A* against the `pathfinding` crate's `astar` on real Moving AI maps.
//!
//! Why this comparison: `pathfinding` is the Rust library most people would reach for instead
//! of this crate, and its `astar` is a clean textbook implementation (binary heap, hash map of
//! parents). Timing both on the same queries says what the bitset grid, exact costs, radix heap
//! and reused scratch memory actually buy.
//!
//! Workload: on each of `Paris_1_512` (street), `random512-20-0` (20 % random obstacles) and
//! `maze512-32-9` (maze, corridors 32 wide), 100 scenarios spread evenly over the scenario
//! file, so every difficulty bucket is represented. Both planners use the Moving AI rules —
//! eight neighbours, √2 diagonals, no corner cutting — and the octile heuristic. One criterion
//! iteration runs the whole scenario set for one planner on one map, so criterion compares the
//! summed search time of the set.
//!
//! Fairness: `pathfinding` gets its successors as a `Vec` built straight from
//! [`Grid::is_free`], with `OrderedFloat<f64>` costs; its API has no reusable memory, so it
//! allocates its heap and parent map on every query, while ours reuses one [`Scratch`] across
//! the set, as a service worker does. Both planners are checked to return the published optimal
//! length on every scenario before anything is timed, so neither can win by being wrong.
//!
//! After criterion's groups, a plain timing loop (15 repetitions, the two planners alternating
//! so that machine noise hits both alike) prints a table of medians per scenario set and the
//! ratio pathfinding / ours, per map and over the three maps together.
//!
//! Run: `cargo bench --bench compare` (5–6 minutes on the 2-core development machine, most of
//! it in `pathfinding` on the maze). Quick mode (20 scenarios per map, short warm-up and
//! measurement, 5 repetitions; about 35 s): `GRIDPLAN_BENCH_QUICK=1 cargo bench --bench compare`.
//! Under `cargo test --benches` criterion runs each benchmark once, on the quick scenario sets,
//! and the table is skipped.

use criterion::{Criterion, SamplingMode};
use gridplan::grid::{parse_movingai, Cell, Grid, MapLimits};
use gridplan::scen::{matches_optimal, parse_scen, Scenario};
use gridplan::search::{plan, Query, Scratch, Stop};
use ordered_float::OrderedFloat;
use std::f64::consts::SQRT_2;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Where the benchmark files live, next to the project rather than inside it.
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/movingai");

/// A street map, a random map and a maze: three very different search profiles.
const MAPS: [&str; 3] = ["Paris_1_512", "random512-20-0", "maze512-32-9"];

/// How much work one run does.
struct Mode {
    /// Scenarios per map.
    scenarios: usize,
    /// Criterion warm-up per benchmark.
    warm_up: Duration,
    /// Criterion measurement target per benchmark (criterion stretches it when 10 samples do
    /// not fit).
    measurement: Duration,
    /// Repetitions of the summary timing loop; 0 skips the table.
    repetitions: usize,
}

impl Mode {
    fn from_env() -> Self {
        let quick = std::env::var("GRIDPLAN_BENCH_QUICK").is_ok_and(|v| v == "1");
        if !benchmarking() {
            // `cargo test --benches`: criterion runs every function once; keep it a smoke test.
            Mode {
                scenarios: 20,
                warm_up: Duration::from_millis(100),
                measurement: Duration::from_millis(100),
                repetitions: 0,
            }
        } else if quick {
            Mode {
                scenarios: 20,
                warm_up: Duration::from_millis(200),
                measurement: Duration::from_secs(1),
                repetitions: 5,
            }
        } else {
            Mode {
                scenarios: 100,
                warm_up: Duration::from_secs(2),
                measurement: Duration::from_secs(10),
                repetitions: 15,
            }
        }
    }
}

/// Whether criterion will measure (as under `cargo bench`) rather than test, list or profile;
/// the same rule criterion applies to its arguments.
fn benchmarking() -> bool {
    let args: Vec<String> = std::env::args().collect();
    let has = |flag: &str| args.iter().any(|a| a == flag);
    has("--bench") && !has("--test") && !has("--list") && !has("--profile-time")
}

/// One map with the scenarios both planners run on it.
struct Workload {
    name: &'static str,
    grid: Grid,
    scenarios: Vec<Scenario>,
}

impl Workload {
    /// `n` scenarios spread evenly over the file (rows are in bucket order, so short and long
    /// queries alike).
    fn load(name: &'static str, n: usize) -> Self {
        let read = |file: String| {
            std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("cannot read {file}: {e}"))
        };
        let grid = parse_movingai(&read(format!("{DATA}/{name}.map")), &MapLimits::default())
            .unwrap_or_else(|e| panic!("{name}.map: {e}"));
        let all = parse_scen(&read(format!("{DATA}/{name}.map.scen")))
            .unwrap_or_else(|e| panic!("{name}.map.scen: {e}"));
        let n = n.min(all.len());
        let scenarios = (0..n).map(|i| all[i * all.len() / n].clone()).collect();
        Self {
            name,
            grid,
            scenarios,
        }
    }

    /// Panics unless both planners return the published optimal length on every scenario.
    fn verify(&self) {
        let mut scratch = Scratch::default();
        for (i, s) in self.scenarios.iter().enumerate() {
            let ours = ours(&self.grid, s, &mut scratch);
            let theirs = theirs(&self.grid, s);
            for (who, cost) in [("gridplan", ours), ("pathfinding", theirs)] {
                assert!(
                    matches_optimal(cost, s.optimal),
                    "{} scenario {i} {:?} -> {:?}: {who} cost {cost}, published optimum {}",
                    self.name,
                    s.start,
                    s.goal,
                    s.optimal
                );
            }
        }
    }

    /// Our planner over the whole set; returns the summed cost so nothing is optimised away.
    fn run_ours(&self, scratch: &mut Scratch) -> f64 {
        self.scenarios
            .iter()
            .map(|s| ours(&self.grid, black_box(s), scratch))
            .sum()
    }

    /// `pathfinding` over the whole set.
    fn run_theirs(&self) -> f64 {
        self.scenarios
            .iter()
            .map(|s| theirs(&self.grid, black_box(s)))
            .sum()
    }
}

/// Our A*: eight neighbours, octile heuristic (the defaults of `Query::new`).
fn ours(grid: &Grid, s: &Scenario, scratch: &mut Scratch) -> f64 {
    plan(grid, &Query::new(s.start, s.goal), scratch, &Stop::never())
        .expect("every benchmark scenario has a path")
        .cost
}

/// The eight moves as (dx, dy), straight ones first.
const MOVES: [(i32, i32); 8] = [
    (0, -1),
    (1, 0),
    (0, 1),
    (-1, 0),
    (1, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
];

/// `pathfinding::prelude::astar` under the same rules: a diagonal needs both orthogonally
/// adjacent cells free. Off-map coordinates wrap to huge values, which `is_free` rejects.
fn theirs(grid: &Grid, s: &Scenario) -> f64 {
    let goal = s.goal;
    let free = |c: Cell, dx: i32, dy: i32| {
        let n = Cell::new(c.x.wrapping_add_signed(dx), c.y.wrapping_add_signed(dy));
        grid.is_free(n).then_some(n)
    };
    let successors = |&c: &Cell| {
        let mut next = Vec::with_capacity(8);
        for (dx, dy) in MOVES {
            let Some(n) = free(c, dx, dy) else { continue };
            let diagonal = dx != 0 && dy != 0;
            if diagonal && (free(c, dx, 0).is_none() || free(c, 0, dy).is_none()) {
                continue;
            }
            next.push((n, OrderedFloat(if diagonal { SQRT_2 } else { 1.0 })));
        }
        next
    };
    let octile = |c: &Cell| {
        let dx = c.x.abs_diff(goal.x) as f64;
        let dy = c.y.abs_diff(goal.y) as f64;
        OrderedFloat(dx.max(dy) + (SQRT_2 - 1.0) * dx.min(dy))
    };
    pathfinding::prelude::astar(&s.start, successors, octile, |c| *c == goal)
        .expect("every benchmark scenario has a path")
        .1
         .0
}

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

/// Prints medians per scenario set and the speed-up of ours over `pathfinding`.
fn summary_table(workloads: &[Workload], repetitions: usize) {
    println!(
        "\nSummary: median over {repetitions} repetitions of one whole scenario set \
         (the two planners alternating)"
    );
    println!(
        "{:<16} {:>9} {:>14} {:>14} {:>22}",
        "map", "scenarios", "gridplan", "pathfinding", "pathfinding/gridplan"
    );
    let mut scratch = Scratch::default();
    let (mut ours_total, mut theirs_total) = (Duration::ZERO, Duration::ZERO);
    for w in workloads {
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        for _ in 0..repetitions {
            let t = Instant::now();
            black_box(w.run_ours(&mut scratch));
            ours.push(t.elapsed());
            let t = Instant::now();
            black_box(w.run_theirs());
            theirs.push(t.elapsed());
        }
        let (ours, theirs) = (median(ours), median(theirs));
        ours_total += ours;
        theirs_total += theirs;
        println!(
            "{:<16} {:>9} {:>14.2?} {:>14.2?} {:>21.2}x",
            w.name,
            w.scenarios.len(),
            ours,
            theirs,
            theirs.as_secs_f64() / ours.as_secs_f64()
        );
    }
    println!(
        "{:<16} {:>9} {:>14.2?} {:>14.2?} {:>21.2}x",
        "total (3 maps)",
        workloads.iter().map(|w| w.scenarios.len()).sum::<usize>(),
        ours_total,
        theirs_total,
        theirs_total.as_secs_f64() / ours_total.as_secs_f64()
    );
}

fn main() {
    let mode = Mode::from_env();
    let workloads: Vec<Workload> = MAPS
        .iter()
        .map(|&name| {
            let w = Workload::load(name, mode.scenarios);
            w.verify();
            w
        })
        .collect();

    let mut criterion = Criterion::default()
        .warm_up_time(mode.warm_up)
        .measurement_time(mode.measurement)
        .sample_size(10)
        .configure_from_args();
    let mut scratch = Scratch::default();
    for w in &workloads {
        let mut group = criterion.benchmark_group(format!("{}/{}", w.name, w.scenarios.len()));
        // An iteration takes from a tenth of a second to seconds: flat sampling runs the same
        // number of iterations per sample instead of a linear ramp that would take minutes.
        group.sampling_mode(SamplingMode::Flat);
        group.bench_function("gridplan", |b| b.iter(|| w.run_ours(&mut scratch)));
        group.bench_function("pathfinding", |b| b.iter(|| w.run_theirs()));
        group.finish();
    }
    criterion.final_summary();

    if mode.repetitions > 0 {
        summary_table(&workloads, mode.repetitions);
    }
}
