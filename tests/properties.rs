//! Property tests: the planners against a textbook Dijkstra on random grids.
//!
//! The core is fast because of several tricks — a bitset grid read three bits at a time, a
//! lookup table that folds in the corner rule, exact packed `a + b·√2` costs, a radix-heap open
//! list, and scratch memory reused through generation stamps. Each trick can be wrong on some
//! odd grid shape without any hand-written example noticing. The reference Dijkstra and the
//! path checker of the harness (`tests/common/check.rs`) are slow and plain (a `BinaryHeap`,
//! moves written out from the rules), and here they read each case's `Vec<bool>` rather than
//! the `Grid`, so they share none of those tricks; random grids compared against them find
//! what examples miss.
//!
//! Queries with options beyond the plain 4/8-neighbour ones (recorded expansions, a sorted-list
//! open list, bidirectional search, Manhattan on eight neighbours) are answered by the general
//! planner instead, with its own memory and `f64` costs; the optimal ones among them are held
//! to the same reference.
//!
//! Every property runs with a fixed seed and without failure persistence, so a run is
//! reproducible offline and writes no files; a failure prints the shrunk grid as text rows.
//!
//! Run: `cargo test --release --test properties`.

mod common;

use common::{check_cells, plan_on, plan_with, reference_cost, Occupancy};
use gridplan::grid::{Cell, Grid};
use gridplan::search::{
    Algorithm, Counts, Heuristic, Meeting, Neighborhood, OpenListKind, PlanError, Query, Scratch,
    Stop,
};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};
use std::f64::consts::SQRT_2;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Costs of two shortest paths on these small grids agree far closer than this; anything
/// larger is a wrong path, not rounding.
const TOLERANCE: f64 = 1e-9;

/// Largest random grid side; 40 × 40 keeps a case well under a millisecond while leaving room
/// for long detours.
const MAX_SIDE: u32 = 40;

/// A fixed-seed configuration: same cases on every run, nothing written to disk.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x6772_6964_706c_616e), // "gridplan"
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A random map with two endpoints, kept as plain booleans so the reference and the checker
/// never touch [`Grid`].
#[derive(Clone)]
struct Case {
    width: u32,
    height: u32,
    /// Row-major, `true` = free.
    free: Vec<bool>,
    start: Cell,
    goal: Cell,
}

/// Prints the map as rows (`S` start, `G` goal, `@` blocked) so a shrunk failure is readable.
impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "Case {}x{} start {:?} goal {:?}",
            self.width, self.height, self.start, self.goal
        )?;
        for y in 0..self.height {
            let row: String = (0..self.width)
                .map(|x| {
                    let c = Cell::new(x, y);
                    match (c == self.start, c == self.goal, self.is_free(c)) {
                        (true, _, _) => 'S',
                        (_, true, _) => 'G',
                        (_, _, true) => '.',
                        _ => '@',
                    }
                })
                .collect();
            writeln!(f, "  {row}")?;
        }
        Ok(())
    }
}

impl Case {
    fn is_free(&self, c: Cell) -> bool {
        c.x < self.width && c.y < self.height && self.free[(c.y * self.width + c.x) as usize]
    }

    fn xy(c: Cell) -> (i64, i64) {
        (c.x as i64, c.y as i64)
    }

    fn grid(&self) -> Grid {
        Grid::from_fn(self.width, self.height, |x, y| {
            self.free[(y * self.width + x) as usize]
        })
    }
}

/// Grids of 1..=40 × 1..=40 cells with obstacle density drawn from 0..0.5, and endpoints
/// anywhere in `0..width + overhang` × `0..height + overhang`. With `force_free` the endpoints
/// are made free (and so must be on the map: pass `overhang = 0`).
fn case(overhang: u32, force_free: bool) -> impl Strategy<Value = Case> {
    (1..=MAX_SIDE, 1..=MAX_SIDE, 0.0f64..0.5).prop_flat_map(move |(width, height, density)| {
        let cells = (width * height) as usize;
        let (xs, ys) = (0..width + overhang, 0..height + overhang);
        (
            vec(prop::bool::weighted(density), cells),
            xs.clone(),
            ys.clone(),
            xs,
            ys,
        )
            .prop_map(move |(blocked, sx, sy, gx, gy)| {
                let mut free: Vec<bool> = blocked.into_iter().map(|b| !b).collect();
                let (start, goal) = (Cell::new(sx, sy), Cell::new(gx, gy));
                if force_free {
                    free[(sy * width + sx) as usize] = true;
                    free[(gy * width + gx) as usize] = true;
                }
                Case {
                    width,
                    height,
                    free,
                    start,
                    goal,
                }
            })
    })
}

/// The reference judges the case's own cells, not the `Grid` built from them.
impl Occupancy for Case {
    fn size(&self) -> (i64, i64) {
        (self.width as i64, self.height as i64)
    }

    fn is_free(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && Case::is_free(self, Cell::new(x as u32, y as u32))
    }
}

/// Which planner answers a query. The fast path (radix heap, exact costs) serves plain 4/8
/// queries; any other option routes the same query to the general planner (binary or sorted
/// open list, `f64` costs, optional bidirectional search). Options that do not change the
/// answer must not change the cost either, so each is a separate setting here.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Route {
    /// Default options.
    Fast,
    /// `record_expanded`: the general planner on the same problem.
    RecordExpanded,
    /// The sorted-list open list of the paper's baseline.
    ListOpen,
    /// Bidirectional search with the optimal stopping rule.
    Bidirectional,
}

/// One planner configuration under test, with whether it promises a shortest path.
#[derive(Debug, Clone, Copy)]
struct Setting {
    algorithm: Algorithm,
    neighborhood: Neighborhood,
    heuristic: Option<Heuristic>,
    route: Route,
    optimal: bool,
}

/// A setting; only A* with Manhattan on eight neighbours gives up optimality, because that
/// heuristic overestimates diagonal moves (Dijkstra ignores the heuristic altogether).
fn setting(
    algorithm: Algorithm,
    neighborhood: Neighborhood,
    heuristic: Option<Heuristic>,
) -> Setting {
    let inadmissible = algorithm == Algorithm::AStar
        && heuristic == Some(Heuristic::Manhattan)
        && neighborhood == Neighborhood::Eight;
    Setting {
        algorithm,
        neighborhood,
        heuristic,
        route: Route::Fast,
        optimal: !inadmissible,
    }
}

/// Every algorithm × neighbourhood × heuristic worth testing, then A* (default heuristic) and
/// Dijkstra through each general-planner route. Dijkstra is also tried with Manhattan, which it
/// must ignore (and so stay optimal on eight neighbours).
fn settings() -> Vec<Setting> {
    let mut out = Vec::new();
    for neighborhood in [Neighborhood::Four, Neighborhood::Eight] {
        for heuristic in [None, Some(Heuristic::Manhattan)] {
            out.push(setting(Algorithm::Dijkstra, neighborhood, heuristic));
        }
        for heuristic in [
            None,
            Some(Heuristic::Octile),
            Some(Heuristic::Euclidean),
            Some(Heuristic::Chebyshev),
            Some(Heuristic::Zero),
            Some(Heuristic::Manhattan),
        ] {
            out.push(setting(Algorithm::AStar, neighborhood, heuristic));
        }
        for algorithm in [Algorithm::AStar, Algorithm::Dijkstra] {
            for route in [Route::RecordExpanded, Route::ListOpen, Route::Bidirectional] {
                out.push(Setting {
                    route,
                    ..setting(algorithm, neighborhood, None)
                });
            }
        }
    }
    out
}

fn query(start: Cell, goal: Cell, s: Setting) -> Query {
    let mut q = Query {
        algorithm: s.algorithm,
        neighborhood: s.neighborhood,
        heuristic: s.heuristic,
        ..Query::new(start, goal)
    };
    match s.route {
        Route::Fast => {}
        Route::RecordExpanded => q.record_expanded = true,
        Route::ListOpen => q.open_list = OpenListKind::List,
        Route::Bidirectional => q.bidirectional = Some(Meeting::Optimal),
    }
    q
}

/// The whole contract for one case and one setting.
fn check_setting(case: &Case, grid: &Grid, s: Setting) -> Result<(), TestCaseError> {
    let q = query(case.start, case.goal, s);
    let result = plan_on(grid, &q);
    let best = reference_cost(
        case,
        Case::xy(case.start),
        Case::xy(case.goal),
        s.neighborhood,
    );
    match (result, best) {
        (Ok(p), Some(best)) => {
            let steps = check_cells(case, &p.path, case.start, case.goal, s.neighborhood)
                .map_err(|why| TestCaseError::fail(format!("{s:?}: illegal path: {why}")))?;
            prop_assert!(
                (p.cost - steps).abs() < TOLERANCE,
                "{s:?}: cost {} but the steps sum to {steps}",
                p.cost
            );
            prop_assert_eq!(p.optimal, s.optimal, "{:?}: optimal flag", s);
            if s.optimal {
                prop_assert!(
                    (p.cost - best).abs() < TOLERANCE,
                    "{s:?}: cost {} but the shortest is {best}",
                    p.cost
                );
            } else {
                prop_assert!(p.cost > best - TOLERANCE, "{s:?}: shorter than shortest");
            }
        }
        (Err(PlanError::NoPath(_)), None) => {}
        (got, best) => {
            return Err(TestCaseError::fail(format!(
                "{s:?}: planner gave {got:?}, reference cost {best:?}"
            )))
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(200))]

    /// Costs match the reference, paths are legal, and `optimal` tells the truth.
    #[test]
    fn planners_agree_with_reference_dijkstra(case in case(0, true)) {
        let grid = case.grid();
        for s in settings() {
            check_setting(&case, &grid, s)?;
        }
    }

    /// A query from a free cell to itself is a one-cell path of cost 0 in every setting.
    #[test]
    fn start_equal_to_goal_is_a_one_cell_path(case in case(0, true)) {
        let grid = case.grid();
        for s in settings() {
            let q = query(case.start, case.start, s);
            let p = plan_on(&grid, &q)
                .map_err(|e| TestCaseError::fail(format!("{s:?}: {e:?}")))?;
            prop_assert_eq!(&p.path, &vec![case.start]);
            prop_assert_eq!(p.cost, 0.0);
            prop_assert_eq!(p.inflection_nodes, 0);
            prop_assert_eq!(p.optimal, s.optimal);
        }
    }

    /// Endpoint errors name the first bad endpoint: bounds before obstacles, start before
    /// goal, with the cell and map size echoed back. Endpoints range up to two cells past
    /// the edges so every variant occurs.
    #[test]
    fn bad_endpoints_give_the_matching_error(case in case(2, false)) {
        let grid = case.grid();
        let (width, height) = (case.width, case.height);
        let on_map = |c: Cell| c.x < width && c.y < height;
        let expected = if !on_map(case.start) {
            Some(PlanError::StartOutOfBounds { cell: case.start, width, height })
        } else if !on_map(case.goal) {
            Some(PlanError::GoalOutOfBounds { cell: case.goal, width, height })
        } else if !case.is_free(case.start) {
            Some(PlanError::StartBlocked(case.start))
        } else if !case.is_free(case.goal) {
            Some(PlanError::GoalBlocked(case.goal))
        } else {
            None
        };
        for s in settings() {
            let got = plan_on(&grid, &query(case.start, case.goal, s));
            match &expected {
                Some(e) => prop_assert_eq!(got.as_ref().err(), Some(e), "{:?}", s),
                None => check_setting(&case, &grid, s)?,
            }
        }
    }
}

/// What a search produced, minus its wall-clock time: two runs that saw the same memory must
/// agree on all of it, node counts included.
#[derive(Debug, PartialEq)]
enum Fingerprint {
    Found {
        path: Vec<Cell>,
        cost_bits: u64,
        optimal: bool,
        counts: Counts,
    },
    Failed {
        message: String,
        counts: Option<Counts>,
    },
}

fn fingerprint(result: Result<gridplan::search::Plan, PlanError>) -> Fingerprint {
    match result {
        Ok(p) => Fingerprint::Found {
            path: p.path,
            cost_bits: p.cost.to_bits(),
            optimal: p.optimal,
            counts: p.stats.counts,
        },
        Err(e) => Fingerprint::Failed {
            message: e.to_string(),
            counts: match e {
                PlanError::NoPath(s) | PlanError::Timeout(s) | PlanError::Cancelled(s) => {
                    Some(s.counts)
                }
                _ => None,
            },
        },
    }
}

/// Leaves a scratch as dirty as a search can: sized for a grid larger than any random case
/// (so later grids use a prefix with a different stride), with cells reached and closed, and
/// the open list abandoned mid-search by a cancellation.
fn dirty_scratch() -> Scratch {
    let mut scratch = Scratch::default();
    let big = Grid::from_fn(64, 64, |x, y| (x * 7 + y * 3) % 11 != 0);
    let cancelled = Stop::new(None, Some(Arc::new(AtomicBool::new(true))));
    let (start, goal) = (Cell::new(1, 1), Cell::new(62, 62));
    // Both planners keep memory in the scratch: dirty the fast path's and the general one's.
    for route in [Route::Fast, Route::Bidirectional] {
        let s = Setting {
            route,
            ..setting(Algorithm::Dijkstra, Neighborhood::Eight, None)
        };
        let result = plan_with(&big, &query(start, goal, s), &mut scratch, &cancelled);
        assert!(matches!(result, Err(PlanError::Cancelled(_))), "{result:?}");
        let s = Setting {
            route,
            ..setting(Algorithm::AStar, Neighborhood::Eight, None)
        };
        assert!(plan_with(&big, &query(start, goal, s), &mut scratch, &Stop::never()).is_ok());
    }
    scratch
}

proptest! {
    #![proptest_config(config(64))]

    /// One scratch reused across a run of queries on grids of different sizes gives exactly
    /// what a fresh scratch gives, node counts included: generation stamps must hide every
    /// trace of earlier searches.
    #[test]
    fn reused_scratch_matches_fresh_scratch(cases in vec(case(1, false), 1..12)) {
        let mut shared = dirty_scratch();
        let picks = [
            setting(Algorithm::Dijkstra, Neighborhood::Four, None),
            setting(Algorithm::AStar, Neighborhood::Four, Some(Heuristic::Euclidean)),
            setting(Algorithm::AStar, Neighborhood::Eight, None),
            setting(Algorithm::AStar, Neighborhood::Eight, Some(Heuristic::Chebyshev)),
            setting(Algorithm::AStar, Neighborhood::Eight, Some(Heuristic::Manhattan)),
            Setting {
                route: Route::Bidirectional,
                ..setting(Algorithm::AStar, Neighborhood::Eight, None)
            },
            Setting {
                route: Route::ListOpen,
                ..setting(Algorithm::Dijkstra, Neighborhood::Four, None)
            },
        ];
        for (i, case) in cases.iter().enumerate() {
            let grid = case.grid();
            // Every setting in turn, starting at a different one per case, and the first once
            // more at the end, so the same cells are touched again by a later generation.
            for k in 0..=picks.len() {
                let s = picks[(i + k) % picks.len()];
                let q = query(case.start, case.goal, s);
                let reused = fingerprint(plan_with(&grid, &q, &mut shared, &Stop::never()));
                let fresh = fingerprint(plan_on(&grid, &q));
                prop_assert_eq!(reused, fresh, "query {} {:?} on {:?}", i, s, case);
            }
        }
    }
}

/// A 2000 × 2000 open map and a corner-to-corner query: thousands of expansions even for A*,
/// so the search reaches its first stop poll.
fn large_open_map() -> (Grid, Cell, Cell) {
    let grid = Grid::from_fn(2000, 2000, |_, _| true);
    (grid, Cell::new(0, 0), Cell::new(1999, 1999))
}

/// Both planners: the fast path, and the general one (which polls the stop on its own).
fn long_settings() -> [Setting; 4] {
    [
        setting(Algorithm::AStar, Neighborhood::Eight, None),
        setting(Algorithm::AStar, Neighborhood::Four, None),
        setting(Algorithm::Dijkstra, Neighborhood::Eight, None),
        Setting {
            route: Route::Bidirectional,
            ..setting(Algorithm::AStar, Neighborhood::Eight, None)
        },
    ]
}

/// A deadline already in the past stops the search at its first poll, not at the end.
#[test]
fn passed_deadline_times_out() {
    let (grid, start, goal) = large_open_map();
    let past = Instant::now()
        .checked_sub(Duration::from_secs(1))
        .unwrap_or_else(Instant::now);
    let stop = Stop::new(Some(past), None);
    let mut scratch = Scratch::default();
    for s in long_settings() {
        let q = query(start, goal, s);
        match plan_with(&grid, &q, &mut scratch, &stop) {
            Err(PlanError::Timeout(stats)) => assert!(
                stats.counts.expanded <= Stop::CHECK_EVERY,
                "{s:?} expanded {} before noticing",
                stats.counts.expanded
            ),
            other => panic!("{s:?}: expected Timeout, got {other:?}"),
        }
    }
}

/// A cancel flag that is already set stops the search at its first poll.
#[test]
fn set_cancel_flag_cancels() {
    let (grid, start, goal) = large_open_map();
    let stop = Stop::new(None, Some(Arc::new(AtomicBool::new(true))));
    let mut scratch = Scratch::default();
    for s in long_settings() {
        let q = query(start, goal, s);
        match plan_with(&grid, &q, &mut scratch, &stop) {
            Err(PlanError::Cancelled(stats)) => {
                assert!(stats.counts.expanded <= Stop::CHECK_EVERY)
            }
            other => panic!("{s:?}: expected Cancelled, got {other:?}"),
        }
    }
}

/// The same long query with a distant deadline and a clear flag runs to the end, so the two
/// tests above see the stop and not some other failure; the scratch they abandoned is reused.
#[test]
fn distant_deadline_and_clear_flag_do_not_stop() {
    let (grid, start, goal) = large_open_map();
    let stop = Stop::new(
        Some(Instant::now() + Duration::from_secs(3600)),
        Some(Arc::new(AtomicBool::new(false))),
    );
    let mut scratch = Scratch::default();
    let cancelled = Stop::new(None, Some(Arc::new(AtomicBool::new(true))));
    for s in long_settings() {
        let q = query(start, goal, s);
        assert!(plan_with(&grid, &q, &mut scratch, &cancelled).is_err());
        let p = plan_with(&grid, &q, &mut scratch, &stop).expect("the search should finish");
        let expected = if s.neighborhood == Neighborhood::Four {
            2.0 * 1999.0
        } else {
            1999.0 * SQRT_2
        };
        assert!((p.cost - expected).abs() < 1e-6, "{} vs {expected}", p.cost);
        check_cells(&grid, &p.path, start, goal, s.neighborhood).unwrap();
    }
}

/// Cells far outside the map (near `u32::MAX`) are reported, not wrapped into range.
#[test]
fn huge_coordinates_are_out_of_bounds() {
    let grid = Grid::from_fn(3, 3, |_, _| true);
    let far = Cell::new(u32::MAX, u32::MAX);
    let inside = Cell::new(1, 1);
    let mut scratch = Scratch::default();
    let stop = Stop::never();
    assert_eq!(
        plan_with(&grid, &Query::new(far, inside), &mut scratch, &stop).unwrap_err(),
        PlanError::StartOutOfBounds {
            cell: far,
            width: 3,
            height: 3
        }
    );
    assert_eq!(
        plan_with(&grid, &Query::new(inside, far), &mut scratch, &stop).unwrap_err(),
        PlanError::GoalOutOfBounds {
            cell: far,
            width: 3,
            height: 3
        }
    );
}

/// Regression: bidirectional search with the optimal rule once returned a detour (or no path)
/// when start == goal.
#[test]
fn bidirectional_start_equal_to_goal() {
    for rows in [vec!["."], vec![".."], vec!["...", "...", "..."]] {
        let grid =
            gridplan::grid::parse_rows(&rows, &gridplan::grid::MapLimits::default()).unwrap();
        let cell = Cell::new(0, 0);
        let q = Query {
            bidirectional: Some(Meeting::Optimal),
            ..Query::new(cell, cell)
        };
        let p = plan_on(&grid, &q).unwrap_or_else(|e| panic!("{rows:?}: {e:?}"));
        assert_eq!((p.path, p.cost), (vec![cell], 0.0), "{rows:?}");
    }
}
