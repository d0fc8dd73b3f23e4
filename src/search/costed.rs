//! Cost-aware A* and Dijkstra: optimal paths on a [`CostLayer`] under Smac 2D's model.
//!
//! A move of length `len` (1 straight, √2 diagonal) into cell `c` costs
//! `len · (1 + m · cost(c) / 252)` with `m` the query's `cost_travel_multiplier` (Nav2's
//! `NodeBasic::getTraversalCost` in `nav2_smac_planner`). Every move costs at least its length,
//! so the geometric heuristics stay admissible and consistent, and `m = 0` is geometric
//! planning. Which moves are legal is the grid's business alone (the map store has blocked every
//! cell at or above `lethal_cost`), so the loop is the fast A*'s with one byte load and one table
//! lookup more per move: the layer is indexed from the padded coordinates the loop already has.
//!
//! # Why rounded costs give the least-cost path, and to what precision
//!
//! Per query the search picks a power of two `q = 2^-k` and rounds every move weight (a
//! 256-entry table per move length) and every heuristic value to a multiple of `q`; `k` is the
//! largest for which `2^53 · q` still bounds every `f` the search can form (the cells times
//! the largest weight, plus the largest `h`: no path has more moves than the map has cells).
//! The search then counts in quanta: `g`, `h` and `f` are whole numbers below `2^53` (`u64`),
//! so the arithmetic is exact, as with [`Cost`](super::Cost) on uniform grids, and each `g`
//! fits the 53 bits that a cell's one-word label keeps for it ([`labels`]: one memory access
//! per neighbour, not two). Counted as `f64` multiples of `q` the same sums would be exact too,
//! and order the same way (the open list's order, ties included, is the same either way):
//!
//! - A* (and Dijkstra, its zero-heuristic case) then runs exactly on the rounded weights `w̃`.
//!   The rounded octile heuristic is the exact open-grid distance under the rounded straight
//!   and diagonal lengths (`1` and `q·round(√2/q)`), which every rounded weight is at least:
//!   it is consistent, and the path returned is exactly least-cost under `w̃`. Manhattan and
//!   Chebyshev are whole numbers; Euclidean is rounded down and can be inconsistent by one `q`,
//!   which the radix heap absorbs by raising such a key (see [`open_list`](super::open_list)).
//! - Rounding moves each weight by at most `q / 2`, and each weight is at least 1, so every
//!   path's rounded cost is within a factor `1 ± q/2` of its true cost. Hence the path returned
//!   costs at most `(1 + q/2) / (1 − q/2) ≈ 1 + q` times the true optimum: a relative error of
//!   at most `2^-28` (4e-9) on a 2000 × 2000 map at `m = 2`, and `2^-31` (5e-10) on the tests'
//!   maps of up to 40 × 40 cells even at `m = 1000`. That is why `tests/costed.rs` may compare
//!   with its plain `f64` reference Dijkstra to 1e-9 relative (whose own rounding, `N · 2^-53`
//!   for `N` moves, is far smaller). In practice the bound is rarely approached: two paths whose
//!   true costs differ by less than `q` per move are all that rounding can swap.
//! - Exactness is also what keeps the search fast: in free space (cost 0) every move inside the
//!   cone toward the goal leaves `f` exactly unchanged, so the radix heap's newest-first order
//!   among equal keys dives toward the goal. With plainly rounded sums those ties would differ
//!   in the last bits and the search would expand the whole cone.
//!
//! The plan reports the true objective, recomputed along the path with unrounded weights
//! ([`path_costs`]); it differs from the search's own `g` by at most `q/2` per move.
//!
//! The general planner (`general.rs`, for 16 neighbours, bidirectional search and the paper's
//! elements) sums unrounded `f64` weights instead: a sum of `N` positive terms is within
//! `N · 2^-53` relative of its true value, so its optimal modes are optimal to that precision.

pub(crate) mod labels;

use super::astar::{Counts, Outcome};
use super::moves::{Direction, MoveTable};
use super::open_list::Entry;
use super::scratch::Scratch;
use super::stop::Stop;
use super::Heuristic;
use crate::grid::{Cell, CostLayer, Grid};
use std::f64::consts::SQRT_2;

/// What the cells along a path cost, start and goal included.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathCosts {
    /// The highest cell cost on the path.
    pub max_cost: u8,
    /// The mean cell cost over the path's cells.
    pub mean_cost: f64,
    /// The smallest distance, in cells, from a path cell's centre to an obstacle cell's
    /// centre ([`CostLayer::clearance`]); `None` when the layer has no distance field or the
    /// map no obstacle.
    pub min_clearance: Option<f64>,
}

/// The factor by which entering a cell of cost `cost` lengthens a move: `1 + m · cost / 252`.
#[inline]
pub(crate) fn factor(multiplier: f64, cost: u8) -> f64 {
    1.0 + multiplier * (f64::from(cost) / 252.0)
}

/// The objective of `path` on `layer` (each move's length times the factor of the cell it
/// enters, summed from the start) and the costs of its cells. Knight moves count √5.
pub(crate) fn path_costs(path: &[Cell], layer: &CostLayer, multiplier: f64) -> (f64, PathCosts) {
    let mut weighted = 0.0;
    let (mut max_cost, mut sum) = (0u8, 0u64);
    let mut min_clearance = f64::INFINITY;
    for (i, &cell) in path.iter().enumerate() {
        let cost = layer.cost(cell);
        if let Some(clearance) = layer.clearance(cell) {
            min_clearance = min_clearance.min(clearance);
        }
        max_cost = max_cost.max(cost);
        sum += u64::from(cost);
        if i > 0 {
            let from = path[i - 1];
            let (dx, dy) = (from.x.abs_diff(cell.x), from.y.abs_diff(cell.y));
            let length = f64::from(dx * dx + dy * dy).sqrt();
            weighted += length * factor(multiplier, cost);
        }
    }
    let mean_cost = if path.is_empty() {
        0.0
    } else {
        sum as f64 / path.len() as f64
    };
    (
        weighted,
        PathCosts {
            max_cost,
            mean_cost,
            min_clearance: min_clearance.is_finite().then_some(min_clearance),
        },
    )
}

/// The rounding grid of one search: weights and estimates are multiples of `1 / scale`, and
/// the search counts them in quanta, as integers.
#[derive(Clone, Copy)]
pub(crate) struct Quantum {
    scale: f64,
}

impl Quantum {
    /// The finest power-of-two grid on which every `f` of a search on `grid` stays exact (in
    /// `f64`: below `2^53` quanta, which is also what a [`CostedLabels`](labels::CostedLabels)
    /// word holds).
    pub(crate) fn for_search(grid: &Grid, multiplier: f64) -> Self {
        let cells = grid.width() as f64 * grid.height() as f64;
        let longest = (grid.width() as f64 + grid.height() as f64) * SQRT_2;
        // No path has more moves than the map has cells; the margin covers the rounding of
        // the weights themselves (at most half a step each).
        let bound = cells * SQRT_2 * factor(multiplier, u8::MAX) * (1.0 + 1e-6) + longest;
        let k = 53 - bound.log2().ceil() as i32;
        Self {
            scale: 2f64.powi(k),
        }
    }

    /// `value` in whole quanta, to the nearest.
    #[inline(always)]
    fn quanta(self, value: f64) -> u64 {
        (value * self.scale).round() as u64
    }

    /// A count of quanta as the `f64` it stands for (exact below `2^53`).
    #[inline(always)]
    fn value(self, quanta: u64) -> f64 {
        quanta as f64 / self.scale
    }

    /// The table of rounded move weights, in quanta, for a move of `length`, by the cost
    /// entered.
    pub(crate) fn weights(self, length: f64, multiplier: f64) -> [u64; 256] {
        std::array::from_fn(|c| self.quanta(length * factor(multiplier, c as u8)))
    }
}

/// The heuristic `h` for a remaining offset `(dx, dy)` in quanta, with `one` and `diagonal`
/// the rounded 1 and √2 in quanta.
#[inline(always)]
fn estimate(heuristic: Heuristic, quantum: Quantum, diagonal: u64, dx: u32, dy: u32) -> u64 {
    let one = quantum.scale as u64;
    match heuristic {
        Heuristic::Octile => {
            let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
            u64::from(hi - lo) * one + u64::from(lo) * diagonal
        }
        Heuristic::Manhattan => u64::from(dx + dy) * one,
        Heuristic::Chebyshev => u64::from(dx.max(dy)) * one,
        Heuristic::Euclidean => {
            let e = f64::from(dx).hypot(f64::from(dy));
            (e * quantum.scale).floor() as u64
        }
        Heuristic::Zero => 0,
    }
}

/// Runs cost-aware A* from `start` to `goal`, both free on-map cells, on `grid` (legality) and
/// `layer` (weights; the grid's size).
///
/// With an admissible heuristic and `weight` 1 the path is least-cost to the precision the
/// module documentation states; with `weight` ≠ 1 it is weighted A* (f = g + w·h), valid but
/// not guaranteed least-cost. Dijkstra is `Heuristic::Zero`.
///
/// Complexity: O(n log n) for n generated nodes, memory in `scratch` (its labels, 8 bytes per
/// padded cell).
#[allow(clippy::too_many_arguments)]
pub(crate) fn astar(
    grid: &Grid,
    layer: &CostLayer,
    moves: &MoveTable,
    heuristic: Heuristic,
    weight: f64,
    multiplier: f64,
    start: Cell,
    goal: Cell,
    scratch: &mut Scratch,
    stop: &Stop,
    counts: &mut Counts,
) -> Outcome {
    debug_assert_eq!(
        (layer.width(), layer.height()),
        (grid.width(), grid.height())
    );
    let quantum = Quantum::for_search(grid, multiplier);
    let weights = [
        quantum.weights(1.0, multiplier),
        quantum.weights(SQRT_2, multiplier),
    ];
    let diagonal = quantum.quanta(SQRT_2);
    let search = Search {
        grid,
        layer,
        moves,
        weights: &weights,
        start,
        goal,
    };
    // One copy of the loop per heuristic, so the estimate inlines into it, as in `astar`. The
    // key is `f` in quanta; weighted A*'s `g + w·h` is no multiple of `q`, so it keys on the
    // bits of the `f64` sum instead (they order as its values do).
    macro_rules! run {
        ($h:expr) => {
            if weight == 1.0 {
                search.run(scratch, stop, counts, |g, dx, dy| {
                    g + estimate($h, quantum, diagonal, dx, dy)
                })
            } else {
                search.run(scratch, stop, counts, |g, dx, dy| {
                    let h = quantum.value(estimate($h, quantum, diagonal, dx, dy));
                    (quantum.value(g) + weight * h).to_bits()
                })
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

/// One search's inputs.
struct Search<'a> {
    grid: &'a Grid,
    layer: &'a CostLayer,
    moves: &'a MoveTable,
    /// Rounded move weights in quanta by cost entered: straight moves, then diagonal ones.
    weights: &'a [[u64; 256]; 2],
    start: Cell,
    goal: Cell,
}

impl Search<'_> {
    /// The search loop, generic over the open-list key `key(g, dx, dy)`, `g` in quanta.
    #[inline(always)]
    fn run(
        &self,
        scratch: &mut Scratch,
        stop: &Stop,
        counts: &mut Counts,
        key_of: impl Fn(u64, u32, u32) -> u64,
    ) -> Outcome {
        let (grid, moves) = (self.grid, self.moves);
        scratch.begin_costed(grid.padded_len());
        let stride = grid.stride();
        let width = self.layer.width() as usize;
        let costs = self.layer.costs();
        let start_index = grid.padded_index(self.start);
        let goal_index = grid.padded_index(self.goal);
        let (goal_x, goal_y) = (self.goal.x as usize + 1, self.goal.y as usize + 1);
        let key_at = |g: u64, x: usize, y: usize| {
            key_of(g, x.abs_diff(goal_x) as u32, y.abs_diff(goal_y) as u32)
        };
        let deltas = Direction::ALL.map(|d| (d.dx() as isize, d.dy() as isize));
        // Layer-index offset of each direction: the layer is unpadded, `width` to a row.
        let layer_offsets =
            Direction::ALL.map(|d| d.dy() as isize * width as isize + d.dx() as isize);

        let mut labels = scratch.costed.view();
        let open = &mut scratch.open;
        labels.open(start_index, labels.open_word(0), 0);
        let (sx, sy) = (self.start.x as usize + 1, self.start.y as usize + 1);
        open.push_key(key_at(0, sx, sy), start_index as u32);
        counts.generated += 1;

        loop {
            let Some(Entry { cell, .. }) = open.pop() else {
                return Outcome::Exhausted;
            };
            let cell = cell as usize;
            // `None`: a stale duplicate of a cell already expanded at lower cost.
            let Some(g) = labels.open_g(cell) else {
                continue;
            };
            if cell == goal_index {
                let buffer = std::mem::take(&mut scratch.path);
                return Outcome::Found(reconstruct(
                    grid,
                    moves,
                    scratch,
                    start_index,
                    cell,
                    buffer,
                ));
            }
            labels.close(cell);
            counts.expanded += 1;
            if counts.expanded % Stop::CHECK_EVERY == 1 {
                if let Some(reason) = stop.check() {
                    return Outcome::Stopped(reason);
                }
            }

            let (x, y) = (cell % stride, cell / stride);
            // The padded coordinates are one more than the map's.
            let here = ((y - 1) * width + (x - 1)) as isize;
            let mut legal = moves.legal[grid.neighbour_mask(cell) as usize];
            while legal != 0 {
                let d = legal.trailing_zeros() as usize;
                legal &= legal - 1;
                let next = (cell as isize + moves.offsets[d]) as usize;
                let entered = costs[(here + layer_offsets[d]) as usize];
                let next_g = g + self.weights[d >> 2][entered as usize];
                let word = labels.open_word(next_g);
                if labels.no_better(next, word) {
                    continue;
                }
                labels.open(next, word, d);
                let (dx, dy) = deltas[d];
                let next_key = key_at(
                    next_g,
                    (x as isize + dx) as usize,
                    (y as isize + dy) as usize,
                );
                open.push_key(next_key, next as u32);
                counts.generated += 1;
            }
        }
    }
}

/// Walks parent directions back from the goal into `path` (cleared first, capacity reused).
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
        let d = scratch.costed.direction(cell);
        cell = (cell as isize - moves.offsets[d]) as usize;
        path.push(grid.cell_at(cell));
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quantum_keeps_every_f_exact_and_is_fine() {
        let grid = Grid::from_fn(2000, 2000, |_, _| true);
        let q = Quantum::for_search(&grid, 2.0);
        // 2000² cells at up to 3√2 a move: below 2^25, so f stays exact on a 2^-28 grid.
        assert_eq!(q.scale, 2f64.powi(28));
        let max_f = 4e6 * SQRT_2 * factor(2.0, 255) * q.scale;
        assert!(max_f < 2f64.powi(53));
        let small = Quantum::for_search(&Grid::from_fn(40, 40, |_, _| true), 1000.0);
        assert_eq!(small.scale, 2f64.powi(31));
    }

    #[test]
    fn rounded_weights_never_undercut_the_rounded_lengths() {
        let grid = Grid::from_fn(100, 100, |_, _| true);
        for m in [0.0, 1e-3, 2.0, 1000.0] {
            let q = Quantum::for_search(&grid, m);
            let (straight, diagonal) = (q.weights(1.0, m), q.weights(SQRT_2, m));
            assert_eq!(straight[0], q.scale as u64);
            assert_eq!(diagonal[0], q.quanta(SQRT_2));
            assert!(straight.windows(2).all(|w| w[0] <= w[1]));
            assert!(diagonal.windows(2).all(|w| w[0] <= w[1]));
        }
    }

    #[test]
    fn path_costs_weigh_each_move_by_the_cell_it_enters() {
        let layer = CostLayer::from_costs(3, 2, vec![10, 0, 126, 0, 252, 0]).unwrap();
        let path = [Cell::new(0, 0), Cell::new(1, 1), Cell::new(2, 0)];
        let (weighted, costs) = path_costs(&path, &layer, 2.0);
        // Into (1, 1) at 252: √2 · 3; into (2, 0) at 126: √2 · 2.
        assert!((weighted - 5.0 * SQRT_2).abs() < 1e-12, "{weighted}");
        assert_eq!(costs.max_cost, 252);
        assert!((costs.mean_cost - (10.0 + 252.0 + 126.0) / 3.0).abs() < 1e-12);
    }
}
