//! Wire types shared by several handlers (and the error body), so that no handler module
//! imports another: a cell on the wire, a map given as JSON, the stats of a failed search.

use crate::grid::{parse_cells, parse_rows, Cell, Frame, MapData, MapError, MapLimits, Origin};
use crate::search::SearchStats;
use serde::{Deserialize, Serialize};
use std::time::Duration;
use utoipa::ToSchema;

/// A cell: `x` is the column (0 = left), `y` the row (0 = the first row of the map). Always an
/// object: `[x, y]` is refused.
#[derive(Debug, Clone, Copy, Serialize, ToSchema, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"x": 1, "y": 2}))]
pub struct Point {
    /// Column, 0 = left.
    #[schema(format = Int64, minimum = 0, maximum = 4294967295_u64)]
    pub x: u32,
    /// Row, 0 = the first row of the uploaded text or matrix.
    #[schema(format = Int64, minimum = 0, maximum = 4294967295_u64)]
    pub y: u32,
}

impl<'de> Deserialize<'de> for Point {
    /// From `{"x", "y"}` only ([`super::body::object`]).
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Fields {
            x: u32,
            y: u32,
        }
        let Fields { x, y } = super::body::object(deserializer)?;
        Ok(Point { x, y })
    }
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

/// A map given as JSON: exactly one of `rows` or `cells`, optionally placed in the world by
/// `resolution` and `origin` (both or neither).
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"rows": ["....@", ".@@..", "....."], "name": "demo",
    "resolution": 0.05, "origin": [2.0, 3.0, 0.0]}))]
pub struct MapJson {
    /// One string per row, row 0 first: `.` `G` `S` free; `@` `O` `T` `W` `#` blocked.
    pub rows: Option<Vec<String>>,
    /// The paper's 0/1 matrix R, one array per row: 0 free, 1 obstacle.
    pub cells: Option<Vec<Vec<u8>>>,
    /// Optional human-readable name, reported back in the metadata.
    pub name: Option<String>,
    /// Metres per cell (a finite number above 0). Give it with `origin` to place the map in
    /// the world (the ROS map frame), so that plans may speak metres.
    #[schema(value_type = Option<f64>, example = 0.05)]
    pub resolution: Option<serde_json::Value>,
    /// `[x, y, yaw]`, as in a Nav2 map YAML: the pose of the lower-left corner of the
    /// lower-left cell (the last row's first cell) in the world, metres and radians.
    #[schema(value_type = Option<Vec<f64>>, example = json!([2.0, 3.0, 0.0]))]
    pub origin: Option<serde_json::Value>,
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
    /// Parses the map (its frame first, then the grid, checking the size limit before reading
    /// the rows) and returns it with its name.
    pub fn into_map(self, limits: &MapLimits) -> Result<(MapData, Option<String>), MapJsonError> {
        let frame = json_frame(self.resolution.as_ref(), self.origin.as_ref())?;
        let grid = match (self.rows, self.cells) {
            (Some(rows), None) => parse_rows(&rows, limits)?,
            (None, Some(cells)) => parse_cells(&cells, limits)?,
            _ => return Err(MapJsonError::NotExactlyOne),
        };
        Ok((MapData::from_grid(grid).with_frame(frame), self.name))
    }
}

/// The frame of a JSON map's optional `resolution` and `origin`: both or neither, each valid,
/// else `invalid_map` naming the key at fault.
fn json_frame(
    resolution: Option<&serde_json::Value>,
    origin: Option<&serde_json::Value>,
) -> Result<Option<Frame>, MapError> {
    let (resolution, origin) = match (resolution, origin) {
        (None, None) => return Ok(None),
        (Some(_), None) => {
            return Err(MapError::invalid(
                "`resolution` is given without `origin`: give both or neither",
            ))
        }
        (None, Some(_)) => {
            return Err(MapError::invalid(
                "`origin` is given without `resolution`: give both or neither",
            ))
        }
        (Some(r), Some(o)) => (r, o),
    };
    let shown = |v: &serde_json::Value| crate::grid::shorten(&v.to_string()).into_owned();
    let metres = resolution
        .as_f64()
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| {
            MapError::invalid(format!(
                "`resolution` must be a number of metres per cell above 0, got {}",
                shown(resolution)
            ))
        })?;
    let numbers: Option<Vec<f64>> = origin
        .as_array()
        .filter(|a| a.len() == 3)
        .and_then(|a| a.iter().map(serde_json::Value::as_f64).collect());
    let Some([x, y, yaw]) = numbers.as_deref().map(|n| [n[0], n[1], n[2]]) else {
        return Err(MapError::invalid(format!(
            "`origin` must be three numbers [x, y, yaw], got {}",
            shown(origin)
        )));
    };
    Frame::new(metres, Origin { x, y, yaw })
        .map(Some)
        .map_err(|e| MapError::invalid(e.to_string()))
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

/// A duration in microseconds, as every `*_time_us` field reports it: rounded to 0.1 µs
/// ([`super::plan_response::round_micros`]).
pub(super) fn micros(d: Duration) -> f64 {
    super::plan_response::round_micros(d.as_secs_f64() * 1e6)
}
