//! The open list: a radix heap keyed on the bits of `f`.
//!
//! A* with a consistent heuristic pops `f` values in non-decreasing order, and a non-negative
//! `f64` orders exactly like its bit pattern read as a `u64`. That is all a radix heap (Ahuja,
//! Mehlhorn, Orlin & Tarjan 1990) needs. This one reads keys in hexadecimal digits: a key that
//! first differs from the last popped key in digit `d` (from the bottom) goes to the bucket of
//! that digit position and of its own value there, so a push is an append to a vector and a pop
//! takes the lowest non-empty bucket of 257, redistributing it into lower ones now and then.
//! Buckets in index order hold ever larger keys, and redistributing one moves each of its
//! entries to a lower digit position, so an entry moves at most 16 times, and on grids — where
//! `f` values cluster tightly — once or twice. Pushes append to short vectors instead of
//! sifting through a large binary heap, so the open list stops being the cache-miss hot spot
//! that it is in a heap-based A*.
//!
//! Why digits rather than bits (the textbook radix heap has one bucket per bit): an entry moves
//! once per bucket it passes through, and with one bucket per bit it passes through up to one
//! per bit of its distance from the last popped key. The cost-aware search counts `f` in
//! quanta of 2⁻²⁶ on a 24 M cell map, so those distances span some thirty bits: on the
//! 6000 × 4000 warehouse, corner to corner, the bit buckets moved each entry 4.7 times, and
//! moving them was two fifths of the search (`tests/costed_timing.rs`, perf). Digit buckets
//! move each entry 2.0 times there, and the plan went from 1.35–1.43 s to 1.10–1.11 s (same
//! expansions and objective, idle machine).
//!
//! Bucket 0 holds keys equal to the last popped one and is used as a stack, so among equal `f`
//! the newest node — the one that went furthest — is expanded first: the usual "prefer larger g"
//! tie-break, for free. Under the octile heuristic every move inside the cone toward the goal keeps
//! `f` unchanged, and costs are exact (see [`Cost`](super::Cost)), so those ties are real. The
//! pop order is the same as a bit-bucket radix heap's, ties included: at any moment a key's
//! bucket is a function of the key and the last popped key alone, so entries of equal keys
//! always share a bucket, in the order they were pushed.
//!
//! A cell whose cost improves is pushed again rather than updated in place; the stale entry is
//! skipped when it surfaces because its cell is already closed.
//!
//! Memory: the buckets share one pool of fixed-size chunks instead of owning a vector each. With
//! a vector per bucket every bucket keeps the capacity of its fullest moment, and since entries
//! migrate from bucket to bucket as they are redistributed, the sum of those capacities measured
//! 10–20 times the most entries ever live at once (16 MB against 0.9 MB on `Boston_0_1024`). A
//! chunk pool holds at most the live entries plus one partly filled chunk per bucket, which is
//! what keeps a worker's whole search memory within 12 bytes per cell (see `tests/memory.rs`).
//! Each entry takes 16 bytes (the key and the cell side by side, so a push writes one cache
//! line); Theta*'s carry its `g` besides, 24 bytes.
//!
//! A key smaller than the last popped one is raised to it. That never happens with the
//! consistent heuristics (exact costs guarantee it); it can with an inconsistent one (Manhattan on
//! eight neighbours), which is not optimal anyway, or by one rounding step with Euclidean. Lazy
//! Theta*, whose keys are not monotone, relies on it (see `theta_star`).

/// One open-list entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry<P = ()> {
    /// Estimated total cost through the cell.
    pub f: f64,
    /// Padded cell index.
    pub cell: u32,
    /// What the search pushed with the cell (Theta* its `g`, to tell stale entries apart).
    pub payload: P,
}

/// Entries per chunk: small, so that the one partly filled chunk each bucket may hold costs
/// little on small maps, and large enough that taking a new chunk is rare.
const CHUNK: usize = 64;
/// Bits per digit of a key.
const DIGIT_BITS: u32 = 4;
/// Values a digit takes.
const DIGIT_VALUES: usize = 1 << DIGIT_BITS;
/// Buckets: one for keys equal to the last popped key, then one per digit position of a `u64`
/// and value of that digit, in the order of the keys they hold.
const BUCKETS: usize = 1 + (u64::BITS / DIGIT_BITS) as usize * DIGIT_VALUES;
/// Words of the occupancy bitmap.
const WORDS: usize = BUCKETS.div_ceil(64);
/// No chunk.
const NONE: u32 = u32::MAX;

/// The top chunk of a bucket and how many entries it holds.
#[derive(Debug, Clone, Copy)]
struct Top {
    chunk: u32,
    len: u32,
}

impl Top {
    /// An empty bucket: no chunk, counted as full so that the next push takes one.
    const EMPTY: Top = Top {
        chunk: NONE,
        len: CHUNK as u32,
    };
}

/// A reusable monotone priority queue on `f`.
///
/// Bucket `b` is a stack of chunks: `top[b].chunk` is its top chunk, filled to `top[b].len`
/// entries (possibly none), and every chunk below it is full. An empty bucket has no chunk and counts as full,
/// so a push tests one number. Chunk `c` owns slots `c * CHUNK ..` of `entries`; `next[c]`
/// links it to the chunk below, or, for a free chunk, to the next free one.
#[derive(Debug)]
pub(crate) struct OpenList<P = ()> {
    last: u64,
    /// Bit `b % 64` of word `b / 64` set when bucket `b` holds entries.
    occupied: [u64; WORDS],
    top: [Top; BUCKETS],
    entries: Vec<(u64, u32, P)>,
    next: Vec<u32>,
    free: u32,
}

impl<P> Default for OpenList<P> {
    fn default() -> Self {
        Self {
            last: 0,
            occupied: [0; WORDS],
            top: [Top::EMPTY; BUCKETS],
            entries: Vec::new(),
            next: Vec::new(),
            free: NONE,
        }
    }
}

/// The bucket of `key` (at least `last`): 0 when equal, else that of the highest digit in which
/// the two differ and of `key`'s value there. A larger bucket holds only larger keys: above that
/// digit all of them agree with `last`, and there a larger position or value means a larger key.
#[inline(always)]
fn bucket_of(key: u64, last: u64) -> usize {
    let differ = key ^ last;
    if differ == 0 {
        return 0;
    }
    let position = (u64::BITS - 1 - differ.leading_zeros()) / DIGIT_BITS;
    let digit = (key >> (position * DIGIT_BITS)) as usize & (DIGIT_VALUES - 1);
    1 + position as usize * DIGIT_VALUES + digit
}

impl<P: Copy + Default> OpenList<P> {
    /// Empties the list, keeping its memory: every chunk goes back to the free list.
    pub fn clear(&mut self) {
        let chunks = self.next.len() as u32;
        for c in 0..chunks {
            self.next[c as usize] = if c + 1 < chunks { c + 1 } else { NONE };
        }
        self.free = if chunks > 0 { 0 } else { NONE };
        self.top = [Top::EMPTY; BUCKETS];
        self.occupied = [0; WORDS];
        self.last = 0;
    }

    /// Adds a cell with total estimate `f` (non-negative).
    #[inline(always)]
    pub fn push(&mut self, f: f64, cell: u32) {
        self.push_with(f, cell, P::default());
    }

    /// [`push`](Self::push) with a payload that [`pop`](Self::pop) hands back.
    #[inline(always)]
    pub fn push_with(&mut self, f: f64, cell: u32, payload: P) {
        debug_assert!(f >= 0.0);
        let key = f.to_bits().max(self.last);
        self.push_to(bucket_of(key, self.last), key, cell, payload);
    }

    /// Adds a cell with an integer key: the cost-aware A* keys on `f` counted in quanta, which
    /// orders as the `f64` values would. One search uses one kind of key only.
    #[inline(always)]
    pub fn push_key(&mut self, key: u64, cell: u32) {
        let key = key.max(self.last);
        self.push_to(bucket_of(key, self.last), key, cell, P::default());
    }

    #[inline(always)]
    fn push_to(&mut self, bucket: usize, key: u64, cell: u32, payload: P) {
        if self.top[bucket].len == CHUNK as u32 {
            let chunk = self.take_chunk();
            self.next[chunk as usize] = self.top[bucket].chunk;
            self.top[bucket] = Top { chunk, len: 0 };
        }
        if self.top[bucket].len == 0 {
            // The bucket may have been empty.
            self.occupied[bucket / 64] |= 1 << (bucket % 64);
        }
        let top = &mut self.top[bucket];
        self.entries[top.chunk as usize * CHUNK + top.len as usize] = (key, cell, payload);
        top.len += 1;
    }

    /// A chunk from the free list, or a new one. The pool grows by half its size at a time, so
    /// at most a third of it is slack.
    #[inline(always)]
    fn take_chunk(&mut self) -> u32 {
        if self.free == NONE {
            self.grow();
        }
        let chunk = self.free;
        self.free = self.next[chunk as usize];
        chunk
    }

    #[cold]
    fn grow(&mut self) {
        let chunks = self.next.len();
        let more = (chunks / 2).max(4);
        self.entries.reserve_exact(more * CHUNK);
        self.next.reserve_exact(more);
        self.entries
            .resize((chunks + more) * CHUNK, (0, 0, P::default()));
        for c in chunks..chunks + more {
            self.next.push(if c + 1 < chunks + more {
                c as u32 + 1
            } else {
                NONE
            });
        }
        self.free = chunks as u32;
    }

    /// Removes the top entry of a non-empty bucket.
    ///
    /// A top chunk that empties stays in place until the bucket needs the chunk below, so a
    /// bucket that is pushed and popped in turn at a chunk boundary does not take and return a
    /// chunk on every step.
    #[inline(always)]
    fn pop_from(&mut self, bucket: usize) -> (u64, u32, P) {
        let top = &mut self.top[bucket];
        if top.len == 0 {
            // Release the empty top chunk and expose the full one below.
            let empty = top.chunk;
            *top = Top {
                chunk: self.next[empty as usize],
                len: CHUNK as u32,
            };
            self.next[empty as usize] = self.free;
            self.free = empty;
        }
        let top = &mut self.top[bucket];
        top.len -= 1;
        let entry = self.entries[top.chunk as usize * CHUNK + top.len as usize];
        if top.len == 0 && self.next[top.chunk as usize] == NONE {
            self.occupied[bucket / 64] &= !(1 << (bucket % 64));
        }
        entry
    }

    /// Removes an entry with the smallest `f` (the newest among equals).
    #[inline(always)]
    pub fn pop(&mut self) -> Option<Entry<P>> {
        if self.occupied[0] & 1 == 0 {
            let (word, bits) = self.occupied.iter().enumerate().find(|(_, &w)| w != 0)?;
            self.redistribute(word * 64 + bits.trailing_zeros() as usize);
        }
        let (key, cell, payload) = self.pop_from(0);
        Some(Entry {
            f: f64::from_bits(key),
            cell,
            payload,
        })
    }

    /// Empties bucket `i`, its smallest key becoming the last popped one: every other key of
    /// the bucket differs from it only below the bucket's digit, so each lands in a lower
    /// bucket (all of them empty, `i` being the lowest non-empty one). Entries are
    /// moved oldest first, so each lower bucket's stack keeps the newest on top.
    ///
    /// A bucket whose keys are all equal — every bucket of the lowest digit holds one key —
    /// becomes bucket 0 as it stands, without moving an entry: that final move was a quarter of
    /// all moves on the warehouse benchmark (2.66 moves an entry without this, 2.02 with it).
    #[cold]
    fn redistribute(&mut self, i: usize) {
        let newest = self.top[i].chunk;
        let newest_len = self.top[i].len as usize;
        let len_of = |chunk: u32| if chunk == newest { newest_len } else { CHUNK };
        let (mut min, mut max) = (u64::MAX, 0);
        if i <= DIGIT_VALUES {
            let key = self.entries[newest as usize * CHUNK].0;
            (min, max) = (key, key);
        } else {
            let mut chunk = newest;
            while chunk != NONE {
                let base = chunk as usize * CHUNK;
                for &(key, _, _) in &self.entries[base..base + len_of(chunk)] {
                    (min, max) = (min.min(key), max.max(key));
                }
                chunk = self.next[chunk as usize];
            }
        }
        self.last = min;
        self.occupied[i / 64] &= !(1 << (i % 64));
        if min == max {
            // Bucket 0 is empty, but may keep a drained chunk (see `pop_from`): free it.
            let drained = self.top[0].chunk;
            if drained != NONE {
                debug_assert!(self.top[0].len == 0 && self.next[drained as usize] == NONE);
                self.next[drained as usize] = self.free;
                self.free = drained;
            }
            self.top[0] = self.top[i];
            self.top[i] = Top::EMPTY;
            self.occupied[0] |= 1;
            return;
        }
        self.top[i] = Top::EMPTY;
        // Reverse the chain, so it runs from the oldest (full) chunk to the newest.
        let (mut chunk, mut reversed) = (newest, NONE);
        while chunk != NONE {
            let below = self.next[chunk as usize];
            self.next[chunk as usize] = reversed;
            reversed = chunk;
            chunk = below;
        }
        let mut chunk = reversed;
        while chunk != NONE {
            let base = chunk as usize * CHUNK;
            for slot in base..base + len_of(chunk) {
                let (key, cell, payload) = self.entries[slot];
                self.push_to(bucket_of(key, min), key, cell, payload);
            }
            // Read to the end: only now may the chunk be reused.
            let after = self.next[chunk as usize];
            self.next[chunk as usize] = self.free;
            self.free = chunk;
            chunk = after;
        }
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.entries.capacity() * std::mem::size_of::<(u64, u32, P)>()
            + self.next.capacity() * std::mem::size_of::<u32>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_smallest_f_newest_first() {
        let mut open = OpenList::<()>::default();
        for (f, cell) in [(5.0, 1), (3.0, 2), (3.0, 3), (4.0, 4)] {
            open.push(f, cell);
        }
        let order: Vec<u32> = std::iter::from_fn(|| open.pop()).map(|e| e.cell).collect();
        assert_eq!(order, vec![3, 2, 4, 1]);
        assert!(open.pop().is_none());
    }

    /// Keys over the whole `u64` range and in tight clusters, with many equal ones: pops must
    /// come out smallest first and, among equal keys, newest first, as a sorted reference says.
    #[test]
    fn pops_integer_keys_in_order_newest_first_among_equals() {
        let mut seed = 11u64;
        let mut random = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            seed >> 11
        };
        for spread in [0u32, 3, 17, 40, 52] {
            let mut open = OpenList::<()>::default();
            // (key, push order), popped as the largest under (Reverse(key), order).
            let mut reference: Vec<(u64, u32)> = Vec::new();
            let mut floor = 0u64;
            for cell in 0..4000u32 {
                let offset = random() & ((1u64 << spread) - 1).max(1);
                // A third of the pushes repeat a key already in the list.
                let key = match reference.get(random() as usize % (reference.len() + 1)) {
                    Some(&(key, _)) if random() % 3 == 0 => key,
                    _ => floor + offset,
                };
                open.push_key(key, cell);
                reference.push((key, cell));
                if random() % 2 == 0 {
                    reference.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
                    let expected = reference.pop().unwrap();
                    let got = open.pop().unwrap();
                    assert_eq!((got.f.to_bits(), got.cell), expected, "spread {spread}");
                    floor = expected.0;
                }
            }
            reference.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
            while let Some(expected) = reference.pop() {
                let got = open.pop().unwrap();
                assert_eq!((got.f.to_bits(), got.cell), expected, "spread {spread}");
            }
            assert!(open.pop().is_none());
        }
    }

    #[test]
    fn each_entry_comes_back_with_its_payload() {
        let mut open = OpenList::<f64>::default();
        for (f, cell, g) in [(5.0, 1, 0.5), (3.0, 2, 1.5), (3.0, 3, 2.5), (4.0, 1, 3.5)] {
            open.push_with(f, cell, g);
        }
        let popped: Vec<(u32, f64)> =
            std::iter::from_fn(|| open.pop().map(|e| (e.cell, e.payload))).collect();
        assert_eq!(popped, [(3, 2.5), (2, 1.5), (1, 3.5), (1, 0.5)]);
    }

    #[test]
    fn behaves_as_a_priority_queue() {
        let mut open = OpenList::<()>::default();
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
