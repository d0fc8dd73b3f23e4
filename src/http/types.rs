//! Wire types shared by several handlers (and the error body), so that no handler module
//! imports another: a cell on the wire, a map given as JSON, the stats of a failed search.

use crate::grid::{parse_cells, parse_rows, Cell, Grid, MapError, MapLimits};
use crate::search::SearchStats;
use serde::{Deserialize, Serialize};
use std::time::Duration;
use utoipa::ToSchema;

/// A cell: `x` is the column (0 = left), `y` the row (0 = the first row of the map).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"x": 1, "y": 2}))]
pub struct Point {
    /// Column, 0 = left.
    pub x: u32,
    /// Row, 0 = the first row of the uploaded text or matrix.
    pub y: u32,
}

impl From<Point> for Cell {
    fn from(p: Point) -> Self {
        Cell::new(p.x, p.y)
    }
}

impl From<Cell> for Point {
    fn from(c: Cell) -> Self {
        Point { x: c.x, y: c.y }
    }
}

/// A map given as JSON: exactly one of `rows` or `cells`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"rows": ["....@", ".@@..", "....."], "name": "demo"}))]
pub struct MapJson {
    /// One string per row, row 0 first: `.` `G` `S` free; `@` `O` `T` `W` `#` blocked.
    pub rows: Option<Vec<String>>,
    /// The paper's 0/1 matrix R, one array per row: 0 free, 1 obstacle.
    pub cells: Option<Vec<Vec<u8>>>,
    /// Optional human-readable name, reported back in the metadata.
    pub name: Option<String>,
}

/// Why a [`MapJson`] gives no grid; the error module maps it to `invalid_request` or to the
/// parser's own code.
#[derive(Debug, thiserror::Error)]
pub enum MapJsonError {
    /// Both or neither of `rows` and `cells`.
    #[error("a JSON map needs exactly one of `rows` or `cells`")]
    NotExactlyOne,
    /// The rows or cells are not a valid map.
    #[error(transparent)]
    Map(#[from] MapError),
}

impl MapJson {
    /// Parses the grid, checking the size limit before reading the rows.
    pub fn into_grid(self, limits: &MapLimits) -> Result<(Grid, Option<String>), MapJsonError> {
        let grid = match (self.rows, self.cells) {
            (Some(rows), None) => parse_rows(&rows, limits)?,
            (None, Some(cells)) => parse_cells(&cells, limits)?,
            _ => return Err(MapJsonError::NotExactlyOne),
        };
        Ok((grid, self.name))
    }
}

/// The work done by a search that found no path (`no_path`, `plan_timeout`).
#[derive(Debug, Serialize, ToSchema)]
pub struct FailedSearchStats {
    /// Nodes expanded.
    pub expanded_nodes: u64,
    /// Nodes put on the open list.
    pub generated_nodes: u64,
    /// Microseconds spent in the search.
    pub search_time_us: f64,
}

impl From<&SearchStats> for FailedSearchStats {
    fn from(s: &SearchStats) -> Self {
        Self {
            expanded_nodes: s.counts.expanded,
            generated_nodes: s.counts.generated,
            search_time_us: micros(s.search_time),
        }
    }
}

/// A duration in microseconds, as every `*_time_us` field reports it.
pub(super) fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}
