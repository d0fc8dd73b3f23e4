//! The layers a robot map carries beside its free/blocked [`Grid`](super::Grid): which cells are
//! *unknown* (never observed), and the *graded* occupancy values 1..99 some maps hold.
//!
//! The planner reads only the grid, where unknown cells are blocked (a fleet must not drive
//! through unmapped space) and graded cells free (as Nav2's static layer reads them below its
//! lethal threshold). The layers keep what the grid cannot say, so that a map can be exported,
//! stored and identified exactly, unknown space can be opened per request (`allow_unknown`), and
//! the graded values are there for a later cost layer.

use super::Cell;

/// A set of cells of a `width` × `height` map: one bit per cell, row-major from the top-left.
///
/// Bits past the last cell stay zero, so two sets with the same cells have the same words (the
/// content id hashes them).
#[derive(Clone, PartialEq, Eq)]
pub struct CellSet {
    width: u32,
    height: u32,
    bits: Vec<u64>,
    len: u64,
}

impl std::fmt::Debug for CellSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CellSet")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("len", &self.len)
            .finish()
    }
}

impl CellSet {
    /// The empty set of a `width` × `height` map.
    pub fn new(width: u32, height: u32) -> Self {
        let cells = width as usize * height as usize;
        Self {
            width,
            height,
            bits: vec![0; cells.div_ceil(64)],
            len: 0,
        }
    }

    fn index(&self, cell: Cell) -> usize {
        assert!(
            cell.x < self.width && cell.y < self.height,
            "cell ({}, {}) is off the map",
            cell.x,
            cell.y
        );
        cell.y as usize * self.width as usize + cell.x as usize
    }

    /// Adds a cell.
    ///
    /// # Panics
    /// If the cell is off the map.
    pub fn insert(&mut self, cell: Cell) {
        let i = self.index(cell);
        let (word, bit) = (i / 64, i % 64);
        if self.bits[word] >> bit & 1 == 0 {
            self.bits[word] |= 1 << bit;
            self.len += 1;
        }
    }

    /// Whether the cell is in the set (`false` off the map).
    pub fn contains(&self, cell: Cell) -> bool {
        if cell.x >= self.width || cell.y >= self.height {
            return false;
        }
        let i = self.index(cell);
        self.bits[i / 64] >> (i % 64) & 1 == 1
    }

    /// Number of cells in the set.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the set has no cell.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The cells in row-major order.
    pub fn iter(&self) -> impl Iterator<Item = Cell> + '_ {
        let width = self.width as usize;
        self.bits.iter().enumerate().flat_map(move |(w, &word)| {
            let mut rest = word;
            std::iter::from_fn(move || {
                if rest == 0 {
                    return None;
                }
                let bit = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                let i = w * 64 + bit;
                Some(Cell::new((i % width) as u32, (i / width) as u32))
            })
        })
    }

    /// The words, for hashing.
    pub(super) fn words(&self) -> &[u64] {
        &self.bits
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.bits.len() * 8
    }
}

/// The graded occupancy values 1..99 of a map (Nav2's `scale` mode, an `OccupancyGrid`'s
/// in-between values): one byte per cell, 0 where the cell has no graded value.
///
/// Kept only for maps that have at least one: a byte per cell is compact enough and lets a cost
/// layer read a cell in O(1).
#[derive(Clone, PartialEq, Eq)]
pub struct GradedCells {
    width: u32,
    values: Vec<u8>,
    len: u64,
}

impl std::fmt::Debug for GradedCells {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GradedCells")
            .field("width", &self.width)
            .field("len", &self.len)
            .finish()
    }
}

impl GradedCells {
    /// No graded cell on a `width` × `height` map.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            values: vec![0; width as usize * height as usize],
            len: 0,
        }
    }

    /// Gives `cell` the graded value `value` (1..=99; 0 clears it).
    ///
    /// # Panics
    /// If the cell is off the map or the value above 99.
    pub fn set(&mut self, cell: Cell, value: u8) {
        assert!(value < 100, "graded values are 1..99, got {value}");
        assert!(
            cell.x < self.width,
            "cell ({}, {}) is off the map",
            cell.x,
            cell.y
        );
        let i = cell.y as usize * self.width as usize + cell.x as usize;
        let old = self.values[i];
        self.values[i] = value;
        match (old, value) {
            (0, v) if v > 0 => self.len += 1,
            (o, 0) if o > 0 => self.len -= 1,
            _ => {}
        }
    }

    /// The cell's graded value, or `None` when it has none (or is off the map).
    pub fn get(&self, cell: Cell) -> Option<u8> {
        if cell.x >= self.width {
            return None;
        }
        let i = cell.y as usize * self.width as usize + cell.x as usize;
        self.values.get(i).copied().filter(|&v| v > 0)
    }

    /// Number of cells with a graded value.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether no cell has a graded value.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The values row-major from the top-left, 0 = none, for hashing.
    pub(super) fn bytes(&self) -> &[u8] {
        &self.values
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.values.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_sets_count_and_iterate_in_row_order() {
        let mut set = CellSet::new(70, 3);
        for cell in [
            Cell::new(69, 2),
            Cell::new(0, 0),
            Cell::new(65, 0),
            Cell::new(0, 0),
        ] {
            set.insert(cell);
        }
        assert_eq!(set.len(), 3);
        assert!(set.contains(Cell::new(65, 0)) && !set.contains(Cell::new(64, 0)));
        assert!(!set.contains(Cell::new(70, 0)), "off the map");
        let cells: Vec<_> = set.iter().collect();
        assert_eq!(cells, [Cell::new(0, 0), Cell::new(65, 0), Cell::new(69, 2)]);
    }

    #[test]
    fn graded_cells_count_what_they_hold() {
        let mut graded = GradedCells::new(4, 2);
        graded.set(Cell::new(3, 1), 42);
        graded.set(Cell::new(0, 0), 1);
        graded.set(Cell::new(0, 0), 0);
        assert_eq!(graded.len(), 1);
        assert_eq!(graded.get(Cell::new(3, 1)), Some(42));
        assert_eq!(graded.get(Cell::new(0, 0)), None);
        assert_eq!(graded.get(Cell::new(9, 0)), None);
    }
}
