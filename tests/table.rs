//! Cost tables against single plans: every entry must be what `astar` finds for the same pair,
//! by every method, on random maps (uniform and cost layers, 4 and 8 neighbours), and the
//! published optimal lengths of Moving AI scenarios.
//!
//! On uniform grids "the same" is exact: an optimal path's cost is `a + b·√2` and every
//! optimal path has the same `a` and `b`, so the entry must equal the step counts of `astar`'s
//! path converted the same way, bit for bit. (`Plan::cost` sums the steps in path order, so two
//! optimal paths may differ from each other in the last bit; the table's conversion is one
//! rounding of the exact counts.) On a cost layer costs are `f64` sums, compared to 1e-9
//! relative as `tests/costed.rs` does.
//!
//! Run: `cargo test --test table` (the Moving AI part reads `../shared/movingai/`).

mod common;

use common::costmap::Costmap;
use common::movingai;
use gridplan::grid::{Cell, Grid};
use gridplan::scen::matches_optimal;
use gridplan::search::table_row_major;
use gridplan::search::{
    plan, table, Algorithm, CostTable, MapView, MethodChoice, Neighborhood, PlanError, PreparedMap,
    Query, Scratch, Stop, StopReason, TableError, TableJob, TableMethod, TableQuery,
};
use std::sync::atomic::AtomicUsize;
use std::time::Instant;

const METHODS: [TableMethod; 3] = [
    TableMethod::DijkstraPerSource,
    TableMethod::DijkstraPerDestination,
    TableMethod::JpsPerPair,
];

/// A seeded xorshift generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u32) -> u32 {
        (self.next() % u64::from(n)) as u32
    }
    fn cell(&mut self, grid: &Grid) -> Cell {
        Cell::new(self.below(grid.width()), self.below(grid.height()))
    }
}

/// The exact cost `straight + diagonal·√2` of a path, converted once.
fn exact(path: &[Cell]) -> f64 {
    let diagonal = path
        .windows(2)
        .filter(|w| w[0].x != w[1].x && w[0].y != w[1].y)
        .count();
    let straight = path.len().saturating_sub(1) - diagonal;
    straight as f64 + diagonal as f64 * std::f64::consts::SQRT_2
}

fn run<'a>(map: impl Into<MapView<'a>>, query: &TableQuery, method: TableMethod) -> CostTable {
    let map = map.into();
    let job = TableJob::new(map, query, method).expect("a valid table");
    let (rows, expanded) = job
        .run_rows(
            &AtomicUsize::new(0),
            &mut Scratch::default(),
            &Stop::never(),
        )
        .expect("never stopped");
    job.assemble(rows, expanded)
}

fn random_grid(rng: &mut Rng, density: u32) -> Grid {
    let (w, h) = (5 + rng.below(30), 5 + rng.below(30));
    Grid::from_fn(w, h, |_, _| rng.below(100) >= density)
}

fn random_query(rng: &mut Rng, grid: &Grid, neighborhood: Neighborhood) -> TableQuery {
    let (s, d) = (1 + rng.below(6) as usize, 1 + rng.below(6) as usize);
    TableQuery {
        sources: (0..s).map(|_| rng.cell(grid)).collect(),
        destinations: (0..d).map(|_| rng.cell(grid)).collect(),
        neighborhood,
        cost_travel_multiplier: 0.0,
        method: MethodChoice::Auto,
        forward_only: false,
    }
}

/// `astar` for one pair: `Some((plan cost, exact cost, path))`, `None` for blocked or no path.
fn astar<'a>(map: impl Into<MapView<'a>>, query: Query) -> Option<(f64, Vec<Cell>, Option<f64>)> {
    match plan(map, &query, &mut Scratch::default(), &Stop::never()) {
        Ok(p) => Some((p.cost, p.path, p.weighted_cost)),
        Err(PlanError::StartBlocked(_) | PlanError::GoalBlocked(_) | PlanError::NoPath(_)) => None,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn every_method_gives_astars_exact_costs_on_random_maps() {
    let mut rng = Rng(0x7461_626c_6573_2121);
    let (mut entries, mut empty) = (0, 0);
    for case in 0..300 {
        let grid = random_grid(&mut rng, [0, 15, 30, 45][case % 4]);
        let map = PreparedMap::new(grid.clone());
        let neighborhood = match case % 3 {
            0 => Neighborhood::Four,
            _ => Neighborhood::Eight,
        };
        let query = random_query(&mut rng, &grid, neighborhood);
        let tables: Vec<CostTable> = METHODS
            .iter()
            .filter(|&&m| m != TableMethod::JpsPerPair || neighborhood == Neighborhood::Eight)
            .map(|&m| run(&map, &query, m))
            .collect();
        for (i, &s) in query.sources.iter().enumerate() {
            for (j, &d) in query.destinations.iter().enumerate() {
                let q = Query {
                    neighborhood,
                    ..Query::new(s, d)
                };
                let expected = astar(&map, q);
                for t in &tables {
                    let got = t.get(i, j);
                    match (&expected, got) {
                        (None, None) => {}
                        (Some((cost, path, _)), Some(entry)) => {
                            assert_eq!(entry.cost.to_bits(), exact(path).to_bits(), "case {case}");
                            assert_eq!(entry.length, entry.cost);
                            assert!((entry.cost - cost).abs() <= 1e-12 * cost.max(1.0));
                        }
                        _ => panic!(
                            "case {case} {:?} ({i}, {j}) {s:?} -> {d:?}: table {got:?}, astar {expected:?}",
                            t.method
                        ),
                    }
                }
                if expected.is_some() {
                    entries += 1;
                } else {
                    empty += 1;
                }
            }
        }
        // Every method, the same table to the bit.
        for t in &tables[1..] {
            assert_eq!(t.entries, tables[0].entries, "case {case}");
        }
    }
    // The cases cover both kinds of entry.
    assert!(
        entries > 1000 && empty > 300,
        "{entries} entries, {empty} empty"
    );
}

/// What `/table` with `motion` times: each entry's path, handed over while its row's search is
/// in the scratch — an optimal path from the source to the destination, for every method.
#[test]
fn measured_rows_hand_over_each_entrys_optimal_path_source_first() {
    let mut rng = Rng(0x7061_7468_7321_2121);
    let mut paths = 0;
    for case in 0..100 {
        let grid = random_grid(&mut rng, [0, 20, 40][case % 3]);
        let map = PreparedMap::new(grid.clone());
        let query = random_query(&mut rng, &grid, Neighborhood::Eight);
        for method in METHODS {
            let job = TableJob::new(&map, &query, method).expect("a valid table");
            let copy = |path: &[Cell]| path.to_vec();
            let (rows, expanded) = job
                .run_rows_measured(
                    &AtomicUsize::new(0),
                    &mut Scratch::default(),
                    &Stop::never(),
                    &copy,
                )
                .expect("never stopped");
            let (entries, measured): (Vec<_>, Vec<_>) =
                rows.into_iter().map(|(r, e, m)| ((r, e), (r, m))).unzip();
            let table = job.assemble(entries, expanded);
            assert_eq!(table, run(&map, &query, method), "case {case} {method:?}");
            let measured = table_row_major(&query, method, measured);
            for (i, &s) in query.sources.iter().enumerate() {
                for (j, &d) in query.destinations.iter().enumerate() {
                    match (table.get(i, j), &measured[i * query.destinations.len() + j]) {
                        (None, None) => {}
                        (Some(entry), Some(path)) => {
                            assert_eq!((path[0], path[path.len() - 1]), (s, d), "case {case}");
                            for w in path.windows(2) {
                                let (dx, dy) = (w[0].x.abs_diff(w[1].x), w[0].y.abs_diff(w[1].y));
                                assert!(dx <= 1 && dy <= 1 && dx + dy > 0, "case {case}: {w:?}");
                                assert!(grid.is_free(w[1]), "case {case}: {w:?}");
                            }
                            assert_eq!(exact(path).to_bits(), entry.cost.to_bits(), "case {case}");
                            paths += 1;
                        }
                        other => panic!("case {case} {method:?} ({i}, {j}): {other:?}"),
                    }
                }
            }
        }
    }
    assert!(paths > 1000, "{paths} paths");
}

#[test]
fn on_a_cost_layer_both_orientations_give_astars_weighted_costs() {
    let mut rng = Rng(0x636f_7374_7461_626c);
    let palette = [0u8, 0, 0, 0, 40, 128, 200, 252, 254];
    for case in 0..150 {
        let (w, h) = (3 + rng.below(25), 3 + rng.below(25));
        let costs = (0..w * h)
            .map(|_| palette[rng.below(palette.len() as u32) as usize])
            .collect();
        let map = Costmap {
            width: w,
            height: h,
            costs,
            allow_unknown: false,
            start: Cell::new(0, 0),
            goal: Cell::new(0, 0),
        };
        let (grid, layer) = (map.grid(), map.layer());
        let view = MapView::with_costs(&grid, &layer);
        let m = [0.0, 2.0, 7.5, 1000.0][case % 4];
        let query = TableQuery {
            cost_travel_multiplier: m,
            ..random_query(&mut rng, &grid, Neighborhood::Eight)
        };
        let forward = run(view, &query, TableMethod::DijkstraPerSource);
        let reverse = run(view, &query, TableMethod::DijkstraPerDestination);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
        for (i, &s) in query.sources.iter().enumerate() {
            for (j, &d) in query.destinations.iter().enumerate() {
                let q = Query {
                    cost_travel_multiplier: m,
                    ..Query::new(s, d)
                };
                let expected = astar(view, q);
                for t in [&forward, &reverse] {
                    match (&expected, t.get(i, j)) {
                        (None, None) => {}
                        (Some((_, _, Some(weighted))), Some(entry)) => assert!(
                            close(entry.cost, *weighted),
                            "case {case} {:?} ({i}, {j}): {} vs astar {weighted}",
                            t.method,
                            entry.cost
                        ),
                        (e, got) => panic!("case {case} {:?}: {got:?} vs {e:?}", t.method),
                    }
                }
            }
        }
    }
    // JPS needs uniform costs.
    let grid = Grid::from_fn(4, 4, |_, _| true);
    let layer = Costmap {
        width: 4,
        height: 4,
        costs: vec![0; 16],
        allow_unknown: false,
        start: Cell::new(0, 0),
        goal: Cell::new(0, 0),
    }
    .layer();
    let query = random_query(&mut Rng(7), &grid, Neighborhood::Eight);
    let view = MapView::with_costs(&grid, &layer);
    let refused = TableJob::new(view, &query, TableMethod::JpsPerPair).err();
    assert_eq!(refused, Some(TableError::JpsUnavailable));
}

#[test]
fn a_rows_tree_gives_each_entrys_path() {
    let mut rng = Rng(0x7061_7468_7321_2121);
    let grid = random_grid(&mut rng, 25);
    let query = random_query(&mut rng, &grid, Neighborhood::Eight);
    for method in [
        TableMethod::DijkstraPerSource,
        TableMethod::DijkstraPerDestination,
    ] {
        let job = TableJob::new(&grid, &query, method).unwrap();
        let mut scratch = Scratch::default();
        let (mut row, mut path) = (Vec::new(), Vec::new());
        for r in 0..job.rows() {
            job.run_row(r, &mut scratch, &Stop::never(), &mut row)
                .unwrap();
            for (k, entry) in row.iter().enumerate() {
                let found = job.row_path(&scratch, r, k, &mut path);
                assert_eq!(found, entry.is_some());
                if let Some(entry) = entry {
                    let (i, j) = match method {
                        TableMethod::DijkstraPerSource => (r, k),
                        _ => (k, r),
                    };
                    assert_eq!(path.first(), Some(&query.sources[i]), "{method:?}");
                    assert_eq!(path.last(), Some(&query.destinations[j]), "{method:?}");
                    assert_eq!(exact(&path), entry.cost);
                    for w in path.windows(2) {
                        let (dx, dy) = (w[0].x.abs_diff(w[1].x), w[0].y.abs_diff(w[1].y));
                        assert!(dx <= 1 && dy <= 1 && dx + dy > 0 && grid.is_free(w[1]));
                        if dx + dy == 2 {
                            // No corner cut: both orthogonal neighbours free.
                            assert!(grid.is_free(Cell::new(w[1].x, w[0].y)));
                            assert!(grid.is_free(Cell::new(w[0].x, w[1].y)));
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn moving_ai_scenarios_meet_their_published_optimal_lengths() {
    for name in ["Paris_1_512", "maze512-4-6", "random512-20-0", "den312d"] {
        let (grid, scenarios) = movingai::load(name);
        let picked = movingai::spread(&scenarios, 12);
        let map = PreparedMap::new(grid);
        let query = TableQuery {
            sources: picked.iter().map(|s| s.start).collect(),
            destinations: picked.iter().map(|s| s.goal).collect(),
            neighborhood: Neighborhood::Eight,
            cost_travel_multiplier: 0.0,
            method: MethodChoice::Auto,
            forward_only: false,
        };
        let auto = table(&map, &query, &mut Scratch::default(), &Stop::never()).unwrap();
        for method in [TableMethod::DijkstraPerSource, TableMethod::JpsPerPair] {
            let t = run(&map, &query, method);
            assert_eq!(t.entries, auto.entries, "{name}: {method:?} against auto");
            for (i, s) in picked.iter().enumerate() {
                let cost = t.get(i, i).expect("a path").cost;
                assert!(
                    matches_optimal(cost, s.optimal),
                    "{name} {i}: {cost} vs {}",
                    s.optimal
                );
            }
        }
    }
}

#[test]
fn points_off_the_map_are_errors_and_a_passed_deadline_stops() {
    let grid = Grid::from_fn(10, 10, |_, _| true);
    let mut query = TableQuery {
        sources: vec![Cell::new(1, 1), Cell::new(10, 1)],
        destinations: vec![Cell::new(5, 5)],
        neighborhood: Neighborhood::Eight,
        cost_travel_multiplier: 0.0,
        method: MethodChoice::Dijkstra,
        forward_only: false,
    };
    let (mut scratch, never) = (Scratch::default(), Stop::never());
    let error = table(&grid, &query, &mut scratch, &never).unwrap_err();
    assert_eq!(
        error.to_string(),
        "sources[1] (10, 1) is outside the 10 x 10 map"
    );
    query.sources.pop();
    query.destinations.push(Cell::new(0, 99));
    assert!(matches!(
        table(&grid, &query, &mut scratch, &never),
        Err(TableError::OutOfBounds {
            side: "destinations",
            index: 1,
            ..
        })
    ));
    query.destinations.pop();
    let past = Stop::new(Some(Instant::now()), None);
    for method in [MethodChoice::Dijkstra, MethodChoice::Jps] {
        let q = TableQuery {
            method,
            ..query.clone()
        };
        let stopped = table(&grid, &q, &mut scratch, &past);
        assert_eq!(stopped, Err(TableError::Stopped(StopReason::Deadline)));
    }
    // The same point on both sides costs nothing; JPS is what Auto runs on a tiny table.
    query.destinations = query.sources.clone();
    query.method = MethodChoice::Auto;
    let t = table(&grid, &query, &mut scratch, &never).unwrap();
    assert_eq!(
        (t.method, t.get(0, 0).map(|e| e.cost)),
        (TableMethod::JpsPerPair, Some(0.0))
    );
    let _ = Algorithm::Jps;
}
