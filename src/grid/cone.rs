//! How far a straight walk may go from each cell, in each of the eight octants, across plain
//! free space: the field Theta*'s line of sight jumps by.
//!
//! A Bresenham walk of a segment whose major axis is x, heading `sx` in x and `sy` in y, takes
//! only two kinds of step: the major step `M = (sx, 0)` and the diagonal step `D = (sx, sy)`;
//! with y the major axis, `M = (0, sy)`. So the cells a walk can reach from `c` within `k`
//! steps are those of the cone `c + i·M + j·D` (`i + j ≤ k`), a 45° wedge pointing the way the
//! segment goes, and a walk never looks at cells behind or beside it. A diagonal step's two
//! corner cells are `q + M`, in the cone, and `q + S`, just beside it (`S = (0, sy)` with x
//! major, `(sx, 0)` with y major).
//!
//! For every cell and octant the field holds `W(c)`: 0 unless `c` is *plain* (on the map, free,
//! and with a cost layer of cost 0) and `c + S` is free; otherwise `1 + min(W(c + M), W(c + D))`,
//! capped at [`ConeClearance::MAX`]. By induction every walk of at most `W(c) − 1` steps from
//! `c` in that octant visits only plain cells and checks only free corners (see
//! [`ConeClearance::at`]), and its traversal cost is a free cell's per step.
//!
//! This replaced a Chebyshev clearance (one byte a cell: the distance to the nearest bad cell
//! in any direction), which stops a walk wherever a bad cell lies behind or beside it, e.g. a
//! segment that runs along an inflated wall. On the costmaps bench's pairs the walks took 41 %
//! fewer turns with the cones (151 M against 256 M over 3 × 100 plans), for eight bytes a cell
//! instead of one.
//!
//! A segment along an axis never steps diagonally, so either octant beside it would do; the
//! walk takes the one its signs give (`sy < 0` for a horizontal segment, `sx < 0` for a
//! vertical one), which may stop short next to a wall the other would ignore. Correct either
//! way, only slower along such walls.
//!
//! Built by one pass per octant over the padded index of [`Grid`], so that a walk reads it with
//! the index it already has: O(cells) per octant. With y the major axis a cell depends only on
//! the row before it in the pass; with x major, on its row neighbour too (a serial chain).

use super::{CostLayer, Grid};

/// For every padded cell of a grid and each of the eight octants, how many steps a Bresenham
/// walk in that octant may take from the cell across plain free space (see the module doc).
///
/// The guarantee a reader relies on: with `w = at(octant, i)`, every walk of at most `w − 1`
/// steps from cell `i` in that octant visits only cells that are on the map, free and (with a
/// cost layer) of cost 0, and every diagonal step among them has both corner cells free.
///
/// ```
/// use gridplan::grid::{parse_rows, Cell, ConeClearance, MapLimits};
/// let grid = parse_rows(&["......", "......", "..@..."], &MapLimits::default()).unwrap();
/// let field = ConeClearance::build(&grid, None);
/// let start = grid.padded_index(Cell::new(0, 0));
/// // Heading right and down (x major): the cone from (0, 0) meets the wall at (2, 2), two
/// // steps away, so one step is certain.
/// assert_eq!(field.at(ConeClearance::octant(true, 1, 1), start), 2);
/// // Heading right and up: the row above is off the map, and a diagonal step would cut it.
/// assert_eq!(field.at(ConeClearance::octant(true, 1, -1), start), 0);
/// ```
#[derive(Clone, PartialEq, Eq)]
pub struct ConeClearance {
    stride: usize,
    padded_len: usize,
    with_costs: bool,
    /// The eight octants' fields one after the other, each `padded_len` bytes.
    steps: Vec<u8>,
}

impl std::fmt::Debug for ConeClearance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConeClearance")
            .field("stride", &self.stride)
            .field("with_costs", &self.with_costs)
            .finish_non_exhaustive()
    }
}

/// The three choices that make an octant: the major axis and the two headings.
#[derive(Debug, Clone, Copy)]
struct Octant {
    x_major: bool,
    sx: isize,
    sy: isize,
}

impl Octant {
    fn of(index: usize) -> Self {
        Self {
            x_major: index & 4 != 0,
            sx: if index & 2 != 0 { 1 } else { -1 },
            sy: if index & 1 != 0 { 1 } else { -1 },
        }
    }
}

impl ConeClearance {
    /// The cap: a cone this deep or deeper reads as this.
    pub const MAX: u8 = u8::MAX;

    /// The index of the octant of a walk whose major axis is x (`x_major`, which includes
    /// `dx == dy`) or y, heading `sx` and `sy` (each ±1; any sign works, only its own sign
    /// counts) in padded index terms: `sy > 0` is down the rows.
    #[inline(always)]
    pub fn octant(x_major: bool, sx: isize, sy: isize) -> usize {
        usize::from(x_major) << 2 | usize::from(sx > 0) << 1 | usize::from(sy > 0)
    }

    /// The field of `grid`, with the cells of nonzero cost in `costs` bad too (the layer must
    /// have the grid's size).
    ///
    /// Time O(8 · width · height); memory eight bytes a padded cell, plus two more while it is
    /// built.
    pub fn build(grid: &Grid, costs: Option<&CostLayer>) -> Self {
        let (width, height) = (grid.width() as usize, grid.height() as usize);
        if let Some(layer) = costs {
            debug_assert_eq!(
                (layer.width(), layer.height()),
                (grid.width(), grid.height())
            );
        }
        let stride = grid.stride();
        let padded_len = grid.padded_len();
        // Per padded cell: free, and plain (free and of cost 0); the padding ring is neither.
        let mut free = vec![0u8; padded_len];
        let mut plain = vec![0u8; padded_len];
        for y in 0..height {
            let row = (y + 1) * stride + 1;
            let cost_row = costs.map(|layer| &layer.costs()[y * width..(y + 1) * width]);
            for x in 0..width {
                let is_free = grid.is_free_padded(row + x);
                free[row + x] = u8::from(is_free);
                plain[row + x] =
                    u8::from(is_free && cost_row.is_none_or(|c| c[x] == CostLayer::FREE));
            }
        }
        let mut steps = vec![0u8; 8 * padded_len];
        for (index, field) in steps.chunks_exact_mut(padded_len).enumerate() {
            fill_octant(field, Octant::of(index), stride, height, &free, &plain);
        }
        Self {
            stride,
            padded_len,
            with_costs: costs.is_some(),
            steps,
        }
    }

    /// `W` of the padded cell `padded` in the octant `octant` (see [`octant`](Self::octant)).
    #[inline(always)]
    pub fn at(&self, octant: usize, padded: usize) -> u8 {
        self.steps[octant * self.padded_len + padded]
    }

    /// One octant's field, indexed by padded cell, for a walk that reads it many times.
    #[inline(always)]
    pub fn octant_field(&self, octant: usize) -> &[u8] {
        &self.steps[octant * self.padded_len..(octant + 1) * self.padded_len]
    }

    /// Whether cells of nonzero cost counted as bad (the field of a cost layer).
    pub fn counts_costs(&self) -> bool {
        self.with_costs
    }

    /// Whether this field was built for a grid of `grid`'s shape.
    pub fn fits(&self, grid: &Grid) -> bool {
        self.stride == grid.stride() && self.padded_len == grid.padded_len()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.steps.capacity()
    }

    /// Bytes a field of `grid` holds, known before it is built.
    pub fn memory_bytes_for(grid: &Grid) -> usize {
        std::mem::size_of::<Self>() + 8 * grid.padded_len()
    }
}

/// One octant's `W` over the padded grid: rows in the order the octant's `sy` leaves them
/// (each row reads the one `sy` beyond it, done before it), and with x major the cells of a
/// row in the order `sx` leaves them (each reads its neighbour `sx` beyond it).
fn fill_octant(
    field: &mut [u8],
    octant: Octant,
    stride: usize,
    height: usize,
    free: &[u8],
    plain: &[u8],
) {
    let Octant { x_major, sx, sy } = octant;
    let mut fill_row = |y: usize| {
        // The row beyond, already done (or the padding ring, all 0), and this one.
        let beyond = (y as isize + sy) as usize;
        let (row, next): (&mut [u8], &[u8]) = if sy > 0 {
            let (head, tail) = field.split_at_mut(beyond * stride);
            (&mut head[y * stride..], &tail[..stride])
        } else {
            let (head, tail) = field.split_at_mut(y * stride);
            (&mut tail[..stride], &head[beyond * stride..][..stride])
        };
        let here = &plain[y * stride..][..stride];
        let interior = 1..stride - 1;
        match (x_major, sx > 0) {
            // `ok` needs the corner cell `S = (0, sy)` free: the row beyond's free flags.
            (true, true) => {
                let side = &free[beyond * stride..][..stride];
                run_x_major(row, here, side, next, interior.rev(), |x| x + 1);
            }
            (true, false) => {
                let side = &free[beyond * stride..][..stride];
                run_x_major(row, here, side, next, interior, |x| x - 1);
            }
            // `ok` needs the corner cell `S = (sx, 0)` free: this row's free flags.
            (false, true) => {
                let side = &free[y * stride..][..stride];
                run_y_major(row, here, side, next, interior, |x| x + 1);
            }
            (false, false) => {
                let side = &free[y * stride..][..stride];
                run_y_major(row, here, side, next, interior, |x| x - 1);
            }
        }
    };
    if sy > 0 {
        (1..=height).rev().for_each(&mut fill_row);
    } else {
        (1..=height).for_each(&mut fill_row);
    }
}

/// One row of an x-major octant, cells in the order `columns` gives (away from the side `sx`
/// points to, `beside(x) = x + sx`): `row[x] = ok ? 1 + min(row[x + sx], next[x + sx]) : 0`
/// with `ok = here[x] && side[x]`.
#[inline(always)]
fn run_x_major(
    row: &mut [u8],
    here: &[u8],
    side: &[u8],
    next: &[u8],
    columns: impl Iterator<Item = usize>,
    beside: impl Fn(usize) -> usize,
) {
    let mut last = 0u8;
    for x in columns {
        let ok = here[x] & side[x] != 0;
        let ahead = last.min(next[beside(x)]).saturating_add(1);
        last = if ok { ahead } else { 0 };
        row[x] = last;
    }
}

/// One row of a y-major octant (`beside(x) = x + sx`): `row[x] = ok ? 1 + min(next[x],
/// next[x + sx]) : 0` with `ok = here[x] && side[x + sx]`. No cell reads its row neighbour.
#[inline(always)]
fn run_y_major(
    row: &mut [u8],
    here: &[u8],
    side: &[u8],
    next: &[u8],
    columns: std::ops::Range<usize>,
    beside: impl Fn(usize) -> usize,
) {
    for x in columns {
        let ok = here[x] & side[beside(x)] != 0;
        let ahead = next[x].min(next[beside(x)]).saturating_add(1);
        row[x] = if ok { ahead } else { 0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;

    /// A little generator with a fixed seed (xorshift), as the planners' tests use.
    struct Rng(u64);

    impl Rng {
        fn below(&mut self, n: u32) -> u32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 % u64::from(n)) as u32
        }
    }

    /// `W` by its meaning, not its recurrence: the least depth `t` at which some cell of the
    /// cone, `c + (t − j)·M + j·D`, is not plain or has its side cell `+ S` blocked.
    fn brute(grid: &Grid, costs: Option<&CostLayer>, octant: Octant, cell: Cell) -> u32 {
        let (w, h) = (i64::from(grid.width()), i64::from(grid.height()));
        let free = |x: i64, y: i64| {
            x >= 0 && y >= 0 && x < w && y < h && grid.is_free(Cell::new(x as u32, y as u32))
        };
        let plain = |x: i64, y: i64| {
            free(x, y) && costs.is_none_or(|l| l.cost(Cell::new(x as u32, y as u32)) == 0)
        };
        let (sx, sy) = (octant.sx as i64, octant.sy as i64);
        let (m, side) = if octant.x_major {
            ((sx, 0), (0, sy))
        } else {
            ((0, sy), (sx, 0))
        };
        for t in 0..u32::from(ConeClearance::MAX) {
            for j in 0..=i64::from(t) {
                let i = i64::from(t) - j;
                let x = i64::from(cell.x) + i * m.0 + j * sx;
                let y = i64::from(cell.y) + i * m.1 + j * sy;
                if !plain(x, y) || !free(x + side.0, y + side.1) {
                    return t;
                }
            }
        }
        u32::from(ConeClearance::MAX)
    }

    #[test]
    fn equals_its_meaning_on_random_grids_and_layers() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for round in 0..40 {
            let (w, h) = (1 + rng.below(30), 1 + rng.below(30));
            let density = 1 + rng.below(20);
            let grid = Grid::from_fn(w, h, |_, _| rng.below(100) >= density);
            let layer = CostLayer::from_costs(
                w,
                h,
                (0..w * h)
                    .map(|_| if rng.below(100) < density { 7 } else { 0 })
                    .collect(),
            )
            .unwrap();
            for costs in [None, Some(&layer)] {
                let field = ConeClearance::build(&grid, costs);
                assert!(field.fits(&grid) && field.counts_costs() == costs.is_some());
                for index in 0..8 {
                    let octant = Octant::of(index);
                    assert_eq!(
                        ConeClearance::octant(octant.x_major, octant.sx, octant.sy),
                        index
                    );
                    for y in 0..h {
                        for x in 0..w {
                            let cell = Cell::new(x, y);
                            assert_eq!(
                                u32::from(field.at(index, grid.padded_index(cell))),
                                brute(&grid, costs, octant, cell),
                                "round {round}, {w} × {h}, {cell:?}, {octant:?}, layer {}",
                                costs.is_some()
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn deep_cones_are_capped_and_the_padding_is_bad() {
        let grid = Grid::from_fn(600, 600, |_, _| true);
        let field = ConeClearance::build(&grid, None);
        let right_down = ConeClearance::octant(true, 1, 1);
        assert_eq!(
            field.at(right_down, grid.padded_index(Cell::new(0, 0))),
            255
        );
        // Every step moves one column right: the edge is 346 steps from column 254, 200 from
        // column 400.
        assert_eq!(
            field.at(right_down, grid.padded_index(Cell::new(254, 0))),
            255
        );
        assert_eq!(
            field.at(right_down, grid.padded_index(Cell::new(400, 0))),
            200
        );
        assert_eq!(field.at(right_down, 0), 0);
        assert_eq!(field.octant_field(right_down).len(), grid.padded_len());
        assert_eq!(field.memory_bytes(), ConeClearance::memory_bytes_for(&grid));
    }
}
