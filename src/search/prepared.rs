//! A grid together with what is derived from it once for all the queries on it.
//!
//! The grid stays the plain occupancy model; everything a planner precomputes per map lives
//! here instead, so that the map model imports nothing of the planners and a new derived
//! artefact (a cost layer, a distance transform) has one obvious home. Today that is the
//! [`JumpTable`] of [`jps`](super::Algorithm::Jps), the [`CostLayer`] that the cost-aware
//! planners weigh moves by, and the [`ConeClearance`] that `theta_star` builds on its first
//! query of the map (in a [`ConeSlot`], which asks the map's cache for room first).

use super::cone_slot::{Admission, ConeSlot};
use super::jump_table::JumpTable;
use crate::grid::{CellSet, ConeClearance, CostLayer, Frame, GradedCells, Grid};
use crate::grid::{MapData, MapParts};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A map ready for planning: the grid and its derived artefacts.
///
/// Build it once per map (the service does so when a map is stored) and share it, e.g. in an
/// `Arc`, between threads: it is immutable.
#[derive(Debug)]
pub struct PreparedMap {
    grid: Grid,
    jump_table: Option<JumpTable>,
    jump_table_build: Option<Duration>,
    /// Where the map lies in the world, when it came with a frame: requests in metres need it.
    frame: Option<Frame>,
    /// The map's unknown cells (blocked in `grid` as stored; a variant that allows unknown
    /// space has them free there and keeps this layer to say which they are). Shared with the
    /// map's variants.
    unknown: Option<Arc<CellSet>>,
    /// The map's graded occupancy values 1..99, kept for a cost layer; shared likewise.
    graded: Option<Arc<GradedCells>>,
    /// The cost layer this variant plans on, when it has one: `grid` then already blocks every
    /// cell the layer makes impassable, so the planners read the layer for weights only.
    costs: Option<Arc<CostLayer>>,
    /// `theta_star`'s line-of-sight field for `grid` and `costs`, built by the first
    /// `theta_star` query that the map's cache admits (34–49 ms at 2000 × 2000, by host),
    /// never for a map that sees none. Behind an `Arc`, so that the map stays small (the HTTP
    /// layer holds one in an enum) and the copy with a jump table shares it.
    cones: Arc<ConeSlot>,
}

impl PreparedMap {
    /// The grid with every artefact built: the jump table, unless the map is larger than
    /// [`JumpTable::MAX_CELLS`] (about 16 bytes a cell; tens of milliseconds for 1024 × 1024).
    pub fn new(grid: Grid) -> Self {
        let started = Instant::now();
        let jump_table = JumpTable::build(&grid);
        let jump_table_build = jump_table.as_ref().map(|_| started.elapsed());
        Self {
            grid,
            jump_table,
            jump_table_build,
            frame: None,
            unknown: None,
            graded: None,
            costs: None,
            cones: Arc::default(),
        }
    }

    /// A whole map (grid, layers, frame) with every artefact built, as [`new`](Self::new).
    pub fn from_data(map: MapData) -> Self {
        let (grid, unknown, graded, frame) = map.into_parts();
        Self::new(grid)
            .with_frame(frame)
            .with_layers(unknown.map(Arc::new), graded.map(Arc::new))
    }

    /// Maps over this many cells are stored first and get their jump table afterwards (see
    /// [`with_jump_table`](Self::with_jump_table)): the table takes about as long to build as
    /// the upload takes to decode at 1024 × 1024, and several times longer at 2000 × 2000, which
    /// an upload should not wait for.
    pub const DEFERRED_TABLE_CELLS: u64 = 1024 * 1024;

    /// Whether a map of `grid`'s size builds its jump table after it is stored.
    pub fn defers_table(grid: &Grid) -> bool {
        grid.width() as u64 * grid.height() as u64 > Self::DEFERRED_TABLE_CELLS
    }

    /// The same map with its jump table built, or `None` when it already has one or is too
    /// large for one: the deferred half of [`from_data`](Self::from_data). Copies the grid and
    /// shares the layers, so plans on `self` go on undisturbed.
    pub fn with_jump_table(&self) -> Option<Self> {
        if self.jump_table.is_some() {
            return None;
        }
        let started = Instant::now();
        let jump_table = JumpTable::build(&self.grid)?;
        Some(Self {
            grid: self.grid.clone(),
            jump_table: Some(jump_table),
            jump_table_build: Some(started.elapsed()),
            frame: self.frame,
            unknown: self.unknown.clone(),
            graded: self.graded.clone(),
            costs: self.costs.clone(),
            cones: self.cones.clone(),
        })
    }

    /// A whole map with nothing derived, as [`plain`](Self::plain).
    pub fn plain_data(map: MapData) -> Self {
        let (grid, unknown, graded, frame) = map.into_parts();
        Self::plain(grid)
            .with_frame(frame)
            .with_layers(unknown.map(Arc::new), graded.map(Arc::new))
    }

    /// The grid with nothing derived: for one-shot plans, where building the artefacts would
    /// cost more than it saves. `jps` then scans its jumps online.
    pub fn plain(grid: Grid) -> Self {
        Self {
            grid,
            jump_table: None,
            jump_table_build: None,
            frame: None,
            unknown: None,
            graded: None,
            costs: None,
            cones: Arc::default(),
        }
    }

    /// The same map placed in the world by `frame` (or in none).
    pub fn with_frame(mut self, frame: Option<Frame>) -> Self {
        self.frame = frame;
        self
    }

    /// The map's frame, when it has one.
    pub fn frame(&self) -> Option<&Frame> {
        self.frame.as_ref()
    }

    /// The same map with the unknown and graded layers given (shared, e.g. by a variant with
    /// its base map).
    pub fn with_layers(
        mut self,
        unknown: Option<Arc<CellSet>>,
        graded: Option<Arc<GradedCells>>,
    ) -> Self {
        self.unknown = unknown.filter(|u| !u.is_empty());
        self.graded = graded.filter(|g| !g.is_empty());
        self
    }

    /// The same map planned on with `costs` as its cost layer (or with none).
    ///
    /// The layer must have the grid's size (a plan on a mismatched pair is refused with
    /// [`QueryError::CostLayerMismatch`](super::QueryError::CostLayerMismatch)), and the grid
    /// should already block the cells the layer makes impassable: the planners take legality
    /// from the grid alone.
    pub fn with_costs(mut self, costs: Option<Arc<CostLayer>>) -> Self {
        self.costs = costs;
        self.cones = Arc::default();
        self
    }

    /// The cost layer, when the map has one.
    pub fn costs(&self) -> Option<&Arc<CostLayer>> {
        self.costs.as_ref()
    }

    /// The unknown cells, when the map has any.
    pub fn unknown(&self) -> Option<&Arc<CellSet>> {
        self.unknown.as_ref()
    }

    /// Number of unknown cells.
    pub fn unknown_cells(&self) -> u64 {
        self.unknown.as_ref().map_or(0, |u| u.len())
    }

    /// The graded values, when the map has any.
    pub fn graded(&self) -> Option<&Arc<GradedCells>> {
        self.graded.as_ref()
    }

    /// The grid, its layers and its frame, borrowed: for exporting or storing the map.
    pub fn parts(&self) -> MapParts<'_> {
        MapParts {
            grid: &self.grid,
            unknown: self.unknown.as_deref(),
            graded: self.graded.as_deref(),
            frame: self.frame.as_ref(),
        }
    }

    /// The occupancy grid.
    #[inline]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The jump table, if one was built.
    #[inline]
    pub fn jump_table(&self) -> Option<&JumpTable> {
        self.jump_table.as_ref()
    }

    /// How long building the jump table took, when there is one.
    pub fn jump_table_build_time(&self) -> Option<Duration> {
        self.jump_table_build
    }

    /// Lets `admission` decide, before `theta_star`'s field is built, whether there is room
    /// for it (see [`ConeSlot`]); a cache installs one when it stores the map. `false` when the
    /// map (or the copy it shares the field with) has one already.
    pub fn admit_cones_with(&self, admission: Admission) -> bool {
        self.cones.admit_with(admission)
    }

    /// A key for the map's `theta_star` field, equal for maps that share it (a map and its copy
    /// with a jump table do), for an admission to find its map by without holding it.
    pub fn cones_key(&self) -> usize {
        Arc::as_ptr(&self.cones) as usize
    }

    /// Bytes of `theta_star`'s field, once built; 0 before.
    pub fn cone_bytes(&self) -> usize {
        self.cones.memory_bytes()
    }

    /// Bytes held: the grid, its layers and every artefact built so far, for a cache's memory
    /// budget. A variant counts the layers it shares with its base map again: an
    /// overestimate, which is the safe side of a budget. `theta_star`'s field (eight bytes a
    /// padded cell, [`ConeClearance::memory_bytes_for`]) counts once it is built; a cache that
    /// holds the map learns of it before, from its [`Admission`].
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() - std::mem::size_of::<Grid>()
            + self.grid.memory_bytes()
            + self.jump_table.as_ref().map_or(0, JumpTable::memory_bytes)
            + self.unknown.as_ref().map_or(0, |u| u.memory_bytes())
            + self.graded.as_ref().map_or(0, |g| g.memory_bytes())
            + self.costs.as_ref().map_or(0, |c| c.memory_bytes())
            + self.cones.memory_bytes()
    }
}

/// What a planner reads of a map: the grid and the artefacts it has. Cheap to copy.
///
/// [`plan`](super::plan) takes anything that converts into one, so a bare `&Grid` plans too
/// (without the artefacts' speed-ups) and a `&PreparedMap` plans with them. The fields are
/// private so that an artefact only ever travels with the grid it was built from.
#[derive(Debug, Clone, Copy)]
pub struct MapView<'a> {
    pub(super) grid: &'a Grid,
    pub(super) jump_table: Option<&'a JumpTable>,
    pub(super) costs: Option<&'a CostLayer>,
    cones: Option<&'a ConeSlot>,
}

impl<'a> MapView<'a> {
    /// A bare grid planned on with a cost layer (for tests and benchmarks; the service builds a
    /// [`PreparedMap`] with [`with_costs`](PreparedMap::with_costs)). The layer must have the
    /// grid's size, which [`plan`](super::plan) checks.
    pub fn with_costs(grid: &'a Grid, costs: &'a CostLayer) -> Self {
        Self {
            grid,
            jump_table: None,
            costs: Some(costs),
            cones: None,
        }
    }

    /// The occupancy grid.
    pub fn grid(&self) -> &'a Grid {
        self.grid
    }

    /// The cost layer, when the view plans on one.
    pub fn costs(&self) -> Option<&'a CostLayer> {
        self.costs
    }

    /// The map's `theta_star` field, built now if this is the map's first `theta_star` query;
    /// `None` for a bare grid, which has nowhere to keep it, and for a map whose cache has no
    /// room for it (the search then walks every cell).
    pub(super) fn cones(&self) -> Option<&'a ConeClearance> {
        let (grid, costs) = (self.grid, self.costs);
        self.cones.and_then(|slot| slot.get_or_build(grid, costs))
    }
}

impl<'a> From<&'a Grid> for MapView<'a> {
    fn from(grid: &'a Grid) -> Self {
        Self {
            grid,
            jump_table: None,
            costs: None,
            cones: None,
        }
    }
}

impl<'a> From<&'a PreparedMap> for MapView<'a> {
    fn from(map: &'a PreparedMap) -> Self {
        Self {
            grid: &map.grid,
            jump_table: map.jump_table.as_ref(),
            costs: map.costs.as_deref(),
            cones: Some(&*map.cones),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;
    use crate::search::{plan, Algorithm, Query, Scratch, Stop};

    #[test]
    fn only_a_theta_star_query_builds_the_cone_field() {
        let map = PreparedMap::new(Grid::from_fn(32, 32, |x, y| (x * 7 + y * 3) % 11 != 0));
        let bytes = map.memory_bytes();
        let query = Query::new(Cell::new(1, 1), Cell::new(30, 28));
        let mut scratch = Scratch::default();
        for algorithm in [Algorithm::AStar, Algorithm::Jps, Algorithm::Dijkstra] {
            let query = Query {
                algorithm,
                ..query.clone()
            };
            assert!(plan(&map, &query, &mut scratch, &Stop::never()).is_ok());
        }
        assert!(map.cones.get().is_none());
        let query = Query {
            algorithm: Algorithm::ThetaStar,
            ..query
        };
        assert!(plan(&map, &query, &mut scratch, &Stop::never()).is_ok());
        assert!(map.cones.get().is_some_and(|c| !c.counts_costs()));
        assert_eq!(
            map.memory_bytes(),
            bytes + ConeClearance::memory_bytes_for(map.grid()),
            "counted once built"
        );
        assert_eq!(
            map.cone_bytes(),
            ConeClearance::memory_bytes_for(map.grid())
        );
        // A new cost layer needs a new field.
        let layer = Arc::new(CostLayer::from_costs(32, 32, vec![0; 32 * 32]).unwrap());
        let costed = map.with_jump_table().unwrap_or(map).with_costs(Some(layer));
        assert!(costed.cones.get().is_none());
    }

    #[test]
    fn new_builds_the_jump_table_and_counts_it() {
        let grid = Grid::from_fn(64, 64, |x, y| (x * 7 + y * 3) % 11 != 0);
        let bare = grid.memory_bytes();
        let prepared = PreparedMap::new(grid.clone());
        let table = prepared.jump_table().expect("a small map gets a table");
        assert!(prepared.jump_table_build_time().is_some());
        assert!(prepared.memory_bytes() >= bare + table.memory_bytes());
        let plain = PreparedMap::plain(grid);
        assert!(plain.jump_table().is_none() && plain.jump_table_build_time().is_none());
        assert!(plain.memory_bytes() < prepared.memory_bytes());
    }

    #[test]
    fn a_cost_layer_is_counted_kept_by_the_deferred_table_and_seen_by_the_view() {
        let grid = Grid::from_fn(64, 64, |x, y| (x + y) % 9 != 0);
        let layer = Arc::new(CostLayer::from_costs(64, 64, vec![7; 64 * 64]).unwrap());
        let plain = PreparedMap::plain(grid.clone());
        let costed = PreparedMap::plain(grid).with_costs(Some(layer.clone()));
        assert_eq!(
            costed.memory_bytes(),
            plain.memory_bytes() + layer.memory_bytes()
        );
        let view = MapView::from(&costed);
        assert!(view.costs().is_some_and(|c| std::ptr::eq(c, &*layer)));
        assert!(MapView::from(&plain).costs().is_none());
        let tabled = costed.with_jump_table().expect("a small map gets a table");
        assert!(tabled.costs().is_some_and(|c| Arc::ptr_eq(c, &layer)));
    }
}
