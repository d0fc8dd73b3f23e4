//! Theta*'s open list: a 4-ary heap of [`Open`] entries.
//!
//! Theta*'s keys are not monotone (a lazily generated cell's `f` may be below the `f` of the
//! cell that generated it), so the radix heap the other planners use does not apply; a heap
//! does. Four children a node instead of two halves the levels a pop descends, and the four
//! sit side by side in memory (96 bytes), so a pop on a large open list touches about half as
//! many cache lines as `std`'s binary heap, whose pops were a fifth of the search's time on the
//! costmaps bench. [`Open`]'s order is total (`f`, then `g`, then the cell), so every correct
//! heap pops the same sequence: swapping the heap cannot change a path.

use super::scratch::Open;

/// Children per node.
const ARITY: usize = 4;

/// A max-heap of [`Open`] under its `Ord` ("greater" pops first).
#[derive(Debug, Default)]
pub(super) struct OpenHeap {
    items: Vec<Open>,
}

impl OpenHeap {
    /// Empties the heap, keeping its memory.
    pub fn clear(&mut self) {
        self.items.clear();
    }

    /// Entries the heap can hold without allocating.
    pub fn capacity(&self) -> usize {
        self.items.capacity()
    }

    /// Adds an entry: O(log₄ n).
    #[inline]
    pub fn push(&mut self, item: Open) {
        let mut hole = self.items.len();
        self.items.push(item);
        while hole > 0 {
            let parent = (hole - 1) / ARITY;
            if item <= self.items[parent] {
                break;
            }
            self.items[hole] = self.items[parent];
            hole = parent;
        }
        self.items[hole] = item;
    }

    /// Removes and returns the greatest entry: O(4 log₄ n).
    #[inline]
    pub fn pop(&mut self) -> Option<Open> {
        let last = self.items.pop()?;
        let Some(&top) = self.items.first() else {
            return Some(last);
        };
        let len = self.items.len();
        let mut hole = 0;
        loop {
            let first = ARITY * hole + 1;
            if first >= len {
                break;
            }
            let mut best = first;
            for child in first + 1..(first + ARITY).min(len) {
                if self.items[child] > self.items[best] {
                    best = child;
                }
            }
            if self.items[best] <= last {
                break;
            }
            self.items[hole] = self.items[best];
            hole = best;
        }
        self.items[hole] = last;
        Some(top)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::theta_star::tests::Rng;
    use std::collections::BinaryHeap;

    #[test]
    fn pops_what_a_binary_heap_pops() {
        let mut rng = Rng(21);
        let mut ours = OpenHeap::default();
        let mut reference = BinaryHeap::new();
        for round in 0..200 {
            ours.clear();
            reference.clear();
            for _ in 0..rng.below(400) {
                // Few distinct keys, so that ties in f and in g are common.
                let item = Open {
                    f: f64::from(rng.below(20)),
                    g: f64::from(rng.below(5)) * 0.5,
                    cell: rng.below(50),
                };
                ours.push(item);
                reference.push(item);
                if rng.below(3) == 0 {
                    let (a, b) = (ours.pop(), reference.pop());
                    assert_eq!(a.map(|o| o.cell), b.map(|o| o.cell), "round {round}");
                }
            }
            while let Some(expected) = reference.pop() {
                let got = ours.pop().expect("as many entries");
                assert_eq!(
                    (got.f, got.g, got.cell),
                    (expected.f, expected.g, expected.cell)
                );
            }
            assert!(ours.pop().is_none());
        }
    }
}
