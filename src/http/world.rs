//! Planning in metres: the request's points as cells, and the answer's cells as metres, through
//! the map's [`Frame`]. This is the only place that converts; the core plans in cells.
//!
//! A request says `"frame": "world"` (default `"cell"`); its `start`, `goal` and `via` points
//! are then metres in the ROS map frame and its tolerances metres. Cells stay `{x: column,
//! y: row}` from the top-left as the map is drawn.

use super::error::ApiError;
use super::types::Point;
use crate::grid::{Cell, Frame};
use crate::route::{RoutePoint, Snap};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// A point of a request: a cell (`x` column, `y` row, whole numbers from 0) in the cell frame,
/// metres in the map frame (y up) with `"frame": "world"`.
#[derive(Debug, Clone, ToSchema)]
#[schema(example = json!({"x": 1, "y": 2}))]
pub struct RequestPoint {
    /// Column, or world x in metres.
    #[schema(value_type = f64)]
    pub x: serde_json::Number,
    /// Row, or world y in metres.
    #[schema(value_type = f64)]
    pub y: serde_json::Number,
}

impl<'de> Deserialize<'de> for RequestPoint {
    /// From `{"x", "y"}` only, never `[x, y]` ([`super::body::object`]).
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Fields {
            x: serde_json::Number,
            y: serde_json::Number,
        }
        let Fields { x, y } = super::body::object(deserializer)?;
        Ok(RequestPoint { x, y })
    }
}

/// The coordinates a request's points and tolerances are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RequestFrame {
    /// Cells, the default.
    #[default]
    Cell,
    /// Metres in the map's frame.
    World,
}

impl RequestFrame {
    /// The frame a request names, or `invalid_request`.
    pub fn parse(name: Option<&str>) -> Result<Self, ApiError> {
        match name {
            None | Some("cell") => Ok(Self::Cell),
            Some("world") => Ok(Self::World),
            Some(other) => Err(ApiError::InvalidRequest(format!(
                "frame must be \"cell\" or \"world\", got {:?}",
                crate::grid::shorten(other)
            ))),
        }
    }

    /// The unit of its lengths, for messages.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Cell => "cells",
            Self::World => "m",
        }
    }
}

/// A request point read as its frame says, before the map is known.
#[derive(Debug, Clone, Copy)]
pub enum ParsedPoint {
    /// A cell (checked against the map by the planner).
    Cell(Cell),
    /// Metres (placed on the map once its frame is known).
    World(f64, f64),
}

impl ParsedPoint {
    /// Reads `point` (called `name` in messages) in `frame`: whole cells that fit in 32 bits,
    /// or finite metres.
    pub fn read(point: &RequestPoint, name: &str, frame: RequestFrame) -> Result<Self, ApiError> {
        match frame {
            RequestFrame::Cell => {
                let cell = |v: &serde_json::Number, axis: &str| {
                    // JSON does not tell 3 from 3.0, and clients that keep numbers as floats
                    // send the latter: a whole number is a cell either way.
                    v.as_u64()
                        .or_else(|| {
                            v.as_f64()
                                .filter(|f| f.fract() == 0.0 && *f >= 0.0)
                                .map(|f| f as u64)
                        })
                        .and_then(|v| u32::try_from(v).ok())
                        .ok_or_else(|| {
                            ApiError::InvalidRequest(format!(
                                "{name}.{axis} must be a whole number of cells from 0 to {} \
                                 in the cell frame, got {v}",
                                u32::MAX
                            ))
                        })
                };
                Ok(Self::Cell(Cell::new(
                    cell(&point.x, "x")?,
                    cell(&point.y, "y")?,
                )))
            }
            RequestFrame::World => {
                let metres = |v: &serde_json::Number, axis: &str| {
                    v.as_f64().filter(|v| v.is_finite()).ok_or_else(|| {
                        ApiError::InvalidRequest(format!(
                            "{name}.{axis} must be a number of metres, got {v}"
                        ))
                    })
                };
                Ok(Self::World(metres(&point.x, "x")?, metres(&point.y, "y")?))
            }
        }
    }
}

/// What the edge needs of a map to convert: its size and frame.
#[derive(Debug, Clone, Copy)]
pub struct Geometry {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Where it lies in the world, if anywhere.
    pub frame: Option<Frame>,
}

/// Which point of a request a conversion is about, for its error code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// The start.
    Start,
    /// Via point number `i`.
    Via(usize),
    /// The goal.
    Goal,
}

impl Endpoint {
    /// The error code for this point off the map.
    pub fn out_of_bounds_code(self) -> &'static str {
        match self {
            Endpoint::Start => "start_out_of_bounds",
            Endpoint::Via(_) => "via_out_of_bounds",
            Endpoint::Goal => "goal_out_of_bounds",
        }
    }

    /// The name in messages: `start`, `via[2]`, `goal`.
    pub fn name(self) -> String {
        match self {
            Endpoint::Start => "start".into(),
            Endpoint::Via(i) => format!("via[{i}]"),
            Endpoint::Goal => "goal".into(),
        }
    }
}

impl Geometry {
    /// What answers in metres for a request in `frame`: the map's frame for the world frame.
    pub fn to_world(&self, frame: RequestFrame) -> Option<ToWorld<'_>> {
        match frame {
            RequestFrame::World => self.frame.as_ref().map(|frame| ToWorld {
                frame,
                height: self.height,
            }),
            RequestFrame::Cell => None,
        }
    }

    /// The map's frame, or 422 `no_frame` for a request that needs one (`what` says why).
    pub fn frame_for(&self, what: &str) -> Result<&Frame, ApiError> {
        self.frame.as_ref().ok_or_else(|| {
            ApiError::NoFrame(format!(
                "{what} needs a map with a frame (a resolution and an origin); this map has none"
            ))
        })
    }

    /// `point` as a cell and a position in it. A cell is taken as it is (the planner checks
    /// it against the map); metres off the map are `*_out_of_bounds`.
    pub fn locate(&self, point: ParsedPoint, which: Endpoint) -> Result<RoutePoint, ApiError> {
        match point {
            ParsedPoint::Cell(cell) => Ok(RoutePoint::cell(cell)),
            ParsedPoint::World(x, y) => {
                let frame = self.frame_for("\"frame\": \"world\"")?;
                let cell = frame
                    .cell_of(x, y, self.width, self.height)
                    .ok_or_else(|| ApiError::OffMap {
                        which,
                        message: format!(
                            "{} ({x}, {y}) m is outside the map, which covers {} x {} cells of \
                             {} m",
                            which.name(),
                            self.width,
                            self.height,
                            frame.resolution()
                        ),
                    })?;
                let (cx, cy) = frame.to_cell_coords(x, y, self.height);
                // Within the cell, whatever rounding did at its edge.
                let clamp = |v: f64, c: u32| v.clamp(f64::from(c) - 0.5, f64::from(c) + 0.5);
                Ok(RoutePoint {
                    cell,
                    point: (clamp(cx, cell.x), clamp(cy, cell.y)),
                })
            }
        }
    }

    /// A length of the request (`name`, in its frame's unit) in cells: finite, not negative.
    pub fn cells(&self, length: f64, name: &str, frame: RequestFrame) -> Result<f64, ApiError> {
        if !(length.is_finite() && length >= 0.0) {
            return Err(ApiError::InvalidRequest(format!(
                "{name} must be a finite number of {} from 0, got {length}",
                frame.unit()
            )));
        }
        match frame {
            RequestFrame::Cell => Ok(length),
            RequestFrame::World => Ok(length / self.frame_for(name)?.resolution()),
        }
    }
}

/// A point in metres.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[schema(example = json!({"x": 2.35, "y": 3.95}))]
pub struct WorldPoint {
    /// World x, metres.
    pub x: f64,
    /// World y, metres (y up).
    pub y: f64,
}

/// A pose of a path in metres, like a `nav_msgs/Path` pose: where, and which way it heads.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[schema(example = json!({"x": 2.35, "y": 3.95, "yaw": 0.785}))]
pub struct Pose {
    /// World x, metres.
    pub x: f64,
    /// World y, metres (y up).
    pub y: f64,
    /// Direction of travel to the next pose, radians in (−π, π], counter-clockwise from world
    /// +x; the last pose keeps the one before it (0 for a path of one pose).
    pub yaw: f64,
}

/// Where a point was moved to, because it was blocked or out of reach.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[schema(example = json!({"cell": {"x": 12, "y": 7}, "world": {"x": 2.65, "y": 3.25},
    "distance": 0.15}))]
pub struct SnapJson {
    /// The cell planned from or to instead.
    pub cell: Point,
    /// Its centre in metres, in the world frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldPoint>,
    /// Distance from the requested point to that centre, in the request's unit (cells, or
    /// metres in the world frame).
    pub distance: f64,
}

/// Converts the answer's cells to metres with a map's frame.
#[derive(Debug, Clone, Copy)]
pub struct ToWorld<'a> {
    /// The map's frame.
    pub frame: &'a Frame,
    /// The map's rows, for the row flip.
    pub height: u32,
}

impl ToWorld<'_> {
    /// Poses along points in continuous cell coordinates, each heading to the next.
    pub fn poses(&self, points: impl ExactSizeIterator<Item = (f64, f64)> + Clone) -> Vec<Pose> {
        let mut out: Vec<Pose> = Vec::with_capacity(points.len());
        let mut next = points.clone().skip(1);
        let mut yaw = 0.0;
        for (x, y) in points {
            if let Some((nx, ny)) = next.next() {
                if (nx, ny) != (x, y) {
                    yaw = self.frame.heading(nx - x, ny - y);
                }
            }
            let (wx, wy) = self.frame.to_world(x, y, self.height);
            out.push(Pose { x: wx, y: wy, yaw });
        }
        out
    }

    /// Poses at the centres of `cells`.
    pub fn cell_poses(&self, cells: &[Cell]) -> Vec<Pose> {
        self.poses(cells.iter().map(|c| (f64::from(c.x), f64::from(c.y))))
    }

    /// A cell's centre.
    pub fn point(&self, cell: Cell) -> WorldPoint {
        let (x, y) = self.frame.cell_centre(cell, self.height);
        WorldPoint { x, y }
    }

    /// A snap as the answer shows it, its distance in metres.
    pub fn snap(&self, snap: &Snap) -> SnapJson {
        SnapJson {
            cell: snap.cell.into(),
            world: Some(self.point(snap.cell)),
            distance: self.frame.metres(snap.distance),
        }
    }
}

/// A snap as the answer shows it: in metres with its centre's world point in the world frame,
/// in cells otherwise.
pub fn snap_json(snap: &Snap, world: Option<ToWorld<'_>>, frame: RequestFrame) -> SnapJson {
    match (world, frame) {
        (Some(w), RequestFrame::World) => w.snap(snap),
        _ => SnapJson {
            cell: snap.cell.into(),
            world: None,
            distance: snap.distance,
        },
    }
}
