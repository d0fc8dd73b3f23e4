//! Figures, not assertions: the cost-aware `astar` on the two workloads of issue 10 that its
//! speed is judged by, for measuring a change to its loop without the whole criterion bench.
//!
//! - the 6000 × 4000 warehouse (`benches/costmaps/warehouse.rs`) corner to corner, with the
//!   benchmark's inflation (0.55 m, k = 3.0, `cost_travel_multiplier` 2): median of
//!   [`CORNER_RUNS`] plans, expansions and generated nodes;
//! - `100by100_10` on Nav2's benchmark pairs (`benches/costmaps/nav2_pairs.rs`): median and p95
//!   over the pairs of the median of [`PAIR_RUNS`] runs each.
//!
//! Both plan through [`plan_into`] with one reused [`Scratch`], as a service worker does. With
//! `GRIDPLAN_TIMING_OBJECTIVES=FILE` the objective of every plan is written to `FILE`, one a
//! line, so that two builds can be checked to agree (the objective is the true, unrounded cost
//! of the path found: a change that keeps the search exact keeps it to 1e-9 relative).
//!
//! Run: `cargo test --release --test costed_timing -- --ignored --nocapture`.

#[path = "benches/costmaps/nav2_pairs.rs"]
mod nav2_pairs;
#[path = "benches/costmaps/warehouse.rs"]
mod warehouse;

use gridplan::grid::{CostLayer, Frame, Inflation, MapLimits, Origin};
use gridplan::maps::{load_nav2_file, CostVariant, Variant};
use gridplan::search::{plan_into, Plan, PlanError, PreparedMap, Query, Scratch, Stop};
use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

const ROBOT_MAP: &str = "../shared/robot-maps/100by100_10.yaml";
const CORNER_RUNS: usize = 5;
const PAIR_RUNS: usize = 3;
const PAIRS: usize = 100;

/// The benchmark's variant: Nav2's radius, the Smac README's scaling factor, a point robot,
/// cells below the inscribed cost free.
fn costed_variant() -> Variant {
    Variant {
        costs: Some(CostVariant {
            inflation: Some(Inflation {
                inflation_radius: 0.55,
                cost_scaling_factor: 3.0,
                inscribed_radius: 0.0,
            }),
            use_map_costs: false,
            keepout: None,
            lethal_cost: CostLayer::INSCRIBED,
        }),
        ..Variant::BASE
    }
}

/// The time this thread has spent on a CPU (`/proc/thread-self/schedstat`, Linux): on a
/// loaded machine it is much closer to what a plan takes alone than the wall clock is.
fn cpu_time() -> Duration {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    let nanos = stat.split_whitespace().next().and_then(|n| n.parse().ok());
    Duration::from_nanos(nanos.unwrap_or(0))
}

/// One plan: its wall-clock and CPU time, or `None` when there is no path.
fn run(
    map: &PreparedMap,
    query: &Query,
    scratch: &mut Scratch,
    plan: &mut Plan,
) -> Option<(Duration, Duration)> {
    let (began, cpu) = (Instant::now(), cpu_time());
    match plan_into(map, query, scratch, &Stop::never(), plan) {
        Ok(()) => Some((began.elapsed(), cpu_time() - cpu)),
        Err(PlanError::NoPath(_)) => None,
        Err(e) => panic!("{query:?}: {e}"),
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn median(mut values: Vec<Duration>) -> Duration {
    values.sort();
    values[values.len() / 2]
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg").unwrap_or_default()
}

#[test]
#[ignore = "timing figures on 24 M and 4 M cell maps; run in release with --nocapture"]
fn costed_astar_timing() {
    nav2_pairs::check_against_python();
    let mut scratch = Scratch::default();
    let mut plan = Plan::default();
    let mut objectives = String::new();

    let (width, height) = (6000, 4000);
    let frame = Frame::new(
        warehouse::RESOLUTION,
        Origin {
            x: 0.0,
            y: 0.0,
            yaw: 0.0,
        },
    )
    .unwrap();
    let built = Instant::now();
    let base = PreparedMap::plain(warehouse::site(width, height)).with_frame(Some(frame));
    let site = costed_variant().build(&base);
    drop(base);
    println!(
        "warehouse 6000 x 4000 built in {:.0} ms",
        ms(built.elapsed())
    );
    let (start, goal) = warehouse::corners(width, height);
    let corner = Query::new(start, goal);
    let (times, cpu): (Vec<Duration>, Vec<Duration>) = (0..CORNER_RUNS)
        .map(|_| run(&site, &corner, &mut scratch, &mut plan).expect("the corners are connected"))
        .unzip();
    let objective = plan.weighted_cost.unwrap_or(plan.cost);
    writeln!(objectives, "{objective:.12}").unwrap();
    println!(
        "corner to corner: median {:.1} ms, CPU median {:.1} ms (wall runs {:?} ms), expanded {}, \
         generated {}, objective {objective:.6}",
        ms(median(times.clone())),
        ms(median(cpu)),
        times.iter().map(|&t| ms(t).round()).collect::<Vec<_>>(),
        plan.stats.counts.expanded,
        plan.stats.counts.generated,
    );
    drop(site);

    let data = load_nav2_file(Path::new(ROBOT_MAP), &MapLimits::default()).unwrap();
    let robot = costed_variant().build(&PreparedMap::plain_data(data));
    let layer = robot.costs().unwrap();
    let (w, h) = (robot.grid().width(), robot.grid().height());
    let pairs = nav2_pairs::draw(w, h, 0.05, |c| layer.cost(c), PAIRS);
    let (mut times, mut cpu, mut expanded) = (Vec::new(), Vec::new(), Vec::new());
    for (s, g) in pairs {
        let query = Query::new(s, g);
        let runs: Option<Vec<(Duration, Duration)>> = (0..PAIR_RUNS)
            .map(|_| run(&robot, &query, &mut scratch, &mut plan))
            .collect();
        let Some(runs) = runs else { continue };
        let (wall, on_cpu): (Vec<Duration>, Vec<Duration>) = runs.into_iter().unzip();
        times.push(median(wall));
        cpu.push(median(on_cpu));
        expanded.push(plan.stats.counts.expanded);
        writeln!(
            objectives,
            "{:.12}",
            plan.weighted_cost.unwrap_or(plan.cost)
        )
        .unwrap();
    }
    let pairs = times.len();
    times.sort();
    cpu.sort();
    expanded.sort();
    let p95 = (pairs * 95).div_ceil(100) - 1;
    println!(
        "100by100_10, {pairs} Nav2 pairs: median {:.2} ms, p95 {:.2} ms, CPU median {:.2} ms, \
         CPU p95 {:.2} ms, expanded median {}, total {}",
        ms(times[pairs / 2]),
        ms(times[p95]),
        ms(cpu[pairs / 2]),
        ms(cpu[p95]),
        expanded[pairs / 2],
        expanded.iter().sum::<u64>(),
    );
    println!("load average {}", load().trim());
    if let Ok(file) = std::env::var("GRIDPLAN_TIMING_OBJECTIVES") {
        std::fs::write(file, objectives).unwrap();
    }
}
