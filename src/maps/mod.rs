//! The map store: map id → `Arc` of a grid, a cache bounded in bytes.
//!
//! Uploaded maps are evicted least recently used first once the budget is exceeded; maps loaded
//! from `--maps-dir` at start-up are pinned and never evicted. The lock is a std `Mutex` held only
//! for map bookkeeping, never across a search: a plan clones the `Arc` and lets go, so eviction or
//! deletion cannot break a plan in flight, and reading the store never waits on one.

mod preload;

pub use preload::{load_dir, PreloadError};

use crate::grid::Grid;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

/// A stored map: its grid and what the API reports about it.
#[derive(Debug)]
pub struct StoredMap {
    /// The map id: the content id for uploads, the file stem for preloaded maps.
    pub id: String,
    /// The optional name given at upload.
    pub name: Option<String>,
    /// Whether the map is exempt from eviction.
    pub pinned: bool,
    /// The grid, shared with plans in flight.
    pub grid: Arc<Grid>,
    /// How long building the grid's jump table took, when it has one (maps up to
    /// [`JumpTable::MAX_CELLS`](crate::search::JumpTable::MAX_CELLS) cells).
    pub jump_table_build: Option<Duration>,
}

impl StoredMap {
    /// Bytes this map counts against the budget.
    pub fn memory_bytes(&self) -> usize {
        self.grid.memory_bytes() + self.id.len() + self.name.as_ref().map_or(0, String::len)
    }
}

/// Why a map could not be stored.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StoreError {
    /// Even after evicting every unpinned map, the map does not fit the budget.
    #[error("the map needs {needed} bytes but the cache budget leaves {available} bytes")]
    CacheFull {
        /// Bytes the map needs.
        needed: usize,
        /// Bytes that could be made free.
        available: usize,
    },
}

/// Whether an insert added a map or found it already there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inserted {
    /// The map is new.
    Created,
    /// A map with the same id (hence the same grid) was already stored.
    Existing,
}

struct Slot {
    map: Arc<StoredMap>,
    last_used: u64,
}

#[derive(Default)]
struct Inner {
    maps: HashMap<String, Slot>,
    /// Inflated versions of stored maps by (map id, radius); counted in `bytes` and dropped
    /// with their map.
    inflated: HashMap<(String, u32), Arc<Grid>>,
    clock: u64,
    bytes: usize,
}

impl Inner {
    /// Removes a map and its inflated versions, returning whether it was there.
    fn remove(&mut self, id: &str) -> bool {
        let Some(slot) = self.maps.remove(id) else {
            return false;
        };
        self.bytes -= slot.map.memory_bytes();
        let derived: Vec<(String, u32)> = self
            .inflated
            .keys()
            .filter(|(m, _)| m == id)
            .cloned()
            .collect();
        for key in derived {
            if let Some(grid) = self.inflated.remove(&key) {
                self.bytes -= grid.memory_bytes();
            }
        }
        true
    }
}

impl Inner {
    fn touch(&mut self, id: &str) -> Option<Arc<StoredMap>> {
        self.clock += 1;
        let clock = self.clock;
        self.maps.get_mut(id).map(|slot| {
            slot.last_used = clock;
            slot.map.clone()
        })
    }
}

/// The map cache. Cheap to share: wrap it in an `Arc`.
pub struct MapStore {
    budget: usize,
    inner: Mutex<Inner>,
}

impl MapStore {
    /// An empty store that keeps up to `budget` bytes of maps.
    pub fn new(budget: usize) -> Self {
        Self {
            budget,
            inner: Mutex::default(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // Bookkeeping never panics midway, so a poisoned lock still holds consistent data.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The map with this id, marking it recently used.
    pub fn get(&self, id: &str) -> Option<Arc<StoredMap>> {
        self.lock().touch(id)
    }

    /// Stores a grid under its content id (or `id` when given, as for preloaded files).
    ///
    /// Storing a grid whose id is already present keeps the stored one and reports
    /// [`Inserted::Existing`]; that is what makes uploads idempotent.
    ///
    /// A new map gets its jump table here, once, outside the lock (tens of milliseconds for a
    /// 1024 × 1024 map); the table counts against the budget with the grid.
    pub fn insert(
        &self,
        mut grid: Grid,
        id: Option<String>,
        name: Option<String>,
        pinned: bool,
    ) -> Result<(Arc<StoredMap>, Inserted), StoreError> {
        let id = id.unwrap_or_else(|| grid.content_id());
        if let Some(existing) = self.lock().touch(&id) {
            return Ok((existing, Inserted::Existing));
        }
        let jump_table_build = grid.prepare_jump_table();
        if let Some(took) = jump_table_build {
            tracing::info!(map_id = %id, build_ms = took.as_secs_f64() * 1e3, "built jump table");
        }
        let mut inner = self.lock();
        // Another request may have stored the same map meanwhile.
        if let Some(existing) = inner.touch(&id) {
            return Ok((existing, Inserted::Existing));
        }
        let map = Arc::new(StoredMap {
            id: id.clone(),
            name,
            pinned,
            grid: Arc::new(grid),
            jump_table_build,
        });
        let needed = map.memory_bytes();
        if !pinned {
            Self::make_room(&mut inner, self.budget, needed)?;
        }
        inner.bytes += needed;
        inner.clock += 1;
        let last_used = inner.clock;
        inner.maps.insert(
            id,
            Slot {
                map: map.clone(),
                last_used,
            },
        );
        Ok((map, Inserted::Created))
    }

    /// Evicts least recently used unpinned maps until `needed` more bytes fit the budget.
    fn make_room(inner: &mut Inner, budget: usize, needed: usize) -> Result<(), StoreError> {
        let pinned: usize = inner
            .maps
            .values()
            .filter(|s| s.map.pinned)
            .map(|s| s.map.memory_bytes())
            .sum();
        let available = budget.saturating_sub(pinned);
        if needed > available {
            return Err(StoreError::CacheFull { needed, available });
        }
        while inner.bytes + needed > budget {
            let victim = inner
                .maps
                .iter()
                .filter(|(_, s)| !s.map.pinned)
                .min_by_key(|(_, s)| s.last_used)
                .map(|(id, _)| id.clone())
                .expect("unpinned maps remain while over budget");
            inner.remove(&victim);
            tracing::info!(map_id = %victim, "evicted map from cache");
        }
        Ok(())
    }

    /// Removes a map; `false` if there was none. Plans holding its grid finish normally.
    pub fn remove(&self, id: &str) -> bool {
        self.lock().remove(id)
    }

    /// The cached inflation of map `id` by `radius`, if there is one.
    pub fn inflated(&self, id: &str, radius: u32) -> Option<Arc<Grid>> {
        let mut inner = self.lock();
        inner.touch(id)?;
        inner.inflated.get(&(id.to_string(), radius)).cloned()
    }

    /// Caches an inflation of map `id` (computed by the caller, outside the lock). It is kept
    /// only while its map is stored and the budget allows; otherwise it is simply not cached.
    pub fn insert_inflated(&self, id: &str, radius: u32, grid: Arc<Grid>) {
        let mut inner = self.lock();
        if !inner.maps.contains_key(id) || inner.inflated.contains_key(&(id.to_string(), radius)) {
            return;
        }
        if inner.bytes + grid.memory_bytes() > self.budget {
            return;
        }
        inner.bytes += grid.memory_bytes();
        inner.inflated.insert((id.to_string(), radius), grid);
    }

    /// Every stored map, sorted by id.
    pub fn list(&self) -> Vec<Arc<StoredMap>> {
        let mut maps: Vec<_> = self.lock().maps.values().map(|s| s.map.clone()).collect();
        maps.sort_by(|a, b| a.id.cmp(&b.id));
        maps
    }

    /// Number of maps and bytes they use.
    pub fn usage(&self) -> (usize, usize) {
        let inner = self.lock();
        (inner.maps.len(), inner.bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(seed: u32) -> Grid {
        Grid::from_fn(64, 64, move |x, y| (x * 31 + y * 17 + seed) % 5 != 0)
    }

    #[test]
    fn uploads_are_idempotent() {
        let store = MapStore::new(1 << 20);
        let (a, first) = store.insert(grid(1), None, None, false).unwrap();
        let (b, second) = store.insert(grid(1), None, None, false).unwrap();
        assert_eq!((first, second), (Inserted::Created, Inserted::Existing));
        assert_eq!(a.id, b.id);
        assert_eq!(store.usage().0, 1);
    }

    #[test]
    fn evicts_least_recently_used_but_never_pinned() {
        // A stored map counts its jump table too.
        let mut tabled = grid(0);
        tabled.prepare_jump_table().unwrap();
        let one = tabled.memory_bytes() + 16;
        let store = MapStore::new(3 * one);
        let (pinned, _) = store.insert(grid(0), Some("p".into()), None, true).unwrap();
        assert!(pinned.grid.jump_table().is_some() && pinned.jump_table_build.is_some());
        let (a, _) = store.insert(grid(1), None, None, false).unwrap();
        let (b, _) = store.insert(grid(2), None, None, false).unwrap();
        store.get(&a.id); // a is now more recent than b
        let (c, _) = store.insert(grid(3), None, None, false).unwrap();
        assert!(store.get(&b.id).is_none(), "b was least recently used");
        assert!(store.get(&a.id).is_some());
        assert!(store.get(&c.id).is_some());
        assert!(store.get(&pinned.id).is_some());
        // An evicted map's grid stays alive for whoever still holds it.
        assert_eq!(b.grid.width(), 64);
    }

    #[test]
    fn refuses_a_map_larger_than_the_budget() {
        let store = MapStore::new(100);
        assert!(matches!(
            store.insert(grid(0), None, None, false),
            Err(StoreError::CacheFull { .. })
        ));
    }
}
