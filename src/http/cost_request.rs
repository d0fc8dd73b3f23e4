//! The costmap settings of a `POST /plan` request: Nav2's inflation, the map's own costs, a
//! keep-out mask, and how a cost-aware planner weighs the costs.
//!
//! Everything is read and checked here, before the map is known (400 `invalid_request`); the
//! lengths become cells by the map's resolution only when the cost layer is built
//! ([`crate::grid::CostLayer::build`]), so a map without a frame takes them in cells.

use super::error::ApiError;
use super::world::Geometry;
use crate::grid::{CostLayer, Inflation};
use crate::maps::{CostVariant, Mask};
use serde::Deserialize;
use utoipa::ToSchema;

/// Nav2's inflation layer parameters. Lengths in metres (cells on a map without a frame).
#[derive(Debug, Clone, Copy, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"inflation_radius": 0.55, "cost_scaling_factor": 3.0}))]
pub struct InflationJson {
    /// How far from an obstacle costs are raised (Nav2 `inflation_radius`, default 0.55 m),
    /// at most 256 cells.
    #[schema(minimum = 0)]
    pub inflation_radius: Option<f64>,
    /// How fast the cost falls off outside the inscribed radius (Nav2 `cost_scaling_factor`,
    /// default 10.0; about 3.0 gives a potential that centres paths between obstacles, as
    /// the Smac planner's README advises), 0..=1000.
    #[schema(minimum = 0, maximum = 1000)]
    pub cost_scaling_factor: Option<f64>,
    /// Within this distance of an obstacle a cell is inscribed (253). Default `robot_radius`,
    /// or 0 without one; at most `inflation_radius`.
    #[schema(minimum = 0)]
    pub inscribed_radius: Option<f64>,
}

/// The costmap fields of a request, checked.
#[derive(Debug, Clone, Default)]
pub struct CostRequest {
    inflation: Option<InflationJson>,
    use_map_costs: bool,
    keepout_mask: Option<String>,
    lethal_cost: u8,
    /// Smac 2D's `cost_travel_multiplier`, for the query (which checks it).
    pub cost_travel_multiplier: Option<f64>,
}

/// The largest inflation radius, in cells: the layer's cost table has one entry per squared
/// distance up to it, so this bounds its size (65 537 entries), not the build's time, which is
/// linear in the map whatever the radius.
pub const MAX_INFLATION_CELLS: f64 = 256.0;
/// The largest `cost_scaling_factor`.
const MAX_FACTOR: f64 = 1000.0;

impl CostRequest {
    /// The fields as given: each number finite and in range, or 400 naming it.
    pub fn read(
        inflation: Option<InflationJson>,
        use_map_costs: Option<bool>,
        keepout_mask: Option<String>,
        lethal_cost: Option<i64>,
        cost_travel_multiplier: Option<f64>,
    ) -> Result<Self, ApiError> {
        if let Some(i) = &inflation {
            non_negative(i.inflation_radius, "inflation.inflation_radius", f64::MAX)?;
            non_negative(
                i.cost_scaling_factor,
                "inflation.cost_scaling_factor",
                MAX_FACTOR,
            )?;
            non_negative(i.inscribed_radius, "inflation.inscribed_radius", f64::MAX)?;
        }
        let lethal_cost = match lethal_cost {
            None => CostLayer::INSCRIBED,
            Some(c @ 1..=254) => c as u8,
            Some(c) => {
                return Err(ApiError::InvalidRequest(format!(
                    "lethal_cost must be a whole number from 1 to 254, got {c}"
                )))
            }
        };
        Ok(Self {
            inflation,
            use_map_costs: use_map_costs.unwrap_or(false),
            keepout_mask,
            lethal_cost,
            cost_travel_multiplier,
        })
    }

    /// Whether the plan runs on a cost layer.
    pub fn is_costed(&self) -> bool {
        self.inflation.is_some() || self.use_map_costs || self.keepout_mask.is_some()
    }

    /// The id of the keep-out mask, when one is named.
    pub fn keepout_mask(&self) -> Option<&str> {
        self.keepout_mask.as_deref()
    }

    /// Whether the robot radius becomes the inscribed radius (an inflation without its own)
    /// rather than growing the obstacles cell by cell.
    pub fn takes_robot_radius(&self) -> bool {
        self.inflation.is_some_and(|i| i.inscribed_radius.is_none())
    }

    /// The cost layer to plan on, for a map of `geometry`, or `None` when the request asks
    /// for none. `robot_radius` (metres) is the inscribed radius when the inflation gives
    /// none; `mask` is the keep-out mask the request names, already found.
    pub fn variant(
        &self,
        geometry: &Geometry,
        robot_radius: Option<f64>,
        mask: Option<Mask>,
    ) -> Result<Option<CostVariant>, ApiError> {
        if !self.is_costed() {
            return Ok(None);
        }
        let inflation = match self.inflation {
            None => None,
            Some(i) => Some(self.inflation(i, geometry, robot_radius)?),
        };
        Ok(Some(CostVariant {
            inflation,
            use_map_costs: self.use_map_costs,
            keepout: mask,
            lethal_cost: self.lethal_cost,
        }))
    }

    fn inflation(
        &self,
        i: InflationJson,
        geometry: &Geometry,
        robot_radius: Option<f64>,
    ) -> Result<Inflation, ApiError> {
        let defaults = Inflation::NAV2_DEFAULT;
        let inflation = Inflation {
            inflation_radius: i.inflation_radius.unwrap_or(defaults.inflation_radius),
            cost_scaling_factor: i
                .cost_scaling_factor
                .unwrap_or(defaults.cost_scaling_factor),
            inscribed_radius: i.inscribed_radius.or(robot_radius).unwrap_or(0.0),
        };
        let (resolution, unit) = match &geometry.frame {
            Some(frame) => (frame.resolution(), "m"),
            None => (1.0, "cells"),
        };
        let cells = inflation.inflation_radius / resolution;
        if cells > MAX_INFLATION_CELLS {
            return Err(ApiError::RadiusTooLarge(format!(
                "inflation.inflation_radius {} {unit} is {cells} cells at {resolution} {unit} a \
                 cell; at most {MAX_INFLATION_CELLS} cells",
                inflation.inflation_radius
            )));
        }
        if inflation.inscribed_radius > inflation.inflation_radius {
            let source = match i.inscribed_radius {
                Some(_) => "inflation.inscribed_radius",
                None => "robot_radius (the default inscribed_radius)",
            };
            return Err(ApiError::InvalidRequest(format!(
                "{source} {} must not exceed inflation.inflation_radius {}: cells between the \
                 two would be free although the robot touches an obstacle there",
                inflation.inscribed_radius, inflation.inflation_radius
            )));
        }
        Ok(inflation)
    }
}

/// `value` when it is a finite number from 0 to `max`, else 400 naming `name`.
fn non_negative(value: Option<f64>, name: &str, max: f64) -> Result<Option<f64>, ApiError> {
    match value {
        Some(v) if !(v.is_finite() && (0.0..=max).contains(&v)) => {
            let range = match max {
                f64::MAX => "from 0".to_string(),
                max => format!("from 0 to {max}"),
            };
            Err(ApiError::InvalidRequest(format!(
                "{name} must be a finite number {range}, got {v}"
            )))
        }
        value => Ok(value),
    }
}
