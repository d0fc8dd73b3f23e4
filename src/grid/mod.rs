//! The map model: a width × height occupancy grid stored as a padded bitset.
//!
//! Cells are addressed as `{x, y}` with `x` the column (0 = left) and `y` the row (0 = the first
//! row of the uploaded text or matrix), the Moving AI convention.
//!
//! Internally the grid keeps a one-cell blocked border around the map, so every cell of the map
//! has eight neighbours inside the storage and the search never needs a bounds check. A cell's
//! *padded index* is `(y + 1) * stride + (x + 1)` with `stride = width + 2`; planners work on
//! padded indices throughout.

mod cone;
mod cost_build;
mod cost_layer;
mod distance;
mod frame;
mod generate;
mod inflate;
mod layers;
mod map_data;
mod nav2;
mod nav2_export;
mod nav2_yaml;
mod page_buffer;
mod parse;
mod ros_grid;

pub use cone::ConeClearance;
pub use cost_layer::{CostLayer, CostLayerError, CostSpec, Inflation};
pub use distance::DistanceField;
pub use frame::{Frame, FrameError, Origin};
pub use generate::{random_map, warehouse_map, SampleMap};
pub use inflate::{inflate, inflate_until};
pub use layers::{CellSet, GradedCells};
pub use map_data::{
    content_id, counts, occupancy, CellCounts, MapData, MapParts, FREE, OCCUPIED, UNKNOWN,
};
pub use nav2::load_nav2;
pub use nav2_export::{export_image, export_pixels, export_yaml, ExportMode, ImageKind};
pub use nav2_yaml::{parse_map_yaml, MapYaml, Nav2Mode};
pub use page_buffer::{PageBuffer, MAPPED_FROM_BYTES};
pub use parse::{
    parse_cells, parse_movingai, parse_movingai_map, parse_rows, shorten, shorten_to, MapError,
    MapLimits, QUOTED_CHARS,
};
pub use ros_grid::{from_ros_grid, quaternion_yaw, DEFAULT_LETHAL_THRESHOLD};

use sha2::{Digest, Sha256};

/// A cell of the grid: `x` is the column, `y` the row (row 0 is the first text row).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    /// Column, 0 = left.
    pub x: u32,
    /// Row, 0 = the first row of the map text or matrix.
    pub y: u32,
}

impl Cell {
    /// The cell at column `x`, row `y`.
    pub const fn new(x: u32, y: u32) -> Self {
        Self { x, y }
    }
}

/// An occupancy grid: each cell is free or blocked.
///
/// Storage is one bit per cell (plus a blocked border) in rows, and again in columns for
/// vertical scans, so an 8192 × 8192 map takes about 16 MiB.
#[derive(Clone)]
pub struct Grid {
    width: u32,
    height: u32,
    /// Padded row length: `width + 2`.
    stride: usize,
    /// One bit per padded cell, set when the cell is free; one spare word at the end so that
    /// reading three consecutive bits never runs past the vector.
    bits: Vec<u64>,
    /// The same cells column by column (transposed index `(x + 1) * (height + 2) + y + 1`), so
    /// that Jump Point Search scans vertical runs 64 cells at a time too. Another bit per cell.
    columns: Vec<u64>,
    free_cells: u64,
}

/// Grids are equal when their cells are (the column copy and the count follow from them).
impl PartialEq for Grid {
    fn eq(&self, other: &Self) -> bool {
        self.width == other.width && self.height == other.height && self.bits == other.bits
    }
}

impl Eq for Grid {}

impl std::fmt::Debug for Grid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Grid")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("free_cells", &self.free_cells)
            .finish()
    }
}

impl Grid {
    /// A grid of the given size with every cell blocked.
    ///
    /// # Panics
    /// If the padded grid would not be addressable with `u32` indices (more than about 4 × 10⁹
    /// cells); parsers reject such sizes long before through [`MapLimits`].
    pub fn blocked(width: u32, height: u32) -> Self {
        let stride = width as usize + 2;
        let padded = stride * (height as usize + 2);
        assert!(padded < u32::MAX as usize, "grid too large for u32 indices");
        Self {
            width,
            height,
            stride,
            bits: vec![0; padded / 64 + 2],
            columns: vec![0; padded / 64 + 2],
            free_cells: 0,
        }
    }

    /// A grid built from a predicate saying which cells are free, asked once per cell in row
    /// order.
    ///
    /// Writes the words directly rather than through [`set_free`](Self::set_free), whose index
    /// arithmetic per cell made loading a 2000 × 2000 robot map several times slower.
    pub fn from_fn(width: u32, height: u32, mut is_free: impl FnMut(u32, u32) -> bool) -> Self {
        let mut grid = Self::blocked(width, height);
        let column_stride = grid.column_stride();
        let mut free = 0;
        for y in 0..height {
            let row = (y as usize + 1) * grid.stride;
            for x in 0..width {
                if is_free(x, y) {
                    let p = row + x as usize + 1;
                    let t = (x as usize + 1) * column_stride + y as usize + 1;
                    grid.bits[p / 64] |= 1 << (p % 64);
                    grid.columns[t / 64] |= 1 << (t % 64);
                    free += 1;
                }
            }
        }
        grid.free_cells = free;
        grid
    }

    /// Number of columns.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Number of free cells.
    pub fn free_cells(&self) -> u64 {
        self.free_cells
    }

    /// Number of blocked cells.
    pub fn blocked_cells(&self) -> u64 {
        self.width as u64 * self.height as u64 - self.free_cells
    }

    /// Whether `(x, y)` lies on the map.
    pub fn contains(&self, cell: Cell) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    /// Whether the cell is on the map and free.
    pub fn is_free(&self, cell: Cell) -> bool {
        self.contains(cell) && self.is_free_padded(self.padded_index(cell))
    }

    /// Marks a cell free or blocked.
    ///
    /// # Panics
    /// If the cell is off the map.
    pub fn set_free(&mut self, x: u32, y: u32, free: bool) {
        assert!(
            x < self.width && y < self.height,
            "cell ({x}, {y}) is off the map"
        );
        let p = self.padded_index(Cell::new(x, y));
        let (word, bit) = (p / 64, p % 64);
        let was_free = self.bits[word] >> bit & 1 == 1;
        let t = self.transposed_index(p);
        let (t_word, t_bit) = (t / 64, t % 64);
        if free && !was_free {
            self.bits[word] |= 1 << bit;
            self.columns[t_word] |= 1 << t_bit;
            self.free_cells += 1;
        } else if !free && was_free {
            self.bits[word] &= !(1 << bit);
            self.columns[t_word] &= !(1 << t_bit);
            self.free_cells -= 1;
        }
    }

    /// Padded row length (`width + 2`): the index distance between vertically adjacent cells.
    #[inline]
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// Number of padded cells: the size planners give their per-cell scratch arrays.
    #[inline]
    pub fn padded_len(&self) -> usize {
        self.stride * (self.height as usize + 2)
    }

    /// The padded index of an on-map cell.
    #[inline]
    pub fn padded_index(&self, cell: Cell) -> usize {
        (cell.y as usize + 1) * self.stride + cell.x as usize + 1
    }

    /// The cell at a padded index that lies on the map.
    #[inline]
    pub fn cell_at(&self, padded: usize) -> Cell {
        Cell::new(
            (padded % self.stride) as u32 - 1,
            (padded / self.stride) as u32 - 1,
        )
    }

    /// Whether the padded cell is free (border cells are always blocked).
    #[inline]
    pub fn is_free_padded(&self, padded: usize) -> bool {
        self.bits[padded / 64] >> (padded % 64) & 1 == 1
    }

    /// Three consecutive cells starting at `padded` as the low bits of the result.
    #[inline(always)]
    fn three_bits(&self, padded: usize) -> u32 {
        let (word, shift) = (padded / 64, padded % 64);
        // The second word contributes only when the triple straddles a word boundary; the
        // double shift keeps every shift amount below 64 without a branch.
        let bits = self.bits[word] >> shift | (self.bits[word + 1] << 1) << (63 - shift);
        bits as u32 & 0b111
    }

    /// Length of a padded column (`height + 2`): the transposed-index distance between
    /// horizontally adjacent cells.
    #[inline]
    pub fn column_stride(&self) -> usize {
        self.height as usize + 2
    }

    /// The transposed (column-major) index of a padded index.
    #[inline]
    pub fn transposed_index(&self, padded: usize) -> usize {
        (padded % self.stride) * self.column_stride() + padded / self.stride
    }

    /// The padded index of a transposed index.
    #[inline]
    pub fn untransposed_index(&self, transposed: usize) -> usize {
        let h = self.column_stride();
        (transposed % h) * self.stride + transposed / h
    }

    /// Like [`bits_from`](Self::bits_from) down a column: bit `i` is the cell at transposed
    /// index `transposed + i`.
    #[inline]
    pub fn column_bits_from(&self, transposed: usize) -> u64 {
        window_from(&self.columns, transposed)
    }

    /// Like [`bits_before`](Self::bits_before) up a column.
    #[inline]
    pub fn column_bits_before(&self, transposed: usize) -> u64 {
        window_before(&self.columns, transposed)
    }

    /// Sixty-four consecutive padded cells: bit `i` is cell `padded + i` (1 = free). Cells past
    /// the end of storage read as blocked. This is what lets Jump Point Search scan a row 64
    /// cells at a time.
    #[inline]
    pub fn bits_from(&self, padded: usize) -> u64 {
        window_from(&self.bits, padded)
    }

    /// Sixty-four padded cells counting down: bit `i` is cell `padded − i` (1 = free); cells
    /// before the start of storage read as blocked.
    #[inline]
    pub fn bits_before(&self, padded: usize) -> u64 {
        window_before(&self.bits, padded)
    }

    /// Which of the eight neighbours of an on-map padded cell are free, one bit per
    /// direction in the planners' order (N, E, S, W, NE, SE, SW, NW).
    ///
    /// Reading the 3 × 3 block as three bit triples is what makes expansion cheap: one call gives
    /// everything the move rules need.
    #[inline(always)]
    pub fn neighbour_mask(&self, padded: usize) -> u8 {
        let top = self.three_bits(padded - self.stride - 1);
        let mid = self.three_bits(padded - 1);
        let bottom = self.three_bits(padded + self.stride - 1);
        let bit = |row: u32, i: u32| ((row >> i) & 1) as u8;
        bit(top, 1)
            | bit(mid, 2) << 1
            | bit(bottom, 1) << 2
            | bit(mid, 0) << 3
            | bit(top, 2) << 4
            | bit(bottom, 2) << 5
            | bit(bottom, 0) << 6
            | bit(top, 0) << 7
    }

    /// Bytes of memory this grid holds, for the map store's budget.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + (self.bits.len() + self.columns.len()) * 8
    }

    /// A content-derived identifier: the same grid gives the same id on every replica and
    /// every run, so uploads are idempotent and a client can re-upload to any replica.
    ///
    /// It is the first 16 hex digits of SHA-256 over the dimensions and the rows' cells.
    pub fn content_id(&self) -> String {
        let mut hasher = Sha256::new();
        hasher.update(b"gridplan-grid-v1");
        hasher.update(self.width.to_le_bytes());
        hasher.update(self.height.to_le_bytes());
        hasher.update(self.cell_bytes());
        let digest = hasher.finalize();
        digest[..8].iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The padded cells as bytes (little-endian words), for content ids.
    pub(crate) fn cell_bytes(&self) -> Vec<u8> {
        self.bits.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    /// The map as Moving AI `.map` text (`.` free, `@` blocked), LF line endings.
    pub fn to_movingai(&self) -> String {
        let mut out = format!(
            "type octile\nheight {}\nwidth {}\nmap\n",
            self.height, self.width
        );
        out.reserve((self.width as usize + 1) * self.height as usize);
        for y in 0..self.height {
            for x in 0..self.width {
                out.push(if self.is_free(Cell::new(x, y)) {
                    '.'
                } else {
                    '@'
                });
            }
            out.push('\n');
        }
        out
    }
}

/// Bits `at .. at + 64` of a bitset; bits past the end read as 0 (blocked).
#[inline]
fn window_from(bits: &[u64], at: usize) -> u64 {
    let (word, shift) = (at / 64, at % 64);
    let lo = bits.get(word).copied().unwrap_or(0);
    let hi = bits.get(word + 1).copied().unwrap_or(0);
    // The double shift keeps every shift amount below 64 without a branch.
    lo >> shift | (hi << 1) << (63 - shift)
}

/// Bits `at, at − 1, …, at − 63` of a bitset as bits 0..64; bits before the start read as 0.
#[inline]
fn window_before(bits: &[u64], at: usize) -> u64 {
    let window = if at >= 63 {
        window_from(bits, at - 63)
    } else {
        window_from(bits, 0) << (63 - at)
    };
    window.reverse_bits()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbour_mask_reads_the_3x3_block() {
        // . @ .
        // . x @
        // @ . .
        let grid = parse_rows(&[".@.", "..@", "@.."], &MapLimits::default()).unwrap();
        let p = grid.padded_index(Cell::new(1, 1));
        // N blocked, E blocked, S free, W free, NE free, SE free, SW blocked, NW free.
        assert_eq!(grid.neighbour_mask(p), 0b1011_1100);
    }

    #[test]
    fn bit_windows_read_cells_in_both_directions() {
        let grid = Grid::from_fn(150, 3, |x, y| (x * 7 + y) % 3 != 0);
        for p in [0, 1, 62, 63, 64, 100, 151, 300, grid.padded_len() - 1] {
            let forward = grid.bits_from(p);
            let backward = grid.bits_before(p);
            for i in 0..64 {
                let ahead = p + i < grid.padded_len() && grid.is_free_padded(p + i);
                assert_eq!(forward >> i & 1 == 1, ahead, "from {p} + {i}");
                let behind = p >= i && grid.is_free_padded(p - i);
                assert_eq!(backward >> i & 1 == 1, behind, "before {p} - {i}");
            }
        }
    }

    #[test]
    fn columns_mirror_rows() {
        let grid = Grid::from_fn(70, 90, |x, y| (x * 5 + y * 3) % 7 != 0);
        for p in (0..grid.padded_len()).step_by(7) {
            let t = grid.transposed_index(p);
            assert_eq!(grid.untransposed_index(t), p);
            let down = grid.column_bits_from(t);
            let up = grid.column_bits_before(t);
            // Consecutive transposed indices run down a column, then on to the next column.
            let free_at = |t: usize| grid.is_free_padded(grid.untransposed_index(t));
            for i in 0..64usize {
                let expect = t + i < grid.padded_len() && free_at(t + i);
                assert_eq!(down >> i & 1 == 1, expect, "down from {p} + {i}");
                let expect = t >= i && free_at(t - i);
                assert_eq!(up >> i & 1 == 1, expect, "up from {p} - {i}");
            }
            if p % grid.stride() > 0
                && p / grid.stride() > 0
                && p + grid.stride() < grid.padded_len()
            {
                assert_eq!(grid.column_bits_from(t) & 1 == 1, grid.is_free_padded(p));
                assert_eq!(
                    grid.column_bits_from(t) >> 1 & 1 == 1,
                    grid.is_free_padded(p + grid.stride())
                );
            }
        }
    }

    #[test]
    fn border_reads_as_blocked() {
        let grid = Grid::from_fn(1, 1, |_, _| true);
        assert_eq!(grid.neighbour_mask(grid.padded_index(Cell::new(0, 0))), 0);
        assert_eq!(grid.free_cells(), 1);
    }

    #[test]
    fn content_id_depends_on_cells_and_shape() {
        let a = Grid::from_fn(4, 2, |x, _| x != 1);
        let b = Grid::from_fn(4, 2, |x, _| x != 2);
        let c = Grid::from_fn(2, 4, |_, y| y != 1);
        assert_eq!(a.content_id(), a.clone().content_id());
        assert_ne!(a.content_id(), b.content_id());
        assert_ne!(a.content_id(), c.content_id());
        assert_eq!(a.content_id().len(), 16);
    }

    /// Ids are what clients keep: the README's demo map has had this one since ids exist, and
    /// a faster way to build grids must not change it.
    #[test]
    fn content_ids_are_stable() {
        let rows = ["......", ".@@@@.", ".@....", "...@.."];
        let grid = parse_rows(&rows, &MapLimits::default()).unwrap();
        assert_eq!(grid.content_id(), "3b5613b87e77f751");
        assert_eq!(MapData::from_grid(grid).content_id(), "3b5613b87e77f751");
    }
}
