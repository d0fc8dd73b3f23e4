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

use crate::grid::{CostLayer, Grid};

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
