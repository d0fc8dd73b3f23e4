//! `POST /plan`: find a path.

use super::body::{parse_json, read_body};
use super::cost_request::CostRequest;
use super::error::{ApiError, ErrorBody};
use super::lookup::stored_map;
use super::map_variant::VariantRequest;
use super::motion_request::{Itinerary, MotionRequest, Timing};
pub use super::plan_request::CreatePlanRequest;
use super::plan_request::{query_settings, RouteRequest};
use super::plan_response::explain_inflated;
pub use super::plan_response::{CurvePoint, LegJson, PlanResponse, PlanStats, RouteShape};
use super::types::MapJson;
use super::world::{Geometry, ToWorld};
use super::AppState;
use crate::draw::plan_svg_with_costs;
use crate::exec::{run_blocking, MapSource};
use crate::grid::{shorten, CostLayer};
use crate::maps::{Mask, Resolved, StoredMap, Variant};
use crate::route::{OnUnreachable, Route};
use crate::search::{Algorithm, Plan, PlanError, PreparedMap, Query, SearchStats};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use axum::Router;
use std::sync::Arc;
use std::time::{Duration, Instant};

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
pub(super) const MAX_INFLATE: u32 = 64;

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
        (status = 400, description = "`invalid_request`: malformed JSON, missing or mistyped fields, unknown algorithm, preset or option value, neighborhood other than 4/8/16/\"16-8\", negative timeout, inflate over 64; a frame other than `cell`/`world`, a cell coordinate that is not a whole number from 0, a world coordinate or tolerance that is not finite, a negative tolerance or `robot_radius`, more than 64 `via` points, `on_unreachable` other than `fail`/`closest`; a `motion` speed that is not a finite number above 0, a `speed_mask` without `motion`, of a `type` other than `percent`/`absolute` or with a base or multiplier that is not finite, an itinerary whose times overflow", body = ErrorBody,
            example = json!({"code": "invalid_request", "message": "goal_tolerance must be a finite number of m from 0, got -0.5"})),
        (status = 404, description = "`map_not_found`: the map, or the `keepout_mask` or `speed_mask` map", body = ErrorBody),
        (status = 413, description = "`payload_too_large`, or `map_too_large` for an inline map", body = ErrorBody),
        (status = 422, description = "`radius_too_large` (a `robot_radius` over 64 cells, or an `inflation_radius` over 256, at the map's resolution), `start_out_of_bounds`, `goal_out_of_bounds`, `via_out_of_bounds`, `start_blocked`, `goal_blocked`, `via_blocked` (also after inflation; with a tolerance, the message names it), `no_frame` (metres on a map without a frame), `mask_mismatch` (a keep-out or speed mask of another size or frame than the map), `invalid_map` (inline map), or `no_path` / `plan_timeout` with `stats`. With `via`, a failed leg adds `last_reached_index` (the index in `via` of the last via point reached, −1 for none)", body = ErrorBody,
            example = json!({"code": "no_path", "message": "leg 2 of 2: the goal cannot be reached from via[0], and no reachable free cell lies within the goal_tolerance of 0.3 m",
                "stats": {"expanded_nodes": 1834, "generated_nodes": 1900, "search_time_us": 210.5}, "last_reached_index": 0})),
        (status = 503, description = "`overloaded` (with `Retry-After`) or `shutting_down`", body = ErrorBody),
        (status = 507, description = "`cache_full`: with `--data-dir`, the map is on disk (evicted from the cache) but the cache cannot hold it now", body = ErrorBody),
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
    let request: CreatePlanRequest = parse_json(&body)?;
    plan_request(&state, request, None, picture, received).await
}

/// Everything `/plan` does with a parsed request, up to its answer: `/plan` itself and each
/// item of `/plan/batch` and variant of `/plan/compare` come through here, so that they answer
/// exactly alike. `map` is the map a batch located once for all its items (whose requests then
/// name none); `None` locates the one the request names.
pub(super) async fn plan_request(
    state: &AppState,
    mut request: CreatePlanRequest,
    map: Option<&Located>,
    picture: bool,
    received: Instant,
) -> Result<Response, ApiError> {
    let costs = CostRequest::try_from(&request)?;
    let mut query = query_settings(&request, &costs)?;
    query.record_expanded = picture;
    let points = RouteRequest::try_from(&request)?;
    let motion = MotionRequest::read(request.motion.as_ref(), request.speed_mask.as_ref())?;
    if costs.is_costed() {
        on_cost_layer(&mut query, &request)?;
    }
    let timeout = timeout(
        &request,
        Duration::from_millis(state.config.plan_timeout_ms),
    )?;
    let inflate = inflate(&request)?;
    let located = match map {
        Some(map) => map.clone(),
        None => locate_map(state, &mut request).await?,
    };
    super::access_log::note_map(match &located {
        Located::Stored(map) => Some(&map.id),
        Located::Inline(_) => None,
    });
    let geometry = located.geometry();
    let settings = VariantRequest {
        frame: points.frame,
        allow_unknown: points.allow_unknown,
        robot_radius: points.robot_radius,
        inflate,
        costs,
    };
    let variant = settings.variant(state, &located).await?;
    let parts = located.prepared().parts();
    let motion = MotionRequest::on_map(motion, state, parts, &geometry, points.frame).await?;
    let route = points.route(query, &geometry)?;
    let inflated_by = variant.inflate;
    // The map before inflation, to tell a point the inflation blocked from a blocked cell.
    let uninflated = (inflated_by > 0).then(|| located.clone());
    let source = located.source(state, variant)?;
    let answer = Answer {
        state,
        timeout,
        picture,
        world: geometry.to_world(points.frame),
        received,
        motion,
    };
    let answered = if points.is_single_search() {
        answer.plan(source, route.query).await
    } else {
        answer.route(source, route, &points).await
    };
    answered.map_err(|e| match &uninflated {
        Some(map) => explain_inflated(e, map.prepared().grid(), inflated_by),
        None => e,
    })
}

/// Adapts the query to a cost layer: `jps` needs uniform costs (400 naming `astar`), so the
/// `balanced` preset, which runs `jps`, runs `astar` there with the same smoothing.
fn on_cost_layer(query: &mut Query, request: &CreatePlanRequest) -> Result<(), ApiError> {
    if query.algorithm != Algorithm::Jps {
        return Ok(());
    }
    if request.algorithm.as_deref() == Some("jps") {
        return Err(ApiError::InvalidRequest(
            "jps needs uniform costs; on a cost layer (inflation, use_map_costs, keepout_mask) \
             use algorithm \"astar\""
                .into(),
        ));
    }
    query.algorithm = Algorithm::AStar;
    Ok(())
}

/// The keep-out mask named `id` (404 `map_not_found` when there is none), checked against the
/// map (422 `mask_mismatch`).
pub(super) async fn keepout_mask(
    state: &AppState,
    id: &str,
    map: &Located,
) -> Result<Mask, ApiError> {
    let mask = stored_map(state, id.to_string()).await?;
    CostLayer::check_mask(map.prepared().parts(), mask.prepared.parts())
        .map_err(|e| ApiError::MaskMismatch(e.to_string()))?;
    Ok(Mask {
        id: mask.id.clone(),
        map: mask.prepared.clone(),
    })
}

/// The `inflate` radius, at most [`MAX_INFLATE`].
fn inflate(request: &CreatePlanRequest) -> Result<u32, ApiError> {
    match request.inflate.unwrap_or(0) {
        radius if radius > MAX_INFLATE => Err(ApiError::InvalidRequest(format!(
            "inflate must be at most {MAX_INFLATE} cells, got {radius}"
        ))),
        radius => Ok(radius),
    }
}

/// How a plan is run and answered, once the request is understood and its map found.
struct Answer<'a> {
    state: &'a AppState,
    timeout: Duration,
    picture: bool,
    /// For world-frame requests: the map's frame, to answer in metres too.
    world: Option<ToWorld<'a>>,
    received: Instant,
    /// With `motion`: how to time the plan.
    motion: Option<Timing>,
}

impl Answer<'_> {
    /// One search: the plain plan, exactly as before routes existed.
    async fn plan(self, source: MapSource, query: Query) -> Result<Response, ApiError> {
        let (map, result) = self
            .state
            .pool
            .run(source, query.clone(), self.timeout)
            .await?;
        self.observe(&query, result.as_ref().map(|p| &p.stats));
        let plan = result?;
        if self.picture {
            return draw(map, query, plan).await;
        }
        let itinerary = self.itinerary(&[&plan])?;
        let response = PlanResponse::new(&query, plan, self.world, self.received);
        json_response(&response.timed(itinerary))
    }

    /// Several searches (via points, snapping, the closest cell) as one job.
    async fn route(
        self,
        source: MapSource,
        route: Route,
        points: &RouteRequest,
    ) -> Result<Response, ApiError> {
        let shape = RouteShape {
            via: route.via.len(),
            closest: route.on_unreachable == OnUnreachable::Closest,
            frame: points.frame,
        };
        let query = route.query.clone();
        let (map, result) = self
            .state
            .pool
            .run_route(source, route, self.timeout)
            .await?;
        let stats = result.as_ref().map(|r| &r.plan.stats);
        self.observe(&query, stats.map_err(|e| &e.error));
        let planned = result.map_err(|e| points.failed(e))?;
        if self.picture {
            return draw(map, query, planned.plan).await;
        }
        let legs: Vec<&Plan> = planned.legs.iter().map(|l| &l.plan).collect();
        let itinerary = self.itinerary(&legs)?;
        let response = PlanResponse::route(&query, planned, shape, self.world, self.received);
        json_response(&response.timed(itinerary))
    }

    /// The timed itinerary along `legs`, with `motion`.
    fn itinerary(&self, legs: &[&Plan]) -> Result<Option<Itinerary>, ApiError> {
        let timing = self.motion.as_ref();
        timing.map(|m| m.itinerary(legs, self.world)).transpose()
    }

    /// Counts a search (or a route's searches) in the metrics, when it ran.
    fn observe(&self, query: &Query, result: Result<&SearchStats, &PlanError>) {
        let stats = match result {
            Ok(stats) => Some(stats),
            Err(PlanError::NoPath(s) | PlanError::Timeout(s) | PlanError::Cancelled(s)) => Some(s),
            Err(_) => None,
        };
        if let Some(stats) = stats {
            self.state
                .metrics
                .observe_search(query.algorithm.name(), stats);
            super::access_log::note_search(query.algorithm.name(), stats.counts.expanded);
        }
    }
}

/// A picture of the plan, drawn off the async threads: a large map takes milliseconds.
async fn draw(
    map: Option<Arc<PreparedMap>>,
    query: Query,
    plan: Plan,
) -> Result<Response, ApiError> {
    // A plan came back, so the worker had the map.
    let map = map.ok_or_else(|| ApiError::Internal("a plan without its map".into()))?;
    run_blocking(move || picture_response(&map, &query, &plan))
        .await
        .map_err(ApiError::from)
}

/// `response` as JSON, written into one buffer sized from the path lengths: axum's `Json`
/// starts at 128 bytes and grows by doubling, three reallocations and copies for a typical plan.
fn json_response(response: &PlanResponse) -> Result<Response, ApiError> {
    let mut body = Vec::with_capacity(response.estimated_json_bytes());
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
pub(super) fn wants_svg(raw_query: Option<&str>, headers: &HeaderMap) -> Result<bool, ApiError> {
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

/// The picture, with the cost layer shaded under the path when the plan ran on one.
fn picture_response(map: &PreparedMap, query: &Query, plan: &Plan) -> Response {
    let image = plan_svg_with_costs(map.grid(), map.costs().map(|c| &**c), query, plan);
    ([(header::CONTENT_TYPE, "image/svg+xml")], image).into_response()
}

/// The map a request names, before its variant is chosen: the variant depends on the map's
/// frame (`robot_radius` in metres), and the points are placed with its size and frame.
/// Cheap to clone, so that a batch locates its map once for all its items.
#[derive(Clone)]
pub(super) enum Located {
    /// A stored map.
    Stored(Arc<StoredMap>),
    /// An inline map, parsed.
    Inline(Arc<PreparedMap>),
}

/// The map the request names — a stored map or its inline one (parsed on the blocking
/// threads; it is not stored).
async fn locate_map(
    state: &AppState,
    request: &mut CreatePlanRequest,
) -> Result<Located, ApiError> {
    locate(state, request.map_id.take(), request.map.take()).await
}

/// [`locate_map`] for a map named by id or given inline: exactly one of them.
pub(super) async fn locate(
    state: &AppState,
    map_id: Option<String>,
    map: Option<MapJson>,
) -> Result<Located, ApiError> {
    match (map_id, map) {
        (Some(id), None) => Ok(Located::Stored(stored_map(state, id).await?)),
        (None, Some(map)) => {
            // Inline maps are parsed for one request and dropped: a smaller limit of their own.
            let mut limits = state.limits();
            limits.max_cells = limits.max_cells.min(state.config.max_inline_cells);
            let data = run_blocking(move || map.into_map(&limits).map(|(data, _)| data));
            Ok(Located::Inline(Arc::new(PreparedMap::plain_data(
                data.await??,
            ))))
        }
        _ => Err(ApiError::InvalidRequest(
            "give exactly one of `map_id` or `map`".into(),
        )),
    }
}

impl Located {
    pub(super) fn prepared(&self) -> &PreparedMap {
        match self {
            Located::Stored(map) => &map.prepared,
            Located::Inline(map) => map,
        }
    }

    pub(super) fn geometry(&self) -> Geometry {
        let map = self.prepared();
        Geometry {
            width: map.grid().width(),
            height: map.grid().height(),
            frame: map.frame().copied(),
        }
    }

    /// The map in `variant`. A stored map's variants are cached by the store; one not cached
    /// yet is built by the planning worker, within the plan's deadline (an inflation takes
    /// seconds on a large map). An inline map is inflated by the worker likewise.
    pub(super) fn source(self, state: &AppState, variant: Variant) -> Result<MapSource, ApiError> {
        match self {
            Located::Stored(map) => match variant.normalised_for(&map.prepared) {
                variant if variant.is_base() => Ok(MapSource::Ready(map.prepared.clone())),
                variant => match state.store.resolve(&map.id, variant) {
                    None => Err(ApiError::MapNotFound(map.id.clone())),
                    Some(Resolved::Ready(map)) => Ok(MapSource::Ready(map)),
                    Some(Resolved::Pending(pending)) => {
                        Ok(MapSource::Build(Box::new(move |stop| {
                            pending.build_until(stop)
                        })))
                    }
                },
            },
            Located::Inline(map) => match variant.normalised_for(&map) {
                variant if variant.is_base() => Ok(MapSource::Ready(map)),
                variant => Ok(MapSource::Build(Box::new(move |stop| {
                    variant.build_until(&map, stop).map(Arc::new)
                }))),
            },
        }
    }
}
