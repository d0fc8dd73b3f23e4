//! Cost-aware planning against a plain reference on random costmaps.
//!
//! The cost-aware A* rounds its weights onto a per-query power-of-two grid so that its `f64`
//! sums are exact (see `src/search/costed.rs`), reads the layer through padded-index offsets,
//! and shares its scratch stamps with the uniform planners; the improved A* mirrors its edge
//! costs in the backward search. Each of those can be wrong without an example noticing. The
//! reference (`tests/common/costmap.rs`) is a textbook Dijkstra (a `BinaryHeap`, `f64`, the moves written out) that reads
//! the case's own cost bytes, never the `Grid` or the `CostLayer`, with Smac 2D's model: a move
//! of length `len` into a cell of cost `c` costs `len · (1 + m · c / 252)`.
//!
//! Cases are up to 40 × 40 cells, half of them drawn from a small palette of costs (many equal
//! costs, so many equally good paths), with multipliers 0, 1e-3, 2, 1000 or anything in 0..10.
//! The grid blocks every cell of cost 253 or more (unknown, 255, only when the case allows
//! unknown space; then it costs 255 like any other value). Fixed seed, no persistence files.
//!
//! Run: `cargo test --release --test costed`.

mod common;

use common::costmap::{reference, step_cost, weighted_cost, Costmap};
use common::{check_cells, reference_cost, Rules};
use gridplan::grid::{Cell, CostLayer, Grid};
use gridplan::search::{
    plan, Algorithm, Heuristic, MapView, Meeting, Neighborhood, Plan, PlanError, PreparedMap,
    Preset, Query, QueryError, Scratch, Stop, COSTED_BYTES_PER_CELL,
};
use ordered_float::OrderedFloat;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::select;
use proptest::test_runner::{RngAlgorithm, RngSeed};
use std::sync::Arc;

/// Relative agreement demanded of least costs: the planner's rounding bound on these maps is
/// below 5e-10 (`costed.rs`), the reference's own far below that.
const TOLERANCE: f64 = 1e-9;

const MAX_SIDE: u32 = 40;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x636f_7374_6d61_7073), // "costmaps"
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// Costs drawn from a palette (many equal costs) or from the whole scale, mostly passable.
fn costmap() -> impl Strategy<Value = Costmap> {
    (1..=MAX_SIDE, 1..=MAX_SIDE, any::<bool>(), any::<bool>()).prop_flat_map(
        |(width, height, palette, allow_unknown)| {
            let cells = (width * height) as usize;
            let cost = if palette {
                select(vec![0u8, 0, 0, 0, 40, 40, 128, 252, 253, 254, 255]).boxed()
            } else {
                prop_oneof![6 => 0u8..=252, 1 => 253u8..=255].boxed()
            };
            (vec(cost, cells), 0..width, 0..height, 0..width, 0..height).prop_map(
                move |(mut costs, sx, sy, gx, gy)| {
                    for (x, y) in [(sx, sy), (gx, gy)] {
                        let c = &mut costs[(y * width + x) as usize];
                        if !Costmap::passable_cost(*c, allow_unknown) {
                            *c %= 253;
                        }
                    }
                    Costmap {
                        width,
                        height,
                        costs,
                        allow_unknown,
                        start: Cell::new(sx, sy),
                        goal: Cell::new(gx, gy),
                    }
                },
            )
        },
    )
}

fn multiplier() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1e-3), Just(2.0), Just(1000.0), 0.0f64..10.0]
}

/// Plans `query` on the costmap's grid with its layer.
fn plan_costed(map: &Costmap, query: &Query, scratch: &mut Scratch) -> Result<Plan, PlanError> {
    let (grid, layer) = (map.grid(), map.layer());
    plan(
        MapView::with_costs(&grid, &layer),
        query,
        scratch,
        &Stop::never(),
    )
}

/// Everything a plan on a costmap must satisfy whatever the planner: legal moves over passable
/// cells only, its length, its objective and its cell costs as recomputed here.
fn check_plan(map: &Costmap, query: &Query, plan: &Plan) -> Result<(), TestCaseError> {
    let length = check_cells(map, &plan.path, map.start, map.goal, Rules::of(query))
        .map_err(TestCaseError::fail)?;
    prop_assert!(close(plan.cost, length), "length {} vs {length}", plan.cost);
    for c in &plan.path {
        let cost = map.cost(c.x as i64, c.y as i64);
        prop_assert!(
            cost < 253 || (map.allow_unknown && cost == 255),
            "{c:?} costs {cost}"
        );
    }
    let weighted = plan
        .weighted_cost
        .expect("a costed plan has a weighted cost");
    let recomputed = weighted_cost(map, &plan.path, query.cost_travel_multiplier);
    prop_assert!(close(weighted, recomputed), "{weighted} vs {recomputed}");
    let costs = plan.path_costs.expect("a costed plan has path costs");
    let cell_costs: Vec<u8> = plan
        .path
        .iter()
        .map(|c| map.cost(c.x as i64, c.y as i64))
        .collect();
    prop_assert_eq!(costs.max_cost, *cell_costs.iter().max().unwrap());
    let mean = cell_costs.iter().map(|&c| f64::from(c)).sum::<f64>() / cell_costs.len() as f64;
    prop_assert!(
        close(costs.mean_cost, mean),
        "{} vs {mean}",
        costs.mean_cost
    );
    Ok(())
}

/// The optimal cost-aware settings: the fast planner on 4 and 8 neighbours (A* with each
/// admissible heuristic, Dijkstra), and the general planner's optimal routes (bidirectional
/// with the optimal meeting rule, which exercises the mirrored backward costs; recorded cells).
fn optimal_settings(map: &Costmap, m: f64) -> Vec<(Query, u8)> {
    let base = Query {
        cost_travel_multiplier: m,
        ..Query::new(map.start, map.goal)
    };
    let on = |algorithm, neighborhood, heuristic| Query {
        algorithm,
        neighborhood,
        heuristic,
        ..base.clone()
    };
    let (eight, four) = (Neighborhood::Eight, Neighborhood::Four);
    vec![
        (on(Algorithm::AStar, eight, None), 8),
        (on(Algorithm::Dijkstra, eight, None), 8),
        (on(Algorithm::AStar, eight, Some(Heuristic::Euclidean)), 8),
        (on(Algorithm::AStar, eight, Some(Heuristic::Chebyshev)), 8),
        (on(Algorithm::AStar, four, None), 4),
        (on(Algorithm::Dijkstra, four, None), 4),
        (
            Query {
                bidirectional: Some(Meeting::Optimal),
                ..base.clone()
            },
            8,
        ),
        (
            Query {
                bidirectional: Some(Meeting::Optimal),
                neighborhood: four,
                ..base.clone()
            },
            4,
        ),
        (
            Query {
                record_expanded: true,
                ..base.clone()
            },
            8,
        ),
    ]
}

proptest! {
    #![proptest_config(config(400))]

    /// Cost-aware `astar` and `dijkstra` (and the general planner's optimal modes) find the
    /// reference's least cost, on paths that are legal move by move and weighed right.
    #[test]
    fn cost_aware_planners_find_the_least_cost(map in costmap(), m in multiplier()) {
        // One scratch for every setting: the weighted and the exact planners share its stamps.
        let mut scratch = Scratch::default();
        for (query, neighbours) in optimal_settings(&map, m) {
            let expected = reference(&map, m, neighbours);
            match (plan_costed(&map, &query, &mut scratch), expected) {
                (Ok(plan), Some(best)) => {
                    check_plan(&map, &query, &plan)?;
                    let got = plan.weighted_cost.unwrap();
                    prop_assert!(close(got, best), "{query:?}: {got} vs reference {best}");
                    prop_assert!(plan.optimal, "{query:?}");
                }
                (Err(PlanError::NoPath(_)), None) => {}
                (got, expected) => {
                    prop_assert!(false, "{query:?}: {got:?} but the reference says {expected:?}");
                }
            }
        }
    }

    /// With multiplier 0 the objective is the length: the geometric optimum that today's A*
    /// finds on the same grid without a layer.
    #[test]
    fn multiplier_zero_plans_geometrically(map in costmap()) {
        let query = Query {
            cost_travel_multiplier: 0.0,
            ..Query::new(map.start, map.goal)
        };
        let grid = map.grid();
        let uniform = plan(&grid, &query, &mut Scratch::default(), &Stop::never());
        let costed = plan_costed(&map, &query, &mut Scratch::default());
        let geometric = reference_cost(&map, Costmap::xy(map.start), Costmap::xy(map.goal), 8);
        match (uniform, costed) {
            (Ok(uniform), Ok(costed)) => {
                check_plan(&map, &query, &costed)?;
                let weighted = costed.weighted_cost.unwrap();
                prop_assert!(close(weighted, uniform.cost), "{weighted} vs {}", uniform.cost);
                prop_assert!(close(costed.cost, uniform.cost));
                prop_assert!(close(uniform.cost, geometric.unwrap()));
                prop_assert!(uniform.weighted_cost.is_none() && uniform.path_costs.is_none());
            }
            (Err(PlanError::NoPath(_)), Err(PlanError::NoPath(_))) => {
                prop_assert!(geometric.is_none());
            }
            (a, b) => prop_assert!(false, "uniform {a:?}, costed {b:?}"),
        }
    }

    /// The paper's improved A* (bidirectional first meeting, the 16-8 neighbourhood with its
    /// fallback, the adaptive weight, the turn penalty, the paper's corner rule) on a costmap:
    /// valid paths whose objective is recomputed exactly, whenever the reference finds one.
    #[test]
    fn improved_astar_on_a_costmap_returns_valid_weighed_paths(
        map in costmap(),
        m in multiplier(),
    ) {
        let query = Query {
            cost_travel_multiplier: m,
            ..Preset::Paper.query(map.start, map.goal)
        };
        match plan_costed(&map, &query, &mut Scratch::default()) {
            Ok(plan) => {
                check_plan(&map, &query, &plan)?;
                prop_assert!(!plan.optimal);
                // Every move costs at least its length.
                prop_assert!(plan.weighted_cost.unwrap() >= plan.cost * (1.0 - TOLERANCE));
            }
            Err(PlanError::NoPath(_)) => {
                // The paper's moves reach at least what 8 neighbours without corner cutting do.
                prop_assert!(reference(&map, m, 8).is_none());
            }
            Err(e) => prop_assert!(false, "{e:?}"),
        }
    }
}

/// A band of cost 200 across the straight line: at m = 2 the path goes round it, at m = 0 it
/// goes straight through.
#[test]
fn a_costly_band_is_avoided_unless_costs_do_not_count() {
    #[rustfmt::skip]
    let costs = vec![
        0, 0, 0, 0, 0,
        0, 200, 200, 200, 0,
        0, 0, 0, 0, 0,
    ];
    let map = Costmap {
        width: 5,
        height: 3,
        costs,
        allow_unknown: false,
        start: Cell::new(0, 1),
        goal: Cell::new(4, 1),
    };
    let query = |m| Query {
        cost_travel_multiplier: m,
        ..Query::new(map.start, map.goal)
    };
    let round = plan_costed(&map, &query(2.0), &mut Scratch::default()).unwrap();
    assert!(round.path.iter().all(|c| c.y != 1 || c.x == 0 || c.x == 4));
    let expected = 2.0 + 2.0 * 2f64.sqrt();
    assert!(close(round.weighted_cost.unwrap(), expected), "{round:?}");
    assert_eq!(round.path_costs.unwrap().max_cost, 0);
    let straight = plan_costed(&map, &query(0.0), &mut Scratch::default()).unwrap();
    assert_eq!(straight.path.len(), 5);
    assert!(close(straight.weighted_cost.unwrap(), 4.0));
    assert_eq!(straight.path_costs.unwrap().max_cost, 200);
    assert!(close(straight.path_costs.unwrap().mean_cost, 120.0));
}

#[test]
fn jps_is_refused_on_a_cost_layer_and_names_astar() {
    let grid = Grid::from_fn(8, 8, |_, _| true);
    let layer = CostLayer::from_costs(8, 8, vec![0; 64]).unwrap();
    let query = Query {
        algorithm: Algorithm::Jps,
        ..Query::new(Cell::new(0, 0), Cell::new(7, 7))
    };
    let view = MapView::with_costs(&grid, &layer);
    let refused = plan(view, &query, &mut Scratch::default(), &Stop::never());
    assert_eq!(
        refused,
        Err(PlanError::InvalidQuery(QueryError::JpsNeedsUniformCosts))
    );
    let message = QueryError::JpsNeedsUniformCosts.to_string();
    assert_eq!(
        message,
        "jps needs uniform costs; on a cost layer use astar"
    );
    // Even when there is nothing to search.
    let here = Query {
        goal: query.start,
        ..query.clone()
    };
    let refused = plan(view, &here, &mut Scratch::default(), &Stop::never());
    assert!(matches!(refused, Err(PlanError::InvalidQuery(_))));
    // Without a layer jps plans as ever.
    assert!(plan(&grid, &query, &mut Scratch::default(), &Stop::never()).is_ok());
}

#[test]
fn a_layer_of_another_size_is_refused() {
    let grid = Grid::from_fn(8, 8, |_, _| true);
    let layer = CostLayer::from_costs(8, 7, vec![0; 56]).unwrap();
    let query = Query::new(Cell::new(0, 0), Cell::new(7, 7));
    let refused = plan(
        MapView::with_costs(&grid, &layer),
        &query,
        &mut Scratch::default(),
        &Stop::never(),
    );
    let expected = QueryError::CostLayerMismatch {
        grid_width: 8,
        grid_height: 8,
        layer_width: 8,
        layer_height: 7,
    };
    assert_eq!(refused, Err(PlanError::InvalidQuery(expected.clone())));
    assert_eq!(
        expected.to_string(),
        "the cost layer is 8 x 7 but the map is 8 x 8"
    );
}

#[test]
fn an_invalid_multiplier_is_refused_naming_the_field() {
    let grid = Grid::from_fn(4, 4, |_, _| true);
    let layer = CostLayer::from_costs(4, 4, vec![0; 16]).unwrap();
    for m in [f64::NAN, -0.5, 1000.5] {
        let query = Query {
            cost_travel_multiplier: m,
            ..Query::new(Cell::new(0, 0), Cell::new(3, 3))
        };
        let refused = plan(
            MapView::with_costs(&grid, &layer),
            &query,
            &mut Scratch::default(),
            &Stop::never(),
        );
        let Err(PlanError::InvalidQuery(e)) = refused else {
            panic!("{m}: {refused:?}");
        };
        assert!(e.to_string().contains("cost_travel_multiplier"), "{e}");
    }
}

/// One scratch serving uniform and costed queries on maps of different sizes, in the order
/// that would read past an array sized for the other planner.
#[test]
fn one_scratch_serves_uniform_and_costed_queries_on_growing_maps() {
    let mut scratch = Scratch::default();
    let small = Grid::from_fn(10, 10, |x, y| (x * 3 + y) % 7 != 0);
    let big = Grid::from_fn(60, 50, |x, y| (x * 3 + y) % 7 != 0);
    let big_layer =
        CostLayer::from_costs(60, 50, (0..3000).map(|i| (i % 97) as u8).collect()).unwrap();
    let corner = |grid: &Grid| Cell::new(grid.width() - 1, grid.height() - 1);
    let uniform = |grid: &Grid, scratch: &mut Scratch| {
        let query = Query::new(Cell::new(1, 0), corner(grid));
        plan(grid, &query, scratch, &Stop::never()).unwrap()
    };
    let on_small = uniform(&small, &mut scratch);
    let costed_query = Query::new(Cell::new(1, 0), corner(&big));
    let costed = plan(
        MapView::with_costs(&big, &big_layer),
        &costed_query,
        &mut scratch,
        &Stop::never(),
    )
    .unwrap();
    let on_big = uniform(&big, &mut scratch);
    assert!(costed.weighted_cost.unwrap() > on_big.cost);
    // The same answers as with fresh memory.
    assert_eq!(on_small.path, uniform(&small, &mut Scratch::default()).path);
    assert_eq!(on_big.path, uniform(&big, &mut Scratch::default()).path);
    let fresh = plan(
        MapView::with_costs(&big, &big_layer),
        &costed_query,
        &mut Scratch::default(),
        &Stop::never(),
    )
    .unwrap();
    assert_eq!(costed.path, fresh.path);
}

/// A worker that only plans on cost layers holds its 8-byte labels (generation, `g` and parent
/// in one word), not the stamps and exact costs of the uniform planners: within the 12 bytes a
/// cell of `tests/memory.rs`.
#[test]
fn a_costed_only_scratch_holds_its_own_array_and_not_the_exact_one() {
    let grid = Grid::from_fn(200, 200, |x, y| (x * 7 + y * 3) % 13 != 0);
    let costs = (0..40_000u32).map(|i| (i * 31 % 200) as u8).collect();
    let layer = CostLayer::from_costs(200, 200, costs).unwrap();
    let mut scratch = Scratch::default();
    let query = Query::new(Cell::new(1, 0), Cell::new(199, 199));
    let view = MapView::with_costs(&grid, &layer);
    plan(view, &query, &mut scratch, &Stop::never()).unwrap();
    let padded = grid.padded_len();
    let held = scratch.memory_bytes();
    assert_eq!(COSTED_BYTES_PER_CELL, 8);
    assert!(held >= COSTED_BYTES_PER_CELL * padded, "{held}");
    assert!(held < 12 * padded, "{held} bytes for {padded} padded cells");
    // A uniform query on the same scratch adds the stamps and the exact array.
    plan(&grid, &query, &mut scratch, &Stop::never()).unwrap();
    assert!(scratch.memory_bytes() >= (COSTED_BYTES_PER_CELL + 10) * padded);
}

/// A prepared map carries its layer to the planner; without one nothing is weighed.
#[test]
fn a_prepared_map_plans_on_its_cost_layer() {
    let grid = Grid::from_fn(30, 30, |_, _| true);
    let costs: Vec<u8> = (0..900)
        .map(|i| if i % 30 == 15 { 250 } else { 0 })
        .collect();
    let layer = Arc::new(CostLayer::from_costs(30, 30, costs).unwrap());
    let plain = PreparedMap::new(grid.clone());
    let costed = PreparedMap::new(grid).with_costs(Some(layer));
    let query = Query::new(Cell::new(0, 0), Cell::new(29, 29));
    let mut scratch = Scratch::default();
    let weighed = plan(&costed, &query, &mut scratch, &Stop::never()).unwrap();
    let unweighed = plan(&plain, &query, &mut scratch, &Stop::never()).unwrap();
    assert!(weighed.weighted_cost.is_some() && unweighed.weighted_cost.is_none());
    // Column 15 must be crossed once; the cheapest crossing is a single straight step.
    assert_eq!(weighed.path_costs.unwrap().max_cost, 250);
    let jps = Query {
        algorithm: Algorithm::Jps,
        ..query
    };
    assert!(plan(&plain, &jps, &mut scratch, &Stop::never()).is_ok());
    assert!(plan(&costed, &jps, &mut scratch, &Stop::never()).is_err());
}

/// A rough timing, not a test: one cost-aware A* corner to corner on a 2000 × 2000 costmap
/// (random rectangles, an inflation-like decay around them), beside today's A* on the same grid
/// and the `pathfinding` crate's A* with the same cost function. Prints; asserts only that all
/// agree. Run: `cargo test --release --test costed -- --ignored --nocapture timing`.
#[test]
#[ignore = "a timing to read, run by hand in release"]
fn timing_costed_astar_on_a_2000_square_costmap() {
    use std::time::Instant;
    let side = 2000u32;
    let map = inflated_rectangles(side, 400, 0x5eed);
    let (grid, layer) = (map.grid(), map.layer());
    let view = MapView::with_costs(&grid, &layer);
    let mut scratch = Scratch::default();
    for m in [2.0, 0.0] {
        let query = Query {
            cost_travel_multiplier: m,
            ..Query::new(map.start, map.goal)
        };
        plan(view, &query, &mut scratch, &Stop::never()).unwrap(); // warm-up
        let started = Instant::now();
        let found = plan(view, &query, &mut scratch, &Stop::never()).unwrap();
        let costed = started.elapsed();
        println!(
            "costed astar m={m}: {costed:?}, {} expanded, objective {:.3}, length {:.3}",
            found.stats.counts.expanded,
            found.weighted_cost.unwrap(),
            found.cost
        );
        let started = Instant::now();
        let theirs = pathfinding_costed(&map, m);
        println!(
            "pathfinding astar m={m}: {:?}, objective {theirs:.3}",
            started.elapsed()
        );
        assert!((theirs - found.weighted_cost.unwrap()).abs() < 1e-6 * theirs);
    }
    let query = Query::new(map.start, map.goal);
    plan(&grid, &query, &mut scratch, &Stop::never()).unwrap();
    let started = Instant::now();
    let uniform = plan(&grid, &query, &mut scratch, &Stop::never()).unwrap();
    println!(
        "uniform astar: {:?}, {} expanded, length {:.3}",
        started.elapsed(),
        uniform.stats.counts.expanded,
        uniform.cost
    );
}

/// A linear congruential generator: numbers below `below`.
fn lcg(seed: u64) -> impl FnMut(u32) -> u32 {
    let mut state = seed;
    move |below| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) % u64::from(below)) as u32
    }
}

/// `count` random rectangles inflated ([`inflate`]) at 0.5 per cell out to 12 cells; endpoints
/// near opposite corners.
fn inflated_rectangles(side: u32, count: usize, seed: u64) -> Costmap {
    let mut next = lcg(seed);
    let n = side as usize;
    let mut lethal = vec![false; n * n];
    for _ in 0..count {
        let (x0, y0, w, h) = (next(side), next(side), 5 + next(60), 5 + next(60));
        for y in y0..(y0 + h).min(side) {
            for x in x0..(x0 + w).min(side) {
                lethal[y as usize * n + x as usize] = true;
            }
        }
    }
    let mut costs = inflate(side, &lethal, 0.5, 12);
    let (start, goal) = (Cell::new(10, 10), Cell::new(side - 11, side - 11));
    for c in [start, goal] {
        costs[c.y as usize * n + c.x as usize] = 0;
    }
    Costmap {
        width: side,
        height: side,
        costs,
        allow_unknown: false,
        start,
        goal,
    }
}

/// A rough inflation for timings (the real one is Euclidean): with `d` the 8-neighbour step
/// distance to the nearest lethal cell, 254 at 0, 253 within 2, ⌊252 · e^(−decay (d − 2))⌋ out
/// to `radius`, then 0.
fn inflate(side: u32, lethal: &[bool], decay: f64, radius: u32) -> Vec<u8> {
    let n = side as usize;
    let mut distance = vec![u32::MAX; n * n];
    let mut frontier = Vec::new();
    for (i, _) in lethal.iter().enumerate().filter(|(_, &l)| l) {
        distance[i] = 0;
        frontier.push(((i % n) as i64, (i / n) as i64));
    }
    let mut d = 0;
    while !frontier.is_empty() && d < radius {
        d += 1;
        let mut grown = Vec::new();
        for (x, y) in frontier {
            for (dx, dy) in [
                (0, 1),
                (1, 0),
                (0, -1),
                (-1, 0),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                let (nx, ny) = (x + dx, y + dy);
                if (0..n as i64).contains(&nx) && (0..n as i64).contains(&ny) {
                    let i = ny as usize * n + nx as usize;
                    if distance[i] == u32::MAX {
                        distance[i] = d;
                        grown.push((nx, ny));
                    }
                }
            }
        }
        frontier = grown;
    }
    distance
        .iter()
        .map(|&d| match d {
            0 => 254,
            1 | 2 => 253,
            u32::MAX => 0,
            d => (252.0 * (-decay * (d as f64 - 2.0)).exp()) as u8,
        })
        .collect()
}

/// Nav2's `100by100_10` (2000 × 2000 at 5 cm) roughly inflated (0.55 m, k = 3 per metre, a
/// 0.1 m robot) and 20 pairs drawn as Nav2's planner benchmark draws them: cost below 210, at
/// least 100 cells from the border, more than 3 m apart. Prints the median and the worst.
/// Run: `cargo test --release --test costed -- --ignored --nocapture timing`.
#[test]
#[ignore = "a timing to read, run by hand in release"]
fn timing_costed_astar_on_100by100_10() {
    use common::{robot_file, robot_text};
    use gridplan::grid::{load_nav2, parse_map_yaml, MapLimits};
    use std::time::{Duration, Instant};
    let yaml = parse_map_yaml(&robot_text("100by100_10.yaml")).unwrap();
    let data = load_nav2(&yaml, &robot_file("100by100_10.pgm"), &MapLimits::default()).unwrap();
    let (side, walls) = (data.grid().width(), data.grid());
    assert_eq!((side, walls.height()), (2000, 2000));
    let lethal: Vec<bool> = (0..side * side)
        .map(|i| !walls.is_free(Cell::new(i % side, i / side)))
        .collect();
    let costs = inflate(side, &lethal, 3.0 * 0.05, 11);
    let layer = CostLayer::from_costs(side, side, costs.clone()).unwrap();
    let grid = Grid::from_fn(side, side, |x, y| costs[(y * side + x) as usize] < 253);
    let mut next = lcg(7);
    let mut pick = || loop {
        let c = Cell::new(100 + next(side - 200), 100 + next(side - 200));
        if costs[(c.y * side + c.x) as usize] < 210 {
            return c;
        }
    };
    let mut scratch = Scratch::default();
    let (mut times, mut expanded) = (Vec::new(), Vec::new());
    while times.len() < 20 {
        let (start, goal) = (pick(), pick());
        let apart = f64::from(start.x.abs_diff(goal.x)).hypot(f64::from(start.y.abs_diff(goal.y)));
        if apart <= 60.0 {
            continue;
        }
        let query = Query::new(start, goal);
        let view = MapView::with_costs(&grid, &layer);
        let started = Instant::now();
        match plan(view, &query, &mut scratch, &Stop::never()) {
            Ok(found) => {
                times.push(started.elapsed());
                expanded.push(found.stats.counts.expanded);
            }
            Err(PlanError::NoPath(_)) => continue,
            Err(e) => panic!("{e:?}"),
        }
    }
    times.sort();
    expanded.sort();
    let median: Duration = times[times.len() / 2];
    println!(
        "100by100_10, 20 pairs: median {median:?}, worst {:?}; median {} expanded",
        times[times.len() - 1],
        expanded[expanded.len() / 2]
    );
}

/// The `pathfinding` crate's A* with Smac 2D's move costs and the octile heuristic.
fn pathfinding_costed(map: &Costmap, m: f64) -> f64 {
    let goal = Costmap::xy(map.goal);
    let successors = |&(x, y): &(i64, i64)| {
        let mut next = Vec::with_capacity(8);
        for (dx, dy) in [
            (0, -1),
            (1, 0),
            (0, 1),
            (-1, 0),
            (1, -1),
            (1, 1),
            (-1, 1),
            (-1, -1),
        ] {
            let diagonal = dx != 0 && dy != 0;
            let legal = map.passable(x + dx, y + dy)
                && (!diagonal || (map.passable(x + dx, y) && map.passable(x, y + dy)));
            if legal {
                let length = if diagonal { 2f64.sqrt() } else { 1.0 };
                let cost = step_cost(length, map.cost(x + dx, y + dy), m);
                next.push(((x + dx, y + dy), OrderedFloat(cost)));
            }
        }
        next
    };
    let octile = |&(x, y): &(i64, i64)| {
        let (dx, dy) = ((x - goal.0).abs() as f64, (y - goal.1).abs() as f64);
        OrderedFloat(dx.max(dy) + (2f64.sqrt() - 1.0) * dx.min(dy))
    };
    let start = Costmap::xy(map.start);
    pathfinding::prelude::astar(&start, successors, octile, |&c| c == goal)
        .expect("the timing map has a path")
        .1
         .0
}
