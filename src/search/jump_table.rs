//! A per-map jump table for [`jps`](super::jps): every jump JPS makes, precomputed (the idea of
//! JPS+, Harabor & Grastien, ICAPS 2014, under our no-corner-cutting rules).
//!
//! For every free cell and each of the eight directions the table holds one signed distance:
//! `+k` when the first jump point in that direction is `k` steps away, `-k` when the run meets
//! a wall (or a forbidden corner) after `k` free steps with no jump point. A straight jump point
//! is a cell where a wall beside the run ends (the forced-neighbour rule of `jps.rs`); a diagonal
//! one is a cell from which one of the two straight components finds a straight jump point.
//! Only the goal is left, and it is checked at query time: a straight run sees it when it lies
//! on the line within reach, and a diagonal run when the goal's row or column crosses the run
//! within reach, at the one cell from which a straight run can see it.
//!
//! With the table every jump is a lookup and a few comparisons instead of a scan, whatever its
//! length. It costs 16 bytes per cell (eight `i16`, one cache line per four cells), which is why
//! it is built only for maps of at most [`JumpTable::MAX_CELLS`] cells, once, when a map is
//! stored; larger maps keep the online scans, which need no extra memory.

use super::moves::{Direction, MoveTable, Neighborhood};
use crate::grid::Grid;

/// Precomputed jump distances, indexed by padded cell.
#[derive(Clone, PartialEq, Eq)]
pub struct JumpTable {
    distances: Vec<[i16; 8]>,
}

impl std::fmt::Debug for JumpTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JumpTable")
            .field("bytes", &self.memory_bytes())
            .finish()
    }
}

impl JumpTable {
    /// Bytes per padded cell.
    pub const BYTES_PER_CELL: usize = std::mem::size_of::<[i16; 8]>();

    /// The largest map (in cells) that gets a table: 2048 × 2048, 64 MiB of table. Distances
    /// must also fit an `i16`, which every map within this size does.
    pub const MAX_CELLS: u64 = 2048 * 2048;

    /// Builds the table, or returns `None` for a map larger than [`Self::MAX_CELLS`].
    ///
    /// Each direction is one pass over the cells in the order that visits a cell's successor
    /// in that direction first, so a cell's distance follows from its neighbour's: O(cells).
    pub fn build(grid: &Grid) -> Option<Self> {
        let cells = u64::from(grid.width()) * u64::from(grid.height());
        if cells > Self::MAX_CELLS || grid.width() >= i16::MAX as u32 {
            return None;
        }
        let moves = MoveTable::new(grid, Neighborhood::Eight);
        let len = grid.padded_len();
        let mut distances = vec![[0i16; 8]; len];
        // `Direction::ALL` lists the straight directions first: diagonal distances are defined
        // through them.
        for d in Direction::ALL {
            let offset = moves.offsets[d as usize];
            // Visit the successor (`p = c + offset`) before the cell itself.
            let order: Box<dyn Iterator<Item = usize>> = if offset > 0 {
                Box::new((0..len).rev())
            } else {
                Box::new(0..len)
            };
            let bit = 1u8 << d as u8;
            for c in order {
                if !grid.is_free_padded(c) {
                    continue;
                }
                let p = (c as isize + offset) as usize;
                distances[c][d as usize] = if d.is_diagonal() {
                    if moves.legal[grid.neighbour_mask(c) as usize] & bit == 0 {
                        0
                    } else {
                        let (h, v) = components(d);
                        if distances[p][h as usize] > 0 || distances[p][v as usize] > 0 {
                            1
                        } else {
                            extend(distances[p][d as usize])
                        }
                    }
                } else if !grid.is_free_padded(p) {
                    0
                } else if super::jps::is_forced(d, grid.neighbour_mask(p)) {
                    1
                } else {
                    extend(distances[p][d as usize])
                };
            }
        }
        Some(Self { distances })
    }

    /// The signed distance from padded cell `cell` in direction `d`.
    #[inline(always)]
    pub(crate) fn get(&self, cell: usize, d: Direction) -> i16 {
        self.distances[cell][d as usize]
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.distances.capacity() * Self::BYTES_PER_CELL
    }
}

/// The distance one step further back along a run: a jump point one step further away, or one
/// more free step before the wall.
fn extend(next: i16) -> i16 {
    if next > 0 {
        next + 1
    } else {
        next - 1
    }
}

/// The horizontal and vertical components of a diagonal direction.
pub(crate) fn components(d: Direction) -> (Direction, Direction) {
    match d {
        Direction::NE => (Direction::E, Direction::N),
        Direction::SE => (Direction::E, Direction::S),
        Direction::SW => (Direction::W, Direction::S),
        Direction::NW => (Direction::W, Direction::N),
        _ => unreachable!("components() takes a diagonal direction"),
    }
}
