//! How many cells around each cell are plain free space, in the Chebyshev (chessboard) metric:
//! the field Theta*'s line of sight jumps by.
//!
//! A straight walk of `j` Bresenham steps from a cell never leaves the `(2j + 1)²` square
//! around it, and neither do the corner cells its diagonal steps check; so when every cell of
//! that square is free and costs what a free cell costs, the `j` steps need not be looked at one
//! by one. The field says, for every cell, how large that square may be.
//!
//! "Bad" cells bound the squares: blocked cells, off-map cells and, when built with a cost
//! layer, every cell whose cost is not 0 (its traversal cost differs from a free cell's, so a
//! walk must read it).
//!
//! Two raster passes of the 8-neighbour chamfer with unit weights, which is exact for the
//! Chebyshev metric (every square ring is reached by a chain of unit 8-moves): O(cells), one
//! byte a cell, built on the padded index of [`Grid`] so that a walk reads it with the index it
//! already has.

use super::{CostLayer, Grid};

/// The Chebyshev distance from every padded cell of a grid to the nearest bad cell (see the
/// module doc), capped at [`ChebyshevClearance::MAX`].
///
/// The guarantee a reader relies on: every cell within Chebyshev distance `at(i) − 1` of cell
/// `i` is on the map, free and (with a cost layer) of cost 0.
///
/// ```
/// use gridplan::grid::{parse_rows, ChebyshevClearance, MapLimits};
/// let grid = parse_rows(&[".....", ".....", "....@"], &MapLimits::default()).unwrap();
/// let field = ChebyshevClearance::build(&grid, None);
/// // The top-left cell: one step from the map's edge.
/// assert_eq!(field.at(grid.padded_index(gridplan::grid::Cell::new(0, 0))), 1);
/// // The centre: two from the edges above and below and from the blocked corner.
/// assert_eq!(field.at(grid.padded_index(gridplan::grid::Cell::new(2, 1))), 2);
/// assert_eq!(field.at(grid.padded_index(gridplan::grid::Cell::new(4, 2))), 0);
/// ```
#[derive(Clone, PartialEq, Eq)]
pub struct ChebyshevClearance {
    stride: usize,
    with_costs: bool,
    steps: Vec<u8>,
}

impl std::fmt::Debug for ChebyshevClearance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChebyshevClearance")
            .field("stride", &self.stride)
            .field("with_costs", &self.with_costs)
            .finish_non_exhaustive()
    }
}

impl ChebyshevClearance {
    /// The cap: a cell this far or further from every bad cell reads as this.
    pub const MAX: u8 = u8::MAX;

    /// The field of `grid`, with the cells of nonzero cost in `costs` bad too (the layer must
    /// have the grid's size).
    ///
    /// Time O(width · height): 13–25 ms for 2000 × 2000 on the shared 2-core development
    /// machine under load (`theta_star`'s timing harness); memory one byte a padded cell.
    pub fn build(grid: &Grid, costs: Option<&CostLayer>) -> Self {
        let (width, height) = (grid.width() as usize, grid.height() as usize);
        if let Some(layer) = costs {
            debug_assert_eq!(
                (layer.width(), layer.height()),
                (grid.width(), grid.height())
            );
        }
        let stride = grid.stride();
        // The padding ring stays 0: off the map is bad.
        let mut steps = vec![0u8; grid.padded_len()];
        for y in 0..height {
            let row = (y + 1) * stride + 1;
            let cost_row = costs.map(|layer| &layer.costs()[y * width..(y + 1) * width]);
            for x in 0..width {
                let good = grid.is_free_padded(row + x)
                    && cost_row.is_none_or(|c| c[x] == CostLayer::FREE);
                steps[row + x] = if good { Self::MAX } else { 0 };
            }
        }
        // Forward: the neighbours above and to the left; backward: below and to the right.
        // Each pass does a row's vertical part first (no dependency along the row, so it
        // vectorises), then the running minimum along the row.
        for y in 1..=height {
            let (above, row) = steps.split_at_mut(y * stride);
            relax_from(&mut row[1..=width], &above[(y - 1) * stride..y * stride]);
            run_forward(&mut row[..=width]);
        }
        for y in (1..=height).rev() {
            let (row, below) = steps.split_at_mut((y + 1) * stride);
            let row = &mut row[y * stride..];
            relax_from(&mut row[1..=width], &below[..stride]);
            run_backward(&mut row[1..stride]);
        }
        Self {
            stride,
            with_costs: costs.is_some(),
            steps,
        }
    }

    /// The capped Chebyshev distance from the padded cell `padded` to the nearest bad cell.
    #[inline(always)]
    pub fn at(&self, padded: usize) -> u8 {
        self.steps[padded]
    }

    /// Whether cells of nonzero cost counted as bad (the field of a cost layer).
    pub fn counts_costs(&self) -> bool {
        self.with_costs
    }

    /// Whether this field was built for a grid of `grid`'s shape.
    pub fn fits(&self, grid: &Grid) -> bool {
        self.stride == grid.stride() && self.steps.len() == grid.padded_len()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.steps.capacity()
    }

    /// Bytes a field of `grid` holds, known before it is built.
    pub fn memory_bytes_for(grid: &Grid) -> usize {
        std::mem::size_of::<Self>() + grid.padded_len()
    }
}

/// `row[x] = min(row[x], other[x] + 1, other[x + 1] + 1, other[x + 2] + 1)` for the interior
/// cells of a row (`row` starts at padded column 1, `other` is the whole adjacent row).
#[inline]
fn relax_from(row: &mut [u8], other: &[u8]) {
    for (x, cell) in row.iter_mut().enumerate() {
        let near = other[x].min(other[x + 1]).min(other[x + 2]);
        *cell = (*cell).min(near.saturating_add(1));
    }
}

/// The running minimum left to right: `row[x] = min(row[x], row[x − 1] + 1)`.
#[inline]
fn run_forward(row: &mut [u8]) {
    let mut last = row[0];
    for cell in &mut row[1..] {
        last = (*cell).min(last.saturating_add(1));
        *cell = last;
    }
}

/// The running minimum right to left: `row[x] = min(row[x], row[x + 1] + 1)`.
#[inline]
fn run_backward(row: &mut [u8]) {
    let mut last = row[row.len() - 1];
    for cell in row.iter_mut().rev().skip(1) {
        last = (*cell).min(last.saturating_add(1));
        *cell = last;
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

    /// The brute-force distance: the nearest bad cell among all on-map cells and the ring
    /// just off the map.
    fn brute(grid: &Grid, costs: Option<&CostLayer>, cell: Cell) -> u32 {
        let (w, h) = (grid.width() as i64, grid.height() as i64);
        let mut best = u32::MAX;
        for y in -1..=h {
            for x in -1..=w {
                let on = x >= 0 && y >= 0 && x < w && y < h;
                let bad = !on || {
                    let c = Cell::new(x as u32, y as u32);
                    !grid.is_free(c) || costs.is_some_and(|l| l.cost(c) != 0)
                };
                if bad {
                    let d = (x - i64::from(cell.x))
                        .unsigned_abs()
                        .max((y - i64::from(cell.y)).unsigned_abs());
                    best = best.min(d as u32);
                }
            }
        }
        best.min(u32::from(ChebyshevClearance::MAX))
    }

    #[test]
    fn equals_brute_force_on_random_grids_and_layers() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for round in 0..60 {
            let (w, h) = (1 + rng.below(40), 1 + rng.below(40));
            let density = 1 + rng.below(30);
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
                let field = ChebyshevClearance::build(&grid, costs);
                assert!(field.fits(&grid) && field.counts_costs() == costs.is_some());
                for y in 0..h {
                    for x in 0..w {
                        let cell = Cell::new(x, y);
                        assert_eq!(
                            u32::from(field.at(grid.padded_index(cell))),
                            brute(&grid, costs, cell),
                            "round {round}, {w} × {h}, {cell:?}, layer {}",
                            costs.is_some()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn far_cells_are_capped_and_the_padding_is_bad() {
        let grid = Grid::from_fn(600, 600, |_, _| true);
        let field = ChebyshevClearance::build(&grid, None);
        assert_eq!(field.at(grid.padded_index(Cell::new(300, 300))), 255);
        assert_eq!(field.at(grid.padded_index(Cell::new(254, 300))), 255);
        assert_eq!(field.at(grid.padded_index(Cell::new(253, 300))), 254);
        assert_eq!(field.at(0), 0);
        assert_eq!(
            field.memory_bytes(),
            ChebyshevClearance::memory_bytes_for(&grid)
        );
    }
}
