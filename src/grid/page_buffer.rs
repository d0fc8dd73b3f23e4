//! Large zero-filled arrays of plain cells, on transparent huge pages where the OS offers them.
//!
//! A search on a 6000 × 4000 costmap reads and writes 190 MB of labels (8 bytes a cell) in an
//! order no prefetcher follows: each expansion touches three rows, 48 KB apart, of the labels
//! and of the cost layer. With 4 KiB pages nearly every such access is a TLB miss of its own;
//! with 2 MiB pages the whole label array fits the second-level TLB. Linux gives huge pages to
//! an anonymous mapping only when asked (`/sys/kernel/mm/transparent_hugepage/enabled` is
//! `madvise` on common distributions, and on our benchmark machine), so arrays of at least
//! [`MAPPED_FROM_BYTES`] are their own anonymous mapping advised `MADV_HUGEPAGE`
//! ([`memmap2`]; the crate forbids `unsafe`). Measured on the 6000 × 4000 corner plan
//! (`tests/costed_timing.rs`, CPU time, median of 5): with the machine loaded, 1824 → 1408 ms
//! and 1766 → 1282 ms before and after this buffer; idle, about 1450 → 1190 ms (README,
//! "Costmaps on Nav2's planner benchmark map").
//!
//! Smaller arrays, systems without the advice, and a mapping that fails fall back to an
//! ordinary zeroed `Vec`: the contents are the same, only the speed differs. Either way the
//! memory is zeroed by the OS page by page as it is first touched, so a search that touches a
//! corner of a large map does not pay for the rest.

use bytemuck::Pod;
use std::fmt;

/// Arrays of at least this many bytes are mapped on their own and advised to use huge pages:
/// two huge pages, below which the advice cannot cover a whole one after alignment.
pub const MAPPED_FROM_BYTES: usize = 4 << 20;

/// A fixed-length, zero-initialised array of `T`, huge-page backed when large.
pub struct PageBuffer<T> {
    storage: Storage<T>,
}

enum Storage<T> {
    Heap(Vec<T>),
    Mapped { map: memmap2::MmapMut, len: usize },
}

impl<T: Pod> PageBuffer<T> {
    /// `len` zeroed elements.
    pub fn zeroed(len: usize) -> Self {
        let bytes = len.saturating_mul(std::mem::size_of::<T>());
        if bytes >= MAPPED_FROM_BYTES {
            if let Some(buffer) = Self::mapped(len, bytes) {
                return buffer;
            }
        }
        Self {
            storage: Storage::Heap(bytemuck::zeroed_vec(len)),
        }
    }

    /// The elements of `vec`: kept as they are when small, copied onto huge pages when large
    /// (for arrays built once per map and then read by every search).
    pub fn from_vec(vec: Vec<T>) -> Self {
        let bytes = std::mem::size_of_val(vec.as_slice());
        if bytes >= MAPPED_FROM_BYTES {
            if let Some(mut buffer) = Self::mapped(vec.len(), bytes) {
                buffer.as_mut_slice().copy_from_slice(&vec);
                return buffer;
            }
        }
        Self {
            storage: Storage::Heap(vec),
        }
    }

    /// An anonymous mapping of `bytes` advised to use huge pages, or `None` when the OS
    /// refuses the mapping (the advice itself is best effort).
    fn mapped(len: usize, bytes: usize) -> Option<Self> {
        let mut map = memmap2::MmapMut::map_anon(bytes).ok()?;
        #[cfg(target_os = "linux")]
        let _ = map.advise(memmap2::Advice::HugePage);
        // Page-aligned, so this cannot fail; checked once here rather than at every access.
        bytemuck::try_cast_slice_mut::<u8, T>(&mut map[..]).ok()?;
        Some(Self {
            storage: Storage::Mapped { map, len },
        })
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        match &self.storage {
            Storage::Heap(vec) => vec.len(),
            Storage::Mapped { len, .. } => *len,
        }
    }

    /// Whether the buffer has no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The elements. Hot loops should take the slice once, not index through the buffer.
    #[inline]
    pub fn as_slice(&self) -> &[T] {
        match &self.storage {
            Storage::Heap(vec) => vec,
            Storage::Mapped { map, .. } => bytemuck::cast_slice(&map[..]),
        }
    }

    /// The elements, writable.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        match &mut self.storage {
            Storage::Heap(vec) => vec,
            Storage::Mapped { map, .. } => bytemuck::cast_slice_mut(&mut map[..]),
        }
    }

    /// Bytes held (the whole mapping, of which the OS commits only the pages touched).
    pub fn memory_bytes(&self) -> usize {
        match &self.storage {
            Storage::Heap(vec) => vec.capacity() * std::mem::size_of::<T>(),
            Storage::Mapped { map, .. } => map.len(),
        }
    }

    /// Whether the array is its own huge-page-advised mapping (for tests and figures).
    pub fn is_mapped(&self) -> bool {
        matches!(self.storage, Storage::Mapped { .. })
    }
}

impl<T> Default for PageBuffer<T> {
    fn default() -> Self {
        Self {
            storage: Storage::Heap(Vec::new()),
        }
    }
}

impl<T: Pod> Clone for PageBuffer<T> {
    fn clone(&self) -> Self {
        let mut copy = Self::zeroed(self.len());
        copy.as_mut_slice().copy_from_slice(self.as_slice());
        copy
    }
}

impl<T: Pod + PartialEq> PartialEq for PageBuffer<T> {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl<T: Pod + Eq> Eq for PageBuffer<T> {}

impl<T: Pod> fmt::Debug for PageBuffer<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PageBuffer")
            .field("len", &self.len())
            .field("mapped", &self.is_mapped())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_arrays_live_on_the_heap_and_large_ones_are_mapped_zeroed() {
        let small = PageBuffer::<u64>::zeroed(1000);
        assert!(!small.is_mapped());
        assert_eq!(small.len(), 1000);
        assert!(small.as_slice().iter().all(|&w| w == 0));

        let len = MAPPED_FROM_BYTES / 8 + 3;
        let mut large = PageBuffer::<u64>::zeroed(len);
        assert!(
            large.is_mapped(),
            "an anonymous mapping is refused on this system"
        );
        assert_eq!(large.as_slice().len(), len);
        assert!(large.as_slice().iter().all(|&w| w == 0));
        large.as_mut_slice()[len - 1] = 7;
        let copy = large.clone();
        assert_eq!(copy.as_slice()[len - 1], 7);
        assert_eq!(copy, large);
        assert!(large.memory_bytes() >= len * 8);
        let vec: Vec<u64> = (0..len as u64).collect();
        let moved = PageBuffer::from_vec(vec.clone());
        assert!(moved.is_mapped());
        assert_eq!(moved.as_slice(), vec.as_slice());
        assert!(!PageBuffer::from_vec(vec![1u8, 2]).is_mapped());
    }

    #[test]
    fn the_empty_buffer_is_the_default() {
        let empty = PageBuffer::<u8>::default();
        assert!(empty.is_empty() && empty.as_slice().is_empty());
        assert_eq!(empty.memory_bytes(), 0);
    }
}
