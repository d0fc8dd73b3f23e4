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
//! [`ConeClearance`] and is what the search runs on a prepared map.

use crate::grid::{ConeClearance, CostLayer, Grid};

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
/// [`ConeClearance`]: the same units for every segment (`None` exactly when [`segment_units`]
/// is `None`), in far fewer steps where the segment runs clear of obstacles and graded cells.
///
/// # Why a jump gives the cell walk's answer
/// Every step of the walk advances the major axis (the longer of `dx`, `dy`) by one, so the
/// walk is `L = max(dx, dy)` steps and after `n` of them it has made `minor(n)` steps on the
/// other axis (see [`Bresenham::minor`], derived from the error term). Its steps are the major
/// and the diagonal step of one octant, so with `w` the cone clearance of the cell `c` it is at
/// in that octant, the `j ≤ w − 1` steps from `c` visit only plain cells (free, and costing
/// what a free cell costs) and check only free corners (the guarantee of [`ConeClearance`]):
/// the walk would find no obstacle there and add `j · units(0)`, which is what the jump adds.
/// Where `w` is 1 or 0 (a bad cell ahead or beside) the walk takes one ordinary step. The units
/// are an integer sum, so the order they are added in does not matter.
///
/// Each turn also reads the field a little further on (as far as the last jump went), so that
/// two reads are in flight instead of one waiting on the other: when that point lies within
/// the first read's clear steps, its own clear steps extend the jump (two overlapping clear
/// stretches make one). And a long segment is walked as two [`Stretch`]es, its halves, one
/// turn of each in turn, for the same reason.
#[inline(always)]
pub(super) fn segment_units_skipping<T: Traversal>(
    grid: &Grid,
    cones: &ConeClearance,
    traversal: &T,
    from: Point,
    to: Point,
) -> Option<u64> {
    let line = Bresenham::new(grid, from, to);
    let field = cones.octant_field(ConeClearance::octant(
        line.dx >= line.dy,
        line.step_x,
        line.step_y,
    ));
    let walker = Walk {
        grid,
        field,
        traversal,
        line: &line,
    };
    if line.len < Stretch::SPLIT {
        let mut whole = Stretch::new(&line, 0, line.len);
        return walker.finish(&mut whole).then_some(whole.units);
    }
    let mut first = Stretch::new(&line, 0, line.len / 2);
    let mut second = Stretch::new(&line, line.len / 2, line.len);
    while !first.done() && !second.done() {
        // Both turns, then the verdict (`&`, not `&&`), so that the two run side by side.
        if !(walker.turn(&mut first) & walker.turn(&mut second)) {
            return None;
        }
    }
    (walker.finish(&mut first) && walker.finish(&mut second)).then_some(first.units + second.units)
}

/// What every turn of one segment's walk reads.
struct Walk<'a, T> {
    grid: &'a Grid,
    /// The cone field of the segment's octant.
    field: &'a [u8],
    traversal: &'a T,
    line: &'a Bresenham,
}

/// Where one stretch of a walk, steps `n..stop`, has got to.
struct Stretch {
    /// Major steps taken; the position, cost-layer index and error term after them.
    n: isize,
    stop: isize,
    p: isize,
    u: isize,
    e: isize,
    /// How far ahead to read the field as well: the last jump's length (the clearance along a
    /// segment changes slowly).
    ahead: isize,
    /// The traversal units of the cells walked.
    units: u64,
}

impl Stretch {
    /// Segments at least this long are walked as two stretches (on the costmaps bench's pairs,
    /// thresholds of 32 and 96 measured no different from this one).
    const SPLIT: isize = 48;

    #[inline(always)]
    fn new(line: &Bresenham, start: isize, stop: isize) -> Self {
        let (p, u, e) = line.after(start);
        Self {
            n: start,
            stop,
            p,
            u,
            e,
            ahead: 1,
            units: 0,
        }
    }

    #[inline(always)]
    fn done(&self) -> bool {
        self.n >= self.stop
    }
}

impl<T: Traversal> Walk<'_, T> {
    /// Turns until the stretch is done; `false` at a blocked cell or cut corner.
    #[inline(always)]
    fn finish(&self, at: &mut Stretch) -> bool {
        while !at.done() {
            if !self.turn(at) {
                return false;
            }
        }
        true
    }

    /// One jump, or one step of [`walk`]; `false` at a blocked cell or cut corner.
    #[inline(always)]
    fn turn(&self, at: &mut Stretch) -> bool {
        let (line, n) = (self.line, at.n);
        let probe = (n + at.ahead).min(at.stop);
        let (probe_p, _, _) = line.after(probe);
        let room = isize::from(self.field[at.p as usize]) - 1;
        let room_there = isize::from(self.field[probe_p as usize]) - 1;
        if room > 0 {
            // The steps up to `n + room` are clear; if the probe lies within them, so are its
            // own `room_there` steps beyond it.
            let reach = if probe <= n + room {
                (n + room).max(probe + room_there)
            } else {
                n + room
            };
            let jump = reach.min(at.stop) - n;
            at.ahead = jump;
            at.units += self.traversal.least_units(jump as u64);
            at.n += jump;
            (at.p, at.u, at.e) = line.after(at.n);
            return true;
        }
        // One step of [`walk`], verbatim; the segment is no longer in plain free space.
        let (grid, p) = (self.grid, at.p);
        if !grid.is_free_padded(p as usize) {
            return false;
        }
        at.units += self.traversal.units(at.u as usize);
        let e2 = 2 * at.e;
        if e2 > -line.dy && e2 <= line.dx {
            if !grid.is_free_padded((p + line.step_x) as usize)
                || !grid.is_free_padded((p + line.step_y) as usize)
            {
                return false;
            }
            at.p += line.step_x + line.step_y;
            at.u += line.unpadded_x + line.unpadded_y;
            at.e += line.dx - line.dy;
        } else if e2 > -line.dy {
            at.p += line.step_x;
            at.u += line.unpadded_x;
            at.e -= line.dy;
        } else {
            at.p += line.step_y;
            at.u += line.unpadded_y;
            at.e += line.dx;
        }
        at.n += 1;
        true
    }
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
    /// `⌊2⁶⁴ / 2·len⌋ + 1`, with which [`minor`](Self::minor) divides by a multiplication; 0
    /// when the segment is too long for that to be exact (see there).
    magic: u64,
    step_x: isize,
    step_y: isize,
    unpadded_x: isize,
    unpadded_y: isize,
    from_padded: isize,
    from_unpadded: isize,
}

impl Bresenham {
    /// Segments shorter than this divide by multiplication in [`minor`](Self::minor).
    const MAGIC_LEN: isize = 1 << 20;

    #[inline(always)]
    pub fn new(grid: &Grid, from: Point, to: Point) -> Self {
        Self::on(grid.stride() as isize, grid.width() as isize, from, to)
    }

    /// [`new`](Self::new) on a map of padded `stride` and `width` cells.
    #[inline(always)]
    fn on(stride: isize, width: isize, from: Point, to: Point) -> Self {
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
            // A segment of no steps never divides; `max(1)` only keeps the division defined.
            magic: if len < Self::MAGIC_LEN {
                u64::MAX / (2 * len.max(1)) as u64 + 1
            } else {
                0
            },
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
    /// The quotient is a multiplication by the divisor's rounded-up reciprocal, `magic = ⌊2⁶⁴/d⌋
    /// + 1` for `d = 2·len`, computed once per segment, and the high word of the 128-bit
    /// product (a jump then costs one multiplication instead of a 64-bit division, which was a
    /// tenth of the search's time, or of the float reciprocal and two correcting multiplications
    /// that replaced it, a quarter). It is exact: `magic = 2⁶⁴/d + ε` with `0 < ε ≤ 1`, so
    /// `N·magic/2⁶⁴ = N/d + N·ε/2⁶⁴`, and the error stays below the `1/d` that separates `N/d`
    /// from the next whole number as long as `N·d < 2⁶⁴`. With `N ≤ 2·len² + len` that holds for
    /// `len < 2²⁰` ([`MAGIC_LEN`](Self::MAGIC_LEN)); a longer segment divides.
    #[inline(always)]
    fn minor(&self, n: isize) -> isize {
        let numerator = (2 * n * self.across + self.bias) as u64;
        if self.magic != 0 {
            ((u128::from(numerator) * u128::from(self.magic)) >> 64) as isize
        } else {
            (numerator / (2 * self.len) as u64) as isize
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The segment of a walk `dx` by `dy` from the top-left cell of a map wide enough for it.
    fn line(dx: isize, dy: isize) -> Bresenham {
        let width = dx + 1;
        let stride = width + 2;
        let from = Point {
            padded: stride as usize + 1,
            x: 1,
            y: 1,
        };
        let to = Point {
            padded: ((dy + 1) * stride + dx + 1) as usize,
            x: dx + 1,
            y: dy + 1,
        };
        Bresenham::on(stride, width, from, to)
    }

    #[test]
    fn the_multiplying_division_is_exact_up_to_the_longest_segments() {
        let lengths = (1..200).chain([
            (1 << 20) - 1,
            (1 << 20) - 2,
            999_983,
            1 << 19,
            1 << 20,
            3 << 20,
        ]);
        for len in lengths {
            let acrosses = [0, 1, 2, len / 3, len / 2, len - 1, len];
            for across in acrosses.into_iter().filter(|&a| a <= len) {
                for (dx, dy) in [(len, across), (across, len)] {
                    let line = line(dx, dy);
                    assert_eq!(line.magic == 0, len >= Bresenham::MAGIC_LEN);
                    let steps = [0, 1, 2, len / 7, len / 2, len - 2, len - 1, len];
                    for n in steps.into_iter().filter(|&n| (0..=len).contains(&n)) {
                        let numerator = 2 * n * line.across + line.bias;
                        assert_eq!(
                            line.minor(n),
                            numerator / (2 * len),
                            "dx {dx}, dy {dy}, step {n}"
                        );
                    }
                }
            }
        }
    }
}
