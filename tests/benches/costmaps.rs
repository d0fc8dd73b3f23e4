//! Benchmark: planning on Nav2 costmaps (issue 10, "Benchmark" and "How cost grows with the
//! map"), in one run.
//!
//! **Robot map.** `../shared/robot-maps/100by100_10` (2000 × 2000 cells at 5 cm) with Nav2's
//! inflation at 0.55 m, `cost_scaling_factor` 3.0 (the Smac README's advice), inscribed radius
//! 0, planned on as the service plans on it: the costed map of [`Variant::build`], whose free
//! cells are those below 253. The start/goal pairs are Nav2's planner benchmark's
//! (`tools/planner_benchmarking/metrics.py`, see [`nav2_pairs`]), and as there a pair is kept
//! only when every contender finds a path. Contenders, on the same pairs in the same run:
//! - gridplan's cost-aware `astar` (optimal under Smac 2D's model, `cost_travel_multiplier`
//!   2.0), `theta_star` (Nav2's Theta* weights) and `improved_astar` (the paper preset; not
//!   optimal), through [`plan_into`] with one reused [`Scratch`] and [`Plan`], as a service
//!   worker runs them;
//! - the `pathfinding` crate's `astar` under the same model ([`crate_astar`]), checked to reach
//!   the same objective as ours (1e-9 relative) on every pair before anything is timed.
//!
//! The cost layer's build ([`CostLayer::build`]) is timed on its own and as the whole costed
//! variant (layer plus costed grid).
//!
//! **Scaling** ([`scaling`]): cost-aware `astar` on generated warehouse sites up to 6000 × 4000.
//!
//! Output, in the house style of `compare.rs`: criterion groups (one query per iteration,
//! cycling through the pairs), then summary tables of medians over alternating repetitions,
//! then the targets, printed as met or not met, never asserted: timings depend on the
//! machine and its load.
//!
//! Run (about 4 minutes on the 2-core development machine, shared, at load 4 to 9):
//! `cargo bench --bench costmaps -- --warm-up-time 1 --measurement-time 3`.
//! Under `cargo test --benches` criterion runs each benchmark once, on 5 pairs and the
//! smallest site, and the tables are skipped.

use criterion::{Criterion, SamplingMode};
use gridplan::grid::{CostLayer, CostSpec, Inflation, MapLimits};
use gridplan::maps::{load_nav2_file, CostVariant, Variant};
use gridplan::search::{plan_into, Plan, PlanError, PreparedMap, Query, Scratch, Stop};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

#[path = "costmaps/chart.rs"]
mod chart;
#[path = "costmaps/crate_astar.rs"]
mod crate_astar;
#[path = "costmaps/nav2_pairs.rs"]
mod nav2_pairs;
#[path = "costmaps/robot_map.rs"]
mod robot_map;
#[path = "costmaps/scaling.rs"]
mod scaling;
#[path = "costmaps/warehouse.rs"]
mod warehouse;

/// The robot map, relative to the repository root.
const MAP: &str = "../shared/robot-maps/100by100_10.yaml";

/// The benchmark's inflation: Nav2's radius, the Smac README's scaling factor, a point robot.
const INFLATION: Inflation = Inflation {
    inflation_radius: 0.55,
    cost_scaling_factor: 3.0,
    inscribed_radius: 0.0,
};

/// The variant every plan here runs on: the inflated cost layer, cells below 253 free.
fn costed_variant() -> Variant {
    Variant {
        costs: Some(CostVariant {
            inflation: Some(INFLATION),
            use_map_costs: false,
            keepout: None,
            lethal_cost: CostLayer::INSCRIBED,
        }),
        ..Variant::BASE
    }
}

/// How much work one run does.
struct Mode {
    /// Start/goal pairs on the robot map.
    pairs: usize,
    /// Repetitions of the summary timing loops; 0 skips the tables.
    repetitions: usize,
    /// Cost layer builds timed per map.
    builds: usize,
    /// The warehouse sites.
    sites: &'static [(u32, u32)],
    /// Random pairs per site.
    site_pairs: usize,
}

impl Mode {
    fn from_env() -> Self {
        if benchmarking() {
            Mode {
                pairs: 100,
                repetitions: 3,
                builds: 11,
                sites: &scaling::SIZES,
                site_pairs: scaling::PAIRS,
            }
        } else {
            // `cargo test --benches`: criterion runs every function once; keep it a smoke test.
            Mode {
                pairs: 5,
                repetitions: 0,
                builds: 1,
                sites: &scaling::SIZES[..1],
                site_pairs: 2,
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

/// Reused memory for our planners, as one service worker keeps it.
#[derive(Default)]
pub struct Worker {
    scratch: Scratch,
    plan: Plan,
}

/// Our planner through the allocation-free entry point: the objective (the weighted cost on a
/// cost layer), `None` when there is no path. Any other error is a bug in the benchmark.
fn ours(map: &PreparedMap, query: &Query, worker: &mut Worker) -> Option<f64> {
    let plan = &mut worker.plan;
    match plan_into(map, query, &mut worker.scratch, &Stop::never(), plan) {
        Ok(()) => Some(plan.weighted_cost.unwrap_or(plan.cost)),
        Err(PlanError::NoPath(_)) => None,
        Err(e) => panic!("{query:?}: {e}"),
    }
}

/// Median (upper median of an even count).
fn median<T: Ord>(mut values: Vec<T>) -> T {
    values.sort();
    values.swap_remove(values.len() / 2)
}

/// The nearest-rank `p`-th percentile.
fn percentile<T: Ord>(mut values: Vec<T>, p: usize) -> T {
    values.sort();
    let rank = (values.len() * p).div_ceil(100).max(1);
    values.swap_remove(rank - 1)
}

/// A duration in milliseconds, to two decimals.
fn ms(d: Duration) -> String {
    format!("{:.2} ms", d.as_secs_f64() * 1e3)
}

/// One target of the issue, printed as met or not.
fn target(what: &str, met: bool, measured: &str) {
    let verdict = if met { "met" } else { "NOT met" };
    println!("  target {what}: {verdict} ({measured})");
}

/// Median time of `builds` cost-layer builds and of `builds` whole costed variants of `base`.
fn build_times(base: &PreparedMap, builds: usize) -> (Duration, Duration) {
    let spec = CostSpec {
        inflation: Some(INFLATION),
        ..Default::default()
    };
    let mut layer = Vec::new();
    let mut variant = Vec::new();
    for _ in 0..builds {
        let t = Instant::now();
        black_box(CostLayer::build(base.parts(), &spec, || false).ok());
        layer.push(t.elapsed());
        let t = Instant::now();
        black_box(costed_variant().build(base));
        variant.push(t.elapsed());
    }
    (median(layer), median(variant))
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
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let load: Vec<&str> = load.split_whitespace().take(3).collect();
    println!(
        "\nMachine: {cpu}, {cores} cores available, load average {}",
        load.join(" ")
    );
}

fn main() {
    // Refuse to run on pairs other than Nav2's.
    nav2_pairs::check_against_python();
    let mode = Mode::from_env();
    let mut worker = Worker::default();

    let data = load_nav2_file(Path::new(MAP), &MapLimits::default()).expect("the robot map loads");
    let base = PreparedMap::plain_data(data);
    let robot = robot_map::Workload::new(&base, mode.pairs, &mut worker);
    let sites: Vec<scaling::Site> = mode
        .sites
        .iter()
        .map(|&(w, h)| scaling::Site::new(w, h, mode.site_pairs, &mut worker))
        .collect();

    let mut criterion = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(10)
        .configure_from_args();
    {
        let mut group = criterion.benchmark_group(format!(
            "100by100_10 costed, one query of {} pairs",
            robot.pairs.len()
        ));
        // From tens of microseconds to a second a query: flat sampling runs the same number of
        // iterations per sample instead of a linear ramp that would take minutes.
        group.sampling_mode(SamplingMode::Flat);
        for planner in robot_map::Planner::ALL {
            let mut next = 0;
            group.bench_function(planner.name(), |b| {
                b.iter(|| {
                    let pair = robot.pairs[next % robot.pairs.len()];
                    next += 1;
                    robot.run(planner, pair, &mut worker)
                })
            });
        }
        let spec = CostSpec {
            inflation: Some(INFLATION),
            ..Default::default()
        };
        group.bench_function("cost layer build", |b| {
            b.iter(|| CostLayer::build(base.parts(), &spec, || false).ok())
        });
        group.finish();
    }
    {
        let mut group = criterion.benchmark_group("warehouse corner to corner, astar");
        group.sampling_mode(SamplingMode::Flat);
        for site in &sites {
            let query = site.corner_query();
            group.bench_function(site.name(), |b| {
                b.iter(|| ours(&site.costed, &query, &mut worker))
            });
        }
        group.finish();
    }
    criterion.final_summary();

    if mode.repetitions > 0 {
        print_machine();
        let (layer, variant) = build_times(&base, mode.builds);
        let measured = robot.measure(mode.repetitions, &mut worker);
        robot.print(&measured, mode.repetitions, (layer, variant), mode.builds);
        let rows: Vec<scaling::Row> = sites
            .iter()
            .map(|site| scaling::measure(site, 5, mode.repetitions, &mut worker))
            .collect();
        scaling::print(&rows, mode.repetitions, 5);
    }
}
