//! Line of sight between two cell centres and the cost of the straight segment, as Nav2's
//! `ThetaStar::losCheck` computes them (`nav2_theta_star_planner/src/theta_star.cpp`, lines
//! 179–211), on our no-corner-cutting grid.
//!
//! The segment is rasterised with Nav2's Bresenham variant, walked from the child to the
//! candidate parent. Bresenham rather than a supercover, for two reasons: it is what Nav2 walks,
//! so a Nav2 user gets the same rasters and costs; and its cells form a chain of 8-moves, so the
//! raster *is* a move-by-move path that our path checks accept. Every diagonal step must have
//! both orthogonal neighbours free (Nav2 checks them too, line 195), and with that the
//! continuous segment between the two centres never enters a blocked cell: between two column
//! centres a line of slope at most 1 stays in the 2 × 2 block the step and its corners span.
//!
//! Two walks give that answer: [`walk`], cell by cell, the reference (and the raster of the
//! returned path), and [`segment_units_skipping`], which jumps by the map's
//! [`ChebyshevClearance`] and is what the search runs on a prepared map.

use crate::grid::{ChebyshevClearance, CostLayer, Grid};

/// A cell seen by the walk: its padded index (for the bitset) and its row-major index (for the
/// cost layer), with its padded coordinates (only differences of them are used).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Point {
    pub padded: usize,
    pub x: isize,
    pub y: isize,
}

impl Point {
    /// The point of a padded index.
    #[inline(always)]
    pub fn at(padded: usize, stride: usize) -> Self {
        Self {
            padded,
            x: (padded % stride) as isize,
            y: (padded / stride) as isize,
        }
    }

    /// Row-major index in a cost layer as wide as the map.
    #[inline(always)]
    pub fn unpadded(self, width: usize) -> usize {
        (self.y as usize - 1) * width + self.x as usize - 1
    }
}

/// Walks Nav2's Bresenham line from `from` to `to`, calling `visit(row_major_index)` for every
/// cell but `to` (so a segment pays for the cells it enters, not for its first one: the walk
/// starts at the child, Nav2's `x0`, and stops before the parent). Returns `false` at the first
/// blocked cell or cut corner.
///
/// Nav2's error rule, kept exactly: with `e2 = 2e`, a diagonal step when `e2 > −dy && e2 ≤ dx`,
/// else a step in x when `e2 > −dy`, else a step in y.
#[inline(always)]
pub(super) fn walk(grid: &Grid, from: Point, to: Point, mut visit: impl FnMut(usize)) -> bool {
    let stride = grid.stride() as isize;
    let width = grid.width() as isize;
    let dx = (to.x - from.x).abs();
    let dy = (to.y - from.y).abs();
    let sx: isize = if from.x < to.x { 1 } else { -1 };
    let sy: isize = if from.y < to.y { 1 } else { -1 };
    let (step_x, step_y) = (sx, sy * stride);
    let (unpadded_x, unpadded_y) = (sx, sy * width);
    let mut e = dx - dy;
    let mut p = from.padded as isize;
    // Only the cost layer reads this; with no layer the compiler drops it.
    let mut u = from.unpadded(width as usize) as isize;
    let end = to.padded as isize;
    // Branches on the error term, as Nav2 writes it: a branch-free form (three bit reads per
    // step) measured slower on this map (25 → 37 ms median, noisy shared machine).
    while p != end {
        if !grid.is_free_padded(p as usize) {
            return false;
        }
        visit(u as usize);
        let e2 = 2 * e;
        if e2 > -dy && e2 <= dx {
            if !grid.is_free_padded((p + step_x) as usize)
                || !grid.is_free_padded((p + step_y) as usize)
            {
                return false;
            }
            p += step_x + step_y;
            u += unpadded_x + unpadded_y;
            e += dx - dy;
        } else if e2 > -dy {
            p += step_x;
            u += unpadded_x;
            e -= dy;
        } else {
            p += step_y;
            u += unpadded_y;
            e += dx;
        }
    }
    true
}

/// What a segment costs besides its length: Nav2's traversal term, summed over the cells the
/// segment enters, or nothing at all when the request has no cost layer.
///
/// Nav2 (`theta_star.hpp`, lines 208–223) scales a cell's cost byte `c` to `s = 26 + 0.9·c` and
/// charges `w_traversal_cost · s² / 252²` per cell. Here the sum over a segment is kept as the
/// integer Σ (10·s)² = Σ (260 + 9c)², so that it is exact and independent of summation order,
/// and converted once: `w_traversal_cost · Σ / (100 · 252²)`. That also makes a segment across
/// free cells cost bit for bit what the lazy estimate assumed (`cells · 260²`).
pub(super) trait Traversal {
    /// The integer traversal units of the cell at a row-major index.
    fn units(&self, row_major: usize) -> u64;
    /// The fewest units a segment entering `cells` cells can cost.
    fn least_units(&self, cells: u64) -> u64;
    /// Units converted to the objective's scale.
    fn cost(&self, units: u64) -> f64;
}

/// No cost layer: geometric any-angle planning, the objective is `w_euc_cost · length`.
pub(super) struct Geometric;

impl Traversal for Geometric {
    #[inline(always)]
    fn units(&self, _: usize) -> u64 {
        0
    }
    #[inline(always)]
    fn least_units(&self, _: u64) -> u64 {
        0
    }
    #[inline(always)]
    fn cost(&self, _: u64) -> f64 {
        0.0
    }
}

/// Nav2's traversal cost over a [`CostLayer`].
pub(super) struct Nav2Costs<'a> {
    costs: &'a [u8],
    /// `(260 + 9c)²` for every byte; unknown (255) is charged as Nav2's line-of-sight check does,
    /// as `s = 253` (`theta_star.hpp`, line 194).
    units: [u32; 256],
    /// `w_traversal_cost / (100 · 252²)`.
    scale: f64,
}

/// Nav2's `MAX_NON_OBSTACLE_COST` (`theta_star.hpp`, line 30), the divisor of the scaled cost.
const MAX_NON_OBSTACLE_COST: f64 = 252.0;

impl<'a> Nav2Costs<'a> {
    pub fn new(layer: &'a CostLayer, w_traversal_cost: f64) -> Self {
        let mut units = [0u32; 256];
        for (c, u) in units.iter_mut().enumerate() {
            let tenfold = if c == CostLayer::UNKNOWN as usize {
                2530
            } else {
                260 + 9 * c as u32
            };
            *u = tenfold * tenfold;
        }
        Self {
            costs: layer.costs(),
            units,
            scale: w_traversal_cost / (100.0 * MAX_NON_OBSTACLE_COST * MAX_NON_OBSTACLE_COST),
        }
    }
}

impl Traversal for Nav2Costs<'_> {
    #[inline(always)]
    fn units(&self, row_major: usize) -> u64 {
        u64::from(self.units[self.costs[row_major] as usize])
    }
    #[inline(always)]
    fn least_units(&self, cells: u64) -> u64 {
        cells * u64::from(self.units[0])
    }
    #[inline(always)]
    fn cost(&self, units: u64) -> f64 {
        self.scale * units as f64
    }
}

/// The traversal units of the segment `from` → `to`, or `None` without line of sight.
#[inline(always)]
pub(super) fn segment_units<T: Traversal>(
    grid: &Grid,
    traversal: &T,
    from: Point,
    to: Point,
) -> Option<u64> {
    let mut units = 0u64;
    walk(grid, from, to, |u| units += traversal.units(u)).then_some(units)
}

/// [`segment_units`], with the walk jumping across plain free space by the map's
/// [`ChebyshevClearance`]: the same `Option<units>` for every segment, in far fewer steps where
/// the segment runs clear of obstacles and graded cells.
///
/// # Why a jump gives the cell walk's answer
/// Every step of the walk advances the major axis (the longer of `dx`, `dy`) by one, so the
/// walk is `L = max(dx, dy)` steps and after `n` of them it has made `minor(n)` steps on the
/// other axis (see [`Bresenham::minor`], derived from the error term). The `j` steps from the
/// cell `c` visit cells, and check corner cells, within Chebyshev distance `j` of `c`; with
/// `j ≤ clearance(c) − 1` all of them are free and cost what a free cell costs, so the walk
/// would find no obstacle there and add `j · units(0)`, which is what the jump adds. Where the
/// clearance is 1 or 0 (next to or on a bad cell) the walk takes one ordinary step. The units
/// are an integer sum, so the order they are added in does not matter.
///
/// Each turn also reads the field a little further on (as far as the last jump went), so that
/// two reads are in flight instead of one waiting on the other: when that point lies within
/// the first read's clear steps, its own clear steps extend the jump (two overlapping clear
/// stretches make one). On the costmaps bench's layer that cut the turns by a fifth.
#[inline(always)]
pub(super) fn segment_units_skipping<T: Traversal>(
    grid: &Grid,
    clearance: &ChebyshevClearance,
    traversal: &T,
    from: Point,
    to: Point,
) -> Option<u64> {
    let line = Bresenham::new(grid, from, to);
    let mut units = 0u64;
    // Major steps taken; the position, cost-layer index and error term after them.
    let mut n = 0;
    let (mut p, mut u, mut e) = line.after(0);
    // How far ahead to read the field as well: the last jump's length (the clearance along a
    // segment changes slowly).
    let mut ahead = 1;
    while n < line.len {
        let probe = (n + ahead).min(line.len);
        let (probe_p, _, _) = line.after(probe);
        let room = isize::from(clearance.at(p as usize)) - 1;
        let room_there = isize::from(clearance.at(probe_p as usize)) - 1;
        if room > 0 {
            // The steps up to `n + room` are clear; if the probe lies within them, so are its
            // own `room_there` steps beyond it.
            let reach = if probe <= n + room {
                (n + room).max(probe + room_there)
            } else {
                n + room
            };
            let jump = reach.min(line.len) - n;
            ahead = jump;
            units += traversal.least_units(jump as u64);
            n += jump;
            (p, u, e) = line.after(n);
            continue;
        }
        // One step of [`walk`], verbatim.
        if !grid.is_free_padded(p as usize) {
            return None;
        }
        units += traversal.units(u as usize);
        let e2 = 2 * e;
        if e2 > -line.dy && e2 <= line.dx {
            if !grid.is_free_padded((p + line.step_x) as usize)
                || !grid.is_free_padded((p + line.step_y) as usize)
            {
                return None;
            }
            p += line.step_x + line.step_y;
            u += line.unpadded_x + line.unpadded_y;
            e += line.dx - line.dy;
        } else if e2 > -line.dy {
            p += line.step_x;
            u += line.unpadded_x;
            e -= line.dy;
        } else {
            p += line.step_y;
            u += line.unpadded_y;
            e += line.dx;
        }
        n += 1;
    }
    Some(units)
}

/// The walk of one segment in closed form: where [`walk`] is after any number of steps.
pub(super) struct Bresenham {
    dx: isize,
    dy: isize,
    /// Steps of the walk: `max(dx, dy)`.
    pub len: isize,
    /// `min(dx, dy)`, and the rest of [`minor`](Self::minor)'s numerator: `dx` when x is the
    /// major axis, `dy − 1` when y is.
    across: isize,
    bias: isize,
    /// `1 / 2·len`.
    reciprocal: f64,
    step_x: isize,
    step_y: isize,
    unpadded_x: isize,
    unpadded_y: isize,
    from_padded: isize,
    from_unpadded: isize,
}

impl Bresenham {
    #[inline(always)]
    pub fn new(grid: &Grid, from: Point, to: Point) -> Self {
        let stride = grid.stride() as isize;
        let width = grid.width() as isize;
        let dx = (to.x - from.x).abs();
        let dy = (to.y - from.y).abs();
        let sx: isize = if from.x < to.x { 1 } else { -1 };
        let sy: isize = if from.y < to.y { 1 } else { -1 };
        let len = dx.max(dy);
        Self {
            dx,
            dy,
            len,
            across: dx.min(dy),
            bias: if dx >= dy { dx } else { dy - 1 },
            reciprocal: 1.0 / (2 * len) as f64,
            step_x: sx,
            step_y: sy * stride,
            unpadded_x: sx,
            unpadded_y: sy * width,
            from_padded: from.padded as isize,
            from_unpadded: from.unpadded(width as usize) as isize,
        }
    }

    /// Minor-axis steps among the first `n` steps.
    ///
    /// Derivation, with `e` the walk's error term (initially `dx − dy`) and `e2 = 2e`. If
    /// `dx ≥ dy`: `e2` stays in the window `(dx − 2dy, 3dx − 2dy]` (it starts there, and a
    /// diagonal step from `e2 ≤ dx` or an x step from `e2 > dx` lands there again), so
    /// `e2 > −dy` always holds and every step moves x, moving y too exactly when `e2 ≤ dx`.
    /// After `n` steps with `m` of them diagonal, `e = dx − dy − n·dy + m·dx`, and the window,
    /// `dx` wide in `e`, admits exactly one `m`: `m = ⌊(2n·dy + dx) / 2dx⌋`. If `dy > dx`: the
    /// window is `(2dx − 3dy, 2dx − dy]`, so `e2 ≤ dx` always holds, every step moves y and
    /// moves x too exactly when `e2 > −dy`; `e = dx − dy + n·dx − m·dy` gives
    /// `m = ⌈(2n·dx − dy) / 2dy⌉ = ⌊(2n·dx + dy − 1) / 2dy⌋` (the numerator is never negative).
    ///
    /// The quotient is taken through `f64` with the divisor's reciprocal, computed once per
    /// segment (a jump then costs a multiplication instead of a 64-bit division, measured as a
    /// tenth of the search's time), and made exact by one integer correction each way: for a
    /// numerator below 2⁵² the product is within one of the true quotient.
    #[inline(always)]
    fn minor(&self, n: isize) -> isize {
        let numerator = 2 * n * self.across + self.bias;
        let guess = (numerator as f64 * self.reciprocal) as isize;
        let divisor = 2 * self.len;
        let guess = guess - isize::from(guess * divisor > numerator);
        guess + isize::from((guess + 1) * divisor <= numerator)
    }

    /// The padded index, the cost-layer index and the error term after `n` steps.
    #[inline(always)]
    pub fn after(&self, n: isize) -> (isize, isize, isize) {
        let m = if n == 0 { 0 } else { self.minor(n) };
        let (xs, ys) = if self.dx >= self.dy { (n, m) } else { (m, n) };
        (
            self.from_padded + xs * self.step_x + ys * self.step_y,
            self.from_unpadded + xs * self.unpadded_x + ys * self.unpadded_y,
            self.dx - self.dy - xs * self.dy + ys * self.dx,
        )
    }
}
