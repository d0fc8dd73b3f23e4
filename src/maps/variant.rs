//! Variants of a stored map that a plan may ask for, and building them.
//!
//! A variant is derived data: it can always be rebuilt from its map, so the store may drop it
//! whenever room is needed, even when its map is pinned.

use crate::grid::{inflate_until, Grid};
use crate::search::PreparedMap;
use std::borrow::Cow;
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

    /// The variant that computes the same map on `base` with nothing asked in vain: on a map
    /// without unknown cells, allowing them changes nothing, so the plan runs on the map
    /// itself (no copy, its jump table kept) and the cache holds one entry, not two.
    pub fn normalised_for(self, base: &PreparedMap) -> Variant {
        Variant {
            allow_unknown: self.allow_unknown && base.unknown_cells() > 0,
            ..self
        }
    }

    /// Builds this variant of `base`: O(cells · radius), so run it off the async threads.
    ///
    /// With `allow_unknown`, unknown cells are free and the inflation grows occupied cells only,
    /// as Nav2's inflation layer treats unknown space as not lethal. Without it, unknown cells
    /// stay blocked and are inflated like obstacles: the robot's body, not just its centre,
    /// keeps out of unmapped space.
    ///
    /// A variant has no jump table: it serves a few requests with one robot radius, where
    /// building the table (about as long as a long `jps` search on online scans) rarely pays.
    /// It shares the base map's frame and layers.
    pub fn build(self, base: &PreparedMap) -> PreparedMap {
        match self.build_until(base, || false) {
            Some(map) => map,
            None => unreachable!("a build that is never told to stop finishes"),
        }
    }

    /// [`build`](Self::build) that gives up (`None`) once `should_stop` returns true, asked
    /// every few rows: a large inflation is held to the request's deadline.
    pub fn build_until(
        self,
        base: &PreparedMap,
        should_stop: impl FnMut() -> bool,
    ) -> Option<PreparedMap> {
        let start = match base.unknown() {
            Some(unknown) if self.allow_unknown => {
                let mut opened = base.grid().clone();
                for cell in unknown.iter() {
                    opened.set_free(cell.x, cell.y, true);
                }
                Cow::Owned(opened)
            }
            _ => Cow::Borrowed(base.grid()),
        };
        let grid: Grid = match start {
            Cow::Owned(opened) if self.inflate == 0 => opened,
            start => inflate_until(&start, self.inflate, should_stop)?,
        };
        Some(
            PreparedMap::plain(grid)
                .with_frame(base.frame().copied())
                .with_layers(base.unknown().cloned(), base.graded().cloned()),
        )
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
        let built = Arc::new(self.variant.build_until(&self.map.prepared, should_stop)?);
        self.store
            .insert_variant(&self.map.id, self.variant, built.clone());
        Some(built)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, MapData};
    use crate::maps::MapStore;

    /// A corridor `0 . ? ? . 0`-like map: row 0 free, row 1 unknown in the middle, an occupied
    /// cell at the right end.
    fn with_unknown() -> MapData {
        #[rustfmt::skip]
        let values = [
            0, 0, 0, 0, 0, 0,
            0, -1, -1, -1, 0, 100,
            0, 0, 0, 0, 0, 0,
        ];
        MapData::from_occupancy(6, 3, &values)
    }

    #[test]
    fn allow_unknown_opens_unknown_cells_and_inflates_from_occupied_ones_only() {
        let base = PreparedMap::from_data(with_unknown());
        let open = Variant {
            allow_unknown: true,
            ..Variant::BASE
        }
        .build(&base);
        assert!(open.grid().is_free(Cell::new(2, 1)));
        assert_eq!(open.grid().free_cells(), 17);
        assert_eq!(
            open.unknown_cells(),
            3,
            "the layer still says which cells are unknown"
        );
        let inflated = Variant {
            inflate: 1,
            allow_unknown: true,
        }
        .build(&base);
        // Only the occupied cell (5, 1) grows: its neighbours (4, 1), (5, 0), (5, 2).
        assert_eq!(inflated.grid().free_cells(), 14);
        assert!(
            inflated.grid().is_free(Cell::new(1, 0)),
            "unknown cells do not grow"
        );
        // Without allow_unknown, unknown cells stay blocked and grow like obstacles.
        let closed = Variant {
            inflate: 1,
            ..Variant::BASE
        }
        .build(&base);
        assert!(!closed.grid().is_free(Cell::new(1, 0)));
    }

    #[test]
    fn allow_unknown_on_a_map_without_unknown_cells_is_the_map_itself() {
        let store = Arc::new(MapStore::new(1 << 20));
        let grid = Grid::from_fn(8, 8, |x, y| (x + y) % 5 != 0);
        let (map, _) = store.insert(grid, None, None, false).unwrap();
        let allow = Variant {
            allow_unknown: true,
            ..Variant::BASE
        };
        let Some(Resolved::Ready(resolved)) = store.resolve(&map.id, allow) else {
            panic!("nothing to build");
        };
        assert!(Arc::ptr_eq(&resolved, &map.prepared));
        assert!(resolved.jump_table().is_some());
        // With unknown cells there is something to build, once.
        let (map, _) = store.insert(with_unknown(), None, None, false).unwrap();
        let Some(Resolved::Pending(pending)) = store.resolve(&map.id, allow) else {
            panic!("an uncached variant must be built");
        };
        let built = pending.build();
        assert_eq!(built.grid().free_cells(), 17);
        assert!(matches!(
            store.resolve(&map.id, allow),
            Some(Resolved::Ready(_))
        ));
    }
}
