//! Per-cell search memory that is reused between queries instead of being cleared.
//!
//! Every cell has a 16-bit stamp: the upper 11 bits hold the generation (query number) that
//! last touched the cell, bit 4 says whether it is closed, and the low four bits hold the
//! direction of its parent. A cell whose generation is not the current one is simply "unseen",
//! so starting a query costs one increment, not a pass over the arrays; only when the
//! generation wraps, once every 2047 queries, are the stamps zeroed (2 bytes per cell, a memset
//! that costs far less than one search over the map). With the 8-byte [`Cost`] that is
//! 10 bytes per cell, which leaves room for the open list within the 12 bytes per cell a worker
//! may use (the README's memory figures).
//!
//! The cost-aware A* ([`costed`](super::costed)) keeps its `g` values as `f64` in an array of
//! its own, beside the same stamps, allocated the first time a worker plans on a cost layer; it
//! never touches the exact [`Cost`] array, so a worker that only plans on cost layers holds
//! [`COSTED_BYTES_PER_CELL`], also 10 bytes per cell, and one that does both holds 18.

use super::cost::Cost;
use super::general::GeneralScratch;
use super::open_list::OpenList;
use super::theta_star::ThetaScratch;
use crate::grid::Cell;

const GENERATION_SHIFT: u32 = 5;
const CLOSED_BIT: u16 = 1 << 4;
const DIRECTION_MASK: u16 = 0x0F;
const MAX_GENERATION: u16 = u16::MAX >> GENERATION_SHIFT;

/// Bytes of per-cell search memory: a 2-byte stamp and an 8-byte [`Cost`].
pub const BYTES_PER_CELL: usize = std::mem::size_of::<u16>() + std::mem::size_of::<Cost>();

/// Bytes of per-cell search memory of the cost-aware A*: the 2-byte stamp and an 8-byte `f64`.
pub const COSTED_BYTES_PER_CELL: usize = std::mem::size_of::<u16>() + std::mem::size_of::<f64>();

/// Reusable memory for one search at a time; keep one per worker thread.
#[derive(Debug, Default)]
pub struct Scratch {
    generation: u16,
    stamps: Vec<u16>,
    costs: Vec<Cost>,
    /// The cost-aware A*'s `g` values; empty until it first runs.
    weighted: Vec<f64>,
    pub(crate) open: OpenList,
    /// The path buffer a fast planner writes into; [`plan_into`](super::plan_into) swaps it
    /// with the caller's, so neither side allocates once both have grown.
    pub(crate) path: Vec<Cell>,
    /// Memory of the general planner, allocated the first time it runs.
    pub(crate) general: GeneralScratch,
    /// Memory of `theta_star`, allocated the first time it runs.
    pub(crate) theta: ThetaScratch,
}

impl Scratch {
    /// Prepares for a query on a grid of `padded_len` padded cells.
    ///
    /// Grows the arrays when a larger map comes along (the only allocation after warm-up) and
    /// clears the stamps only when the generation counter wraps, once every 2047 queries.
    pub(crate) fn begin(&mut self, padded_len: usize) {
        if self.costs.len() < padded_len {
            self.costs.resize(padded_len, Cost::ZERO);
        }
        self.begin_stamps(padded_len);
    }

    /// [`begin`](Self::begin) for the cost-aware A*: the same stamps, and the `f64` array for
    /// its `g` values instead of the exact costs (which it leaves unallocated).
    pub(crate) fn begin_weighted(&mut self, padded_len: usize) {
        if self.weighted.len() < padded_len {
            self.weighted.resize(padded_len, 0.0);
        }
        self.begin_stamps(padded_len);
    }

    /// Grows the stamps and starts a new generation. Each planner sizes its own cost array
    /// first, by that array's own length: the stamps may have grown for the other planner.
    fn begin_stamps(&mut self, padded_len: usize) {
        if self.stamps.len() < padded_len {
            self.stamps.resize(padded_len, 0);
        }
        if self.generation == MAX_GENERATION {
            self.stamps.fill(0);
            self.generation = 0;
        }
        self.generation += 1;
        self.open.clear();
    }

    /// Bytes held by the per-cell arrays, the open list and the path buffer (not by the paper
    /// planner's separate memory).
    pub fn memory_bytes(&self) -> usize {
        self.stamps.capacity() * std::mem::size_of::<u16>()
            + self.costs.capacity() * std::mem::size_of::<Cost>()
            + self.weighted.capacity() * std::mem::size_of::<f64>()
            + self.open.memory_bytes()
            + self.path.capacity() * std::mem::size_of::<Cell>()
    }

    /// Bytes held in all, the general planner's and Theta*'s memory included: what a worker
    /// keeps between jobs.
    pub fn held_bytes(&self) -> usize {
        self.memory_bytes() + self.general.memory_bytes() + self.theta.memory_bytes()
    }

    /// Frees everything when more than `cap` bytes are held, so that one huge map does not
    /// leave a worker holding its memory forever; the next query grows the arrays again.
    /// Returns whether it did.
    pub fn release_if_over(&mut self, cap: usize) -> bool {
        if self.held_bytes() <= cap {
            return false;
        }
        *self = Self::default();
        true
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

    /// [`is_closed`](Self::is_closed) that answers `false` past the arrays, for readers after
    /// the search ([`Reached`](super::Reached)).
    pub(crate) fn was_closed(&self, cell: usize) -> bool {
        cell < self.stamps.len() && self.is_closed(cell)
    }

    /// The best cost found so far to a seen cell.
    #[inline(always)]
    pub(crate) fn cost(&self, cell: usize) -> Cost {
        self.costs[cell]
    }

    /// The direction index of the move that reached a seen cell.
    #[inline(always)]
    pub(crate) fn direction(&self, cell: usize) -> u32 {
        u32::from(self.stamps[cell] & DIRECTION_MASK)
    }

    /// Records a better cost to `cell`, reached by move `direction`; the cell is open.
    #[inline(always)]
    pub(crate) fn reach(&mut self, cell: usize, cost: Cost, direction: u32) {
        debug_assert!(direction <= u32::from(DIRECTION_MASK));
        self.stamps[cell] = self.generation << GENERATION_SHIFT | direction as u16;
        self.costs[cell] = cost;
    }

    /// The best weighted cost found so far to a seen cell (cost-aware A* only).
    #[inline(always)]
    pub(crate) fn weighted(&self, cell: usize) -> f64 {
        self.weighted[cell]
    }

    /// [`reach`](Self::reach) with a weighted cost (cost-aware A* only).
    #[inline(always)]
    pub(crate) fn reach_weighted(&mut self, cell: usize, g: f64, direction: u32) {
        debug_assert!(direction <= u32::from(DIRECTION_MASK));
        self.stamps[cell] = self.generation << GENERATION_SHIFT | direction as u16;
        self.weighted[cell] = g;
    }

    /// Marks a reached cell as expanded.
    #[inline(always)]
    pub(crate) fn close(&mut self, cell: usize) {
        self.stamps[cell] |= CLOSED_BIT;
    }
}
