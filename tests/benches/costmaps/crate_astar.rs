//! The `pathfinding` crate's `astar` on a costmap: the textbook A* a user would write with the
//! crate, under the same model as gridplan's cost-aware `astar` — Smac 2D's move weight
//! `len · (1 + m · cost / 252)` for the cell entered, eight neighbours, no corner cutting (a
//! diagonal needs both orthogonal cells traversable), traversable = free in the costed grid
//! (cost below 253), the octile heuristic. Successors are built straight from
//! [`Grid::is_free`] and [`CostLayer::cost`]; the crate allocates its heap and parent map per
//! query, as it always does.

use gridplan::grid::{Cell, CostLayer, Grid};
use ordered_float::OrderedFloat;
use std::cell::Cell as Counter;
use std::f64::consts::SQRT_2;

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

/// What the crate found.
pub struct Found {
    /// The objective: the summed move weights.
    pub objective: f64,
    /// Geometric length in cells (1 a straight step, √2 a diagonal).
    pub length: f64,
    /// Nodes expanded (calls of the successor function: one per node taken off the heap).
    pub expanded: u64,
}

/// Least-cost path from `start` to `goal` on `grid` (legality) weighted by `layer`, with
/// Smac 2D's `cost_travel_multiplier` `multiplier`; `None` when there is none. Off-map
/// coordinates wrap to huge values, which `is_free` rejects.
pub fn astar(
    grid: &Grid,
    layer: &CostLayer,
    multiplier: f64,
    start: Cell,
    goal: Cell,
) -> Option<Found> {
    let expanded = Counter::new(0u64);
    let free = |c: Cell, dx: i32, dy: i32| {
        let n = Cell::new(c.x.wrapping_add_signed(dx), c.y.wrapping_add_signed(dy));
        grid.is_free(n).then_some(n)
    };
    let successors = |&c: &Cell| {
        expanded.set(expanded.get() + 1);
        let mut next = Vec::with_capacity(8);
        for (dx, dy) in MOVES {
            let Some(n) = free(c, dx, dy) else { continue };
            let diagonal = dx != 0 && dy != 0;
            if diagonal && (free(c, dx, 0).is_none() || free(c, 0, dy).is_none()) {
                continue;
            }
            let length = if diagonal { SQRT_2 } else { 1.0 };
            let factor = 1.0 + multiplier * (f64::from(layer.cost(n)) / 252.0);
            next.push((n, OrderedFloat(length * factor)));
        }
        next
    };
    let octile = |c: &Cell| {
        let dx = c.x.abs_diff(goal.x) as f64;
        let dy = c.y.abs_diff(goal.y) as f64;
        OrderedFloat(dx.max(dy) + (SQRT_2 - 1.0) * dx.min(dy))
    };
    let (path, objective) =
        pathfinding::prelude::astar(&start, successors, octile, |c| *c == goal)?;
    let length = path
        .windows(2)
        .map(|w| {
            if w[0].x != w[1].x && w[0].y != w[1].y {
                SQRT_2
            } else {
                1.0
            }
        })
        .sum();
    Some(Found {
        objective: objective.0,
        length,
        expanded: expanded.get(),
    })
}
