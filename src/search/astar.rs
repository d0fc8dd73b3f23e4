//! A* (and Dijkstra, as A* with a zero heuristic) on the padded bitset grid.

use super::cost::Cost;
use super::moves::{Direction, MoveTable};
use super::open_list::Entry;
use super::scratch::Scratch;
use super::stop::{Stop, StopReason};
use super::Heuristic;
use crate::grid::{Cell, Grid};

/// What one search produced, before it is turned into a [`Plan`](super::Plan).
pub(crate) enum Outcome {
    /// The goal was reached; the path runs from start to goal (written into the
    /// scratch's path buffer, whose capacity it carries).
    Found(Vec<Cell>),
    /// The open list emptied without reaching the goal.
    Exhausted,
    /// The search was stopped.
    Stopped(StopReason),
}

/// Node counts of one search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Nodes taken off the open list and expanded.
    pub expanded: u64,
    /// Entries pushed onto the open list (the start included).
    pub generated: u64,
}

/// Runs A* from `start` to `goal`, both free on-map cells.
///
/// With a consistent heuristic each cell is expanded at most once and the first path to reach
/// the goal is shortest. With an inconsistent one (Manhattan on eight neighbours) a cell is still
/// closed on its first expansion, so the path is valid but may be longer than necessary.
///
/// With `weight` ≠ 1 it is weighted A* (f = g + w·h): `f` is then no longer monotone, and the
/// radix heap raises a key below the last popped one to it, which expands such a node next —
/// where a binary heap would put it too — with ties among those broken newest-first. The path is
/// valid; its length is measured, not guaranteed (see the README's trade-off chart).
///
/// Complexity: O(n log n) for n generated nodes; memory lives in `scratch`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn astar(
    grid: &Grid,
    moves: &MoveTable,
    heuristic: Heuristic,
    weight: f64,
    start: Cell,
    goal: Cell,
    scratch: &mut Scratch,
    stop: &Stop,
    counts: &mut Counts,
) -> Outcome {
    // One copy of the loop per heuristic, so the estimate inlines into it; plain A* keeps the
    // exact `f` of `Heuristic::f`, weighted A* pays one multiplication.
    macro_rules! run {
        ($h:expr) => {
            if weight == 1.0 {
                search(
                    grid,
                    moves,
                    start,
                    goal,
                    scratch,
                    stop,
                    counts,
                    |g, dx, dy| $h.f(g, dx, dy),
                )
            } else {
                search(
                    grid,
                    moves,
                    start,
                    goal,
                    scratch,
                    stop,
                    counts,
                    |g, dx, dy| g.value() + weight * $h.estimate(dx as f64, dy as f64),
                )
            }
        };
    }
    match heuristic {
        Heuristic::Octile => run!(Heuristic::Octile),
        Heuristic::Manhattan => run!(Heuristic::Manhattan),
        Heuristic::Euclidean => run!(Heuristic::Euclidean),
        Heuristic::Chebyshev => run!(Heuristic::Chebyshev),
        Heuristic::Zero => run!(Heuristic::Zero),
    }
}

/// The search loop, generic over `f(g, dx, dy)` so that each heuristic gets its own inlined copy.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn search(
    grid: &Grid,
    moves: &MoveTable,
    start: Cell,
    goal: Cell,
    scratch: &mut Scratch,
    stop: &Stop,
    counts: &mut Counts,
    f_of: impl Fn(Cost, u32, u32) -> f64,
) -> Outcome {
    scratch.begin(grid.padded_len());
    let stride = grid.stride();
    let start_index = grid.padded_index(start);
    let goal_index = grid.padded_index(goal);
    // Padded coordinates of the goal; differences are the same as in map coordinates.
    let (goal_x, goal_y) = (goal.x as usize + 1, goal.y as usize + 1);
    let f_at =
        |g: Cost, x: usize, y: usize| f_of(g, x.abs_diff(goal_x) as u32, y.abs_diff(goal_y) as u32);
    let steps = Direction::ALL.map(|d| {
        if d.is_diagonal() {
            Cost::DIAGONAL
        } else {
            Cost::STRAIGHT
        }
    });
    let deltas = Direction::ALL.map(|d| (d.dx() as isize, d.dy() as isize));

    scratch.reach(start_index, Cost::ZERO, 0);
    scratch.open.push(
        f_at(Cost::ZERO, start.x as usize + 1, start.y as usize + 1),
        start_index as u32,
    );
    counts.generated += 1;

    // Deliberately kept apart from JPS's loop (`jps::search`), which has the same head and relax
    // step: sharing both through `#[inline(always)]` helpers measured (callgrind, `plan_view`
    // inclusive, 2026-12-15) -1.7 % / -1.5 % here but +1.1 % / +1.2 % for JPS on
    // Paris_1_512 / random512-20-0 (register spills in `plan_view`, where JPS inlines), over the
    // 1 % budget; a first version returning `Result<usize, Outcome>` cost A* +6.9 %.
    loop {
        let Some(Entry { cell, .. }) = scratch.open.pop() else {
            return Outcome::Exhausted;
        };
        let cell = cell as usize;
        if scratch.is_closed(cell) {
            continue; // a stale duplicate of a cell already expanded at lower cost
        }
        if cell == goal_index {
            let buffer = std::mem::take(&mut scratch.path);
            return Outcome::Found(reconstruct(
                grid,
                moves,
                scratch,
                start_index,
                goal_index,
                buffer,
            ));
        }
        scratch.close(cell);
        counts.expanded += 1;
        // Poll on the first expansion (so an expired deadline stops at once) and every
        // CHECK_EVERY after.
        if counts.expanded % Stop::CHECK_EVERY == 1 {
            if let Some(reason) = stop.check() {
                return Outcome::Stopped(reason);
            }
        }

        let g = scratch.cost(cell);
        let (x, y) = (cell % stride, cell / stride);
        let mut legal = moves.legal[grid.neighbour_mask(cell) as usize];
        while legal != 0 {
            let d = legal.trailing_zeros() as usize;
            legal &= legal - 1;
            let next = (cell as isize + moves.offsets[d]) as usize;
            let next_g = g + steps[d];
            if scratch.is_seen(next)
                && (scratch.is_closed(next) || next_g.value() >= scratch.cost(next).value())
            {
                continue;
            }
            scratch.reach(next, next_g, d as u32);
            let (dx, dy) = deltas[d];
            let next_f = f_at(
                next_g,
                (x as isize + dx) as usize,
                (y as isize + dy) as usize,
            );
            scratch.open.push(next_f, next as u32);
            counts.generated += 1;
        }
    }
}

/// Walks parent directions back from the goal and returns the path from start to goal, written
/// into `path` (cleared first) so that its capacity is reused.
fn reconstruct(
    grid: &Grid,
    moves: &MoveTable,
    scratch: &Scratch,
    start: usize,
    goal: usize,
    mut path: Vec<Cell>,
) -> Vec<Cell> {
    path.clear();
    path.push(grid.cell_at(goal));
    let mut cell = goal;
    while cell != start {
        let d = scratch.direction(cell) as usize;
        cell = (cell as isize - moves.offsets[d]) as usize;
        path.push(grid.cell_at(cell));
    }
    path.reverse();
    path
}
