//! Routes in the core (`gridplan::route`), judged by brute force: via legs join into one legal
//! path, a snapped goal is the nearest reachable free cell within the tolerance, a blocked start
//! moves to the nearest free cell, and the closest partial path ends at the reachable cell
//! nearest to the goal — for every planner family, on seeded random grids.
//!
//! "Reachable" comes from the harness's textbook Dijkstra (`tests/common/check.rs`) under the
//! query's own moves, never from the crate's searches.
//!
//! Run: `cargo test --test route`.

mod common;

use common::*;
use gridplan::grid::{parse_rows, Cell, Grid, MapLimits};
use gridplan::route::{plan_route, OnUnreachable, Route, RoutePoint};
use gridplan::search::{
    Algorithm, Meeting, PlanError, Preset, Query, Scratch, Smoothing, Stop, Weight,
};
use std::time::Instant;

/// A small xorshift generator: the same cases on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    /// A point anywhere in a random cell of a `width` × `height` map, edges included.
    fn point(&mut self, width: u32, height: u32) -> RoutePoint {
        let cell = Cell::new(
            self.below(width.into()) as u32,
            self.below(height.into()) as u32,
        );
        let mut offset = || (self.below(1001) as f64 / 1000.0) - 0.5;
        let point = (f64::from(cell.x) + offset(), f64::from(cell.y) + offset());
        RoutePoint { cell, point }
    }
}

fn grid_of(rows: &[String]) -> Grid {
    parse_rows(rows, &MapLimits::default()).expect("a valid map")
}

/// One query of each planner family, from `start` to `goal`.
fn families(start: Cell, goal: Cell) -> Vec<Query> {
    let q = Query::new(start, goal);
    vec![
        q.clone(),
        Query {
            algorithm: Algorithm::Dijkstra,
            ..q.clone()
        },
        Query {
            weight: Weight::Fixed(3.0),
            ..q.clone()
        },
        Query {
            bidirectional: Some(Meeting::Optimal),
            ..q.clone()
        },
        Preset::Balanced.query(start, goal), // jps
        Preset::Paper.query(start, goal),    // 16-8, paper corners, bidirectional
    ]
}

fn xy(c: Cell) -> (i64, i64) {
    (c.x as i64, c.y as i64)
}

fn distance(point: (f64, f64), c: Cell) -> f64 {
    (f64::from(c.x) - point.0).hypot(f64::from(c.y) - point.1)
}

/// Distances this close are ties (the crate's documented slack), broken by row, then column.
const SLACK: f64 = 1e-9;

fn before(a: (f64, Cell), b: (f64, Cell)) -> bool {
    if (a.0 - b.0).abs() > SLACK {
        return a.0 < b.0;
    }
    (a.1.y, a.1.x) < (b.1.y, b.1.x)
}

/// The reference answer: the reachable cell whose centre is nearest to `to.point` within
/// `radius` (ties: row, then column), from the textbook Dijkstra's reachable set.
fn nearest_reachable(
    grid: &Grid,
    query: &Query,
    from: Cell,
    to: RoutePoint,
    radius: f64,
) -> Option<(Cell, f64)> {
    let reach = reference_distances(grid, xy(from), Rules::of(query));
    let mut best: Option<(f64, Cell)> = None;
    for (y, row) in reach.iter().enumerate() {
        for (x, d) in row.iter().enumerate() {
            let cell = Cell::new(x as u32, y as u32);
            let dist = distance(to.point, cell);
            if d.is_some() && dist <= radius + SLACK && best.is_none_or(|b| before((dist, cell), b))
            {
                best = Some((dist, cell));
            }
        }
    }
    best.map(|(d, cell)| (cell, d))
}

/// A route from `start` to `goal` with `query`'s settings.
fn route(query: &Query, start: RoutePoint, goal: RoutePoint) -> Route {
    Route {
        query: query.clone(),
        start,
        goal,
        ..Route::new(query.clone())
    }
}

#[test]
fn a_snapped_goal_is_the_nearest_reachable_free_cell_within_the_tolerance() {
    let mut rng = Rng(0x5eed_0001);
    let mut snapped = 0;
    let mut refused = 0;
    for case in 0..160 {
        let rows = random_rows(12, 9, 33, case);
        let grid = grid_of(&rows);
        let Some(start) = (0..200)
            .map(|_| rng.point(12, 9).cell)
            .find(|&c| grid.is_free(c))
        else {
            continue;
        };
        let goal = rng.point(12, 9);
        let tolerance = [0.5, 1.0, 1.5, 2.5, 4.0][rng.below(5) as usize];
        for query in families(start, goal.cell) {
            let mut r = route(&query, RoutePoint::cell(start), goal);
            r.goal_tolerance = tolerance;
            let result = plan_route(&grid, &r, &mut Scratch::default(), &Stop::never());
            let goal_reachable =
                reference_cost(&grid, xy(start), xy(goal.cell), Rules::of(&query)).is_some();
            let expected = if goal_reachable {
                Some((goal.cell, distance(goal.point, goal.cell)))
            } else {
                nearest_reachable(&grid, &query, start, goal, tolerance)
            };
            let what = format!("case {case}, {goal:?} within {tolerance}, {query:?}");
            match (result, expected) {
                (Ok(planned), Some((cell, d))) => {
                    let path = &planned.plan.path;
                    assert_eq!(path.last(), Some(&cell), "{what}");
                    check_cells(&grid, path, start, cell, Rules::of(&query)).expect(&what);
                    assert!(!planned.partial, "{what}");
                    let snap = planned.legs[0].snapped_goal;
                    if cell == goal.cell {
                        assert_eq!(snap, None, "{what}");
                    } else {
                        let snap = snap.expect(&what);
                        assert_eq!(snap.cell, cell, "{what}");
                        assert!((snap.distance - d).abs() < 1e-12, "{what}");
                        snapped += 1;
                    }
                    if query.is_optimal() {
                        let best = reference_cost(&grid, xy(start), xy(cell), Rules::of(&query));
                        assert!(
                            (planned.plan.cost - best.unwrap()).abs() < TOLERANCE,
                            "{what}"
                        );
                    }
                }
                (Err(e), None) => {
                    // Nothing free within the tolerance of a blocked goal: goal_blocked;
                    // free cells, none reachable: no_path. Either way naming the tolerance.
                    let any_free = (0..9)
                        .flat_map(|y| (0..12).map(move |x| Cell::new(x, y)))
                        .any(|c| grid.is_free(c) && distance(goal.point, c) <= tolerance + 1e-9);
                    let blocked_goal = !grid.is_free(goal.cell);
                    match e.error {
                        PlanError::GoalBlocked(c) => {
                            assert!(blocked_goal && !any_free && c == goal.cell, "{what}")
                        }
                        PlanError::NoPath(_) => assert!(any_free || !blocked_goal, "{what}"),
                        other => panic!("{what}: {other:?}"),
                    }
                    assert_eq!(e.tolerance, Some(tolerance), "{what}");
                    assert_eq!((e.leg, e.at_via, e.last_reached_index()), (0, false, -1));
                    refused += 1;
                }
                (got, expected) => panic!("{what}: got {got:?}, expected {expected:?}"),
            }
        }
    }
    assert!(
        snapped > 100 && refused > 20,
        "{snapped} snapped, {refused} refused"
    );
}

#[test]
fn the_closest_partial_path_ends_at_the_reachable_cell_nearest_to_the_goal() {
    let mut rng = Rng(0x5eed_0002);
    let mut partial = 0;
    for case in 0..120 {
        let rows = random_rows(14, 10, 38, 1000 + case);
        let grid = grid_of(&rows);
        let Some(start) = (0..200)
            .map(|_| rng.point(14, 10).cell)
            .find(|&c| grid.is_free(c))
        else {
            continue;
        };
        let goal = rng.point(14, 10);
        for query in families(start, goal.cell) {
            let mut r = route(&query, RoutePoint::cell(start), goal);
            r.on_unreachable = OnUnreachable::Closest;
            let what = format!("case {case}, {goal:?}, {query:?}");
            let planned = plan_route(&grid, &r, &mut Scratch::default(), &Stop::never())
                .unwrap_or_else(|e| panic!("{what}: {e:?}"));
            let end = *planned.plan.path.last().unwrap();
            check_cells(&grid, &planned.plan.path, start, end, Rules::of(&query)).expect(&what);
            let reachable =
                reference_cost(&grid, xy(start), xy(goal.cell), Rules::of(&query)).is_some();
            if reachable {
                assert_eq!((end, planned.partial), (goal.cell, false), "{what}");
                continue;
            }
            let (cell, d) =
                nearest_reachable(&grid, &query, start, goal, f64::INFINITY).expect("the start");
            assert_eq!(end, cell, "{what}");
            assert!(planned.partial, "{what}");
            let snap = planned.legs[0].snapped_goal.expect(&what);
            assert!((snap.distance - d).abs() < 1e-12, "{what}");
            assert_eq!(planned.last_reached_index(), -1);
            partial += 1;
        }
    }
    assert!(partial > 100, "only {partial} partial paths");
}

#[test]
fn a_blocked_start_moves_to_the_nearest_free_cell() {
    let mut rng = Rng(0x5eed_0003);
    let mut moved = 0;
    for case in 0..200 {
        let rows = random_rows(10, 8, 45, 2000 + case);
        let grid = grid_of(&rows);
        let start = rng.point(10, 8);
        let goal = start; // planning to where the start snapped is always possible
        let tolerance = [1.0, 2.0, 3.0][rng.below(3) as usize];
        let query = Query::new(start.cell, goal.cell);
        let mut r = route(&query, start, RoutePoint::cell(Cell::new(0, 0)));
        r.start_tolerance = tolerance;
        r.on_unreachable = OnUnreachable::Closest;
        let result = plan_route(&grid, &r, &mut Scratch::default(), &Stop::never());
        let free_near = (0..8)
            .flat_map(|y| (0..10).map(move |x| Cell::new(x, y)))
            .filter(|&c| grid.is_free(c) && distance(start.point, c) <= tolerance + SLACK)
            .fold(None, |best: Option<Cell>, c| match best {
                Some(b)
                    if !before((distance(start.point, c), c), (distance(start.point, b), b)) =>
                {
                    Some(b)
                }
                _ => Some(c),
            });
        let what = format!("case {case}: {start:?} within {tolerance}");
        match (result, grid.is_free(start.cell), free_near) {
            (Ok(p), true, _) => {
                assert_eq!(p.plan.path[0], start.cell, "{what}");
                assert_eq!(p.snapped_start, None);
            }
            (Ok(p), false, Some(cell)) => {
                assert_eq!(p.plan.path[0], cell, "{what}");
                let snap = p.snapped_start.expect(&what);
                assert_eq!(snap.cell, cell);
                assert!((snap.distance - distance(start.point, cell)).abs() < 1e-12);
                moved += 1;
            }
            (Err(e), false, None) => {
                assert_eq!(e.error, PlanError::StartBlocked(start.cell), "{what}");
                assert_eq!(e.tolerance, Some(tolerance));
            }
            (got, free, near) => panic!("{what}: {got:?} (start free: {free}, near: {near:?})"),
        }
    }
    assert!(moved > 50, "only {moved} starts moved");
}

#[test]
fn via_legs_join_into_one_legal_path_through_every_via_point() {
    let mut rng = Rng(0x5eed_0004);
    let mut routes = 0;
    for case in 0..60 {
        let rows = random_rows(20, 14, 25, 3000 + case);
        let grid = grid_of(&rows);
        let Some(start) = (0..200)
            .map(|_| rng.point(20, 14).cell)
            .find(|&c| grid.is_free(c))
        else {
            continue;
        };
        let reach = reference_distances(&grid, xy(start), 8);
        let reachable: Vec<Cell> = (0..14)
            .flat_map(|y| (0..20).map(move |x| Cell::new(x, y)))
            .filter(|c| reach[c.y as usize][c.x as usize].is_some())
            .collect();
        if reachable.len() < 10 {
            continue;
        }
        let mut pick = || reachable[rng.below(reachable.len() as u64) as usize];
        let mut via: Vec<Cell> = (0..1 + case % 4).map(|_| pick()).collect();
        if case % 5 == 0 {
            via.push(*via.last().unwrap()); // a leg of no steps
        }
        let goal = pick();
        let query = Query {
            smoothing: Smoothing::Bezier,
            ..Query::new(start, goal)
        };
        let mut r = route(&query, RoutePoint::cell(start), RoutePoint::cell(goal));
        r.via = via.iter().copied().map(RoutePoint::cell).collect();
        let what = format!("case {case}: {start:?} via {via:?} to {goal:?}");
        let planned = plan_route(&grid, &r, &mut Scratch::default(), &Stop::never()).expect(&what);
        assert_eq!(planned.legs.len(), via.len() + 1, "{what}");
        assert_eq!((planned.partial, planned.last_reached_index()), (false, -1));
        let mut joined = vec![start];
        let mut cost = 0.0;
        let ends = via.iter().chain(std::iter::once(&goal));
        for (leg, (&end, &begin)) in planned
            .legs
            .iter()
            .zip(ends.zip(std::iter::once(&start).chain(&via)))
        {
            let path = &leg.plan.path;
            let leg_cost = check_cells(&grid, path, begin, end, 8).expect(&what);
            let best = reference_cost(&grid, xy(begin), xy(end), 8).unwrap();
            assert!((leg_cost - best).abs() < TOLERANCE, "{what}");
            assert!((leg.plan.cost - best).abs() < TOLERANCE, "{what}");
            joined.extend_from_slice(&path[1..]);
            cost += best;
            // Each leg is smoothed on its own, so the curve passes the via point itself.
            let curve = leg.plan.smoothed.as_ref().expect("smoothed");
            assert_eq!(curve.last(), Some(&(f64::from(end.x), f64::from(end.y))));
        }
        assert_eq!(planned.plan.path, joined, "{what}");
        assert!((planned.plan.cost - cost).abs() < TOLERANCE, "{what}");
        check_cells(&grid, &planned.plan.path, start, goal, 8).expect(&what);
        let curve = planned.plan.smoothed.as_ref().expect("smoothed");
        for v in &via {
            let centre = (f64::from(v.x), f64::from(v.y));
            assert!(curve.contains(&centre), "{what}: the curve misses {v:?}");
        }
        let counted: u64 = planned
            .legs
            .iter()
            .map(|l| l.plan.stats.counts.expanded)
            .sum();
        assert_eq!(planned.plan.stats.counts.expanded, counted);
        routes += 1;
    }
    assert!(routes > 40, "only {routes} routes");
}

/// Two rooms split by a wall at column 4; the right room holds column 5 onwards.
fn rooms() -> Grid {
    grid_of(&rows(&["....@....", "....@....", "....@.@..", "....@...."]))
}

#[test]
fn a_failing_leg_says_which_and_how_far_the_route_got() {
    let grid = rooms();
    let base = Query::new(Cell::new(0, 0), Cell::new(3, 3));
    let plan = |via: &[Cell], goal: Cell, closest: bool| {
        let mut r = route(&base, RoutePoint::cell(base.start), RoutePoint::cell(goal));
        r.via = via.iter().copied().map(RoutePoint::cell).collect();
        if closest {
            r.on_unreachable = OnUnreachable::Closest;
        }
        plan_route(&grid, &r, &mut Scratch::default(), &Stop::never())
    };
    // via[1] lies in the other room: leg 1 (0-based) fails, via[0] was the last reached.
    let e = plan(&[Cell::new(2, 1), Cell::new(7, 1)], Cell::new(3, 3), false).unwrap_err();
    assert!(matches!(e.error, PlanError::NoPath(_)), "{e:?}");
    assert_eq!((e.leg, e.at_via, e.last_reached_index()), (1, true, 0));
    // The goal unreachable after both via points: the last leg.
    let e = plan(&[Cell::new(2, 1), Cell::new(1, 3)], Cell::new(8, 3), false).unwrap_err();
    assert_eq!((e.leg, e.at_via, e.last_reached_index()), (2, false, 1));
    // A blocked via point, and one off the map (found before any search).
    let e = plan(&[Cell::new(2, 1), Cell::new(4, 0)], Cell::new(3, 3), false).unwrap_err();
    assert_eq!(e.error, PlanError::GoalBlocked(Cell::new(4, 0)));
    assert_eq!((e.leg, e.at_via, e.tolerance), (1, true, None));
    let e = plan(&[Cell::new(9, 1)], Cell::new(3, 3), false).unwrap_err();
    assert!(
        matches!(e.error, PlanError::GoalOutOfBounds { .. }),
        "{e:?}"
    );
    assert_eq!((e.leg, e.at_via), (0, true));
    // Closest: the route stops at the cell nearest the unreachable via[1], marked partial.
    let p = plan(&[Cell::new(2, 1), Cell::new(7, 1)], Cell::new(3, 3), true).unwrap();
    assert!(p.partial);
    assert_eq!(p.legs.len(), 2);
    assert_eq!(p.last_reached_index(), 0);
    assert_eq!(p.plan.path.last(), Some(&Cell::new(3, 1)));
    let snap = p.legs[1].snapped_goal.unwrap();
    assert_eq!((snap.cell, snap.distance), (Cell::new(3, 1), 4.0));
}

#[test]
fn a_plain_route_is_the_plain_plan_and_the_deadline_covers_every_leg() {
    let grid = grid_of(&random_rows(40, 30, 20, 77));
    let start = Cell::new(0, 0);
    let (goal, _) = farthest_reachable(&grid, xy(start));
    let goal = Cell::new(goal.0 as u32, goal.1 as u32);
    for query in families(start, goal) {
        let alone = plan_on(&grid, &query).unwrap();
        let routed = plan_route(
            &grid,
            &Route::new(query.clone()),
            &mut Scratch::default(),
            &Stop::never(),
        )
        .unwrap();
        assert_eq!(routed.plan.path, alone.path, "{query:?}");
        assert_eq!(routed.plan.stats.counts, alone.stats.counts, "{query:?}");
        assert_eq!(routed.legs.len(), 1);
        assert!(routed.snapped_start.is_none() && !routed.partial);
    }
    let mut r = Route::new(Query::new(start, goal));
    r.via = vec![RoutePoint::cell(goal), RoutePoint::cell(start)];
    let expired = Stop::new(Some(Instant::now()), None);
    let e = plan_route(&grid, &r, &mut Scratch::default(), &expired).unwrap_err();
    assert!(matches!(e.error, PlanError::Timeout(_)), "{e:?}");
    assert_eq!(e.leg, 0);
}

#[test]
fn an_unknown_goal_snaps_unless_unknown_space_is_allowed() {
    use gridplan::maps::Variant;
    use gridplan::search::PreparedMap;
    // Row 1 is unknown from column 2 on; the goal lies in it.
    #[rustfmt::skip]
    let values: [i8; 18] = [
        0, 0, 0, 0, 0, 0,
        0, 0, -1, -1, -1, -1,
        0, 0, 0, 0, 0, 0,
    ];
    let base = PreparedMap::from_data(gridplan::grid::MapData::from_occupancy(6, 3, &values));
    let open = Variant {
        allow_unknown: true,
        ..Variant::BASE
    }
    .build(&base);
    let goal = Cell::new(4, 1);
    let mut r = Route::new(Query::new(Cell::new(0, 1), goal));
    r.goal_tolerance = 1.0;
    let planned = plan_route(&base, &r, &mut Scratch::default(), &Stop::never()).unwrap();
    // (4, 0) and (4, 2) are one cell away; the upper row wins.
    assert_eq!(planned.plan.path.last(), Some(&Cell::new(4, 0)));
    assert_eq!(planned.legs[0].snapped_goal.unwrap().distance, 1.0);
    let planned = plan_route(&open, &r, &mut Scratch::default(), &Stop::never()).unwrap();
    assert_eq!(planned.plan.path.last(), Some(&goal));
    assert_eq!(planned.legs[0].snapped_goal, None);
}

#[test]
fn tolerances_that_are_not_distances_are_none() {
    let grid = rooms();
    for tolerance in [f64::NAN, -1.0, f64::NEG_INFINITY] {
        let mut r = Route::new(Query::new(Cell::new(4, 0), Cell::new(4, 1)));
        r.start_tolerance = tolerance;
        r.goal_tolerance = tolerance;
        let e = plan_route(&grid, &r, &mut Scratch::default(), &Stop::never()).unwrap_err();
        assert_eq!(e.error, PlanError::StartBlocked(Cell::new(4, 0)));
        assert_eq!(e.tolerance, None, "{tolerance}");
        r.start = RoutePoint::cell(Cell::new(0, 0));
        let e = plan_route(&grid, &r, &mut Scratch::default(), &Stop::never()).unwrap_err();
        assert_eq!(e.error, PlanError::GoalBlocked(Cell::new(4, 1)));
        assert_eq!(e.tolerance, None, "{tolerance}");
    }
}
