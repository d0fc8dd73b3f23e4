//! The exact Euclidean distance transform: for every cell, how far the nearest *source* cell is.
//!
//! A cost layer needs the distance from each cell to the nearest obstacle twice: Nav2's
//! inflation potential is a function of it, and a planner reports a path's clearance with it.
//! Nav2 itself has computed it with this transform since March 2026 (`distance_transform.hpp`,
//! in `f32`); before, its brushfire gave the distance to the obstacle whose wave reached a cell
//! first, an approximation of the nearest one.
//!
//! # Method
//! Felzenszwalb & Huttenlocher, *Distance Transforms of Sampled Functions* (Theory of Computing
//! 8, 2012): the squared distance separates into a vertical and a horizontal part.
//!
//! 1. Per column, the vertical distance g to the nearest source in that column: a sweep down
//!    the map in whole rows (memory read in order, the loop vectorises) for the nearest source
//!    above, then one up for the nearest below, which keeps a single row of scratch.
//! 2. Per row, d²(x) = min over columns p of (x − p)² + g(p)²: the lower envelope of parabolas
//!    of equal shape, one per column that has a source, built left to right and read off right
//!    to left. Each row is transformed during the upward sweep, as soon as its g is final and
//!    while it is still in cache.
//!
//! Everything is integer arithmetic (Meijster, Roerdink & Hesselink's form of the envelope), so
//! the result is exact, not a float approximation.
//!
//! Time O(width · height), a few nanoseconds per cell; memory 4 bytes per cell (the
//! result, also the scratch of step 1) plus O(width) words of scratch.

use super::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

/// What [`DistanceField::squared`] holds for a cell when the map has no source at all.
const NO_SOURCE: u32 = u32::MAX;

/// The largest squared distance stored: distances beyond 65 535.99 cells (only on maps far
/// longer than the default size limit allows) read as that, so `u32::MAX` keeps meaning
/// "no source".
const MAX_SQUARED: u32 = u32::MAX - 1;

/// Rows between two polls of `should_stop` in [`DistanceField::compute_until`], as in
/// [`inflate_until`](super::inflate_until).
const ROWS_PER_POLL: usize = 8;

/// Maps of at least this many cells are transformed by two threads where the machine has two
/// cores (a map this small takes a millisecond or two either way). The two halves only gain
/// when the second core is idle: on the loaded 2-core machine the 2000 × 2000 benchmark layer
/// took 54.2 and 44.6 ms against 54.4 and 41.7 ms on one thread (median of 10 each,
/// `cargo test --release --test costmap -- --ignored --nocapture build_time`); on the idle
/// machine the costmaps bench built it in 23.8 ms (median of 11), against 43–52 ms on one
/// thread in quieter runs before.
const PARALLEL_FROM_CELLS: usize = 1 << 20;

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
    pub fn compute(width: u32, height: u32, is_source: impl Fn(usize) -> bool + Sync) -> Self {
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
        is_source: impl Fn(usize) -> bool + Sync,
        mut should_stop: impl FnMut() -> bool,
    ) -> Option<Self> {
        assert!(
            width < 1 << 31 && height < 1 << 31,
            "a {width} x {height} map is too large for a distance field"
        );
        let (w, h) = (width as usize, height as usize);
        let two_cores = std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2);
        let squared = if two_cores && w * h >= PARALLEL_FROM_CELLS {
            in_two_halves(w, h, &is_source, &mut should_stop)?
        } else {
            in_one_pass(w, h, &is_source, &mut should_stop)?
        };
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

/// The transform on one thread, cache-friendly: step 1 down the map, then up it, transforming
/// each row (step 2) as soon as its vertical distances are final, while it is in cache.
fn in_one_pass(
    w: usize,
    h: usize,
    is_source: &impl Fn(usize) -> bool,
    should_stop: &mut impl FnMut() -> bool,
) -> Option<Vec<u32>> {
    let mut squared = Vec::with_capacity(w * h);
    distances_above(&mut squared, w, h, is_source, should_stop)?;
    if w > 0 {
        // Upwards, each row's nearest source below joins the one above (one row of
        // scratch), and the row is transformed at once.
        let mut below = vec![NO_SOURCE; w];
        let mut envelope = Envelope::with_capacity(w);
        for (y, row) in squared.chunks_exact_mut(w).enumerate().rev() {
            if y % ROWS_PER_POLL == 0 && should_stop() {
                return None;
            }
            join_below(row, &mut below);
            envelope.transform_row(row);
        }
    }
    Some(squared)
}

/// The transform on two threads, with the same result: step 1 on the left and the right half
/// of the columns (columns are independent), then step 2 on the top and the bottom half of the
/// rows (rows are independent). This thread polls `should_stop` and tells the other through a
/// flag.
fn in_two_halves(
    w: usize,
    h: usize,
    is_source: &(impl Fn(usize) -> bool + Sync),
    should_stop: &mut impl FnMut() -> bool,
) -> Option<Vec<u32>> {
    let mut squared = vec![0u32; w * h];
    let stopped = AtomicBool::new(false);
    let mut poll = || {
        if should_stop() {
            stopped.store(true, Ordering::Relaxed);
        }
        stopped.load(Ordering::Relaxed)
    };
    let told = || stopped.load(Ordering::Relaxed);
    let middle = w / 2;
    let (mut left, mut right): (Vec<&mut [u32]>, Vec<&mut [u32]>) = squared
        .chunks_exact_mut(w)
        .map(|row| row.split_at_mut(middle))
        .unzip();
    let columns_done = std::thread::scope(|scope| {
        let other = scope.spawn(|| vertical(&mut right, w, middle, is_source, told));
        let mine = vertical(&mut left, w, 0, is_source, &mut poll);
        mine.and(other.join().unwrap_or(None))
    });
    columns_done?;
    let (top, bottom) = squared.split_at_mut(h / 2 * w);
    let rows_done = std::thread::scope(|scope| {
        let other = scope.spawn(|| horizontal(bottom, w, told));
        let mine = horizontal(top, w, &mut poll);
        mine.and(other.join().unwrap_or(None))
    });
    rows_done?;
    Some(squared)
}

/// Step 1 on a strip of columns, given as one slice per row starting at column `x0` of a map
/// `w` wide: down for the nearest source above, up for the nearest below. `None` when told to
/// stop.
fn vertical(
    strip: &mut [&mut [u32]],
    w: usize,
    x0: usize,
    is_source: &impl Fn(usize) -> bool,
    mut should_stop: impl FnMut() -> bool,
) -> Option<()> {
    let width = strip.first().map_or(0, |row| row.len());
    let mut nearest = vec![NO_SOURCE; width];
    for (y, row) in strip.iter_mut().enumerate() {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        let base = y * w + x0;
        for (i, (d, above)) in row.iter_mut().zip(&mut nearest).enumerate() {
            *above = if is_source(base + i) {
                0
            } else {
                above.saturating_add(1)
            };
            *d = *above;
        }
    }
    nearest.fill(NO_SOURCE);
    for (y, row) in strip.iter_mut().enumerate().rev() {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        join_below(row, &mut nearest);
    }
    Some(())
}

/// Step 2 on whole rows of a map `w` wide. `None` when told to stop.
fn horizontal(rows: &mut [u32], w: usize, mut should_stop: impl FnMut() -> bool) -> Option<()> {
    let mut envelope = Envelope::with_capacity(w);
    for (y, row) in rows.chunks_exact_mut(w.max(1)).enumerate() {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        envelope.transform_row(row);
    }
    Some(())
}

/// Going up the map: `below` (the distance to the nearest source below each cell of the row
/// underneath) moves up one row and joins the row's own distances from above.
#[inline]
fn join_below(row: &mut [u32], below: &mut [u32]) {
    for (d, b) in row.iter_mut().zip(below) {
        *b = if *d == 0 { 0 } else { b.saturating_add(1) };
        *d = (*d).min(*b);
    }
}

/// Step 1, downwards: appends to `out` each cell's vertical distance to the nearest source
/// above it or at it in its column (`NO_SOURCE` for none), row by row. `None` when told to stop.
///
/// The sources of a row are marked first and combined with the row above in a second loop,
/// which then vectorises (a call of `is_source` inside it would not). `saturating_add` keeps
/// NO_SOURCE as it is; a finite distance stays below the height, far from u32::MAX.
fn distances_above(
    out: &mut Vec<u32>,
    w: usize,
    h: usize,
    is_source: &impl Fn(usize) -> bool,
    should_stop: &mut impl FnMut() -> bool,
) -> Option<()> {
    for y in 0..h {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        let base = y * w;
        out.extend((base..base + w).map(|i| if is_source(i) { 0 } else { NO_SOURCE }));
        if y > 0 {
            let (above, row) = out.split_at_mut(base);
            for (d, &p) in row.iter_mut().zip(&above[base - w..]) {
                *d = (*d).min(p.saturating_add(1));
            }
        }
    }
    Some(())
}

/// Step 2's scratch: the lower envelope of one row's parabolas, reused from row to row.
///
/// Meijster, Roerdink & Hesselink's integer form of the construction (*A General Algorithm
/// for Computing Distance Transforms in Linear Time*, 2000): each parabola of the envelope
/// keeps the first whole column where it is the lowest, so whether a new parabola hides it is
/// decided by comparing the two at that column, exactly.
struct Envelope {
    parabolas: Vec<Parabola>,
}

/// A parabola (x − vertex)² + height of the envelope, the lowest from column `start` on.
#[derive(Clone, Copy, Default)]
struct Parabola {
    vertex: i64,
    height: i64,
    start: i64,
}

impl Parabola {
    #[inline]
    fn at(&self, x: i64) -> i64 {
        (x - self.vertex) * (x - self.vertex) + self.height
    }
}

impl Envelope {
    fn with_capacity(width: usize) -> Self {
        Self {
            parabolas: vec![Parabola::default(); width],
        }
    }

    /// Replaces a row of vertical distances by the squared distances to the nearest source.
    fn transform_row(&mut self, row: &mut [u32]) {
        let m = row.len() as i64;
        let parabolas = &mut self.parabolas[..row.len()];
        // The envelope is parabolas[..len].
        let mut len = 0;
        for (u, &g) in row.iter().enumerate() {
            if g == NO_SOURCE {
                continue;
            }
            let new = Parabola {
                vertex: u as i64,
                height: i64::from(g) * i64::from(g),
                start: 0,
            };
            // Drop the parabolas the new one is below at their own start: it is then below
            // them over all of their span, since two parabolas of one shape cross once.
            while len > 0
                && parabolas[len - 1].at(parabolas[len - 1].start)
                    > new.at(parabolas[len - 1].start)
            {
                len -= 1;
            }
            let start = match len {
                0 => 0,
                _ => {
                    let top = parabolas[len - 1];
                    // The first column where the new parabola is the lower: ⌊crossing⌋ + 1.
                    // The crossing lies at or after the top one's start, so it is not negative.
                    let num = (new.vertex * new.vertex + new.height)
                        - (top.vertex * top.vertex + top.height);
                    debug_assert!(num >= 0, "the envelope is built left to right");
                    1 + num / (2 * (new.vertex - top.vertex))
                }
            };
            if start < m {
                parabolas[len] = Parabola { start, ..new };
                len += 1;
            }
        }
        if len == 0 {
            return; // no source in the whole map: the row stays NO_SOURCE
        }
        // Right to left, stepping down the envelope where a parabola's span begins.
        let mut k = len - 1;
        let mut current = parabolas[k];
        for (u, out) in row.iter_mut().enumerate().rev() {
            let u = u as i64;
            *out = current.at(u).min(i64::from(MAX_SQUARED)) as u32;
            if u == current.start && k > 0 {
                k -= 1;
                current = parabolas[k];
            }
        }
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
    fn two_threads_give_the_one_pass_result() {
        let mut rng = SplitMix64::new(11);
        for (w, h, percent) in [
            (1, 1, 50),
            (3, 1, 50),
            (1, 5, 50),
            (37, 23, 3),
            (64, 65, 30),
        ] {
            let sources: Vec<bool> = (0..w * h).map(|_| rng.next_u64() % 100 < percent).collect();
            let source = |i: usize| sources[i];
            let one = in_one_pass(w, h, &source, &mut || false).unwrap();
            let two = in_two_halves(w, h, &source, &mut || false).unwrap();
            assert_eq!(one, two, "{w} x {h}");
            assert_eq!(one, brute_force(w as u32, h as u32, &sources), "{w} x {h}");
        }
        let none = |_: usize| false;
        assert_eq!(
            in_two_halves(4, 4, &none, &mut || false).unwrap(),
            vec![NO_SOURCE; 16]
        );
        let mut polls = 0;
        let stopped = in_two_halves(64, 64, &none, &mut || {
            polls += 1;
            polls > 3
        });
        assert!(stopped.is_none());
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
        // The rows of the downward sweep and of the upward one.
        assert_eq!(polls, 2 * 40 / ROWS_PER_POLL);
    }

    #[test]
    fn empty_maps_have_no_cells() {
        let field = DistanceField::compute(0, 5, |_| true);
        assert!(field.squared.is_empty());
        assert!(DistanceField::compute(5, 0, |_| true).squared.is_empty());
    }
}
