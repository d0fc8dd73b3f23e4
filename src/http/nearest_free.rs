//! `GET /maps/{id}/nearest_free`: the free cell nearest to a point, e.g. to place a task or a
//! parking spot that a robot can actually stand on (and, with `from`, reach).

use super::cost_request::CostRequest;
use super::error::{ApiError, ErrorBody};
use super::lookup::stored_map;
use super::map_variant::{geometry, VariantRequest};
use super::world::{snap_json, Endpoint, ParsedPoint, RequestFrame, RequestPoint, SnapJson};
use super::AppState;
use crate::route::{nearest_free, RoutePoint};
use crate::search::{PlanError, PreparedMap, Scratch, SearchStats, Stop, StopReason};
use axum::extract::rejection::QueryRejection;
use axum::extract::{Path, Query, State};
use axum::routing::get;
use axum::{Json, Router};
use serde::Deserialize;
use std::time::Duration;
use utoipa::IntoParams;

/// The `nearest_free` route.
pub fn router() -> Router<AppState> {
    Router::new().route("/maps/{id}/nearest_free", get(nearest_free_cell))
}

/// The query of `nearest_free`.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct NearestFreeQuery {
    /// Column (cell frame) or world x in metres.
    #[param(example = 4)]
    pub x: String,
    /// Row (cell frame) or world y in metres.
    #[param(example = 2)]
    pub y: String,
    /// `cell` (default) or `world`: the frame of the points and of `max_distance`.
    pub frame: Option<String>,
    /// How far the cell may be, in cells (metres in the world frame), from the point's cell
    /// centre; default: any distance (the scan is at most one pass over the map).
    #[param(example = 3)]
    pub max_distance: Option<f64>,
    /// With `from_y`: only cells reachable from this point (8 neighbours, no corner cutting)
    /// count. It must be a free cell on the map.
    pub from_x: Option<String>,
    /// With `from_x`.
    pub from_y: Option<String>,
    /// As in `/plan`: whether unknown cells count as free. Default `false`.
    pub allow_unknown: Option<bool>,
    /// As in `/plan`: the robot radius in metres; cells within it of an obstacle are not free.
    pub robot_radius: Option<f64>,
    /// As in `/plan`: the robot radius in cells, at most 64.
    pub inflate: Option<u32>,
}

/// Find the free cell nearest to a point.
///
/// The free cell whose centre is nearest (Euclidean) to the centre of the point's cell, within
/// `max_distance`; with `from_x`/`from_y`, the nearest one reachable from there. Ties go to the
/// upper row, then the left column. `distance` is in the request's unit (cells, or metres in
/// the world frame, which adds the cell's centre in metres as `world`).
#[utoipa::path(get, path = "/maps/{id}/nearest_free", tag = "maps",
    params(("id" = String, Path, description = "Map id"), NearestFreeQuery),
    responses(
        (status = 200, description = "The nearest free cell", body = SnapJson,
            example = json!({"cell": {"x": 3, "y": 1}, "distance": 1.0})),
        (status = 400, description = "`invalid_request`: a missing or malformed `x`/`y`, an unknown parameter, a frame other than `cell`/`world`, a `max_distance` that is negative or not a number, only one of `from_x`/`from_y`, an invalid `robot_radius` or `inflate`", body = ErrorBody,
            example = json!({"code": "invalid_request", "message": "max_distance must be a finite number of cells from 0, got -1"})),
        (status = 404, description = "`map_not_found`, or `no_free_cell`: no (reachable) free cell within `max_distance`", body = ErrorBody,
            example = json!({"code": "no_free_cell", "message": "no free cell within 0.5 cells of (2, 1)"})),
        (status = 422, description = "`radius_too_large` (a `robot_radius` over 64 cells at the map's resolution), `start_out_of_bounds` (the point, or `from`, off the map), `start_blocked` (`from` is not free), `no_frame` (metres on a map without a frame), or `plan_timeout`", body = ErrorBody,
            example = json!({"code": "start_out_of_bounds", "message": "(30, 2) is outside the 5 x 3 map"})),
        (status = 503, description = "`overloaded` (with `Retry-After`) or `shutting_down`", body = ErrorBody),
    ))]
pub async fn nearest_free_cell(
    State(state): State<AppState>,
    Path(id): Path<String>,
    query: Result<Query<NearestFreeQuery>, QueryRejection>,
) -> Result<Json<SnapJson>, ApiError> {
    let Query(q) = query.map_err(|e| ApiError::InvalidRequest(e.body_text()))?;
    let frame = RequestFrame::parse(q.frame.as_deref())?;
    let point = ParsedPoint::read(&request_point(&q.x, &q.y, "x", "y")?, "point", frame)?;
    let from = match (&q.from_x, &q.from_y) {
        (None, None) => None,
        (Some(x), Some(y)) => Some(ParsedPoint::read(
            &request_point(x, y, "from_x", "from_y")?,
            "from",
            frame,
        )?),
        _ => {
            return Err(ApiError::InvalidRequest(
                "give both from_x and from_y, or neither".into(),
            ))
        }
    };
    let variant = VariantRequest::read(
        frame,
        q.allow_unknown,
        q.robot_radius,
        q.inflate,
        CostRequest::default(),
    )?;
    let map = stored_map(&state, id).await?;
    let geometry = geometry(&map);
    let max_distance = match q.max_distance {
        None => f64::INFINITY,
        Some(d) => geometry.cells(d, "max_distance", frame)?,
    };
    let around = RoutePoint::cell(geometry.locate(point, Endpoint::Start)?.cell);
    let from = match from {
        Some(p) => Some(geometry.locate(p, Endpoint::Start)?.cell),
        None => None,
    };
    let source = variant.source(&state, &map).await?;
    let timeout = Duration::from_millis(state.config.plan_timeout_ms);
    let work = move |map: &PreparedMap, scratch: &mut Scratch, stop: &Stop| {
        find(map, around, max_distance, from, scratch, stop)
    };
    let (_, found) = state
        .pool
        .run_work(source, "nearest_free", work, timeout)
        .await?;
    let snap = found??.ok_or_else(|| {
        let reachable = match from {
            Some(f) => format!(" reachable from ({}, {})", f.x, f.y),
            None => String::new(),
        };
        let (c, unit) = (around.cell, frame.unit());
        ApiError::NoFreeCell(match q.max_distance {
            Some(d) => format!(
                "no free cell{reachable} within {d} {unit} of ({}, {})",
                c.x, c.y
            ),
            None => format!("no free cell{reachable} on the map"),
        })
    })?;
    Ok(Json(snap_json(&snap, geometry.to_world(frame), frame)))
}

/// The search on the worker: the point's (and `from`'s) bounds and `from`'s freedom checked
/// on the variant, then the scan.
fn find(
    map: &PreparedMap,
    around: RoutePoint,
    max_distance: f64,
    from: Option<crate::grid::Cell>,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<Option<crate::route::Snap>, ApiError> {
    let grid = map.grid();
    for cell in std::iter::once(around.cell).chain(from) {
        if !grid.contains(cell) {
            return Err(ApiError::Plan(PlanError::StartOutOfBounds {
                cell,
                width: grid.width(),
                height: grid.height(),
            }));
        }
    }
    if let Some(from) = from.filter(|&f| !grid.is_free(f)) {
        return Err(ApiError::Plan(PlanError::StartBlocked(from)));
    }
    nearest_free(grid, around, max_distance, from, scratch, stop).map_err(|reason| {
        ApiError::Plan(match reason {
            StopReason::Deadline => PlanError::Timeout(SearchStats::default()),
            StopReason::Cancelled => PlanError::Cancelled(SearchStats::default()),
        })
    })
}

/// A point from two query values, read as JSON numbers (400 naming the parameter).
fn request_point(x: &str, y: &str, x_name: &str, y_name: &str) -> Result<RequestPoint, ApiError> {
    let number = |v: &str, name: &str| {
        v.parse::<serde_json::Number>().map_err(|_| {
            ApiError::InvalidRequest(format!(
                "{name} must be a number, got {:?}",
                crate::grid::shorten(v)
            ))
        })
    };
    Ok(RequestPoint {
        x: number(x, x_name)?,
        y: number(y, y_name)?,
    })
}
