//! Benchmark: gridplan's planners against the Rust crates a user would reach for instead, on
//! the 13 Moving AI maps in `../shared/movingai/`, in one run.
//!
//! Contenders, all on the same scenarios of each map:
//! - gridplan `astar`, `jps` and `improved_astar` (the paper preset: 16-8 neighbours, adaptive
//!   weight, turn penalty, bidirectional search, Bezier smoothing — not optimal), each through
//!   [`plan_into`] with one reused [`Scratch`] and [`Plan`], as a service worker runs them;
//! - the `pathfinding` crate's `astar`: a clean textbook A* (binary heap, hash map of parents)
//!   under the same rules — eight neighbours, √2 diagonals, no corner cutting, octile
//!   heuristic — with successors built straight from [`Grid::is_free`]. It is the baseline every
//!   speed-up is measured against;
//! - the `grid_pathfinding` crate's JPS. **It lets paths cut corners**, so it solves an easier
//!   problem and its paths are not comparable: only its time is reported, labelled as such. It
//!   is timed returning its jump points (its cheapest output), its connected-component tables
//!   built beforehand.
//!
//! Fairness: `astar`, `jps` and `pathfinding` are checked to return the published optimal
//! length on every scenario before anything is timed, so nothing can win by being wrong.
//! `pathfinding` has no reusable memory, so it allocates its heap and parent map per query;
//! ours reuse theirs, which is the point of the design.
//!
//! Workload: on each map, `n` scenarios spread evenly over the scenario file (rows come in
//! bucket order, so every difficulty bucket is represented; the small maps have fewer rows than
//! `n` and run them all). One timing covers a whole scenario set for one planner, so the ratios
//! are ratios of summed search time, as the targets are defined.
//!
//! Output:
//! 1. criterion groups, one per map and planner (statistics, change detection between runs);
//! 2. a summary table: the median over several repetitions, the planners alternating inside
//!    each repetition so that machine noise hits all of them alike, with the speed-up of each
//!    over `pathfinding`;
//! 3. the targets of issue 4 against Warthog, the C++ reference (`astar` faster than Warthog's
//!    A*; `jps` at least half of Warthog jps2's speed-up on every map and at least equal on half
//!    of them; `jps` never slower than our `astar`);
//! 4. `jps` corner to corner on a generated 8192 × 8192 random map, against the default plan
//!    timeout (too large for a jump table: this is the online scan).
//!
//! Each map gets its jump table first, as the service builds it when a map is stored; the build
//! time is printed with the verification line.
//!
//! Run: `cargo bench --bench compare` (200 scenarios per map; about 25 minutes on the 2-core
//! development machine, most of it in `pathfinding` and `improved_astar`). Quick mode (25
//! scenarios per map, short criterion runs, 3 repetitions; about 3 minutes):
//! `GRIDPLAN_BENCH_QUICK=1 cargo bench --bench compare`. Under `cargo test --benches` criterion
//! runs each benchmark once on 10 scenarios per map and the tables are skipped.

use criterion::{Criterion, SamplingMode};
use grid_pathfinding::PathingGrid;
use grid_util::grid::ValueGrid;
use grid_util::point::Point;
use gridplan::config::DEFAULT_PLAN_TIMEOUT_MS;
use gridplan::grid::{random_map, Cell, Grid};
use gridplan::scen::{matches_optimal, Scenario};
use gridplan::search::{
    plan_into, Algorithm, MapView, Plan, PreparedMap, Preset, Query, Scratch, Stop,
};
use ordered_float::OrderedFloat;
use std::f64::consts::SQRT_2;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The list of the 13 maps and their loader, shared with the tests.
#[path = "../common/movingai.rs"]
mod movingai;

/// Warthog's speed-ups over `pathfinding` on map `name`, measured on this machine kind
/// (issue 4: A*, online JPS "jps2"), where the issue gives them.
fn warthog(name: &str) -> Option<Warthog> {
    let (astar, jps2) = match name {
        "8room_000" => (1.8, 22.0),
        "AR0500SR" => (2.5, 105.0),
        "Boston_0_256" => (2.5, 45.0),
        "Boston_0_1024" => (2.9, 310.0),
        "Paris_1_512" => (3.2, 168.0),
        "den312d" => (2.0, 39.0),
        "maze512-32-9" => (2.4, 1580.0),
        "maze512-4-6" => (1.9, 77.0),
        "random512-20-0" => (1.7, 3.2),
        "random512-40-0" => (1.5, 3.6),
        _ => return None,
    };
    Some(Warthog { astar, jps2 })
}

/// Warthog's speed-ups over the `pathfinding` crate on one map.
#[derive(Clone, Copy)]
struct Warthog {
    astar: f64,
    jps2: f64,
}

/// How much work one run does.
struct Mode {
    /// Scenarios per map.
    scenarios: usize,
    /// Criterion warm-up per benchmark.
    warm_up: Duration,
    /// Criterion measurement target per benchmark (criterion stretches it when 10 samples do
    /// not fit).
    measurement: Duration,
    /// Repetitions of the summary timing loop; 0 skips the tables.
    repetitions: usize,
}

impl Mode {
    fn from_env() -> Self {
        let quick = std::env::var("GRIDPLAN_BENCH_QUICK").is_ok_and(|v| v == "1");
        if !benchmarking() {
            // `cargo test --benches`: criterion runs every function once; keep it a smoke test.
            Mode {
                scenarios: 10,
                warm_up: Duration::from_millis(1),
                measurement: Duration::from_millis(1),
                repetitions: 0,
            }
        } else if quick {
            Mode {
                scenarios: 25,
                warm_up: Duration::from_millis(100),
                measurement: Duration::from_millis(300),
                repetitions: 3,
            }
        } else {
            Mode {
                scenarios: 200,
                warm_up: Duration::from_millis(500),
                measurement: Duration::from_secs(2),
                repetitions: 5,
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

/// The contenders, in table order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Planner {
    PathfindingAstar,
    Astar,
    Jps,
    ImprovedAstar,
    GridPathfindingJps,
}

impl Planner {
    const ALL: [Planner; 5] = [
        Planner::PathfindingAstar,
        Planner::Astar,
        Planner::Jps,
        Planner::ImprovedAstar,
        Planner::GridPathfindingJps,
    ];

    fn name(self) -> &'static str {
        match self {
            Planner::PathfindingAstar => "pathfinding astar",
            Planner::Astar => "gridplan astar",
            Planner::Jps => "gridplan jps",
            Planner::ImprovedAstar => "gridplan improved_astar",
            Planner::GridPathfindingJps => "grid_pathfinding jps (cuts corners)",
        }
    }

    fn column(self) -> &'static str {
        match self {
            Planner::PathfindingAstar => "pathfinding",
            Planner::Astar => "astar",
            Planner::Jps => "jps",
            Planner::ImprovedAstar => "improved",
            Planner::GridPathfindingJps => "grid_pf*",
        }
    }
}

/// One map with its scenarios and each contender's view of it.
struct Workload {
    name: &'static str,
    warthog: Option<Warthog>,
    /// The map as the service stores it: with its jump table.
    map: PreparedMap,
    theirs_jps: PathingGrid,
    scenarios: Vec<Scenario>,
}

/// Reused memory for our planners, as one service worker keeps it.
#[derive(Default)]
struct Worker {
    scratch: Scratch,
    plan: Plan,
}

impl Workload {
    fn load(name: &'static str, n: usize) -> Self {
        let (grid, all) = movingai::load(name);
        let scenarios = movingai::spread(&all, n);
        Self {
            name,
            warthog: warthog(name),
            theirs_jps: pathing_grid(&grid),
            // As the service does when it stores a map.
            map: PreparedMap::new(grid),
            scenarios,
        }
    }

    /// Panics unless the optimal contenders return the published optimal length everywhere;
    /// returns the mean length ratio of `improved_astar` and of `grid_pathfinding` (whose paths
    /// cut corners) to the optimum, for the record.
    fn verify(&self, worker: &mut Worker) -> (f64, f64) {
        let (mut improved, mut cutting) = (0.0, 0.0);
        for (i, s) in self.scenarios.iter().enumerate() {
            for planner in [Planner::Astar, Planner::Jps, Planner::PathfindingAstar] {
                let cost = self.run_one(planner, s, worker);
                assert!(
                    matches_optimal(cost, s.optimal),
                    "{} scenario {i} {:?} -> {:?}: {} cost {cost}, published optimum {}",
                    self.name,
                    s.start,
                    s.goal,
                    planner.name(),
                    s.optimal
                );
            }
            let ratio = |cost: f64| {
                if s.optimal > 0.0 {
                    cost / s.optimal
                } else {
                    1.0
                }
            };
            improved += ratio(self.run_one(Planner::ImprovedAstar, s, worker));
            cutting += ratio(grid_pathfinding_path_length(&self.theirs_jps, s));
        }
        let n = self.scenarios.len() as f64;
        (improved / n, cutting / n)
    }

    /// One contender on one scenario; returns the path length so nothing is optimised away.
    fn run_one(&self, planner: Planner, s: &Scenario, worker: &mut Worker) -> f64 {
        match planner {
            Planner::Astar => ours(&self.map, &Query::new(s.start, s.goal), worker),
            Planner::Jps => ours(
                &self.map,
                &Query {
                    algorithm: Algorithm::Jps,
                    ..Query::new(s.start, s.goal)
                },
                worker,
            ),
            Planner::ImprovedAstar => {
                ours(&self.map, &Preset::Paper.query(s.start, s.goal), worker)
            }
            Planner::PathfindingAstar => pathfinding_astar(self.map.grid(), s),
            Planner::GridPathfindingJps => grid_pathfinding_jps(&self.theirs_jps, s),
        }
    }

    /// One contender over the whole scenario set.
    fn run_set(&self, planner: Planner, worker: &mut Worker) -> f64 {
        self.scenarios
            .iter()
            .map(|s| self.run_one(planner, black_box(s), worker))
            .sum()
    }
}

/// Our planner through the allocation-free entry point.
fn ours<'a>(map: impl Into<MapView<'a>>, query: &Query, worker: &mut Worker) -> f64 {
    plan_into(
        map,
        query,
        &mut worker.scratch,
        &Stop::never(),
        &mut worker.plan,
    )
    .expect("every benchmark scenario has a path");
    worker.plan.cost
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

/// `pathfinding::prelude::astar` under the Moving AI rules: a diagonal needs both orthogonally
/// adjacent cells free. Off-map coordinates wrap to huge values, which `is_free` rejects.
fn pathfinding_astar(grid: &Grid, s: &Scenario) -> f64 {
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

/// The same map for `grid_pathfinding`: blocked cells set, connected components built.
fn pathing_grid(grid: &Grid) -> PathingGrid {
    let mut theirs = PathingGrid::new(grid.width() as usize, grid.height() as usize, false);
    for y in 0..grid.height() {
        for x in 0..grid.width() {
            if !grid.is_free(Cell::new(x, y)) {
                theirs.set(x as i32, y as i32, true);
            }
        }
    }
    theirs.generate_components();
    theirs
}

/// `grid_pathfinding`'s JPS, returning its jump points; the length of the polyline through
/// them (octile distance between consecutive points, corner cuts and all).
fn grid_pathfinding_jps(theirs: &PathingGrid, s: &Scenario) -> f64 {
    let point = |c: Cell| Point::new(c.x as i32, c.y as i32);
    let waypoints = theirs
        .get_waypoints_single_goal(point(s.start), point(s.goal), false)
        .expect("every benchmark scenario has a path");
    waypoints
        .windows(2)
        .map(|w| {
            let dx = w[0].x.abs_diff(w[1].x) as f64;
            let dy = w[0].y.abs_diff(w[1].y) as f64;
            dx.max(dy) + (SQRT_2 - 1.0) * dx.min(dy)
        })
        .sum()
}

/// The length of `grid_pathfinding`'s full cell path (its waypoints walked step by step).
fn grid_pathfinding_path_length(theirs: &PathingGrid, s: &Scenario) -> f64 {
    let point = |c: Cell| Point::new(c.x as i32, c.y as i32);
    let path = theirs
        .get_path_single_goal(point(s.start), point(s.goal), false)
        .expect("every benchmark scenario has a path");
    path.windows(2)
        .map(|w| {
            if w[0].x != w[1].x && w[0].y != w[1].y {
                SQRT_2
            } else {
                1.0
            }
        })
        .sum()
}

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

/// Medians per map and planner, in `Planner::ALL` order.
struct Measured {
    map: &'static str,
    warthog: Option<Warthog>,
    scenarios: usize,
    medians: [Duration; 5],
}

impl Measured {
    fn of(&self, planner: Planner) -> Duration {
        self.medians[Planner::ALL.iter().position(|&p| p == planner).unwrap()]
    }

    /// Speed-up of `planner` over the `pathfinding` crate.
    fn speedup(&self, planner: Planner) -> f64 {
        self.of(Planner::PathfindingAstar).as_secs_f64() / self.of(planner).as_secs_f64()
    }
}

/// Times every planner on every map, alternating within each repetition.
fn measure(workloads: &[Workload], repetitions: usize, worker: &mut Worker) -> Vec<Measured> {
    workloads
        .iter()
        .map(|w| {
            let mut times: [Vec<Duration>; 5] = Default::default();
            for _ in 0..repetitions {
                for (i, &planner) in Planner::ALL.iter().enumerate() {
                    let t = Instant::now();
                    black_box(w.run_set(planner, worker));
                    times[i].push(t.elapsed());
                }
            }
            Measured {
                map: w.name,
                warthog: w.warthog,
                scenarios: w.scenarios.len(),
                medians: times.map(median),
            }
        })
        .collect()
}

fn print_summary(measured: &[Measured], repetitions: usize) {
    println!(
        "\nSummary: median time of each whole scenario set over {repetitions} repetitions \
         (planners alternating), and speed-up over the pathfinding crate's astar"
    );
    print!("{:<15} {:>5}", "map", "scen");
    for planner in Planner::ALL {
        print!(" {:>12}", planner.column());
    }
    for planner in &Planner::ALL[1..] {
        print!(" {:>9}", format!("{}x", planner.column()));
    }
    println!();
    let mut totals = [Duration::ZERO; 5];
    for m in measured {
        print!("{:<15} {:>5}", m.map, m.scenarios);
        for (i, t) in m.medians.iter().enumerate() {
            totals[i] += *t;
            print!(" {:>12.2?}", t);
        }
        for &planner in &Planner::ALL[1..] {
            print!(" {:>9.1}", m.speedup(planner));
        }
        println!();
    }
    print!(
        "{:<15} {:>5}",
        "all 13 maps",
        measured.iter().map(|m| m.scenarios).sum::<usize>()
    );
    for t in totals {
        print!(" {:>12.2?}", t);
    }
    for i in 1..5 {
        print!(
            " {:>9.1}",
            totals[0].as_secs_f64() / totals[i].as_secs_f64()
        );
    }
    println!();
    println!(
        "* grid_pathfinding lets paths cut corners: an easier problem, timed for reference only."
    );
}

fn print_targets(measured: &[Measured]) {
    println!(
        "\nIssue 4 targets (speed-ups over pathfinding; Warthog measured on this machine kind)"
    );
    println!(
        "{:<15} {:>7} {:>9} {:>6} {:>7} {:>9} {:>7} {:>11}",
        "map", "astar", "Warthog", "", "jps", "jps2", "", "jps/astar"
    );
    let (mut equal, mut rows, mut met) = (0, 0, true);
    for m in measured {
        let astar = m.speedup(Planner::Astar);
        let jps = m.speedup(Planner::Jps);
        let jps_over_astar = m.of(Planner::Astar).as_secs_f64() / m.of(Planner::Jps).as_secs_f64();
        let own = if jps_over_astar >= 1.0 {
            "ok"
        } else {
            "SLOWER"
        };
        met &= jps_over_astar >= 1.0;
        let Some(w) = m.warthog else {
            println!(
                "{:<15} {:>7.1} {:>9} {:>6} {:>7.1} {:>9} {:>7} {:>8.1} {own}",
                m.map, astar, "-", "", jps, "-", "", jps_over_astar
            );
            continue;
        };
        rows += 1;
        let astar_mark = if astar > w.astar { "ok" } else { "BELOW" };
        let jps_mark = if jps >= w.jps2 {
            equal += 1;
            ">= jps2"
        } else if jps >= w.jps2 / 2.0 {
            ">= half"
        } else {
            "BELOW"
        };
        met &= astar > w.astar && jps >= w.jps2 / 2.0;
        println!(
            "{:<15} {:>7.1} {:>9.1} {:>6} {:>7.1} {:>9.1} {:>7} {:>8.1} {own}",
            m.map, astar, w.astar, astar_mark, jps, w.jps2, jps_mark, jps_over_astar
        );
    }
    met &= 2 * equal >= rows;
    println!(
        "jps at least equal to jps2 on {equal} of {rows} maps (target: half); all targets {}",
        if met { "met" } else { "NOT met" }
    );
}

/// `jps` corner to corner on a generated 8192 × 8192 map with 20 % random obstacles.
fn print_large_map(repetitions: usize) {
    let size = 8192;
    let built = Instant::now();
    let grid = random_map(size, size, 0.2, 1);
    let built = built.elapsed();
    let query = Query {
        algorithm: Algorithm::Jps,
        ..Query::new(Cell::new(0, 0), Cell::new(size - 1, size - 1))
    };
    let mut worker = Worker::default();
    let times: Vec<Duration> = (0..repetitions.max(1))
        .map(|_| {
            let t = Instant::now();
            black_box(ours(&grid, &query, &mut worker));
            t.elapsed()
        })
        .collect();
    let timeout = Duration::from_millis(DEFAULT_PLAN_TIMEOUT_MS);
    let t = median(times);
    println!(
        "\n8192 x 8192 random map (20 % obstacles, generated in {built:.1?}): jps corner to corner \
         in {t:.2?} (median of {}), {} nodes expanded; default plan timeout {timeout:?}: {}; \
         search memory {} MB",
        repetitions.max(1),
        worker.plan.stats.counts.expanded,
        if t < timeout { "within" } else { "EXCEEDED" },
        worker.scratch.memory_bytes() / 1_000_000
    );
}

/// The machine, for the record next to the figures.
fn print_machine() {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    println!("\nMachine: {cpu}, {cores} cores available");
}

fn main() {
    let mode = Mode::from_env();
    let mut worker = Worker::default();
    // In name order, as the README's tables, rather than the list's slowest-first order.
    let mut names = movingai::MAPS;
    names.sort_unstable();
    let workloads: Vec<Workload> = names
        .into_iter()
        .map(|name| {
            let w = Workload::load(name, mode.scenarios);
            let (improved, cutting) = w.verify(&mut worker);
            if mode.repetitions > 0 {
                println!(
                    "{name}: {} scenarios verified; jump table built in {:.1?} ({} kB); \
                     mean length / optimum: improved_astar {improved:.4}, grid_pathfinding \
                     {cutting:.4}",
                    w.scenarios.len(),
                    w.map.jump_table_build_time().unwrap_or_default(),
                    w.map.jump_table().map_or(0, |t| t.memory_bytes() / 1000),
                );
            }
            w
        })
        .collect();

    let mut criterion = Criterion::default()
        .warm_up_time(mode.warm_up)
        .measurement_time(mode.measurement)
        .sample_size(10)
        .configure_from_args();
    for w in &workloads {
        let mut group = criterion.benchmark_group(format!("{}/{}", w.name, w.scenarios.len()));
        // An iteration takes from a millisecond to seconds: flat sampling runs the same number
        // of iterations per sample instead of a linear ramp that would take minutes.
        group.sampling_mode(SamplingMode::Flat);
        for planner in Planner::ALL {
            group.bench_function(planner.name(), |b| {
                b.iter(|| w.run_set(planner, &mut worker))
            });
        }
        group.finish();
    }
    criterion.final_summary();

    if mode.repetitions > 0 {
        print_machine();
        let measured = measure(&workloads, mode.repetitions, &mut worker);
        print_summary(&measured, mode.repetitions);
        print_targets(&measured);
        print_large_map(mode.repetitions.min(3));
    }
}
