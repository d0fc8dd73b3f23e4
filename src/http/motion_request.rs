//! `motion` and `speed_mask` on a plan request: the robot's limits and Nav2's speed filter, and
//! the timed itinerary they add to the answer ([`crate::path::itinerary`] does the timing).
//!
//! Read and checked before the map is looked at (400 `invalid_request`); the speed mask is
//! found and checked against the map once the map is known (404 `map_not_found`, 422
//! `mask_mismatch`), as the keep-out mask is.

use super::error::ApiError;
use super::lookup::stored_map;
use super::world::{Geometry, RequestFrame, ToWorld};
use super::AppState;
use crate::grid::{shorten, Cell, CostLayer, MapParts};
use crate::maps::StoredMap;
use crate::path::{itinerary, FilterType, MotionLimits, SpeedFilter, SpeedMask, Timed};
use crate::search::Plan;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use utoipa::ToSchema;

/// A robot's motion limits, for a timed itinerary.
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"max_speed": 0.5, "max_acceleration": 0.25, "max_yaw_rate": 1.0}))]
pub struct MotionJson {
    /// Top speed: m/s in the world frame, cells/s in the cell frame. Finite, above 0.
    #[schema(exclusive_minimum = 0)]
    pub max_speed: f64,
    /// Acceleration, and deceleration, limit: m/s² (world) or cells/s² (cell). Absent: the
    /// robot reaches its speed and stops at once. Finite, above 0.
    #[schema(exclusive_minimum = 0)]
    pub max_acceleration: Option<f64>,
    /// Turning rate in place, rad/s in either frame. Absent: turning takes no time. Finite,
    /// above 0.
    #[schema(exclusive_minimum = 0)]
    pub max_yaw_rate: Option<f64>,
}

/// A Nav2 speed-filter mask and its filter info (`nav2_msgs/CostmapFilterInfo`).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"map_id": "depot_speed", "type": "percent", "base": 100.0, "multiplier": -1.0}))]
pub struct SpeedMaskJson {
    /// Id of the uploaded mask: the same size and frame as the map (else 422
    /// `mask_mismatch`), e.g. a `mode: scale` image whose grey levels load as values 1..99.
    pub map_id: String,
    /// `percent` (Nav2 type 1: the limit is a percentage of `max_speed`) or `absolute`
    /// (type 2: the limit is a speed in the request's unit, m/s or cells/s).
    #[serde(rename = "type")]
    #[schema(example = "percent")]
    pub kind: String,
    /// Added to the scaled mask value (Nav2's default 0). Finite.
    pub base: Option<f64>,
    /// The mask value's scale (Nav2's default 1). Finite.
    pub multiplier: Option<f64>,
}

/// One waypoint of a timed itinerary.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[schema(example = json!({"x": 4.05, "y": 2.5, "t": 12.4, "t_depart": 13.97}))]
pub struct ItineraryPoint {
    /// Column (cell frame) or world x in metres (world frame), of the waypoint's cell centre.
    pub x: f64,
    /// Row (cell frame) or world y in metres (world frame).
    pub y: f64,
    /// Seconds from the start when the robot arrives.
    pub t: f64,
    /// With `max_yaw_rate`: seconds from the start when it leaves, after turning in place
    /// toward the next waypoint (`t` at the start, which it leaves without turning, and at the
    /// goal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_depart: Option<f64>,
}

/// A request's motion settings, checked, before the map is known.
#[derive(Debug, Clone)]
pub struct MotionRequest {
    limits: MotionLimits,
    mask: Option<(String, SpeedFilter)>,
}

impl MotionRequest {
    /// The settings as given, or `None` without `motion`: every number finite (speeds above
    /// 0), the filter type known, and no speed mask without `motion` (400 naming the field).
    pub fn read(
        motion: Option<&MotionJson>,
        speed_mask: Option<&SpeedMaskJson>,
    ) -> Result<Option<Self>, ApiError> {
        let Some(motion) = motion else {
            return match speed_mask {
                Some(_) => Err(ApiError::InvalidRequest(
                    "speed_mask needs motion: {max_speed, ...}; it caps the speeds of a timed \
                     itinerary"
                        .into(),
                )),
                None => Ok(None),
            };
        };
        let limits = MotionLimits::new(
            motion.max_speed,
            motion.max_acceleration,
            motion.max_yaw_rate,
        )
        .map_err(|e| ApiError::InvalidRequest(format!("motion.{e}")))?;
        let mask = speed_mask.map(filter).transpose()?;
        Ok(Some(Self { limits, mask }))
    }

    /// The settings on the map of `geometry` (`map` its cells), `None` without `motion`: the
    /// speed mask found and checked against it, lengths in the unit of the request's `frame`.
    pub async fn on_map(
        motion: Option<Self>,
        state: &AppState,
        map: MapParts<'_>,
        geometry: &Geometry,
        frame: RequestFrame,
    ) -> Result<Option<Timing>, ApiError> {
        let Some(motion) = motion else {
            return Ok(None);
        };
        let cell_size = match frame {
            RequestFrame::Cell => 1.0,
            RequestFrame::World => geometry.frame_for("motion in metres")?.resolution(),
        };
        let mask = match motion.mask {
            None => None,
            Some((id, filter)) => {
                let mask = stored_map(state, id).await?;
                CostLayer::check_aligned(map, mask.prepared.parts(), "speed mask")
                    .map_err(|e| ApiError::MaskMismatch(e.to_string()))?;
                Some((mask, filter))
            }
        };
        Ok(Some(Timing {
            limits: motion.limits,
            cell_size,
            mask,
        }))
    }
}

/// The filter info of `mask`, checked.
fn filter(mask: &SpeedMaskJson) -> Result<(String, SpeedFilter), ApiError> {
    let kind = match mask.kind.as_str() {
        "percent" => FilterType::Percent,
        "absolute" => FilterType::Absolute,
        other => {
            return Err(ApiError::InvalidRequest(format!(
                "speed_mask.type must be \"percent\" or \"absolute\", got {:?}",
                shorten(other)
            )))
        }
    };
    let finite = |value: Option<f64>, name: &str, default: f64| match value {
        None => Ok(default),
        Some(v) if v.is_finite() => Ok(v),
        Some(v) => Err(ApiError::InvalidRequest(format!(
            "speed_mask.{name} must be a finite number, got {v}"
        ))),
    };
    let filter = SpeedFilter {
        kind,
        base: finite(mask.base, "base", 0.0)?,
        multiplier: finite(mask.multiplier, "multiplier", 1.0)?,
    };
    Ok((mask.map_id.clone(), filter))
}

/// The motion settings on the map: what times a plan.
pub struct Timing {
    limits: MotionLimits,
    /// Metres per cell (world frame) or 1 (cell frame).
    cell_size: f64,
    mask: Option<(Arc<StoredMap>, SpeedFilter)>,
}

/// A timed itinerary as the answer shows it.
pub struct Itinerary {
    /// The waypoints with their times.
    pub points: Vec<ItineraryPoint>,
    /// Seconds to the goal.
    pub duration_s: f64,
}

impl Timing {
    /// The itinerary along `legs` (one plan, or a route's legs in order), in metres with
    /// `world`: each leg's waypoints — its own, or its path after co-linear removal — joined at
    /// the via points, which the robot reaches and leaves like any waypoint.
    pub fn itinerary(
        &self,
        legs: &[&Plan],
        world: Option<ToWorld<'_>>,
    ) -> Result<Itinerary, ApiError> {
        let mut waypoints = Vec::new();
        for (i, plan) in legs.iter().enumerate() {
            let own = match &plan.waypoints {
                Some(w) => std::borrow::Cow::Borrowed(w.as_slice()),
                None => std::borrow::Cow::Owned(crate::path::remove_collinear(&plan.path)),
            };
            // Every leg after the first starts where the one before ended.
            waypoints.extend(own.iter().skip(usize::from(i > 0)));
        }
        let times = self.times(&waypoints)?;
        let turns = self.limits.turns_take_time();
        let points = waypoints.iter().zip(&times).map(|(&cell, time)| {
            let (x, y) = match world {
                Some(w) => w.frame.cell_centre(cell, w.height),
                None => (f64::from(cell.x), f64::from(cell.y)),
            };
            ItineraryPoint {
                x,
                y,
                t: time.arrive,
                t_depart: turns.then_some(time.depart),
            }
        });
        Ok(Itinerary {
            points: points.collect(),
            duration_s: times.last().map_or(0.0, |t| t.arrive),
        })
    }

    /// Seconds to the end of `path` (a plan's path, source first): the `duration_s` of the
    /// itinerary along its waypoints after co-linear removal, as [`itinerary`](Self::itinerary)
    /// times a plan without waypoints of its own — a `/table` entry's duration.
    pub fn duration(&self, path: &[Cell]) -> Result<f64, ApiError> {
        let times = self.times(&crate::path::remove_collinear(path))?;
        Ok(times.last().map_or(0.0, |t| t.arrive))
    }

    /// The arrival and departure times at `waypoints`.
    fn times(&self, waypoints: &[Cell]) -> Result<Vec<Timed>, ApiError> {
        let mask = self.mask.as_ref().map(|(map, filter)| SpeedMask {
            map: map.prepared.parts(),
            filter: *filter,
        });
        itinerary(waypoints, self.cell_size, &self.limits, mask.as_ref())
            .map_err(|e| ApiError::InvalidRequest(format!("motion: {e}")))
    }
}
