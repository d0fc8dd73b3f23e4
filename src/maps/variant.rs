//! Variants of a stored map that a plan may ask for, and building them.
//!
//! A variant is derived data: it can always be rebuilt from its map, so the store may drop it
//! whenever room is needed, even when its map is pinned.

use crate::grid::{inflate_until, CostLayer, CostSpec, Grid, Inflation};
use crate::search::PreparedMap;
use std::borrow::Cow;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// How a plan wants a map: as stored, or derived from it. The key of the store's cache of
/// derived maps, so every field must be part of what the derivation computes.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub struct Variant {
    /// Robot radius in cells by which obstacles are grown (0 = as stored).
    pub inflate: u32,
    /// Whether unknown cells are traversable (Nav2's `allow_unknown`); as stored they are not.
    pub allow_unknown: bool,
    /// The cost layer to plan on, if any.
    pub costs: Option<CostVariant>,
}

/// A cost layer a plan asks for ([`CostLayer::build`]'s settings) and which of its cells the
/// planner may enter.
#[derive(Debug, Clone)]
pub struct CostVariant {
    /// Nav2's inflation, if any.
    pub inflation: Option<Inflation>,
    /// Whether the map's graded values become costs (Nav2's `trinary_costmap: false`).
    pub use_map_costs: bool,
    /// The keep-out mask, if any.
    pub keepout: Option<Mask>,
    /// Cells of this cost or more are blocked (unknown ones follow `allow_unknown`).
    pub lethal_cost: u8,
}

impl PartialEq for CostVariant {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}
impl Eq for CostVariant {}
impl Hash for CostVariant {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

impl CostVariant {
    /// What identifies the layer: the numbers bit for bit (two spellings of one number are one
    /// float), and the mask by its id, which names its content.
    fn key(&self) -> (Option<[u64; 3]>, bool, Option<&str>, u8) {
        (
            self.inflation.map(|i| {
                [
                    i.inflation_radius.to_bits(),
                    i.cost_scaling_factor.to_bits(),
                    i.inscribed_radius.to_bits(),
                ]
            }),
            self.use_map_costs,
            self.keepout.as_ref().map(|m| m.id.as_str()),
            self.lethal_cost,
        )
    }

    /// Whether the planner may enter a cell of cost `c`.
    fn traversable(&self, c: u8, allow_unknown: bool) -> bool {
        c < self.lethal_cost || (c == CostLayer::UNKNOWN && allow_unknown)
    }
}

/// A keep-out mask: a stored map whose occupied cells are lethal.
#[derive(Debug, Clone)]
pub struct Mask {
    /// Its id.
    pub id: String,
    /// The mask.
    pub map: Arc<PreparedMap>,
}

impl Variant {
    /// The map as stored.
    pub const BASE: Variant = Variant {
        inflate: 0,
        allow_unknown: false,
        costs: None,
    };

    /// Whether this is the map as stored, with nothing to derive.
    pub fn is_base(&self) -> bool {
        *self == Self::BASE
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
    /// With a cost layer, the grid's free cells are those the planner may enter: below
    /// `lethal_cost`, or unknown when allowed. The layer rides along for the weights.
    ///
    /// A variant has no jump table: it serves a few requests with one robot radius, where
    /// building the table (about as long as a long `jps` search on online scans) rarely pays.
    /// It shares the base map's frame and layers.
    pub fn build(&self, base: &PreparedMap) -> PreparedMap {
        match self.build_until(base, || false) {
            Some(map) => map,
            None => unreachable!("a build that is never told to stop finishes"),
        }
    }

    /// [`build`](Self::build) that gives up (`None`) once `should_stop` returns true, asked
    /// every few rows: a large inflation is held to the request's deadline.
    pub fn build_until(
        &self,
        base: &PreparedMap,
        mut should_stop: impl FnMut() -> bool,
    ) -> Option<PreparedMap> {
        let (start, costs) = match &self.costs {
            Some(costs) => {
                let layer = cost_layer(base, costs, &mut should_stop)?;
                let grid = Grid::from_fn(layer.width(), layer.height(), |x, y| {
                    let c = layer.costs()[y as usize * layer.width() as usize + x as usize];
                    costs.traversable(c, self.allow_unknown)
                });
                (Cow::Owned(grid), Some(Arc::new(layer)))
            }
            None => (self.opened(base), None),
        };
        let grid: Grid = match start {
            Cow::Owned(opened) if self.inflate == 0 => opened,
            start => inflate_until(&start, self.inflate, should_stop)?,
        };
        Some(
            PreparedMap::plain(grid)
                .with_frame(base.frame().copied())
                .with_layers(base.unknown().cloned(), base.graded().cloned())
                .with_costs(costs),
        )
    }

    /// The base grid with its unknown cells free when they are allowed.
    fn opened<'a>(&self, base: &'a PreparedMap) -> Cow<'a, Grid> {
        match base.unknown() {
            Some(unknown) if self.allow_unknown => {
                let mut opened = base.grid().clone();
                for cell in unknown.iter() {
                    opened.set_free(cell.x, cell.y, true);
                }
                Cow::Owned(opened)
            }
            _ => Cow::Borrowed(base.grid()),
        }
    }
}

/// The cost layer of `base` as `costs` asks; `None` when stopped. The mask was checked
/// against the map when the request was read, so a mismatch here is a stop too.
fn cost_layer(
    base: &PreparedMap,
    costs: &CostVariant,
    should_stop: impl FnMut() -> bool,
) -> Option<CostLayer> {
    let spec = CostSpec {
        inflation: costs.inflation,
        use_map_costs: costs.use_map_costs,
        keepout: costs.keepout.as_ref().map(|m| m.map.parts()),
    };
    CostLayer::build(base.parts(), &spec, should_stop)
        .ok()
        .flatten()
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
            .insert_variant(&self.map.id, self.variant.clone(), built.clone());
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
            costs: None,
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
        let Some(Resolved::Ready(resolved)) = store.resolve(&map.id, allow.clone()) else {
            panic!("nothing to build");
        };
        assert!(Arc::ptr_eq(&resolved, &map.prepared));
        assert!(resolved.jump_table().is_some());
        // With unknown cells there is something to build, once.
        let (map, _) = store.insert(with_unknown(), None, None, false).unwrap();
        let Some(Resolved::Pending(pending)) = store.resolve(&map.id, allow.clone()) else {
            panic!("an uncached variant must be built");
        };
        let built = pending.build();
        assert_eq!(built.grid().free_cells(), 17);
        assert!(matches!(
            store.resolve(&map.id, allow.clone()),
            Some(Resolved::Ready(_))
        ));
    }
}
