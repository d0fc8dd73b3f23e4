//! `POST /plan`: find a path.

use super::body::{parse_json, read_body};
use super::error::{ApiError, ErrorBody};
pub use super::plan_request::CreatePlanRequest;
use super::types::{micros, Point};
use super::AppState;
use crate::draw::plan_svg;
use crate::exec::{run_blocking, MapSource};
use crate::grid::{shorten, Grid};
use crate::maps::{Resolved, Variant};
use crate::search::{Plan, PlanError, PreparedMap, Query};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use axum::Router;
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};
use utoipa::ToSchema;

/// The `/plan` route.
pub fn router() -> Router<AppState> {
    Router::new().route("/plan", post(create_plan))
}

/// How long the search may run: the request's `timeout_ms`, capped by the server.
fn timeout(request: &CreatePlanRequest, cap: Duration) -> Result<Duration, ApiError> {
    match request.timeout_ms {
        None => Ok(cap),
        Some(ms) if ms < 0 => Err(ApiError::InvalidRequest(format!(
            "timeout_ms must not be negative, got {ms}"
        ))),
        Some(ms) => Ok(Duration::from_millis(ms as u64).min(cap)),
    }
}

/// Largest accepted `inflate` radius, in cells.
const MAX_INFLATE: u32 = 64;

/// The paper's five metrics plus generated nodes.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"path_cost": 52.38, "path_nodes": 45, "inflection_nodes": 7,
    "expanded_nodes": 812, "generated_nodes": 2301, "search_time_us": 93.1, "total_time_us": 120.4}))]
pub struct PlanStats {
    /// Path length in cells: 1 per straight step, √2 per diagonal.
    pub path_cost: f64,
    /// Number of cells on the path, start and goal included.
    pub path_nodes: usize,
    /// Number of direction changes along the path (the paper's "inflection nodes").
    pub inflection_nodes: usize,
    /// Nodes expanded by the search (the paper's "traversal nodes").
    pub expanded_nodes: u64,
    /// Nodes put on the open list.
    pub generated_nodes: u64,
    /// Microseconds spent in the search.
    pub search_time_us: f64,
    /// Microseconds from receiving the request to building the response.
    pub total_time_us: f64,
    /// Length of the smoothed curve, with `smoothing: "bezier"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed_length: Option<f64>,
    /// Whether the 16-8 neighbourhood found no path and all 16 moves were used instead.
    pub fallback_used: bool,
    /// Where the two searches met, for bidirectional search.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub meeting_node: Option<Point>,
    /// Nodes expanded by the forward search, for bidirectional search.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expanded_forward: Option<u64>,
    /// Nodes expanded by the backward search, for bidirectional search.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expanded_backward: Option<u64>,
}

/// A point of a smoothed curve, in cell coordinates: cell centres are at whole numbers.
#[derive(Debug, Serialize, ToSchema)]
pub struct CurvePoint {
    /// Column coordinate.
    pub x: f64,
    /// Row coordinate.
    pub y: f64,
}

/// A found path.
#[derive(Debug, Serialize, ToSchema)]
pub struct PlanResponse {
    /// The algorithm that ran.
    #[schema(example = "astar")]
    pub algorithm: &'static str,
    /// Whether the path is guaranteed to be a shortest one.
    pub optimal: bool,
    /// The cells from start to goal found by the search, each one legal move from the previous.
    pub path: Vec<Point>,
    /// The path after co-linear node removal (Eq. 14), with `smoothing` `collinear` or `bezier`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<Point>>,
    /// The Bezier-smoothed curve (Eq. 15) from start to goal, sampled at most 0.1 cells apart
    /// and collision-free, with `smoothing: "bezier"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed: Option<Vec<CurvePoint>>,
    /// Metrics of the path and the search.
    pub stats: PlanStats,
}

impl PlanResponse {
    /// The response for `plan`, timed from `received`.
    pub fn new(query: &Query, plan: Plan, received: Instant) -> Self {
        let stats = PlanStats {
            path_cost: plan.cost,
            path_nodes: plan.path.len(),
            inflection_nodes: plan.inflection_nodes,
            expanded_nodes: plan.stats.counts.expanded,
            generated_nodes: plan.stats.counts.generated,
            search_time_us: micros(plan.stats.search_time),
            total_time_us: 0.0,
            smoothed_length: plan.smoothed.as_deref().map(crate::path::polyline_length),
            fallback_used: plan.fallback_used,
            meeting_node: plan.meeting.map(Point::from),
            expanded_forward: plan.expanded_per_direction.map(|e| e[0]),
            expanded_backward: plan.expanded_per_direction.map(|e| e[1]),
        };
        let mut response = Self {
            algorithm: query.algorithm.name(),
            optimal: plan.optimal,
            path: plan.path.into_iter().map(Point::from).collect(),
            waypoints: plan
                .waypoints
                .map(|w| w.into_iter().map(Point::from).collect()),
            smoothed: plan
                .smoothed
                .map(|c| c.into_iter().map(|(x, y)| CurvePoint { x, y }).collect()),
            stats,
        };
        response.stats.total_time_us = micros(received.elapsed());
        response
    }
}

/// Plan a path.
///
/// The search runs on the planning pool, at most `--max-concurrent-plans` at once with a
/// bounded queue behind them; it stops at its deadline or when the client disconnects.
/// With `?format=svg` (or `Accept: image/svg+xml`) the answer is a picture of the plan in the
/// style of the paper's figures instead: free and blocked cells, start green, goal blue,
/// expanded nodes (forward circles, backward triangles), the path red, the smoothed curve green.
#[utoipa::path(post, path = "/plan", tag = "plan",
    request_body = CreatePlanRequest,
    params(("format" = Option<String>, Query, description = "`svg` for a picture instead of JSON")),
    responses(
        (status = 200, description = "A path was found (JSON, or an SVG picture with `format=svg`)",
            content((PlanResponse = "application/json"), (String = "image/svg+xml"))),
        (status = 400, description = "`invalid_request`: malformed JSON, missing or mistyped fields, unknown algorithm, preset or option value, neighborhood other than 4/8/16/\"16-8\", negative timeout, inflate over 64", body = ErrorBody),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 413, description = "`payload_too_large`, or `map_too_large` for an inline map", body = ErrorBody),
        (status = 422, description = "`start_out_of_bounds`, `goal_out_of_bounds`, `start_blocked`, `goal_blocked` (also after inflation), `invalid_map` (inline map), or `no_path` / `plan_timeout` with `stats`", body = ErrorBody),
        (status = 503, description = "`overloaded` (with `Retry-After`) or `shutting_down`", body = ErrorBody),
    ))]
pub async fn create_plan(
    State(state): State<AppState>,
    RawQuery(raw_query): RawQuery,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let received = Instant::now();
    let picture = wants_svg(raw_query.as_deref(), &headers)?;
    let body = read_body(body, state.config.max_body_bytes)?;
    let mut request: CreatePlanRequest = parse_json(&body)?;
    let mut query = Query::try_from(&request)?;
    query.record_expanded = picture;
    let timeout = timeout(
        &request,
        Duration::from_millis(state.config.plan_timeout_ms),
    )?;
    let map = resolve_map(&state, &mut request).await?;
    let (map, result) = state.pool.run(map, query.clone(), timeout).await?;
    let stats = match &result {
        Ok(plan) => Some(plan.stats),
        Err(PlanError::NoPath(s) | PlanError::Timeout(s) | PlanError::Cancelled(s)) => Some(*s),
        Err(_) => None,
    };
    if let Some(stats) = stats {
        state.metrics.observe_search(query.algorithm.name(), &stats);
    }
    let plan = result?;
    if picture {
        // A picture of a large map takes milliseconds to draw: off the async threads too.
        // A plan came back, so the worker had the map.
        let map = map.ok_or_else(|| ApiError::Internal("a plan without its map".into()))?;
        return run_blocking(move || picture_response(map.grid(), &query, &plan))
            .await
            .map_err(ApiError::from);
    }
    json_response(&PlanResponse::new(&query, plan, received))
}

/// `response` as JSON, written into one buffer sized from the path lengths: axum's `Json`
/// starts at 128 bytes and grows by doubling, three reallocations and copies for a typical plan.
fn json_response(response: &PlanResponse) -> Result<Response, ApiError> {
    // About 20 bytes per `{"x":..,"y":..}`, 48 per float point, 320 for the stats.
    let estimate = 320
        + 20 * response.path.len()
        + 20 * response.waypoints.as_ref().map_or(0, Vec::len)
        + 48 * response.smoothed.as_ref().map_or(0, Vec::len);
    let mut body = Vec::with_capacity(estimate);
    // Writing into memory fails only if a value cannot be serialised, which none of these can;
    // should that ever change, the client gets a 500, not a dropped connection.
    serde_json::to_writer(&mut body, response)
        .map_err(|e| ApiError::Internal(format!("serialising the plan: {e}")))?;
    Ok((
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        body,
    )
        .into_response())
}

/// Whether the client asked for a picture.
fn wants_svg(raw_query: Option<&str>, headers: &HeaderMap) -> Result<bool, ApiError> {
    let mut format = None;
    for pair in raw_query.unwrap_or("").split('&').filter(|p| !p.is_empty()) {
        format = match pair.split_once('=') {
            Some(("format", "svg")) => Some(true),
            Some(("format", "json")) => Some(false),
            _ => {
                return Err(ApiError::InvalidRequest(format!(
                    "unknown query parameter {:?}; only format=svg or format=json",
                    shorten(pair)
                )))
            }
        };
    }
    if let Some(svg) = format {
        return Ok(svg);
    }
    let accept = headers
        .get(header::ACCEPT)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    Ok(accept.contains("image/svg+xml"))
}

fn picture_response(grid: &Grid, query: &Query, plan: &Plan) -> Response {
    let image = plan_svg(grid, query, plan);
    ([(header::CONTENT_TYPE, "image/svg+xml")], image).into_response()
}

/// The map the request names — a stored map or its inline one — in the variant it asks for.
///
/// A stored map's variants are cached by the store; one not cached yet is built by the planning
/// worker, within the plan's deadline (an inflation takes seconds on a large map). An inline map
/// is parsed on the blocking threads and inflated by the worker likewise.
async fn resolve_map(
    state: &AppState,
    request: &mut CreatePlanRequest,
) -> Result<MapSource, ApiError> {
    let radius = request.inflate.unwrap_or(0);
    if radius > MAX_INFLATE {
        return Err(ApiError::InvalidRequest(format!(
            "inflate must be at most {MAX_INFLATE} cells, got {radius}"
        )));
    }
    let variant = Variant {
        inflate: radius,
        allow_unknown: false,
    };
    match (request.map_id.take(), request.map.take()) {
        (Some(id), None) => match state.store.resolve(&id, variant) {
            None => Err(ApiError::MapNotFound(id)),
            Some(Resolved::Ready(map)) => Ok(MapSource::Ready(map)),
            Some(Resolved::Pending(pending)) => Ok(MapSource::Build(Box::new(move |stop| {
                pending.build_until(stop)
            }))),
        },
        (None, Some(map)) => {
            // Inline maps are parsed for one request and dropped: a smaller limit of their own.
            let mut limits = state.limits();
            limits.max_cells = limits.max_cells.min(state.config.max_inline_cells);
            let data = run_blocking(move || map.into_map(&limits).map(|(data, _)| data));
            let prepared = PreparedMap::plain_data(data.await??);
            let variant = variant.normalised_for(&prepared);
            if variant.is_base() {
                return Ok(MapSource::Ready(Arc::new(prepared)));
            }
            Ok(MapSource::Build(Box::new(move |stop| {
                variant.build_until(&prepared, stop).map(Arc::new)
            })))
        }
        _ => Err(ApiError::InvalidRequest(
            "give exactly one of `map_id` or `map`".into(),
        )),
    }
}
