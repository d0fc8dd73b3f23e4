//! Differential: on a small grid drawn from the input, `astar`, `dijkstra` and `jps` (with and
//! without its jump table) agree on whether a path exists and on its cost, and every path they
//! return is legal move by move (8 neighbours, no corner cutting, free cells, cost = length).
#![no_main]

use gridplan::grid::{Cell, Grid};
use gridplan::search::{plan, Algorithm, Plan, PlanError, PreparedMap, Query, Scratch, Stop};
use libfuzzer_sys::fuzz_target;

/// The grid, start and goal the input describes: two size bytes, two bytes per endpoint, then
/// two bits per cell (a cell is blocked when both are set, about a quarter of them).
fn decode(data: &[u8]) -> Option<(Grid, Cell, Cell)> {
    let (&[w, h, sx, sy, gx, gy], rest) = data.split_first_chunk::<6>()?;
    let (width, height) = (u32::from(w % 24) + 1, u32::from(h % 24) + 1);
    let bit = |i: usize| rest.get(i / 8).is_some_and(|b| b >> (i % 8) & 1 == 1);
    let grid = Grid::from_fn(width, height, |x, y| {
        let i = 2 * (y * width + x) as usize;
        !(bit(i) && bit(i + 1))
    });
    let start = Cell::new(u32::from(sx) % width, u32::from(sy) % height);
    let goal = Cell::new(u32::from(gx) % width, u32::from(gy) % height);
    Some((grid, start, goal))
}

/// Checks `plan` move by move on `grid`, returning its recomputed length.
fn legal_length(grid: &Grid, plan: &Plan, start: Cell, goal: Cell) -> f64 {
    assert_eq!(plan.path.first(), Some(&start));
    assert_eq!(plan.path.last(), Some(&goal));
    let mut length = 0.0;
    for pair in plan.path.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        assert!(
            grid.is_free(a) && grid.is_free(b),
            "{a:?} -> {b:?} off free cells"
        );
        let (dx, dy) = (
            i64::from(b.x) - i64::from(a.x),
            i64::from(b.y) - i64::from(a.y),
        );
        assert!(
            dx.abs() <= 1 && dy.abs() <= 1 && (dx, dy) != (0, 0),
            "{a:?} -> {b:?} not a move"
        );
        if dx != 0 && dy != 0 {
            let side_a = Cell::new(b.x, a.y);
            let side_b = Cell::new(a.x, b.y);
            assert!(
                grid.is_free(side_a) && grid.is_free(side_b),
                "{a:?} -> {b:?} cuts a corner"
            );
            length += std::f64::consts::SQRT_2;
        } else {
            length += 1.0;
        }
    }
    assert!(
        (length - plan.cost).abs() < 1e-9,
        "cost {} but length {length}",
        plan.cost
    );
    length
}

fuzz_target!(|data: &[u8]| {
    let Some((grid, start, goal)) = decode(data) else {
        return;
    };
    let prepared = PreparedMap::new(grid.clone());
    let mut scratch = Scratch::default();
    let mut costs = Vec::new();
    for (algorithm, with_table) in [
        (Algorithm::AStar, false),
        (Algorithm::Dijkstra, false),
        (Algorithm::Jps, false),
        (Algorithm::Jps, true),
    ] {
        let query = Query {
            algorithm,
            ..Query::new(start, goal)
        };
        let result = if with_table {
            plan(&prepared, &query, &mut scratch, &Stop::never())
        } else {
            plan(&grid, &query, &mut scratch, &Stop::never())
        };
        let cost = match result {
            Ok(found) => Some(legal_length(&grid, &found, start, goal)),
            Err(PlanError::NoPath(_)) => None,
            Err(PlanError::StartBlocked(_) | PlanError::GoalBlocked(_)) => return,
            Err(other) => panic!("{algorithm:?}: unexpected {other:?}"),
        };
        costs.push((algorithm, with_table, cost));
    }
    let (_, _, reference) = costs[0];
    for &(algorithm, with_table, cost) in &costs {
        match (reference, cost) {
            (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9, "{algorithm:?} (table {with_table}): {b} vs astar {a}"),
            (None, None) => {}
            _ => panic!("{algorithm:?} (table {with_table}) disagrees with astar on reachability: {cost:?} vs {reference:?}"),
        }
    }
});
