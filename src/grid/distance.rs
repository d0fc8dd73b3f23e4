//! The exact Euclidean distance transform: for every cell, how far the nearest *source* cell is.
//!
//! A cost layer needs the distance from each cell to the nearest obstacle twice: Nav2's
//! inflation potential is a function of it, and a planner reports a path's clearance with it.
//! Nav2 itself (since 2026) computes it with the same transform; before, its brushfire gave the
//! distance to the obstacle whose wave arrived first, which is not always the nearest one.
//!
//! # Method
//! Felzenszwalb & Huttenlocher, *Distance Transforms of Sampled Functions* (Theory of Computing
//! 8, 2012): the squared distance separates into a vertical and a horizontal part.
//!
//! 1. Per column, the vertical distance g to the nearest source in that column. Done as two
//!    sweeps over whole rows (down, then up), so memory is read in order and the loop
//!    vectorises, rather than one column at a time across a cache line per cell.
//! 2. Per row, d²(x) = min over columns p of (x − p)² + g(p)²: the lower envelope of parabolas
//!    of equal shape, one per column that has a source, built left to right and then read off.
//!
//! Everything is integer arithmetic, so the result is exact, not a float approximation: the
//! envelope compares the parabolas' intersections as fractions (cross-multiplied in `i128`),
//! and reading it off compares parabola values directly.
//!
//! Time O(width · height); memory 4 bytes per cell (the result, also the scratch of step 1)
//! plus O(width) words of scratch.

use super::Cell;

/// What [`DistanceField::squared`] holds for a cell when the map has no source at all.
const NO_SOURCE: u32 = u32::MAX;

/// The largest squared distance stored: distances beyond 65 535.99 cells (only on maps far
/// longer than the default size limit allows) read as that, so `u32::MAX` keeps meaning
/// "no source".
const MAX_SQUARED: u32 = u32::MAX - 1;

/// Rows between two polls of `should_stop` in [`DistanceField::compute_until`], as in
/// [`inflate_until`](super::inflate_until).
const ROWS_PER_POLL: usize = 8;

/// Exact squared Euclidean distance (in cells, centre to centre) from every cell of a
/// `width` × `height` map to the nearest "source" cell; `u32::MAX` where there is no source
/// at all. Row-major from the top-left, as everywhere in [`grid`](super).
///
/// Computed by the Felzenszwalb–Huttenlocher transform in linear time (see the module doc).
///
/// ```
/// use gridplan::grid::{Cell, DistanceField};
/// // A 5 × 3 map whose only source is the cell (0, 0).
/// let field = DistanceField::compute(5, 3, |i| i == 0);
/// assert_eq!(field.squared(Cell::new(4, 2)), 4 * 4 + 2 * 2);
/// assert_eq!(field.distance(Cell::new(3, 0)), 3.0);
/// let empty = DistanceField::compute(5, 3, |_| false);
/// assert_eq!(empty.distance(Cell::new(1, 1)), f64::INFINITY);
/// ```
#[derive(Clone, PartialEq, Eq)]
pub struct DistanceField {
    width: u32,
    height: u32,
    squared: Vec<u32>,
}

impl std::fmt::Debug for DistanceField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DistanceField")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl DistanceField {
    /// The field of a `width` × `height` map whose source cells are those with
    /// `is_source(y · width + x)`; asked once per cell, in row order.
    pub fn compute(width: u32, height: u32, is_source: impl Fn(usize) -> bool) -> Self {
        match Self::compute_until(width, height, is_source, || false) {
            Some(field) => field,
            None => unreachable!("a transform that is never told to stop finishes"),
        }
    }

    /// [`compute`](Self::compute) that gives up, answering `None`, once `should_stop` returns
    /// true; it is asked every few rows of each pass, so that a large map can be held to a
    /// request's deadline.
    ///
    /// # Panics
    /// If a side is 2³¹ cells or more (every [`Grid`](super::Grid) is far smaller).
    pub fn compute_until(
        width: u32,
        height: u32,
        is_source: impl Fn(usize) -> bool,
        mut should_stop: impl FnMut() -> bool,
    ) -> Option<Self> {
        assert!(
            width < 1 << 31 && height < 1 << 31,
            "a {width} x {height} map is too large for a distance field"
        );
        let (w, h) = (width as usize, height as usize);
        let mut squared = vec![NO_SOURCE; w * h];
        if w > 0 {
            vertical_distances(&mut squared, w, &is_source, &mut should_stop)?;
            let mut envelope = Envelope::with_capacity(w);
            for (y, row) in squared.chunks_exact_mut(w).enumerate() {
                if y % ROWS_PER_POLL == 0 && should_stop() {
                    return None;
                }
                envelope.transform_row(row);
            }
        }
        Some(Self {
            width,
            height,
            squared,
        })
    }

    /// Width in cells.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The squared distance from the cell's centre to the nearest source's centre, in cells²;
    /// `u32::MAX` when there is no source.
    ///
    /// # Panics
    /// If the cell is off the map.
    #[inline]
    pub fn squared(&self, cell: Cell) -> u32 {
        assert!(
            cell.x < self.width,
            "cell ({}, {}) is off the map",
            cell.x,
            cell.y
        );
        self.squared[cell.y as usize * self.width as usize + cell.x as usize]
    }

    /// All squared distances, row-major: cell `(x, y)` is at `y · width + x`.
    #[inline]
    pub fn squared_all(&self) -> &[u32] {
        &self.squared
    }

    /// The distance in cells from the cell's centre to the nearest source's centre;
    /// `f64::INFINITY` when there is no source.
    ///
    /// # Panics
    /// If the cell is off the map.
    #[inline]
    pub fn distance(&self, cell: Cell) -> f64 {
        match self.squared(cell) {
            NO_SOURCE => f64::INFINITY,
            d2 => f64::from(d2).sqrt(),
        }
    }

    /// Bytes held: 4 per cell.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.squared.capacity() * std::mem::size_of::<u32>()
    }
}

/// Step 1: fills `out` (row-major, `w` wide) with each cell's vertical distance to the nearest
/// source in its column, `NO_SOURCE` for a column without one. `None` when told to stop.
fn vertical_distances(
    out: &mut [u32],
    w: usize,
    is_source: &impl Fn(usize) -> bool,
    should_stop: &mut impl FnMut() -> bool,
) -> Option<()> {
    let h = out.len() / w;
    // Downwards: distance to the nearest source above or at the cell. `saturating_add` keeps
    // NO_SOURCE as it is; a finite distance stays below the height, far from u32::MAX.
    for y in 0..h {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        let (above, rest) = out.split_at_mut(y * w);
        let row = &mut rest[..w];
        let base = y * w;
        if y == 0 {
            for (x, d) in row.iter_mut().enumerate() {
                *d = if is_source(base + x) { 0 } else { NO_SOURCE };
            }
        } else {
            let previous = &above[(y - 1) * w..];
            for (x, (d, &p)) in row.iter_mut().zip(previous).enumerate() {
                *d = if is_source(base + x) {
                    0
                } else {
                    p.saturating_add(1)
                };
            }
        }
    }
    // Upwards: the nearer of that and the nearest source below.
    for y in (0..h.saturating_sub(1)).rev() {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        let (rest, below) = out.split_at_mut((y + 1) * w);
        let row = &mut rest[y * w..];
        for (d, &b) in row.iter_mut().zip(&below[..w]) {
            *d = (*d).min(b.saturating_add(1));
        }
    }
    Some(())
}

/// Step 2's scratch: the lower envelope of one row's parabolas, reused from row to row.
///
/// Parabola `k` has its vertex at column `vertex[k]` and height `height[k]` (the squared
/// vertical distance there); it is the lowest from the intersection with parabola `k − 1`,
/// the fraction `start_num[k] / start_den[k]` (denominator > 0), to the next one's start.
/// The first parabola starts at −∞ and its fraction is not read.
struct Envelope {
    vertex: Vec<i64>,
    height: Vec<i64>,
    start_num: Vec<i64>,
    start_den: Vec<i64>,
}

impl Envelope {
    fn with_capacity(width: usize) -> Self {
        Self {
            vertex: Vec::with_capacity(width),
            height: Vec::with_capacity(width),
            start_num: Vec::with_capacity(width),
            start_den: Vec::with_capacity(width),
        }
    }

    /// Replaces a row of vertical distances by the squared distances to the nearest source.
    fn transform_row(&mut self, row: &mut [u32]) {
        self.vertex.clear();
        self.height.clear();
        self.start_num.clear();
        self.start_den.clear();
        for (q, &g) in row.iter().enumerate() {
            if g != NO_SOURCE {
                self.push(q as i64, i64::from(g) * i64::from(g));
            }
        }
        if self.vertex.is_empty() {
            return; // no source in the whole map: the row stays NO_SOURCE
        }
        let value = |k: usize, q: i64| {
            let dx = q - self.vertex[k];
            dx * dx + self.height[k]
        };
        let mut k = 0;
        for (q, out) in row.iter_mut().enumerate() {
            let q = q as i64;
            // The envelope's parabolas are lowest in order of their vertices, and two of them
            // cross once, so the next one takes over exactly where it is no higher.
            while k + 1 < self.vertex.len() && value(k + 1, q) <= value(k, q) {
                k += 1;
            }
            *out = value(k, q).min(i64::from(MAX_SQUARED)) as u32;
        }
    }

    /// Adds the parabola of vertex `q` and height `f` (vertices come in increasing order),
    /// dropping those it hides.
    fn push(&mut self, q: i64, f: i64) {
        loop {
            let Some(&p) = self.vertex.last() else {
                self.push_raw(q, f, 0, 1);
                return;
            };
            let k = self.vertex.len() - 1;
            // Where the new parabola crosses the top one: s = ((f + q²) − (f_p + p²)) / 2(q − p).
            // Sides below 2³¹ (asserted in compute_until) keep f + q² below 2⁶³.
            let num = (f + q * q) - (self.height[k] + p * p);
            let den = 2 * (q - p);
            // The top parabola is hidden when the new one takes over no later than the top one
            // started (s ≤ start, compared as fractions); the first one never is.
            let hidden = k > 0
                && i128::from(num) * i128::from(self.start_den[k])
                    <= i128::from(self.start_num[k]) * i128::from(den);
            if !hidden {
                self.push_raw(q, f, num, den);
                return;
            }
            self.vertex.pop();
            self.height.pop();
            self.start_num.pop();
            self.start_den.pop();
        }
    }

    fn push_raw(&mut self, q: i64, f: i64, num: i64, den: i64) {
        self.vertex.push(q);
        self.height.push(f);
        self.start_num.push(num);
        self.start_den.push(den);
    }
}

#[cfg(test)]
mod tests {
    use super::super::generate::SplitMix64;
    use super::*;

    /// The definition: the nearest source by scanning them all.
    fn brute_force(w: u32, h: u32, sources: &[bool]) -> Vec<u32> {
        let cells: Vec<(i64, i64)> = (0..w as usize * h as usize)
            .filter(|&i| sources[i])
            .map(|i| ((i % w as usize) as i64, (i / w as usize) as i64))
            .collect();
        (0..w as usize * h as usize)
            .map(|i| {
                let (x, y) = ((i % w as usize) as i64, (i / w as usize) as i64);
                cells
                    .iter()
                    .map(|&(sx, sy)| ((sx - x).pow(2) + (sy - y).pow(2)) as u32)
                    .min()
                    .unwrap_or(u32::MAX)
            })
            .collect()
    }

    #[test]
    fn matches_brute_force_on_small_random_grids() {
        let mut rng = SplitMix64::new(10);
        for _ in 0..300 {
            let w = 1 + (rng.next_u64() % 12) as u32;
            let h = 1 + (rng.next_u64() % 12) as u32;
            let density = rng.next_f64() * rng.next_f64();
            let sources: Vec<bool> = (0..w * h).map(|_| rng.next_f64() < density).collect();
            let field = DistanceField::compute(w, h, |i| sources[i]);
            assert_eq!(field.squared, brute_force(w, h, &sources), "{w}x{h}");
        }
    }

    #[test]
    fn stops_when_told() {
        assert!(DistanceField::compute_until(30, 40, |i| i == 7, || true).is_none());
        let mut polls = 0;
        let field = DistanceField::compute_until(
            30,
            40,
            |i| i == 7,
            || {
                polls += 1;
                false
            },
        );
        assert_eq!(field, Some(DistanceField::compute(30, 40, |i| i == 7)));
        // Two sweeps of step 1 and the rows of step 2.
        assert_eq!(polls, 3 * 40 / ROWS_PER_POLL);
    }

    #[test]
    fn empty_maps_have_no_cells() {
        let field = DistanceField::compute(0, 5, |_| true);
        assert!(field.squared.is_empty());
        assert!(DistanceField::compute(5, 0, |_| true).squared.is_empty());
    }
}
