//! Figures, not assertions: Theta* on Nav2's 2000 × 2000 planner-benchmark map, with no cost
//! layer, with a synthetic inflation layer, and with the real layer the costmaps bench plans on
//! (inflation 0.55 m, k = 3.0, inscribed radius 0, cells below 253 free), on pairs drawn the
//! way Nav2's `tools/planner_benchmarking/metrics.py` draws them. Each case ends with a digest
//! of every path (waypoints, cost and length bits) and the total expansions, so that a change
//! that must keep the results can be checked against the figures of the commit before it. Run
//! in release: `cargo test --release --lib theta_star::timing -- --ignored --nocapture`.

use super::tests::Rng;
use super::*;
use crate::grid::{load_nav2, parse_map_yaml, CostSpec, Inflation, MapLimits, MapParts};
use crate::search::{plan, Query, Scratch};
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::time::{Duration, Instant};

const MAP: &str = "../shared/robot-maps/100by100_10";
const RESOLUTION: f64 = 0.05;

/// A stand-in for Nav2's inflation until the real layer lands: a two-pass chamfer distance
/// (1, √2) to the nearest blocked cell, then Nav2's `computeCost` with inflation radius
/// 0.55 m, cost scaling factor 3.0 and inscribed radius 0.22 m. Returns the grid with the
/// inscribed cells blocked (the map store blocks cells at or above `lethal_cost` = 253).
fn inflated(grid: &Grid) -> (Grid, CostLayer) {
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    let mut d: Vec<f64> = (0..w * h)
        .map(|i| {
            let free = grid.is_free(Cell::new((i % w) as u32, (i / w) as u32));
            if free {
                f64::INFINITY
            } else {
                0.0
            }
        })
        .collect();
    let s2 = std::f64::consts::SQRT_2;
    let forward = [
        (-1isize, 0isize, 1.0),
        (0, -1, 1.0),
        (-1, -1, s2),
        (1, -1, s2),
    ];
    for pass in 0..2 {
        for k in 0..w * h {
            let i = if pass == 0 { k } else { w * h - 1 - k };
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            for &(dx, dy, step) in &forward {
                let (dx, dy) = if pass == 0 { (dx, dy) } else { (-dx, -dy) };
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
                    let candidate = d[ny as usize * w + nx as usize] + step;
                    if candidate < d[i] {
                        d[i] = candidate;
                    }
                }
            }
        }
    }
    let (radius, k, inscribed) = (0.55, 3.0, 0.22);
    let cells_out = (radius / RESOLUTION).ceil();
    let costs: Vec<u8> = d
        .iter()
        .map(|&d| {
            let metres = d * RESOLUTION;
            if d == 0.0 {
                CostLayer::LETHAL
            } else if metres <= inscribed {
                CostLayer::INSCRIBED
            } else if d <= cells_out {
                (252.0 * (-k * (metres - inscribed)).exp()) as u8
            } else {
                CostLayer::FREE
            }
        })
        .collect();
    let blocked = Grid::from_fn(w as u32, h as u32, |x, y| {
        costs[y as usize * w + x as usize] < CostLayer::INSCRIBED
    });
    (
        blocked,
        CostLayer::from_costs(w as u32, h as u32, costs).unwrap(),
    )
}

/// The costmaps bench's layer (`tests/benches/costmaps.rs`): Nav2's inflation at 0.55 m,
/// k = 3.0, a point robot; the grid frees the cells below 253 as the service's costed variant
/// does.
fn bench_layer(map: MapParts<'_>) -> (Grid, CostLayer) {
    let spec = CostSpec {
        inflation: Some(Inflation {
            inflation_radius: 0.55,
            cost_scaling_factor: 3.0,
            inscribed_radius: 0.0,
        }),
        ..Default::default()
    };
    let layer = CostLayer::build(map, &spec, || false).unwrap().unwrap();
    let w = layer.width() as usize;
    let grid = Grid::from_fn(layer.width(), layer.height(), |x, y| {
        layer.costs()[y as usize * w + x as usize] < CostLayer::INSCRIBED
    });
    (grid, layer)
}

/// 100 pairs as Nav2's benchmark draws them: cost below 210, at least 100 cells from the
/// border, more than 3 m apart (fixed seed).
fn pairs(grid: &Grid, layer: &CostLayer) -> Vec<(Cell, Cell)> {
    let mut rng = Rng(33);
    let (w, h) = (grid.width(), grid.height());
    let mut draw = || loop {
        let cell = Cell::new(100 + rng.below(w - 200), 100 + rng.below(h - 200));
        if grid.is_free(cell) && layer.cost(cell) < 210 {
            return cell;
        }
    };
    let mut out = Vec::new();
    while out.len() < 100 {
        let (start, goal) = (draw(), draw());
        let apart = f64::from(start.x.abs_diff(goal.x)).hypot(f64::from(start.y.abs_diff(goal.y)));
        if apart * RESOLUTION > 3.0 {
            out.push((start, goal));
        }
    }
    out
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn report(label: &str, mut times: Vec<f64>, mut expanded: Vec<f64>, mut lengths: Vec<f64>) {
    for v in [&mut times, &mut expanded, &mut lengths] {
        v.sort_by(f64::total_cmp);
    }
    println!(
        "{label:<34} median {:7.2} ms  p95 {:7.2} ms  expanded median {:8.0}  length median {:7.1} m",
        quantile(&times, 0.5),
        quantile(&times, 0.95),
        quantile(&expanded, 0.5),
        quantile(&lengths, 0.5) * RESOLUTION,
    );
}

/// The time this thread has spent on a CPU (`/proc/thread-self/schedstat`, Linux): summed over
/// all pairs it is much closer to what they take alone than the wall clock on a loaded machine.
fn cpu_time() -> Duration {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    let nanos = stat.split_whitespace().next().and_then(|n| n.parse().ok());
    Duration::from_nanos(nanos.unwrap_or(0))
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// One map, one line-of-sight walk, and the pairs planned on it.
struct Case<'a> {
    grid: &'a Grid,
    costs: Option<&'a CostLayer>,
    clearance: Option<&'a ConeClearance>,
    pairs: &'a [(Cell, Cell)],
}

impl Case<'_> {
    /// Plans every pair, then prints the figures and the digest of the paths.
    fn run(&self, label: &str, scratch: &mut ThetaScratch) {
        let (mut times, mut expanded, mut lengths) = (Vec::new(), Vec::new(), Vec::new());
        let mut digest = DefaultHasher::new();
        let cpu_before = cpu_time();
        for &(start, goal) in self.pairs {
            let mut counts = Counts::default();
            let began = Instant::now();
            let outcome = theta_star(
                self.grid,
                self.costs,
                self.clearance,
                &ThetaParams::default(),
                start,
                goal,
                scratch,
                &Stop::never(),
                &mut counts,
            );
            times.push(ms(began.elapsed()));
            expanded.push(counts.expanded as f64);
            match outcome {
                ThetaOutcome::Found(found) => {
                    lengths.push(found.length);
                    found.waypoints.hash(&mut digest);
                    found.cells.hash(&mut digest);
                    found.cost.to_bits().hash(&mut digest);
                    found.length.to_bits().hash(&mut digest);
                }
                other => panic!("{start:?} -> {goal:?}: {other:?}"),
            }
        }
        let total: f64 = expanded.iter().sum();
        let wall: f64 = times.iter().sum();
        report(label, times, expanded, lengths);
        println!(
            "{:<34} all pairs: {wall:.1} ms wall, {:.1} ms on a CPU",
            "",
            ms(cpu_time() - cpu_before)
        );
        println!(
            "{:<34} paths digest {:016x}, {total} expansions in all",
            "",
            digest.finish()
        );
    }
}

#[test]
#[ignore = "timing figures on a 2000 × 2000 map; run in release with --nocapture"]
fn theta_star_on_nav2s_benchmark_map() {
    let yaml = std::fs::read_to_string(format!("{MAP}.yaml")).unwrap();
    let image = std::fs::read(format!("{MAP}.pgm")).unwrap();
    let map = load_nav2(
        &parse_map_yaml(&yaml).unwrap(),
        &image,
        &MapLimits::default(),
    )
    .unwrap();
    let raw = map.grid();
    let built = Instant::now();
    let (grid, layer) = inflated(raw);
    println!(
        "synthetic inflation layer built in {:.0} ms",
        ms(built.elapsed())
    );
    let pairs = pairs(&grid, &layer);
    let (bench_grid, bench_costs) = bench_layer(map.parts());
    let bench_pairs = self::pairs(&bench_grid, &bench_costs);
    let mut scratch = ThetaScratch::default();
    for (label, grid, costs, pairs) in [
        ("no cost layer", raw, None, &pairs),
        ("inflated layer", &grid, Some(&layer), &pairs),
        (
            "bench's layer",
            &bench_grid,
            Some(&bench_costs),
            &bench_pairs,
        ),
    ] {
        let mut builds: Vec<f64> = (0..5)
            .map(|_| {
                let began = Instant::now();
                std::hint::black_box(ConeClearance::build(grid, costs));
                ms(began.elapsed())
            })
            .collect();
        builds.sort_by(f64::total_cmp);
        println!(
            "theta_star, {label}: cone field built in {:.1} ms (median of 5)",
            builds[2]
        );
        let clearance = ConeClearance::build(grid, costs);
        for (walk, clearance) in [("cell walk", None), ("jumps", Some(&clearance))] {
            let case = Case {
                grid,
                costs,
                clearance,
                pairs,
            };
            case.run(&format!("  {walk}"), &mut scratch);
        }
    }
    // The geometric 8-neighbour A* on the same pairs, for scale.
    let mut astar_scratch = Scratch::default();
    let (mut times, mut expanded, mut lengths) = (Vec::new(), Vec::new(), Vec::new());
    for &(start, goal) in &pairs {
        let began = Instant::now();
        let found = plan(
            raw,
            &Query::new(start, goal),
            &mut astar_scratch,
            &Stop::never(),
        )
        .unwrap();
        times.push(ms(began.elapsed()));
        expanded.push(found.stats.counts.expanded as f64);
        lengths.push(found.cost);
    }
    report("astar (geometric), no cost layer", times, expanded, lengths);
    println!("theta scratch: {} MB", scratch.memory_bytes() / 1_000_000);
}
