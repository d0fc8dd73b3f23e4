//! The cost-aware A*'s per-cell memory: one 8-byte word a cell, so that checking a neighbour
//! reads one cache line, not two.
//!
//! On a 6000 × 4000 costmap the search touches hundreds of megabytes, and each array a
//! neighbour check reads is a cache miss of its own: a 2-byte stamp array beside an 8-byte `g`
//! array cost two. The search keeps `g` as a whole number of quanta (every weight and estimate
//! is a multiple of the search's `q = 2^-k`, see [`costed`](super::costed)), below `2^53`, which
//! leaves 11 bits of a `u64` for the rest:
//!
//! ```text
//!  63      56 55                                   3 2   0
//! [generation][ value: 53 bits                      ][dir]
//! ```
//!
//! - `generation` (1..=255) is the query that last touched the cell, as in the stamps of
//!   [`Scratch`](super::Scratch); an older one means "unseen". The array is zeroed when it wraps,
//!   once every 255 queries (on a 2000 × 2000 map a 32 MB memset, some milliseconds in 255
//!   searches).
//! - `value` is `OPEN_TOP − g` for an open cell and `CLOSED` (all ones, above every open value)
//!   for a closed one: larger is better, so one unsigned comparison of whole words answers the
//!   neighbour test "seen, and closed or already reached at no more than this `g`" — an unseen
//!   word has an older generation in its top bits and compares lower than any candidate.
//! - `dir` is the direction index (0..8) of the move that reached the cell, kept when it closes:
//!   the path is read back from it.

use crate::grid::PageBuffer;

/// One generation's labels; see the module documentation for the layout. The array is a
/// [`PageBuffer`], on huge pages when large; a search reads and writes it through the
/// [`Labels`] view, which holds the slice.
#[derive(Debug, Default)]
pub(crate) struct CostedLabels {
    generation: u64,
    words: PageBuffer<u64>,
}

/// A search's access to the labels: the current generation and the words as a plain slice, so
/// that the loop indexes memory directly.
pub(crate) struct Labels<'a> {
    generation: u64,
    words: &'a mut [u64],
}

const DIRECTION_BITS: u32 = 3;
const DIRECTION_MASK: u64 = (1 << DIRECTION_BITS) - 1;
const VALUE_BITS: u32 = 53;
const GENERATION_SHIFT: u32 = VALUE_BITS + DIRECTION_BITS;
const MAX_GENERATION: u64 = u64::MAX >> GENERATION_SHIFT;
/// The value of a closed cell.
const CLOSED: u64 = (1 << VALUE_BITS) - 1;
/// The value of an open cell at `g` = 0; an open cell at `g` has `OPEN_TOP − g`.
const OPEN_TOP: u64 = CLOSED - 1;

impl CostedLabels {
    /// Bytes a cell.
    pub const BYTES_PER_CELL: usize = std::mem::size_of::<u64>();

    /// The largest `g`, in quanta, a label holds.
    pub const MAX_G: u64 = OPEN_TOP;

    /// Starts a query on `padded_len` cells: grows the array if needed, then a new generation.
    pub fn begin(&mut self, padded_len: usize) {
        if self.words.len() < padded_len {
            // Fresh zeroes: every word reads as unseen in any generation, as before.
            self.words = PageBuffer::zeroed(padded_len);
        }
        if self.generation == MAX_GENERATION {
            self.words.as_mut_slice().fill(0);
            self.generation = 0;
        }
        self.generation += 1;
    }

    /// The view a search works through.
    pub fn view(&mut self) -> Labels<'_> {
        Labels {
            generation: self.generation,
            words: self.words.as_mut_slice(),
        }
    }

    /// The direction index of the move that reached a seen cell.
    #[inline]
    pub fn direction(&self, cell: usize) -> usize {
        (self.words.as_slice()[cell] & DIRECTION_MASK) as usize
    }

    /// Whether the cell was closed in this generation; `false` past the array.
    pub fn was_closed(&self, cell: usize) -> bool {
        self.words.as_slice().get(cell).is_some_and(|&word| {
            word >> GENERATION_SHIFT == self.generation
                && (word >> DIRECTION_BITS) & CLOSED == CLOSED
        })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.words.memory_bytes()
    }
}

impl Labels<'_> {
    /// The word of an open cell at `g`, direction bits clear: the candidate
    /// [`no_better`](Self::no_better) compares.
    #[inline(always)]
    pub fn open_word(&self, g: u64) -> u64 {
        debug_assert!(g <= CostedLabels::MAX_G);
        self.generation << GENERATION_SHIFT | (OPEN_TOP - g) << DIRECTION_BITS
    }

    /// Whether a cell reached with the [`open_word`](Self::open_word) `candidate` gains
    /// nothing: it is closed, or already open at a `g` no larger.
    #[inline(always)]
    pub fn no_better(&self, cell: usize, candidate: u64) -> bool {
        self.words[cell] >= candidate
    }

    /// Opens `cell` with the [`open_word`](Self::open_word) `word`, reached by `direction`.
    #[inline(always)]
    pub fn open(&mut self, cell: usize, word: u64, direction: usize) {
        debug_assert!(direction as u64 <= DIRECTION_MASK);
        self.words[cell] = word | direction as u64;
    }

    /// For a cell popped off the open list: its `g`, or `None` when it is already closed (the
    /// entry is a stale duplicate).
    #[inline(always)]
    pub fn open_g(&self, cell: usize) -> Option<u64> {
        let value = (self.words[cell] >> DIRECTION_BITS) & CLOSED;
        debug_assert_eq!(self.words[cell] >> GENERATION_SHIFT, self.generation);
        (value != CLOSED).then(|| OPEN_TOP - value)
    }

    /// Marks a seen cell closed, keeping its direction.
    #[inline(always)]
    pub fn close(&mut self, cell: usize) {
        self.words[cell] |= CLOSED << DIRECTION_BITS;
    }

    /// The direction index of the move that reached a seen cell.
    #[cfg(test)]
    pub fn direction(&self, cell: usize) -> usize {
        (self.words[cell] & DIRECTION_MASK) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_comparison_tells_whether_a_neighbour_improves() {
        let mut labels = CostedLabels::default();
        labels.begin(4);
        let mut view = labels.view();
        // Unseen: anything improves.
        assert!(!view.no_better(0, view.open_word(CostedLabels::MAX_G)));
        view.open(0, view.open_word(100), 7);
        assert!(view.no_better(0, view.open_word(100)));
        assert!(view.no_better(0, view.open_word(101)));
        assert!(!view.no_better(0, view.open_word(99)));
        assert_eq!((view.open_g(0), view.direction(0)), (Some(100), 7));
        assert!(!labels.was_closed(0));
        let mut view = labels.view();
        view.close(0);
        assert!(view.no_better(0, view.open_word(0)));
        assert_eq!((view.open_g(0), view.direction(0)), (None, 7));
        // The start: open at g = 0, distinct from closed.
        view.open(1, view.open_word(0), 0);
        assert_eq!(view.open_g(1), Some(0));
        assert_eq!(labels.direction(0), 7);
        assert!(labels.was_closed(0) && !labels.was_closed(1) && !labels.was_closed(9));
        // A new generation forgets everything.
        labels.begin(4);
        assert!(!labels.was_closed(0));
        let view = labels.view();
        assert!(!view.no_better(0, view.open_word(CostedLabels::MAX_G)));
    }

    #[test]
    fn the_array_is_zeroed_when_the_generation_wraps() {
        let mut labels = CostedLabels::default();
        labels.begin(2);
        let mut view = labels.view();
        view.open(0, view.open_word(5), 1);
        view.close(0);
        for _ in 0..MAX_GENERATION {
            labels.begin(2);
        }
        // The generation is 1 again: an unzeroed word would read as closed.
        assert_eq!(labels.generation, 1);
        assert!(!labels.was_closed(0));
        let view = labels.view();
        assert!(!view.no_better(0, view.open_word(CostedLabels::MAX_G)));
    }

    #[test]
    fn a_large_map_gets_its_labels_mapped_and_a_growing_one_starts_unseen() {
        let mut labels = CostedLabels::default();
        labels.begin(10);
        let mut view = labels.view();
        view.open(3, view.open_word(1), 2);
        view.close(3);
        let large = crate::grid::MAPPED_FROM_BYTES / CostedLabels::BYTES_PER_CELL;
        labels.begin(large);
        assert!(labels.words.is_mapped());
        assert!(!labels.was_closed(3));
        let view = labels.view();
        assert!(!view.no_better(3, view.open_word(CostedLabels::MAX_G)));
    }
}
