//! Any-angle Lazy Theta* (Nash, Koenig & Tovey, AAAI 2010) with the cost model of Nav2's
//! `nav2_theta_star_planner`, so that a Nav2 user gets the paths and parameters they know.
//!
//! # The objective (Nav2's, `nav2_theta_star_planner/README.md`, "Cost function")
//! A path is a chain of straight segments between cell centres. A segment from `a` to `b` costs
//! `w_euc_cost · |ab| + Σ w_traversal_cost · (26 + 0.9·c)² / 252²` over the cells `c` it enters
//! (`theta_star.hpp` lines 208–233, `theta_star.cpp` lines 98–100 and 128–129); the heuristic
//! is `w_heuristic_cost · |n goal|` (`theta_star.hpp` line 242), admissible and consistent because
//! `w_heuristic_cost ≤ w_euc_cost`; on a cost layer we add the least traversal cost still to
//! pay (see `Search::heuristic`), which is also admissible and consistent. Without a cost layer
//! the traversal term is left out and the objective is `w_euc_cost · length`.
//!
//! # The search
//! Lazy Theta*: a generated cell assumes line of sight to its generator's parent and is queued
//! with that optimistic cost; when it is popped the segment is walked (see [`line_of_sight`]).
//! If the segment is blocked, or dearer than assumed, the cell takes the best of it and its
//! expanded neighbours; if that is dearer than the key it was popped with, it goes back into
//! the open list with its exact cost instead of being expanded out of order (only a segment
//! through graded cells can be dearer than assumed, so on free space this never happens).
//! Expanded cells are never reopened.
//!
//! The open list is the other planners' radix heap ([`OpenList`](crate::search::open_list)),
//! each entry carrying the `g` it was pushed with. Lazy Theta*'s keys are not monotone — a cell
//! generated from the one just popped may have a slightly smaller `f`, because both were costed
//! from the same parent — and the radix heap raises such a key to the last popped one, so the
//! cell still comes out before every larger key, as from a binary heap; among equal keys the
//! newest entry comes first, where the 4-ary heap this replaced took the smaller `f`, then the
//! larger `g`. The paths differ a little, the work less (see the README's costmaps section).
//!
//! # Line of sight by jumps
//! The walks are the largest part of the work (one per popped cell, a few hundred cells long
//! on a robot map, nearly all clear). On a [`PreparedMap`](crate::search::PreparedMap) they
//! jump across plain free space by the map's [`ConeClearance`], which says for each cell and
//! each of the eight octants how many steps a walk heading that way may take across cells that
//! are free and, on a cost layer, of cost 0: a walk at a cell `c` may take that many steps less
//! one at once, adding a free cell's traversal units per step, and gets exactly the cell walk's
//! answer (see `line_of_sight::segment_units_skipping`; the tests compare the two on random
//! segments and whole searches). The field is built by the map's first `theta_star` query and
//! kept with the map: eight bytes a cell, eight passes over the map that query pays (see the
//! README's costmaps section for the time on `100by100_10`). A bare [`Grid`] has nowhere to
//! keep it and walks every cell.
//!
//! Where this differs from Nav2, our grid's rules win: a cell is traversable iff
//! [`Grid::is_free`]; an 8-move, like a segment's diagonal step, needs both orthogonal cells free
//! (Nav2's neighbour generation, `theta_star.cpp` lines 116–126, cuts corners; its line of sight does
//! not); and the cost of the start cell, a constant Nav2 adds to every `g` (line 51), is not part
//! of [`ThetaFound::cost`].
//!
//! Not optimal: any-angle search on a grid can miss the shortest polyline, but a Theta* path is
//! never longer than the 8-neighbour path of the same search, and in practice much shorter.

mod line_of_sight;
mod scratch;
#[cfg(test)]
mod skip_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod timing;

pub use scratch::ThetaScratch;

use super::astar::Counts;
use super::moves::{MoveTable, Neighborhood};
use super::open_list::OpenList;
use super::stop::{Stop, StopReason};
use crate::grid::{Cell, ConeClearance, CostLayer, Grid};
use line_of_sight::Traversal;
use line_of_sight::{segment_units, segment_units_skipping, walk, Geometric, Nav2Costs, Point};
use scratch::Nodes;

/// Nav2's Theta* weights (`nav2_theta_star_planner/src/parameter_handler.cpp`, lines 46–50).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThetaParams {
    /// Weight of a segment's length (Nav2's default 1.0).
    pub w_euc_cost: f64,
    /// Weight of the cost of the cells a segment enters (Nav2's default 2.0).
    pub w_traversal_cost: f64,
    /// Weight of the Euclidean distance to the goal; Nav2 fixes it at `min(w_euc_cost, 1)` so
    /// that the heuristic stays admissible, and a larger value trades path quality for speed.
    pub w_heuristic_cost: f64,
}

impl ThetaParams {
    /// Nav2's parameters from its two user-facing weights, `w_heuristic_cost` derived as Nav2
    /// derives it (`parameter_handler.cpp`, line 50).
    pub fn with_weights(w_euc_cost: f64, w_traversal_cost: f64) -> Self {
        Self {
            w_euc_cost,
            w_traversal_cost,
            w_heuristic_cost: w_euc_cost.min(1.0),
        }
    }
}

impl Default for ThetaParams {
    fn default() -> Self {
        Self::with_weights(1.0, 2.0)
    }
}

/// A found any-angle path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ThetaFound {
    /// The corners from start to goal; consecutive ones see each other.
    pub waypoints: Vec<Cell>,
    /// Every cell the segments cross, from start to goal, each a legal 8-move from the one
    /// before (Bresenham rasters of the segments).
    pub cells: Vec<Cell>,
    /// The objective (see the module doc).
    pub cost: f64,
    /// Length of the polyline through the waypoints, in cells.
    pub length: f64,
}

/// What one Theta* search produced.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ThetaOutcome {
    /// A path.
    Found(ThetaFound),
    /// The goal cannot be reached.
    Exhausted,
    /// The search was stopped.
    Stopped(StopReason),
}

/// Plans an any-angle path from `start` to `goal`, both free on-map cells.
///
/// - `costs`: Nav2-scale costs of the same map (width and height must equal the grid's); `None`
///   plans geometrically.
/// - `clearance`: the map's [`ConeClearance`] (built from `grid` and `costs`), with which
///   line of sight jumps across free space; `None` walks every cell, with the same result.
/// - `params`: Nav2's weights; all finite and non-negative, `w_euc_cost` positive.
/// - `scratch`: reused memory; keep one per thread.
/// - `stop`: polled every [`Stop::CHECK_EVERY`] expansions.
///
/// Complexity: O(n) open-list work for n generated cells (each entry moves between the radix
/// heap's buckets at most 16 times), plus at most one line-of-sight walk (at most the segment's
/// length in cells) per popped cell; 16 bytes per padded cell of scratch.
#[allow(clippy::too_many_arguments)]
pub(crate) fn theta_star(
    grid: &Grid,
    costs: Option<&CostLayer>,
    clearance: Option<&ConeClearance>,
    params: &ThetaParams,
    start: Cell,
    goal: Cell,
    scratch: &mut ThetaScratch,
    stop: &Stop,
    counts: &mut Counts,
) -> ThetaOutcome {
    if start == goal {
        return ThetaOutcome::Found(ThetaFound {
            waypoints: vec![start],
            cells: vec![start],
            cost: 0.0,
            length: 0.0,
        });
    }
    // A field of another shape, or one blind to costs on a cost layer, would skip cells the
    // walk must read: walk every cell instead (the entry points pass the map's own field).
    let clearance = clearance.filter(|c| c.fits(grid) && c.counts_costs() == costs.is_some());
    let search = Search {
        grid,
        clearance,
        params,
        stride: grid.stride(),
        width: grid.width() as usize,
        moves: MoveTable::new(grid, Neighborhood::Eight),
        start: grid.padded_index(start),
        goal: Point::at(grid.padded_index(goal), grid.stride()),
    };
    match costs {
        None => search.run(&Geometric, scratch, stop, counts),
        Some(layer) => {
            debug_assert_eq!(
                (layer.width(), layer.height()),
                (grid.width(), grid.height())
            );
            let traversal = Nav2Costs::new(layer, params.w_traversal_cost);
            search.run(&traversal, scratch, stop, counts)
        }
    }
}

/// One query's fixed inputs.
struct Search<'a> {
    grid: &'a Grid,
    clearance: Option<&'a ConeClearance>,
    params: &'a ThetaParams,
    stride: usize,
    width: usize,
    moves: MoveTable,
    start: usize,
    goal: Point,
}

impl Search<'_> {
    /// The traversal units of the segment `from` → `to`, or `None` without line of sight.
    #[inline(always)]
    fn sight<T: Traversal>(&self, traversal: &T, from: Point, to: Point) -> Option<u64> {
        match self.clearance {
            Some(cones) => segment_units_skipping(self.grid, cones, traversal, from, to),
            None => segment_units(self.grid, traversal, from, to),
        }
    }

    /// The cost of the segment `from` → `to` whose traversal units are known.
    #[inline(always)]
    fn segment<T: Traversal>(&self, traversal: &T, from: Point, to: Point, units: u64) -> f64 {
        let (dx, dy) = (from.x - to.x, from.y - to.y);
        self.params.w_euc_cost * ((dx * dx + dy * dy) as f64).sqrt() + traversal.cost(units)
    }

    /// Nav2's `w_heuristic_cost · |p goal|`, plus the least traversal cost any path to the
    /// goal pays: it enters at least Chebyshev-distance many cells, each costing at least a free
    /// cell's `T(0)` (Nav2's scaled cost starts at 26, so this is not zero). Still admissible
    /// and consistent (both terms obey the triangle inequality along any segment), and on
    /// free space it is the exact remaining cost of the straight line, which keeps the search
    /// as narrow as the geometric one instead of flooding the ~2 % a free cell adds per cell.
    #[inline(always)]
    fn heuristic<T: Traversal>(&self, traversal: &T, p: Point) -> f64 {
        let (dx, dy) = (p.x - self.goal.x, p.y - self.goal.y);
        let cells = dx.unsigned_abs().max(dy.unsigned_abs()) as u64;
        self.params.w_heuristic_cost * ((dx * dx + dy * dy) as f64).sqrt()
            + traversal.cost(traversal.least_units(cells))
    }

    fn run<T: Traversal>(
        &self,
        traversal: &T,
        scratch: &mut ThetaScratch,
        stop: &Stop,
        counts: &mut Counts,
    ) -> ThetaOutcome {
        let (grid, stride) = (self.grid, self.stride);
        scratch.begin(grid.padded_len());
        let (mut nodes, open) = scratch.view();
        let start = Point::at(self.start, stride);
        nodes.reach(self.start, 0.0, self.start, true);
        open.push_with(self.heuristic(traversal, start), self.start as u32, 0.0);
        counts.generated += 1;

        while let Some(entry) = open.pop() {
            let cell = entry.cell as usize;
            // Stale: expanded already, or improved since this entry was pushed (it is pushed
            // again on every improvement rather than moved within the open list).
            if nodes.is_closed(cell) || nodes.g(cell) != entry.payload {
                continue;
            }
            let here = Point::at(cell, stride);
            if !nodes.is_verified(cell) {
                let (g, parent) = self.set_vertex(traversal, &nodes, here, entry.payload);
                nodes.reach(cell, g, parent, true);
                if g > entry.payload {
                    // Dearer than its key promised: expanding it now would be out of order.
                    let f = g + self.heuristic(traversal, here);
                    open.push_with(f, cell as u32, g);
                    counts.generated += 1;
                    continue;
                }
            }
            if here == self.goal {
                return ThetaOutcome::Found(self.reconstruct(traversal, &nodes));
            }
            nodes.close(cell);
            counts.expanded += 1;
            if counts.expanded % Stop::CHECK_EVERY == 1 {
                if let Some(reason) = stop.check() {
                    return ThetaOutcome::Stopped(reason);
                }
            }
            self.expand(traversal, &mut nodes, open, here, counts);
        }
        ThetaOutcome::Exhausted
    }

    /// Queues the neighbours of `here`, each assuming line of sight to `here`'s parent.
    #[inline(always)]
    fn expand<T: Traversal>(
        &self,
        traversal: &T,
        nodes: &mut Nodes<'_>,
        open: &mut OpenList<f64>,
        here: Point,
        counts: &mut Counts,
    ) {
        let cell = here.padded;
        let parent = nodes.parent(cell);
        let from_start = parent == cell;
        let base = Point::at(parent, self.stride);
        let base_g = nodes.g(parent);
        let legal = self.moves.legal[self.grid.neighbour_mask(cell) as usize];
        let mut legal = legal & !self.closed_around(nodes, cell);
        while legal != 0 {
            let d = legal.trailing_zeros() as usize;
            legal &= legal - 1;
            let next = (cell as isize + self.moves.offsets[d]) as usize;
            let to = Point::at(next, self.stride);
            // From the start the parent is the cell itself and the move is exact; elsewhere the
            // segment from the parent is assumed clear and as cheap as free cells can make it.
            let (units, verified) = if from_start {
                // The walk from `next` to the start visits `next` alone.
                (traversal.units(to.unpadded(self.width)), true)
            } else {
                let cells = (to.x - base.x)
                    .unsigned_abs()
                    .max((to.y - base.y).unsigned_abs());
                (traversal.least_units(cells as u64), false)
            };
            let g = base_g + self.segment(traversal, base, to, units);
            if nodes.is_seen(next) && g >= nodes.g(next) {
                continue;
            }
            nodes.reach(next, g, parent, verified);
            let f = g + self.heuristic(traversal, to);
            open.push_with(f, next as u32, g);
            counts.generated += 1;
        }
    }

    /// Which of the eight neighbours of a cell (bit `d` for direction `d`) are expanded.
    ///
    /// All eight records are read with no branch between the reads, so that their cache
    /// misses (a neighbour's record is often out of the cache by the time a cell is expanded)
    /// overlap instead of each waiting for the branch on the one before it. Every neighbour of
    /// a map cell is inside the padded index, so all eight reads are in bounds.
    #[inline(always)]
    fn closed_around(&self, nodes: &Nodes<'_>, cell: usize) -> u8 {
        let mut closed = 0;
        for (d, &offset) in self.moves.offsets.iter().enumerate() {
            let next = (cell as isize + offset) as usize;
            closed |= u8::from(nodes.is_closed(next)) << d;
        }
        closed
    }

    /// Lazy Theta*'s SetVertex: the exact cost and parent of a popped cell whose parent was
    /// assumed visible. The assumed parent if it is visible at the cost assumed (`key`);
    /// else the cheapest of it (if visible) and the expanded neighbours reached by one legal
    /// move.
    fn set_vertex<T: Traversal>(
        &self,
        traversal: &T,
        nodes: &Nodes<'_>,
        here: Point,
        key: f64,
    ) -> (f64, usize) {
        let cell = here.padded;
        let assumed = nodes.parent(cell);
        let mut best = (f64::INFINITY, assumed);
        let parent = Point::at(assumed, self.stride);
        if let Some(units) = self.sight(traversal, here, parent) {
            best.0 = nodes.g(assumed) + self.segment(traversal, parent, here, units);
            if best.0 <= key {
                return best;
            }
        }
        let own_units = traversal.units(here.unpadded(self.width));
        let legal = self.moves.legal[self.grid.neighbour_mask(cell) as usize];
        let mut expanded = legal & self.closed_around(nodes, cell);
        while expanded != 0 {
            let d = expanded.trailing_zeros() as usize;
            expanded &= expanded - 1;
            let next = (cell as isize + self.moves.offsets[d]) as usize;
            let from = Point::at(next, self.stride);
            let g = nodes.g(next) + self.segment(traversal, from, here, own_units);
            if g < best.0 {
                best = (g, next);
            }
        }
        best
    }

    /// The waypoints and the rasterised cells from start to goal, walked back from the goal,
    /// with the corners that cost nothing to skip taken out ([`Self::pull_strings`]).
    fn reconstruct<T: Traversal>(&self, traversal: &T, nodes: &Nodes<'_>) -> ThetaFound {
        let (grid, stride) = (self.grid, self.stride);
        let mut corners = vec![self.goal];
        let mut child = self.goal;
        while child.padded != self.start {
            child = Point::at(nodes.parent(child.padded), stride);
            corners.push(child);
        }
        let corners = self.pull_strings(traversal, corners);
        let mut cells = Vec::new();
        let (mut length, mut cost) = (0.0, 0.0);
        for pair in corners.windows(2) {
            let (child, parent) = (pair[0], pair[1]);
            // The same walk that verified the segment, child to parent, so the raster is the
            // one that was checked.
            let mut units = 0;
            let clear = walk(grid, child, parent, |u| {
                units += traversal.units(u);
                cells.push(Cell::new((u % self.width) as u32, (u / self.width) as u32));
            });
            debug_assert!(clear, "a kept segment is visible");
            let (dx, dy) = (child.x - parent.x, child.y - parent.y);
            length += ((dx * dx + dy * dy) as f64).sqrt();
            cost += self.segment(traversal, parent, child, units);
        }
        cells.push(grid.cell_at(self.start));
        cells.reverse();
        let waypoints = corners
            .iter()
            .rev()
            .map(|p| grid.cell_at(p.padded))
            .collect();
        ThetaFound {
            waypoints,
            cells,
            cost,
            length,
        }
    }

    /// Drops every corner whose two neighbours (in `corners`, goal first) see each other at no
    /// more cost than the two segments through it.
    ///
    /// Lazy Theta* leaves such corners where a cell's assumed parent proved dearer than its key
    /// — on a cost layer, wherever a segment crosses graded cells — and a neighbour one move
    /// away became its parent instead: runs of corners one cell apart along a line. Skipping a
    /// corner never raises the objective, so the path stays at least as good as the search's.
    /// Greedy, one pass: at most three line-of-sight walks per corner.
    fn pull_strings<T: Traversal>(&self, traversal: &T, corners: Vec<Point>) -> Vec<Point> {
        let cost = |child: Point, parent: Point| {
            self.sight(traversal, child, parent)
                .map(|units| self.segment(traversal, parent, child, units))
        };
        let mut kept: Vec<Point> = Vec::with_capacity(corners.len());
        for (i, &corner) in corners.iter().enumerate() {
            let (Some(&last), Some(&next)) = (kept.last(), corners.get(i + 1)) else {
                kept.push(corner);
                continue;
            };
            let through = cost(last, corner)
                .zip(cost(corner, next))
                .map(|(a, b)| a + b);
            let skipping = cost(last, next);
            match (skipping, through) {
                (Some(direct), Some(through)) if direct <= through => {}
                _ => kept.push(corner),
            }
        }
        kept
    }
}
