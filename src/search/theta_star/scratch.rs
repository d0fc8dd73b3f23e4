//! Reusable per-cell memory of the Theta* search, stamped with a generation like
//! [`Scratch`](crate::search::Scratch) so that starting a query costs an increment, not a pass.
//!
//! One 16-byte record per padded cell — cost, parent, stamp side by side — because Theta* reads
//! all three of a cell together (a parent's cost and position for every lazy candidate), so one
//! cache line per cell beats three arrays. The stamp keeps two flags below the generation:
//!
//! ```text
//!  31          2 1        0
//! [ generation  ][verified][closed]
//! ```

use crate::grid::PageBuffer;
use crate::search::open_list::OpenList;

/// Bit set when the cell has been expanded.
const CLOSED: u32 = 1;
/// Bit set when the cell's parent has been checked for line of sight and its cost is exact;
/// a lazily generated cell carries an assumed parent and a lower bound until it is popped.
const VERIFIED: u32 = 2;
const GENERATION_SHIFT: u32 = 2;
const MAX_GENERATION: u32 = u32::MAX >> GENERATION_SHIFT;

/// `repr(C)` and without padding, so that it is [`Pod`](bytemuck::Pod): the records live in a
/// [`PageBuffer`], on huge pages when large.
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct Node {
    g: f64,
    parent: u32,
    stamp: u32,
}

/// Reusable memory for one Theta* search at a time; keep one per worker thread.
#[derive(Debug, Default)]
pub struct ThetaScratch {
    generation: u32,
    nodes: PageBuffer<Node>,
    /// The open list, each entry with the `g` it was pushed with: a cell whose `g` has changed
    /// since is a stale duplicate.
    pub(super) open: OpenList<f64>,
}

impl ThetaScratch {
    #[cfg(test)]
    /// Bytes of per-cell memory (the open list comes on top).
    pub const BYTES_PER_CELL: usize = std::mem::size_of::<Node>();

    /// Prepares for a query on a grid of `padded_len` padded cells: grows the records when a
    /// larger map comes along, and zeroes the stamps only when the generation wraps.
    pub(super) fn begin(&mut self, padded_len: usize) {
        if self.nodes.len() < padded_len {
            // Fresh zeroes: stamp 0 is unseen in every generation, as the old records were.
            self.nodes = PageBuffer::zeroed(padded_len);
        }
        if self.generation == MAX_GENERATION {
            self.nodes
                .as_mut_slice()
                .iter_mut()
                .for_each(|n| n.stamp = 0);
            self.generation = 0;
        }
        self.generation += 1;
        self.open.clear();
    }

    /// Bytes held by the records and the open list.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.memory_bytes() + self.open.memory_bytes()
    }

    /// The search's view of the records, and the open list.
    pub(super) fn view(&mut self) -> (Nodes<'_>, &mut OpenList<f64>) {
        let nodes = Nodes {
            generation: self.generation,
            nodes: self.nodes.as_mut_slice(),
        };
        (nodes, &mut self.open)
    }

    /// Makes the next [`begin`](Self::begin) wrap the generation.
    #[cfg(test)]
    pub(super) fn force_wrap(&mut self) {
        self.generation = MAX_GENERATION;
    }
}

/// A search's access to the records of [`ThetaScratch`]: the current generation and the records
/// as a plain slice, taken once so that the loop indexes memory directly (through the
/// [`PageBuffer`] every access would first ask where the records live).
pub(super) struct Nodes<'a> {
    generation: u32,
    nodes: &'a mut [Node],
}

impl Nodes<'_> {
    #[inline(always)]
    pub(super) fn is_seen(&self, cell: usize) -> bool {
        self.nodes[cell].stamp >> GENERATION_SHIFT == self.generation
    }

    #[inline(always)]
    pub(super) fn is_closed(&self, cell: usize) -> bool {
        self.nodes[cell].stamp == self.generation << GENERATION_SHIFT | VERIFIED | CLOSED
    }

    #[inline(always)]
    pub(super) fn is_verified(&self, cell: usize) -> bool {
        self.nodes[cell].stamp & VERIFIED != 0
    }

    /// The cost of a seen cell: exact once verified, a lower bound before.
    #[inline(always)]
    pub(super) fn g(&self, cell: usize) -> f64 {
        self.nodes[cell].g
    }

    #[inline(always)]
    pub(super) fn parent(&self, cell: usize) -> usize {
        self.nodes[cell].parent as usize
    }

    /// Records a (better) cost and parent for an open cell.
    #[inline(always)]
    pub(super) fn reach(&mut self, cell: usize, g: f64, parent: usize, verified: bool) {
        let flag = if verified { VERIFIED } else { 0 };
        self.nodes[cell] = Node {
            g,
            parent: parent as u32,
            stamp: self.generation << GENERATION_SHIFT | flag,
        };
    }

    /// Marks a verified cell as expanded.
    #[inline(always)]
    pub(super) fn close(&mut self, cell: usize) {
        self.nodes[cell].stamp |= CLOSED;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_generation_forgets_every_cell() {
        let mut scratch = ThetaScratch::default();
        scratch.begin(10);
        let (mut nodes, _) = scratch.view();
        nodes.reach(3, 1.0, 2, true);
        nodes.close(3);
        assert!(nodes.is_closed(3) && nodes.is_seen(3) && nodes.is_verified(3));
        nodes.reach(4, 2.0, 3, false);
        assert!(!nodes.is_verified(4) && !nodes.is_closed(4) && nodes.is_seen(4));
        scratch.begin(10);
        let (nodes, _) = scratch.view();
        assert!(!nodes.is_seen(3) && !nodes.is_closed(3));
        // Generation 1 again after the wrap: only zeroed stamps keep generation 1's cells unseen.
        let mut scratch = ThetaScratch::default();
        scratch.begin(10);
        scratch.view().0.reach(3, 1.0, 2, true);
        scratch.force_wrap();
        scratch.begin(10);
        assert!(
            !scratch.view().0.is_seen(3),
            "a wrapped generation clears the stamps"
        );
        assert_eq!(ThetaScratch::BYTES_PER_CELL, 16);
    }
}
