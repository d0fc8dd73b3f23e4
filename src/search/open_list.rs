//! The open list: a radix heap keyed on the bits of `f`.
//!
//! A* with a consistent heuristic pops `f` values in non-decreasing order, and a non-negative
//! `f64` orders exactly like its bit pattern read as a `u64`. That is all a radix heap (Ahuja,
//! Mehlhorn, Orlin & Tarjan 1990) needs: bucket `i` holds the keys that first differ from the
//! last popped key at bit `i − 1`, so a push is an append to a vector and a pop scans 65 bucket
//! lengths, redistributing one bucket into lower ones now and then. Each entry moves down at
//! most 64 times, and on grids — where `f` values cluster tightly — only a few. Pushes append to
//! short vectors instead of sifting through a large binary heap, so the open list stops being
//! the cache-miss hot spot that it is in a heap-based A*.
//!
//! Bucket 0 holds keys equal to the last popped one and is used as a stack, so among equal `f`
//! the newest node — the one that went furthest — is expanded first: the usual "prefer larger g"
//! tie-break, for free. Under the octile heuristic every move inside the cone toward the goal keeps
//! `f` unchanged, and costs are exact (see [`Cost`](super::Cost)), so those ties are real.
//!
//! A cell whose cost improves is pushed again rather than updated in place; the stale entry is
//! skipped when it surfaces because its cell is already closed.
//!
//! A key smaller than the last popped one is raised to it. That never happens with the
//! consistent heuristics (exact costs guarantee it); it can with an inconsistent one (Manhattan on
//! eight neighbours), which is not optimal anyway, or by one rounding step with Euclidean.

/// One open-list entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry {
    /// Estimated total cost through the cell.
    pub f: f64,
    /// Padded cell index.
    pub cell: u32,
}

/// A reusable monotone priority queue on `f`.
#[derive(Debug)]
pub(crate) struct OpenList {
    last: u64,
    buckets: [Vec<(u64, u32)>; 65],
}

impl Default for OpenList {
    fn default() -> Self {
        Self {
            last: 0,
            buckets: std::array::from_fn(|_| Vec::new()),
        }
    }
}

#[inline(always)]
fn bucket_of(key: u64, last: u64) -> usize {
    (64 - (key ^ last).leading_zeros()) as usize
}

impl OpenList {
    /// Empties the list, keeping its capacity.
    pub fn clear(&mut self) {
        for bucket in &mut self.buckets {
            bucket.clear();
        }
        self.last = 0;
    }

    /// Adds a cell with total estimate `f` (non-negative).
    #[inline(always)]
    pub fn push(&mut self, f: f64, cell: u32) {
        debug_assert!(f >= 0.0);
        let key = f.to_bits().max(self.last);
        self.buckets[bucket_of(key, self.last)].push((key, cell));
    }

    /// Removes an entry with the smallest `f` (the newest among equals).
    #[inline(always)]
    pub fn pop(&mut self) -> Option<Entry> {
        if self.buckets[0].is_empty() {
            let i = self.buckets.iter().position(|b| !b.is_empty())?;
            let (lower, upper) = self.buckets.split_at_mut(i);
            let source = &mut upper[0];
            let min = source.iter().map(|&(key, _)| key).min().unwrap();
            // Every key of bucket i differs from `min` below bit i - 1, so each lands lower.
            for (key, cell) in source.drain(..) {
                lower[bucket_of(key, min)].push((key, cell));
            }
            self.last = min;
        }
        let (key, cell) = self.buckets[0].pop()?;
        Some(Entry {
            f: f64::from_bits(key),
            cell,
        })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.buckets.iter().map(|b| b.capacity() * 16).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_smallest_f_newest_first() {
        let mut open = OpenList::default();
        for (f, cell) in [(5.0, 1), (3.0, 2), (3.0, 3), (4.0, 4)] {
            open.push(f, cell);
        }
        let order: Vec<u32> = std::iter::from_fn(|| open.pop()).map(|e| e.cell).collect();
        assert_eq!(order, vec![3, 2, 4, 1]);
        assert!(open.pop().is_none());
    }

    #[test]
    fn behaves_as_a_priority_queue() {
        let mut open = OpenList::default();
        let mut seed = 7u64;
        let mut reference = Vec::new();
        let mut floor = 0.0f64;
        for cell in 0..500u32 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Monotone use: never below the last popped value.
            let f = floor + (seed >> 40) as f64 / 1000.0;
            open.push(f, cell);
            reference.push((f, cell));
            if cell % 3 == 0 {
                reference.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
                let expected = reference.pop().unwrap();
                let got = open.pop().unwrap();
                assert_eq!((got.f, got.cell), expected);
                floor = got.f;
            }
        }
    }
}
