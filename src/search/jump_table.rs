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
//! # Runs longer than an `i16`
//! A map may be one row or one column of millions of cells, so a straight run can be longer
//! than an `i16` counts. Distances up to [`JumpTable::MAX_RUN`] are stored as they are; a longer
//! run stores one of two reserved *far* values (see [`is_far`]), which say: the next `MAX_RUN`
//! cells are free and none of them is a jump point, so continue the lookup from the entry
//! `MAX_RUN` cells on. A lookup thus takes one extra step per `MAX_RUN` cells. Tables of
//! ordinary maps (no side over `MAX_RUN` cells) have no far entries and say so
//! ([`JumpTable::has_far_runs`]), and `jps` looks them up without the far branch at all. The
//! two far values differ only in whether the run ends at a jump point or at a wall, which the
//! build of the diagonals needs. A diagonal run is never far: it is shorter than the map's
//! shorter side, at most √[`JumpTable::MAX_CELLS`] = 2048 cells.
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
    /// Whether some entries may be [far](is_far): a side is longer than [`Self::MAX_RUN`].
    far_runs: bool,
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

    /// The largest map (in cells) that gets a table: 2048 × 2048, 64 MiB of table. Any shape
    /// within this size gets one, runs longer than [`Self::MAX_RUN`] stored as far values —
    /// unless its padded cells exceed [`Self::MAX_PADDED_CELLS`].
    pub const MAX_CELLS: u64 = 2048 * 2048;

    /// The most padded cells (the map plus its one-cell border) a table is built for: twice
    /// [`Self::MAX_CELLS`], so no table passes 128 MiB. The border costs a thin map up to
    /// twice its own cells (a 1-wide map pads to 3 columns); without this bound a 4 million × 1
    /// map would take a 200 MB table, where its online scans are cheap anyway.
    pub const MAX_PADDED_CELLS: u64 = 2 * Self::MAX_CELLS;

    /// The longest run an entry states exactly, in steps; longer ones are *far* (see the module
    /// documentation of `jump_table.rs`).
    pub const MAX_RUN: i16 = i16::MAX - 1;

    /// Builds the table, or returns `None` for a map larger than [`Self::MAX_CELLS`] (or
    /// [`Self::MAX_PADDED_CELLS`] with its border).
    ///
    /// Each direction is one pass over the cells in the order that visits a cell's successor
    /// in that direction first, so a cell's distance follows from its neighbour's: O(cells).
    pub fn build(grid: &Grid) -> Option<Self> {
        let cells = u64::from(grid.width()) * u64::from(grid.height());
        if cells > Self::MAX_CELLS || grid.padded_len() as u64 > Self::MAX_PADDED_CELLS {
            return None;
        }
        // Only a map with a side longer than `MAX_RUN` can have a run that long; the others
        // skip the saturating arithmetic, in the build and in the lookups of `jps`.
        let far_runs = grid.width().max(grid.height()) > Self::MAX_RUN as u32;
        let distances = if far_runs {
            fill::<true>(grid)
        } else {
            fill::<false>(grid)
        };
        Some(Self {
            distances,
            far_runs,
        })
    }

    /// Whether entries may be [far](is_far), so lookups must check for them; false for every
    /// map with both sides within [`Self::MAX_RUN`] cells.
    #[inline]
    pub(crate) fn has_far_runs(&self) -> bool {
        self.far_runs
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

// Every map within `MAX_CELLS` has a side shorter than `MAX_RUN`, so its diagonal runs are never
// far: the diagonal lookups of `jps.rs` rely on it.
const _: () =
    assert!((JumpTable::MAX_RUN as u64) * (JumpTable::MAX_RUN as u64) > JumpTable::MAX_CELLS);

/// A far run that ends at a jump point, more than [`JumpTable::MAX_RUN`] steps away.
const FAR_TO_JUMP_POINT: i16 = i16::MIN + 1;
/// A far run that ends at a wall, after more than [`JumpTable::MAX_RUN`] free steps.
const FAR_TO_WALL: i16 = i16::MIN;

/// Whether an entry is one of the two far values: the next [`JumpTable::MAX_RUN`] cells along
/// the run are free and none of them is a jump point, and the lookup continues from the entry
/// of the cell `MAX_RUN` steps on (which is free, so it has one).
#[inline(always)]
pub(crate) fn is_far(distance: i16) -> bool {
    distance < -JumpTable::MAX_RUN
}

/// The distances of every padded cell, direction by direction. `SATURATE` turns on the far
/// values, needed only when a run can be longer than [`JumpTable::MAX_RUN`].
fn fill<const SATURATE: bool>(grid: &Grid) -> Vec<[i16; 8]> {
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
                    if finds_jump_point::<SATURATE>(distances[p][h as usize])
                        || finds_jump_point::<SATURATE>(distances[p][v as usize])
                    {
                        1
                    } else {
                        extend::<SATURATE>(distances[p][d as usize])
                    }
                }
            } else if !grid.is_free_padded(p) {
                0
            } else if super::jps::is_forced(d, grid.neighbour_mask(p)) {
                1
            } else {
                extend::<SATURATE>(distances[p][d as usize])
            };
        }
    }
    distances
}

/// Whether a run with this entry ends at a jump point, however far.
#[inline(always)]
fn finds_jump_point<const SATURATE: bool>(distance: i16) -> bool {
    distance > 0 || SATURATE && distance == FAR_TO_JUMP_POINT
}

/// The distance one step further back along a run: a jump point one step further away, or one
/// more free step before the wall — far once that is more than [`JumpTable::MAX_RUN`] steps.
#[inline(always)]
fn extend<const SATURATE: bool>(next: i16) -> i16 {
    if SATURATE {
        match next {
            FAR_TO_JUMP_POINT | FAR_TO_WALL => return next,
            JumpTable::MAX_RUN => return FAR_TO_JUMP_POINT,
            n if n == -JumpTable::MAX_RUN => return FAR_TO_WALL,
            _ => {}
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The table's memory stays bounded whatever the shape: thin maps pay for their border.
    #[test]
    fn tables_are_built_within_the_cell_and_padded_cell_bounds() {
        let open = |w, h| Grid::from_fn(w, h, |_, _| true);
        assert!(JumpTable::build(&open(2048, 2048)).is_some());
        assert!(JumpTable::build(&open(1, 70_000)).is_some(), "a tall strip");
        assert!(
            JumpTable::build(&open(2049, 2048)).is_none(),
            "over MAX_CELLS"
        );
        // 3 × 3 000 002 padded cells: more than twice MAX_CELLS, though the map is within it.
        let thin = open(3_000_000, 1);
        assert!(u64::from(thin.width()) <= JumpTable::MAX_CELLS);
        assert!(JumpTable::build(&thin).is_none(), "over MAX_PADDED_CELLS");
        let table = JumpTable::build(&open(1_000_000, 1)).expect("within both bounds");
        assert!(table.memory_bytes() as u64 <= JumpTable::MAX_PADDED_CELLS * 16);
    }
}
