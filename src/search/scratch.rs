//! Per-cell search memory that is reused between queries instead of being cleared.
//!
//! Every cell has a 32-bit stamp: the upper 27 bits hold the generation (query number) that
//! last touched the cell, bit 4 says whether it is closed, and the low four bits hold the
//! direction of its parent. A cell whose generation is not the current one is simply "unseen",
//! so starting a query costs one increment, not a pass over the arrays. With the 8-byte
//! [`Cost`] that is 12 bytes per cell.

use super::cost::Cost;
use super::general::GeneralScratch;
use super::open_list::OpenList;

const GENERATION_SHIFT: u32 = 5;
const CLOSED_BIT: u32 = 1 << 4;
const DIRECTION_MASK: u32 = 0x0F;
const MAX_GENERATION: u32 = u32::MAX >> GENERATION_SHIFT;

/// Reusable memory for one search at a time; keep one per worker thread.
#[derive(Debug, Default)]
pub struct Scratch {
    generation: u32,
    stamps: Vec<u32>,
    costs: Vec<Cost>,
    pub(crate) open: OpenList,
    /// Memory of the general planner, allocated the first time it runs.
    pub(crate) general: GeneralScratch,
}

impl Scratch {
    /// Prepares for a query on a grid of `padded_len` padded cells.
    ///
    /// Grows the arrays when a larger map comes along (the only allocation after warm-up) and
    /// clears them only when the generation counter wraps, once every 134 million queries.
    pub(crate) fn begin(&mut self, padded_len: usize) {
        if self.stamps.len() < padded_len {
            self.stamps.resize(padded_len, 0);
            self.costs.resize(padded_len, Cost::ZERO);
        }
        if self.generation == MAX_GENERATION {
            self.stamps.fill(0);
            self.generation = 0;
        }
        self.generation += 1;
        self.open.clear();
    }

    /// Bytes held by the per-cell arrays and the open list.
    pub fn memory_bytes(&self) -> usize {
        self.stamps.capacity() * 4 + self.costs.capacity() * 8 + self.open.memory_bytes()
    }

    /// Whether the cell has been reached in this query.
    #[inline(always)]
    pub(crate) fn is_seen(&self, cell: usize) -> bool {
        self.stamps[cell] >> GENERATION_SHIFT == self.generation
    }

    /// Whether the cell has been expanded in this query.
    #[inline(always)]
    pub(crate) fn is_closed(&self, cell: usize) -> bool {
        self.stamps[cell] & !DIRECTION_MASK == self.generation << GENERATION_SHIFT | CLOSED_BIT
    }

    /// The best cost found so far to a seen cell.
    #[inline(always)]
    pub(crate) fn cost(&self, cell: usize) -> Cost {
        self.costs[cell]
    }

    /// The direction index of the move that reached a seen cell.
    #[inline(always)]
    pub(crate) fn direction(&self, cell: usize) -> u32 {
        self.stamps[cell] & DIRECTION_MASK
    }

    /// Records a better cost to `cell`, reached by move `direction`; the cell is open.
    #[inline(always)]
    pub(crate) fn reach(&mut self, cell: usize, cost: Cost, direction: u32) {
        self.stamps[cell] = self.generation << GENERATION_SHIFT | direction;
        self.costs[cell] = cost;
    }

    /// Marks a reached cell as expanded.
    #[inline(always)]
    pub(crate) fn close(&mut self, cell: usize) {
        self.stamps[cell] |= CLOSED_BIT;
    }
}
