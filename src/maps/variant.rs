//! Variants of a stored map that a plan may ask for, and building them.
//!
//! A variant is derived data: it can always be rebuilt from its map, so the store may drop it
//! whenever room is needed, even when its map is pinned.

use crate::grid::{inflate_until, Grid};
use crate::search::PreparedMap;
use std::sync::Arc;

/// How a plan wants a map: as stored, or derived from it. The key of the store's cache of
/// derived maps, so every field must be part of what the derivation computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Variant {
    /// Robot radius in cells by which obstacles are grown (0 = as stored).
    pub inflate: u32,
    /// Whether unknown cells are traversable (Nav2's `allow_unknown`); as stored they are not.
    pub allow_unknown: bool,
}

impl Variant {
    /// The map as stored.
    pub const BASE: Variant = Variant {
        inflate: 0,
        allow_unknown: false,
    };

    /// Whether this is the map as stored, with nothing to derive.
    pub fn is_base(self) -> bool {
        self == Self::BASE
    }

    /// Builds this variant of `base`: O(cells · radius), so run it off the async threads.
    ///
    /// A variant has no jump table: it serves a few requests with one robot radius, where
    /// building the table (about as long as a long `jps` search on online scans) rarely pays.
    pub fn build(self, base: &Grid) -> PreparedMap {
        match self.build_until(base, || false) {
            Some(map) => map,
            None => unreachable!("a build that is never told to stop finishes"),
        }
    }

    /// [`build`](Self::build) that gives up (`None`) once `should_stop` returns true, asked
    /// every few rows: a large inflation is held to the request's deadline.
    pub fn build_until(
        self,
        base: &Grid,
        should_stop: impl FnMut() -> bool,
    ) -> Option<PreparedMap> {
        inflate_until(base, self.inflate, should_stop).map(PreparedMap::plain)
    }
}

/// What [`MapStore::resolve`](super::MapStore::resolve) found.
pub enum Resolved {
    /// The map, or its variant from the cache: ready to plan on.
    Ready(Arc<PreparedMap>),
    /// The variant is not cached: [`PendingVariant::build`] makes it.
    Pending(PendingVariant),
}

/// A variant still to be built, with what building it needs.
pub struct PendingVariant {
    pub(super) store: Arc<super::MapStore>,
    pub(super) map: Arc<super::StoredMap>,
    pub(super) variant: Variant,
}

impl PendingVariant {
    /// Builds the variant (slow: run it off the async threads) and caches it while its map
    /// is stored and the budget has room; the caller gets it either way.
    pub fn build(self) -> Arc<PreparedMap> {
        match self.build_until(|| false) {
            Some(map) => map,
            None => unreachable!("a build that is never told to stop finishes"),
        }
    }

    /// [`build`](Self::build) that gives up (`None`, nothing cached) once `should_stop`
    /// returns true, asked every few rows.
    pub fn build_until(self, should_stop: impl FnMut() -> bool) -> Option<Arc<PreparedMap>> {
        let base = &self.map.prepared;
        let built = Arc::new(
            self.variant
                .build_until(base.grid(), should_stop)?
                .with_frame(base.frame().copied()),
        );
        self.store
            .insert_variant(&self.map.id, self.variant, built.clone());
        Some(built)
    }
}
