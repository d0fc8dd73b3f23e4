//! Smoothed curves are truly collision-free (issue 9): every segment of every returned
//! `smoothed` polyline, judged by the harness's exact rational checker
//! (`tests/common/curve_check.rs`), stays out of the open interior of every blocked cell and on
//! the map — on random grids for every smoothing-capable configuration, and on Moving AI maps.
//!
//! A held-out check had found Bezier curves clipping blocked cells between their samples
//! (sampling at ≤ 0.1 cells is not enough); these tests fail on that smoother.
//!
//! Run: `cargo test --release --test smoothed_curves` (debug works too, more slowly).

mod common;

use common::curve_check::{check_polyline, deepest_intrusion, Point};
use common::movingai::{load, spread};
use common::{check_cells, plan_on, Occupancy, Rules};
use gridplan::grid::{Cell, Grid};
use gridplan::path::SAMPLE_SPACING;
use gridplan::search::{Algorithm, CornerRule, Neighborhood, Preset, Query, Smoothing};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};

/// A fixed-seed configuration: same cases on every run, nothing written to disk.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x6265_7a69_6572), // "bezier"
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A random map with two free endpoints, kept as plain booleans for the checker.
#[derive(Clone)]
struct Case {
    width: u32,
    height: u32,
    /// Row-major, `true` = free.
    free: Vec<bool>,
    start: Cell,
    goal: Cell,
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "Case {}x{}", self.width, self.height)?;
        for y in 0..self.height {
            let row: String = (0..self.width)
                .map(|x| match Cell::new(x, y) {
                    c if c == self.start => 'S',
                    c if c == self.goal => 'G',
                    _ if self.free[(y * self.width + x) as usize] => '.',
                    _ => '@',
                })
                .collect();
            writeln!(f, "  {row}")?;
        }
        Ok(())
    }
}

impl Occupancy for Case {
    fn size(&self) -> (i64, i64) {
        (self.width as i64, self.height as i64)
    }

    fn is_free(&self, x: i64, y: i64) -> bool {
        (0..self.width as i64).contains(&x)
            && (0..self.height as i64).contains(&y)
            && self.free[(y * self.width as i64 + x) as usize]
    }
}

/// Grids of 3..=30 cells a side, either noise (density up to 0.45) or up to six solid
/// rectangles: paths round a rectangle's corner with long legs, where a full-size curve cuts
/// into the obstacle, and hug diagonal rows of blocked cells under the paper's corner rule.
fn case() -> impl Strategy<Value = Case> {
    (3u32..=30, 3u32..=30).prop_flat_map(|(width, height)| {
        let cells = (width * height) as usize;
        let noise = (0.0f64..0.45)
            .prop_flat_map(move |d| vec(prop::bool::weighted(d), cells))
            .boxed();
        let rectangle = (0..width, 0..height, 1..=width / 2 + 1, 1..=height / 2 + 1);
        let rectangles = vec(rectangle, 1..=6)
            .prop_map(move |rects| {
                let mut blocked = vec![false; cells];
                for (x0, y0, w, h) in rects {
                    for y in y0..(y0 + h).min(height) {
                        for x in x0..(x0 + w).min(width) {
                            blocked[(y * width + x) as usize] = true;
                        }
                    }
                }
                blocked
            })
            .boxed();
        (prop_oneof![noise, rectangles], 0..cells, 0..cells).prop_map(move |(blocked, s, g)| {
            let mut free: Vec<bool> = blocked.into_iter().map(|b| !b).collect();
            free[s] = true;
            free[g] = true;
            let cell = |i: usize| Cell::new(i as u32 % width, i as u32 / width);
            Case {
                width,
                height,
                free,
                start: cell(s),
                goal: cell(g),
            }
        })
    })
}

/// Every configuration that smooths: each planner and neighbourhood under both corner rules
/// where the planner takes them, and both `improved_astar` presets.
fn settings(start: Cell, goal: Cell) -> Vec<Query> {
    let bezier = |q: Query| Query {
        smoothing: Smoothing::Bezier,
        ..q
    };
    let mut out = Vec::new();
    for algorithm in [Algorithm::AStar, Algorithm::ImprovedAStar] {
        for neighborhood in [
            Neighborhood::Four,
            Neighborhood::Eight,
            Neighborhood::Sixteen,
            Neighborhood::SixteenEight,
        ] {
            for corner_rule in [CornerRule::NoCut, CornerRule::Paper] {
                out.push(bezier(Query {
                    algorithm,
                    neighborhood,
                    corner_rule,
                    ..Query::new(start, goal)
                }));
            }
        }
    }
    out.push(bezier(Query {
        algorithm: Algorithm::Dijkstra,
        corner_rule: CornerRule::Paper,
        ..Query::new(start, goal)
    }));
    out.push(bezier(Query {
        algorithm: Algorithm::Jps,
        ..Query::new(start, goal)
    }));
    out.push(Preset::Paper.query(start, goal));
    out.push(Preset::Balanced.query(start, goal));
    out
}

fn centre(c: Cell) -> Point {
    (c.x as f64, c.y as f64)
}

/// Everything promised of one smoothed plan, on the map as `map` (the checker's own copy).
fn check_plan(map: &(impl Occupancy + ?Sized), grid: &Grid, q: &Query) -> Result<(), String> {
    let Ok(plan) = plan_on(grid, q) else {
        return Ok(()); // no path: nothing to smooth
    };
    check_cells(map, &plan.path, q.start, q.goal, Rules::of(q))?;
    let waypoints = plan.waypoints.ok_or("no waypoints")?;
    let sharp: Vec<Point> = waypoints.iter().map(|&c| centre(c)).collect();
    check_polyline(map, &sharp).map_err(|e| format!("waypoint polyline: {e}"))?;
    let curve = plan.smoothed.ok_or("no smoothed curve")?;
    check_polyline(map, &curve).map_err(|e| format!("smoothed: {e}"))?;
    if curve.first() != Some(&centre(q.start)) || curve.last() != Some(&centre(q.goal)) {
        return Err(format!(
            "the curve does not run from start to goal: {curve:?}"
        ));
    }
    let gap = curve
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .fold(0.0, f64::max);
    if gap > SAMPLE_SPACING + 1e-12 {
        return Err(format!("points {gap} apart"));
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(300))]

    /// Every returned curve passes the exact check, on every configuration that smooths.
    #[test]
    fn smoothed_polylines_never_enter_blocked_cells(case in case()) {
        let grid = Grid::from_fn(case.width, case.height, |x, y| {
            case.free[(y * case.width + x) as usize]
        });
        for q in settings(case.start, case.goal) {
            if let Err(why) = check_plan(&case, &grid, &q) {
                return Err(TestCaseError::fail(format!("{q:?}: {why}")));
            }
        }
    }
}

/// A coordinate near the half-integer lattice `k / 2` where cell edges, corners and centres
/// lie: exactly on it, one unit in the last place either side, 1e-12 either side, or anywhere
/// within half a cell.
fn coordinate(max: i32) -> impl Strategy<Value = f64> {
    (-2..=2 * max + 1, 0u8..7, -0.5f64..0.5).prop_map(|(k, nudge, r)| {
        let v = k as f64 / 2.0;
        match nudge {
            0 | 1 => v,
            2 => next_up(v),
            3 => -next_up(-v),
            4 => v + 1e-12,
            5 => v - 1e-12,
            _ => v + r,
        }
    })
}

/// The next `f64` above `v` (`f64::next_up` is newer than the crate's MSRV).
fn next_up(v: f64) -> f64 {
    match v {
        0.0 => f64::from_bits(1),
        _ if v > 0.0 => f64::from_bits(v.to_bits() + 1),
        _ => f64::from_bits(v.to_bits() - 1),
    }
}

proptest! {
    #![proptest_config(config(3000))]

    /// The crate's check and the harness's rational one agree on every segment: random maps,
    /// and segments whose ends sit on or a hair off cell edges and corners, half of them along
    /// a diagonal or straight line through lattice points, where exactness matters most.
    #[test]
    fn the_core_check_agrees_with_the_rational_one(
        case in case(),
        p in (coordinate(30), coordinate(30)),
        q in (coordinate(30), coordinate(30)),
        along in 0u8..4,
        k in -6i32..=6,
    ) {
        let grid = Grid::from_fn(case.width, case.height, |x, y| {
            case.free[(y * case.width + x) as usize]
        });
        let q = match along {
            0 => (p.0 + k as f64, p.1 + k as f64),
            1 => (p.0 + k as f64, p.1 - k as f64),
            _ => q,
        };
        let core = gridplan::path::segment_clear(&grid, p, q);
        let exact = check_polyline(&case, &[p, q]);
        prop_assert_eq!(core, exact.is_ok(), "{:?} -> {:?}: {:?}", p, q, exact);
    }
}

/// The held-out check, on 512 × 512 Moving AI maps: 50 scenarios spread over each of
/// four maps, planned with the default A* and with the paper's preset (its corner rule), all
/// smoothed. Prints how many plans entered blocked cells and how deep, then asserts none did.
#[test]
fn moving_ai_curves_enter_no_blocked_cell() {
    let maps = ["Paris_1_512", "8room_000", "random512-20-0", "maze512-32-9"];
    type MakeQuery = fn(Cell, Cell) -> Query;
    let configs: [(&str, MakeQuery); 2] = [
        ("astar 8 no_cut", |s, g| Query {
            smoothing: Smoothing::Bezier,
            ..Query::new(s, g)
        }),
        ("improved_astar paper", |s, g| Preset::Paper.query(s, g)),
    ];
    let mut failures = Vec::new();
    for (name, make) in configs {
        let (mut plans, mut entered, mut deepest) = (0, 0, 0.0f64);
        for map in maps {
            let (grid, scenarios) = load(map);
            for s in spread(&scenarios, 50) {
                let q = make(s.start, s.goal);
                let Ok(plan) = plan_on(&grid, &q) else {
                    continue;
                };
                plans += 1;
                let curve = plan.smoothed.expect("smoothing was asked for");
                if let Some(depth) = deepest_intrusion(&grid, &curve) {
                    entered += 1;
                    deepest = deepest.max(depth);
                }
                if let Err(why) = check_polyline(&grid, &curve) {
                    failures.push(format!("{name} on {map} {:?}: {why}", (s.start, s.goal)));
                }
            }
        }
        eprintln!("{name}: {entered} of {plans} smoothed plans enter a blocked cell, deepest {deepest:.4} cells");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
