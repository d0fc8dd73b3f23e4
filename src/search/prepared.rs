//! A grid together with what is derived from it once for all the queries on it.
//!
//! The grid stays the plain occupancy model; everything a planner precomputes per map lives
//! here instead, so that the map model imports nothing of the planners and a new derived
//! artefact (a cost layer, a distance transform) has one obvious home. Today that is the
//! [`JumpTable`] of [`jps`](super::Algorithm::Jps).

use super::jump_table::JumpTable;
use crate::grid::{CellSet, Frame, GradedCells, Grid, MapData, MapParts};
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
        }
    }

    /// A whole map (grid, layers, frame) with every artefact built, as [`new`](Self::new).
    pub fn from_data(map: MapData) -> Self {
        let (grid, unknown, graded, frame) = map.into_parts();
        Self::new(grid)
            .with_frame(frame)
            .with_layers(unknown.map(Arc::new), graded.map(Arc::new))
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

    /// Bytes held: the grid, its layers and every artefact, for a cache's memory budget. A
    /// variant counts the layers it shares with its base map again: an overestimate, which is
    /// the safe side of a budget.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() - std::mem::size_of::<Grid>()
            + self.grid.memory_bytes()
            + self.jump_table.as_ref().map_or(0, JumpTable::memory_bytes)
            + self.unknown.as_ref().map_or(0, |u| u.memory_bytes())
            + self.graded.as_ref().map_or(0, |g| g.memory_bytes())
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
}

impl<'a> MapView<'a> {
    /// The occupancy grid.
    pub fn grid(&self) -> &'a Grid {
        self.grid
    }
}

impl<'a> From<&'a Grid> for MapView<'a> {
    fn from(grid: &'a Grid) -> Self {
        Self {
            grid,
            jump_table: None,
        }
    }
}

impl<'a> From<&'a PreparedMap> for MapView<'a> {
    fn from(map: &'a PreparedMap) -> Self {
        Self {
            grid: &map.grid,
            jump_table: map.jump_table.as_ref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
