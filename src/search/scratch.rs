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
//! The cost-aware A* ([`costed`](super::costed)) keeps everything it knows about a cell in one
//! 8-byte [`CostedLabels`] word of an array of its own, allocated the first time a worker plans
//! on a cost layer; it touches neither the stamps nor the exact [`Cost`] array, so a worker that
//! only plans on cost layers holds [`COSTED_BYTES_PER_CELL`], 8 bytes per cell, and one that
//! does both holds 18.

use super::cost::Cost;
use super::costed::labels::CostedLabels;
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

/// Bytes of per-cell search memory of the cost-aware A*: one 8-byte word holding the
/// generation, `g` and the parent direction ([`CostedLabels`]).
pub const COSTED_BYTES_PER_CELL: usize = CostedLabels::BYTES_PER_CELL;

/// Reusable memory for one search at a time; keep one per worker thread.
#[derive(Debug, Default)]
pub struct Scratch {
    generation: u16,
    stamps: Vec<u16>,
    costs: Vec<Cost>,
    /// The cost-aware A*'s labels; empty until it first runs.
    pub(crate) costed: CostedLabels,
    /// Whether the last search was the cost-aware A* (whose closed cells are in `costed`, not
    /// in the stamps), for [`was_closed`](Self::was_closed).
    last_costed: bool,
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
        self.last_costed = false;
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

    /// [`begin`](Self::begin) for the cost-aware A*: a new generation of its labels (which it
    /// alone uses) and an empty open list; the stamps and the exact costs stay unallocated.
    pub(crate) fn begin_costed(&mut self, padded_len: usize) {
        self.last_costed = true;
        self.costed.begin(padded_len);
        self.open.clear();
    }

    /// Bytes held by the per-cell arrays, the open list and the path buffer (not by the paper
    /// planner's separate memory).
    pub fn memory_bytes(&self) -> usize {
        self.stamps.capacity() * std::mem::size_of::<u16>()
            + self.costs.capacity() * std::mem::size_of::<Cost>()
            + self.costed.memory_bytes()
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
        if self.last_costed {
            return self.costed.was_closed(cell);
        }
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

    /// Marks a reached cell as expanded.
    #[inline(always)]
    pub(crate) fn close(&mut self, cell: usize) {
        self.stamps[cell] |= CLOSED_BIT;
    }
}
