//! The map variant a `/table` or `nearest_free` request plans on, resolved as `POST /plan`
//! resolves it: the same settings (`allow_unknown`, `inflate`, `robot_radius`, the costmap
//! fields) checked by the same functions ([`CostRequest`]) and turned into a variant by the
//! same one, [`VariantRequest::variant`], which `/plan` itself calls, so a request with the same
//! settings gets the very map — the same cache entry — `/plan` uses.
//! The map's geometry, the keep-out lookup and the cache resolution are `/plan`'s own
//! ([`Located`], [`keepout_mask`]).

use super::cost_request::CostRequest;
use super::error::ApiError;
use super::plan::MAX_INFLATE;
use super::plan::{keepout_mask, Located};
use super::world::{Geometry, RequestFrame};
use super::AppState;
use crate::exec::MapSource;
use crate::maps::{StoredMap, Variant};
use std::sync::Arc;

/// The variant settings of a request, read and checked before the map is looked at.
#[derive(Debug, Clone, Default)]
pub struct VariantRequest {
    /// The frame of the request's points and lengths.
    pub frame: RequestFrame,
    /// Whether unknown cells are traversable.
    pub allow_unknown: bool,
    /// Robot radius in metres.
    pub robot_radius: Option<f64>,
    /// Robot radius in cells.
    pub inflate: u32,
    /// The costmap settings.
    pub costs: CostRequest,
}

impl VariantRequest {
    /// The settings, each checked as `/plan` checks it (400 `invalid_request`).
    pub fn read(
        frame: RequestFrame,
        allow_unknown: Option<bool>,
        robot_radius: Option<f64>,
        inflate: Option<u32>,
        costs: CostRequest,
    ) -> Result<Self, ApiError> {
        if let Some(r) = robot_radius {
            if !(r.is_finite() && r >= 0.0) {
                return Err(ApiError::InvalidRequest(format!(
                    "robot_radius must be a finite number of metres from 0, got {r}"
                )));
            }
        }
        let inflate = inflate.unwrap_or(0);
        if inflate > MAX_INFLATE {
            return Err(ApiError::InvalidRequest(format!(
                "inflate must be at most {MAX_INFLATE} cells, got {inflate}"
            )));
        }
        Ok(Self {
            frame,
            allow_unknown: allow_unknown.unwrap_or(false),
            robot_radius,
            inflate,
            costs,
        })
    }

    /// The inflation radius in cells: `inflate`, or the robot radius in cells
    /// (⌈radius / resolution⌉, less a hair so that 0.25 m at 0.05 m is 5 cells, not 6) if
    /// that is larger; at most [`MAX_INFLATE`] (422 `radius_too_large` beyond: the map's
    /// resolution decides; 422 `no_frame` for a radius on a map without a frame).
    fn inflation(&self, geometry: &Geometry) -> Result<u32, ApiError> {
        let Some(radius) = self.robot_radius else {
            return Ok(self.inflate);
        };
        let resolution = geometry.frame_for("robot_radius")?.resolution();
        let cells = (radius / resolution - 1e-9).ceil().max(0.0);
        if cells > f64::from(MAX_INFLATE) {
            return Err(ApiError::RadiusTooLarge(format!(
                "robot_radius {radius} m is {cells} cells at {resolution} m a cell; \
                 at most {MAX_INFLATE} cells"
            )));
        }
        Ok(self.inflate.max(cells as u32))
    }

    /// The variant these settings select on `located`: `/plan`'s rule, written only here (a
    /// keep-out mask is looked up and checked first: 404, 422 `mask_mismatch`; a robot radius
    /// on a map without a frame is 422 `no_frame`, on a cost layer too, where it sets the
    /// inscribed radius instead of growing the obstacles).
    pub(super) async fn variant(
        &self,
        state: &AppState,
        located: &Located,
    ) -> Result<Variant, ApiError> {
        let geometry = located.geometry();
        let mask = match self.costs.keepout_mask() {
            Some(id) => Some(keepout_mask(state, id, located).await?),
            None => None,
        };
        // Checked either way, so that a robot radius on a map without a frame is always 422.
        let grown = self.inflation(&geometry)?;
        Ok(Variant {
            inflate: if self.costs.takes_robot_radius() {
                self.inflate
            } else {
                grown
            },
            allow_unknown: self.allow_unknown,
            costs: self.costs.variant(&geometry, self.robot_radius, mask)?,
        })
    }

    /// The map `map` in this variant ([`variant`](Self::variant)): ready, or to be built by the
    /// planning worker under the request's deadline.
    pub async fn source(
        &self,
        state: &AppState,
        map: &Arc<StoredMap>,
    ) -> Result<MapSource, ApiError> {
        let located = Located::Stored(map.clone());
        let variant = self.variant(state, &located).await?;
        located.source(state, variant)
    }
}

/// A stored map's size and frame.
pub fn geometry(map: &Arc<StoredMap>) -> Geometry {
    Located::Stored(map.clone()).geometry()
}
