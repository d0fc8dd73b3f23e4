//! The map store: map id → `Arc` of a prepared map, a cache bounded in bytes.
//!
//! Uploaded maps are evicted least recently used first once the budget is exceeded; maps loaded
//! from `--maps-dir` at start-up are pinned and never evicted. The store also owns the cache of
//! [`Variant`]s (inflated copies): derived data, counted in the same budget and evicted like
//! uploads — even those of pinned maps, since they can always be rebuilt.
//!
//! A map's `theta_star` field (eight bytes a cell, built by its first `theta_star` query) is
//! counted once it exists: the store installs an [`Admission`] on every map and variant it
//! holds, and the field is built only when room can be made for it among the variants, as a
//! variant's own room is made (see [`Inner::admit_cones`]).
//!
//! With `--data-dir` the store also holds the [`DataDir`] that keeps uploads across restarts
//! (`durable.rs`); the cache itself never touches the disk.
//!
//! The lock is a std `Mutex` held only for bookkeeping, never across a search or a build: a
//! plan clones the `Arc` and lets go, so eviction or deletion cannot break a plan in flight, and
//! reading the store never waits on one.

mod bundle_file;
mod durable;
mod format;
mod preload;
mod variant;

pub use bundle_file::{load_nav2_file, BundleFileError};
pub use durable::{
    decode_record, persist_upload, read_through, record_files, reload, remove_durably, DataDir,
    Loaded, StorageError,
};
pub use format::MapFormat;
pub use preload::{load_dir, PreloadError};
pub use variant::{CostVariant, Mask, PendingVariant, Resolved, Variant};

use crate::grid::MapData;
use crate::search::{Admission, JumpTable, PreparedMap};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock, Weak};

/// A stored map: its prepared grid and what the API reports about it.
#[derive(Debug)]
pub struct StoredMap {
    /// The map id: the content id for uploads, the file stem for preloaded maps.
    pub id: String,
    /// The optional name given at upload.
    pub name: Option<String>,
    /// Whether the map is exempt from eviction.
    pub pinned: bool,
    /// The format of the upload (or file) that created it.
    pub format: MapFormat,
    /// The grid with its jump table (for maps within
    /// [`JumpTable::MAX_CELLS`](crate::search::JumpTable::MAX_CELLS) cells and
    /// [`JumpTable::MAX_PADDED_CELLS`](crate::search::JumpTable::MAX_PADDED_CELLS) with their
    /// border), shared with plans in flight.
    pub prepared: Arc<PreparedMap>,
}

impl StoredMap {
    /// Bytes this map holds now (its `theta_star` field once built): what it counts against
    /// the budget once the field is admitted.
    pub fn memory_bytes(&self) -> usize {
        self.prepared.memory_bytes() + self.id.len() + self.name.as_ref().map_or(0, String::len)
    }
}

/// Why a map could not be stored.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StoreError {
    /// Even after evicting every unpinned map and every variant, the map does not fit.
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

/// What [`MapStore::remove`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Removal {
    /// The map and its variants are gone.
    Removed,
    /// No map has that id.
    NotFound,
    /// The map is pinned (preloaded) and stays.
    Pinned,
}

struct Slot {
    map: Arc<StoredMap>,
    last_used: u64,
    /// Bytes this map adds to [`Inner::bytes`]: its size when stored, plus its `theta_star`
    /// field once admitted. Subtracted as counted, so that a map that grew cannot skew the sum.
    counted: usize,
}

struct VariantSlot {
    map: Arc<PreparedMap>,
    last_used: u64,
    /// As [`Slot::counted`].
    counted: usize,
}

/// Which entry an [`Admission`] is for.
#[derive(Clone)]
enum Entry {
    Map(String),
    Variant(String, Variant),
}

/// What may be evicted to make room.
enum Victim {
    Map(String),
    Variant(String, Variant),
}

#[derive(Default)]
struct Inner {
    maps: HashMap<String, Slot>,
    /// Derived maps by (map id, variant); dropped with their map.
    variants: HashMap<(String, Variant), VariantSlot>,
    clock: u64,
    /// Bytes of every map and variant held.
    bytes: usize,
    /// Bytes of the pinned maps alone: what eviction can never free.
    pinned_bytes: usize,
}

impl Inner {
    fn tick(&mut self) -> u64 {
        self.clock += 1;
        self.clock
    }

    fn touch(&mut self, id: &str) -> Option<Arc<StoredMap>> {
        let clock = self.tick();
        self.maps.get_mut(id).map(|slot| {
            slot.last_used = clock;
            slot.map.clone()
        })
    }

    fn touch_variant(&mut self, id: &str, variant: &Variant) -> Option<Arc<PreparedMap>> {
        let clock = self.tick();
        // The key is owned; building it costs one short allocation on a cache hit.
        let slot = self.variants.get_mut(&(id.to_string(), variant.clone()))?;
        slot.last_used = clock;
        Some(slot.map.clone())
    }

    /// Removes a map and its variants, returning whether it was there.
    fn remove(&mut self, id: &str) -> bool {
        let Some(slot) = self.maps.remove(id) else {
            return false;
        };
        self.bytes -= slot.counted;
        if slot.map.pinned {
            self.pinned_bytes -= slot.counted;
        }
        let mut freed = 0;
        self.variants.retain(|(map, _), v| {
            let keep = map != id;
            if !keep {
                freed += v.counted;
            }
            keep
        });
        self.bytes -= freed;
        true
    }

    /// The least recently used variant, or unpinned map when `maps` allows.
    fn least_recently_used(&self, maps: bool) -> Option<Victim> {
        let map = self
            .maps
            .iter()
            .filter(|(_, s)| maps && !s.map.pinned)
            .min_by_key(|(_, s)| s.last_used)
            .map(|(id, s)| (s.last_used, Victim::Map(id.clone())));
        let variant = self
            .variants
            .iter()
            .min_by_key(|(_, s)| s.last_used)
            .map(|((id, v), s)| (s.last_used, Victim::Variant(id.clone(), v.clone())));
        match (map, variant) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a.1 } else { b.1 }),
            (a, b) => a.or(b).map(|(_, victim)| victim),
        }
    }

    /// Evicts least recently used variants — and unpinned maps too when `maps` is set —
    /// until `needed` more bytes fit `budget`.
    ///
    /// A map makes room with `maps` set: variants are derived data, evicted first come first.
    /// A variant makes room among the other variants only, so caching an inflated copy can
    /// never push a client's upload (or its own map) out of the cache.
    fn make_room(&mut self, budget: usize, needed: usize, maps: bool) -> Result<(), StoreError> {
        let unevictable = if maps {
            self.pinned_bytes
        } else {
            self.maps.values().map(|s| s.counted).sum()
        };
        let available = budget.saturating_sub(unevictable);
        if needed > available {
            return Err(StoreError::CacheFull { needed, available });
        }
        while self.bytes + needed > budget {
            match self.least_recently_used(maps) {
                Some(Victim::Map(id)) => {
                    self.remove(&id);
                    tracing::info!(map_id = %id, "evicted map from cache");
                }
                Some(Victim::Variant(id, variant)) => {
                    if let Some(slot) = self.variants.remove(&(id.clone(), variant.clone())) {
                        self.bytes -= slot.counted;
                    }
                    tracing::info!(map_id = %id, inflate = variant.inflate, "evicted map variant from cache");
                }
                // Only what may not be evicted is left, and it leaves room for `needed`
                // (checked above), so this is unreachable; refusing is still the safe answer.
                None => return Err(StoreError::CacheFull { needed, available }),
            }
        }
        Ok(())
    }

    /// Whether `entry`, still holding the map whose `theta_star` field has the key
    /// `cones_key`, may grow by the field's `bytes`: yes when room can be made among the
    /// variants (never by evicting a map), as for a new variant; the entry then counts them.
    ///
    /// The entry is taken out while room is made, so that a variant cannot evict itself for
    /// its own field. A refused field is not built (the query walks cell by cell) and is asked
    /// for again by the next `theta_star` query on the map.
    fn admit_cones(
        &mut self,
        budget: usize,
        entry: &Entry,
        cones_key: usize,
        bytes: usize,
    ) -> bool {
        let admitted = match entry {
            Entry::Map(id) => {
                let Some(mut slot) = self.maps.remove(id) else {
                    return false;
                };
                let admitted = slot.map.prepared.cones_key() == cones_key
                    && self.grow(budget, &mut slot.counted, slot.map.pinned, bytes);
                self.maps.insert(id.clone(), slot);
                admitted
            }
            Entry::Variant(id, variant) => {
                let key = (id.clone(), variant.clone());
                let Some(mut slot) = self.variants.remove(&key) else {
                    return false;
                };
                let admitted = slot.map.cones_key() == cones_key
                    && self.grow(budget, &mut slot.counted, false, bytes);
                self.variants.insert(key, slot);
                admitted
            }
        };
        let id = match entry {
            Entry::Map(id) | Entry::Variant(id, _) => id,
        };
        if admitted {
            tracing::info!(map_id = %id, bytes, "admitted theta_star's cone field");
        } else {
            tracing::info!(map_id = %id, bytes, "no room for theta_star's cone field; lines of sight are walked cell by cell");
        }
        admitted
    }

    /// Makes room for an entry, taken out of the store, that counts `counted` bytes to grow by
    /// `bytes`, among the variants only (see [`Self::make_room`]), and counts it in again,
    /// grown when there was room. `pinned` says whether it counts in `pinned_bytes` too.
    fn grow(&mut self, budget: usize, counted: &mut usize, pinned: bool, bytes: usize) -> bool {
        self.bytes -= *counted;
        if pinned {
            self.pinned_bytes -= *counted;
        }
        let admitted = self.make_room(budget, *counted + bytes, false).is_ok();
        if admitted {
            *counted += bytes;
        }
        self.bytes += *counted;
        if pinned {
            self.pinned_bytes += *counted;
        }
        admitted
    }
}

/// The map cache. Cheap to share: wrap it in an `Arc`.
pub struct MapStore {
    budget: usize,
    /// Shared with the [`Admission`]s of the maps held, which reach it weakly.
    inner: Arc<Mutex<Inner>>,
    /// The `--data-dir` folder that keeps uploads across restarts, once attached.
    data_dir: OnceLock<Arc<DataDir>>,
}

impl MapStore {
    /// An empty store that keeps up to `budget` bytes of maps.
    pub fn new(budget: usize) -> Self {
        Self {
            budget,
            inner: Arc::default(),
            data_dir: OnceLock::new(),
        }
    }

    /// Makes uploads durable in `dir` from now on (see [`persist_upload`]). Only the first call
    /// counts: the folder does not change while the server runs.
    pub fn attach_data_dir(&self, dir: DataDir) {
        let _ = self.data_dir.set(Arc::new(dir));
    }

    /// The data folder, when uploads are durable.
    pub fn data_dir(&self) -> Option<Arc<DataDir>> {
        self.data_dir.get().cloned()
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        lock(&self.inner)
    }

    /// The admission of `entry`'s `theta_star` field, for the map whose field has the key
    /// `cones_key`; see [`Inner::admit_cones`]. It holds the store weakly: a map that outlives
    /// the store (in a plan in flight) is refused.
    fn admission(&self, entry: Entry, cones_key: usize) -> Admission {
        let inner: Weak<Mutex<Inner>> = Arc::downgrade(&self.inner);
        let budget = self.budget;
        Box::new(move |bytes| {
            inner
                .upgrade()
                .is_some_and(|inner| lock(&inner).admit_cones(budget, &entry, cones_key, bytes))
        })
    }

    /// The map with this id, marking it recently used.
    pub fn get(&self, id: &str) -> Option<Arc<StoredMap>> {
        self.lock().touch(id)
    }

    /// What a plan on map `id` in `variant` runs on, taking the lock once: the stored map, its
    /// cached variant, or a [`PendingVariant`] to build (outside the lock, off the async
    /// threads). `None` when there is no such map.
    pub fn resolve(self: &Arc<Self>, id: &str, variant: Variant) -> Option<Resolved> {
        let mut inner = self.lock();
        let map = inner.touch(id)?;
        let variant = variant.normalised_for(&map.prepared);
        if variant.is_base() {
            return Some(Resolved::Ready(map.prepared.clone()));
        }
        if let Some(derived) = inner.touch_variant(id, &variant) {
            return Some(Resolved::Ready(derived));
        }
        Some(Resolved::Pending(PendingVariant {
            store: self.clone(),
            map,
            variant,
        }))
    }

    /// Stores a map given in Moving AI text; see [`insert_map`](Self::insert_map).
    pub fn insert(
        &self,
        map: impl Into<MapData>,
        id: Option<String>,
        name: Option<String>,
        pinned: bool,
    ) -> Result<(Arc<StoredMap>, Inserted), StoreError> {
        self.insert_map(map.into(), id, name, pinned, MapFormat::MovingAi)
    }

    /// Stores a map under its content id (or `id` when given, as for preloaded files),
    /// remembering the format it came in.
    ///
    /// Storing a map whose id is already present keeps the stored one (and its format) and
    /// reports [`Inserted::Existing`]; that is what makes uploads idempotent.
    ///
    /// A new map is prepared here, once, outside the lock (its jump table takes tens of
    /// milliseconds for a 1024 × 1024 map); the artefacts count against the budget with the
    /// grid.
    pub fn insert_map(
        &self,
        data: MapData,
        id: Option<String>,
        name: Option<String>,
        pinned: bool,
        format: MapFormat,
    ) -> Result<(Arc<StoredMap>, Inserted), StoreError> {
        let id = id.unwrap_or_else(|| data.content_id());
        if let Some(existing) = self.lock().touch(&id) {
            return Ok((existing, Inserted::Existing));
        }
        // A large upload is answered before its jump table exists: `jps` scans online until
        // `complete_jump_table` swaps the table in. Pinned maps load before the server is ready
        // and build it at once.
        let prepared = if !pinned && PreparedMap::defers_table(data.grid()) {
            PreparedMap::plain_data(data)
        } else {
            PreparedMap::from_data(data)
        };
        if let Some(took) = prepared.jump_table_build_time() {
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
            format,
            prepared: Arc::new(prepared),
        });
        let needed = map.memory_bytes();
        if pinned {
            inner.pinned_bytes += needed;
        } else {
            inner.make_room(self.budget, needed, true)?;
        }
        inner.bytes += needed;
        let last_used = inner.tick();
        let cones_key = map.prepared.cones_key();
        map.prepared
            .admit_cones_with(self.admission(Entry::Map(id.clone()), cones_key));
        inner.maps.insert(
            id,
            Slot {
                map: map.clone(),
                last_used,
                counted: needed,
            },
        );
        Ok((map, Inserted::Created))
    }

    /// Builds the jump table of `map` if it was stored without one (a large upload, see
    /// [`PreparedMap::DEFERRED_TABLE_CELLS`]) and swaps it in: the stored entry is replaced by
    /// the same map with the table, counted in the budget like a new map (other maps may be
    /// evicted for it; if it does not fit, the map stays without one). Nothing happens when the
    /// map was deleted, evicted or already completed meanwhile. Blocking: run it off the async
    /// threads, after answering the upload.
    pub fn complete_jump_table(&self, map: &Arc<StoredMap>) {
        // A map deleted, evicted or completed meanwhile is not worth the build.
        if !self.holds(map) {
            return;
        }
        let Some(prepared) = map.prepared.with_jump_table() else {
            return;
        };
        let build_ms = prepared
            .jump_table_build_time()
            .map_or(0.0, |t| t.as_secs_f64() * 1e3);
        let upgraded = Arc::new(StoredMap {
            id: map.id.clone(),
            name: map.name.clone(),
            pinned: map.pinned,
            format: map.format,
            prepared: Arc::new(prepared),
        });
        let mut inner = self.lock();
        match inner.maps.get(&map.id) {
            Some(slot) if Arc::ptr_eq(&slot.map, map) => {}
            _ => return,
        }
        // Taken out while room is made, so that the map cannot evict itself.
        let Some(slot) = inner.maps.remove(&map.id) else {
            return;
        };
        inner.bytes -= slot.counted;
        // The copy shares the `theta_star` field (and its admission): it adds the table alone.
        let table = upgraded
            .prepared
            .jump_table()
            .map_or(0, JumpTable::memory_bytes);
        let needed = slot.counted + table;
        let (kept, counted, outcome) = match inner.make_room(self.budget, needed, true) {
            Ok(()) => (upgraded, needed, "built deferred jump table"),
            Err(_) => (
                slot.map,
                slot.counted,
                "no room for the deferred jump table; jps scans online",
            ),
        };
        inner.bytes += counted;
        inner.maps.insert(
            map.id.clone(),
            Slot {
                map: kept,
                last_used: slot.last_used,
                counted,
            },
        );
        tracing::info!(map_id = %map.id, build_ms, "{outcome}");
    }

    /// Whether the store holds this very map (not a later one with its id).
    fn holds(&self, map: &Arc<StoredMap>) -> bool {
        self.lock()
            .maps
            .get(&map.id)
            .is_some_and(|slot| Arc::ptr_eq(&slot.map, map))
    }

    /// Removes an uploaded map and its variants. Plans holding it finish normally. A pinned
    /// (preloaded) map stays: it is part of the deployment, not the client's to take away.
    pub fn remove(&self, id: &str) -> Removal {
        let mut inner = self.lock();
        match inner.maps.get(id) {
            None => Removal::NotFound,
            Some(slot) if slot.map.pinned => Removal::Pinned,
            Some(_) => {
                inner.remove(id);
                Removal::Removed
            }
        }
    }

    /// Caches a variant of map `id`, built by the caller outside the lock. It is kept only
    /// while its map is stored and the budget has room once older variants are evicted (never
    /// a map); otherwise it is simply not cached.
    fn insert_variant(&self, id: &str, variant: Variant, map: Arc<PreparedMap>) {
        let mut inner = self.lock();
        let key = (id.to_string(), variant);
        if !inner.maps.contains_key(id) || inner.variants.contains_key(&key) {
            return;
        }
        let needed = map.memory_bytes();
        if inner.make_room(self.budget, needed, false).is_err() {
            return;
        }
        inner.bytes += needed;
        let last_used = inner.tick();
        let entry = Entry::Variant(key.0.clone(), key.1.clone());
        map.admit_cones_with(self.admission(entry, map.cones_key()));
        inner.variants.insert(
            key,
            VariantSlot {
                map,
                last_used,
                counted: needed,
            },
        );
    }

    /// Every stored map, sorted by id.
    pub fn list(&self) -> Vec<Arc<StoredMap>> {
        let mut maps: Vec<_> = self.lock().maps.values().map(|s| s.map.clone()).collect();
        maps.sort_by(|a, b| a.id.cmp(&b.id));
        maps
    }

    /// Number of maps and bytes they use (variants included).
    pub fn usage(&self) -> (usize, usize) {
        let inner = self.lock();
        (inner.maps.len(), inner.bytes)
    }
}

/// The store's lock. Bookkeeping never panics midway, so a poisoned lock still holds
/// consistent data.
fn lock(inner: &Mutex<Inner>) -> MutexGuard<'_, Inner> {
    inner.lock().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
#[path = "store_tests.rs"]
mod tests;
