//! `POST /plan`: find a path.

use super::body::{parse_json, read_body};
use super::error::{ApiError, ErrorBody};
use super::maps::MapJson;
use super::AppState;
use crate::grid::{Cell, Grid};
use crate::search::{Algorithm, Heuristic, Neighborhood, Plan, PlanError, Query, SearchStats};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::routing::post;
use axum::{Json, Router};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::{Duration, Instant};
use utoipa::ToSchema;

/// The `/plan` route.
pub fn router() -> Router<AppState> {
    Router::new().route("/plan", post(create_plan))
}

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

/// A planning request: a map (by id or inline), two cells, and search settings.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"map_id": "random-50x50", "start": {"x": 0, "y": 0},
    "goal": {"x": 49, "y": 49}, "algorithm": "astar", "neighborhood": 8,
    "heuristic": "octile", "timeout_ms": 1000}))]
pub struct CreatePlanRequest {
    /// Id of a stored map. Give this or `map`.
    pub map_id: Option<String>,
    /// An inline map for one-shot requests, in either JSON form; it is not stored.
    pub map: Option<MapJson>,
    /// Where the path starts.
    pub start: Point,
    /// Where the path ends.
    pub goal: Point,
    /// `astar` (default) or `dijkstra`.
    #[schema(example = "astar")]
    pub algorithm: Option<String>,
    /// 4 or 8 (default). Diagonal steps never cut corners: both orthogonally adjacent cells must
    /// be free. Costs: 1 straight, √2 diagonal.
    #[schema(example = 8)]
    pub neighborhood: Option<u8>,
    /// `octile` (default on 8), `manhattan` (default on 4), `euclidean`, `chebyshev`, `zero`.
    /// Manhattan on an 8-neighbourhood overestimates, so its result is not guaranteed shortest.
    /// Ignored by `dijkstra`.
    #[schema(example = "octile")]
    pub heuristic: Option<String>,
    /// Deadline for the search in milliseconds, capped by the server's `--plan-timeout-ms`
    /// (also the default).
    #[schema(example = 1000)]
    pub timeout_ms: Option<i64>,
}

const HEURISTICS: [(Heuristic, &str); 5] = [
    (Heuristic::Octile, "octile"),
    (Heuristic::Manhattan, "manhattan"),
    (Heuristic::Euclidean, "euclidean"),
    (Heuristic::Chebyshev, "chebyshev"),
    (Heuristic::Zero, "zero"),
];

impl CreatePlanRequest {
    /// The core query this request asks for, or `invalid_request` saying what is wrong.
    fn query(&self) -> Result<Query, ApiError> {
        let invalid = |m: String| ApiError::InvalidRequest(m);
        let algorithm = match &self.algorithm {
            None => Algorithm::AStar,
            Some(name) => Algorithm::from_name(name).ok_or_else(|| {
                invalid(format!(
                    "unknown algorithm {name:?}; known algorithms: {}",
                    Algorithm::known_names()
                ))
            })?,
        };
        let neighborhood = match self.neighborhood {
            None | Some(8) => Neighborhood::Eight,
            Some(4) => Neighborhood::Four,
            Some(other) => {
                return Err(invalid(format!("neighborhood must be 4 or 8, not {other}")))
            }
        };
        let heuristic = match &self.heuristic {
            None => None,
            Some(name) => Some(
                HEURISTICS
                    .iter()
                    .find(|(_, n)| n == name)
                    .map(|(h, _)| *h)
                    .ok_or_else(|| {
                        let known: Vec<&str> = HEURISTICS.iter().map(|(_, n)| *n).collect();
                        invalid(format!(
                            "unknown heuristic {name:?}; known heuristics: {}",
                            known.join(", ")
                        ))
                    })?,
            ),
        };
        Ok(Query {
            start: self.start.into(),
            goal: self.goal.into(),
            algorithm,
            neighborhood,
            heuristic,
        })
    }

    /// How long the search may run.
    fn timeout(&self, cap: Duration) -> Result<Duration, ApiError> {
        match self.timeout_ms {
            None => Ok(cap),
            Some(ms) if ms < 0 => Err(ApiError::InvalidRequest(format!(
                "timeout_ms must not be negative, got {ms}"
            ))),
            Some(ms) => Ok(Duration::from_millis(ms as u64).min(cap)),
        }
    }
}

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

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

/// A found path.
#[derive(Debug, Serialize, ToSchema)]
pub struct PlanResponse {
    /// The algorithm that ran.
    #[schema(example = "astar")]
    pub algorithm: &'static str,
    /// Whether the path is guaranteed to be a shortest one.
    pub optimal: bool,
    /// The cells from start to goal, each one legal move from the previous.
    pub path: Vec<Point>,
    /// Metrics of the path and the search.
    pub stats: PlanStats,
}

impl PlanResponse {
    fn new(query: &Query, plan: Plan, received: Instant) -> Self {
        let stats = PlanStats {
            path_cost: plan.cost,
            path_nodes: plan.path.len(),
            inflection_nodes: plan.inflection_nodes,
            expanded_nodes: plan.stats.counts.expanded,
            generated_nodes: plan.stats.counts.generated,
            search_time_us: micros(plan.stats.search_time),
            total_time_us: 0.0,
        };
        let mut response = Self {
            algorithm: query.algorithm.name(),
            optimal: plan.optimal,
            path: plan.path.into_iter().map(Point::from).collect(),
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
#[utoipa::path(post, path = "/plan", tag = "plan",
    request_body = CreatePlanRequest,
    responses(
        (status = 200, description = "A path was found", body = PlanResponse),
        (status = 400, description = "`invalid_request`: malformed JSON, missing or mistyped fields, unknown algorithm or heuristic, neighborhood other than 4/8, negative timeout", body = ErrorBody),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 413, description = "`payload_too_large`, or `map_too_large` for an inline map", body = ErrorBody),
        (status = 422, description = "`start_out_of_bounds`, `goal_out_of_bounds`, `start_blocked`, `goal_blocked`, `invalid_map` (inline map), or `no_path` / `plan_timeout` with `stats`", body = ErrorBody),
        (status = 503, description = "`overloaded` (with `Retry-After`) or `shutting_down`", body = ErrorBody),
    ))]
pub async fn create_plan(
    State(state): State<AppState>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<PlanResponse>, ApiError> {
    let received = Instant::now();
    let body = read_body(body, state.config.max_body_bytes)?;
    let mut request: CreatePlanRequest = parse_json(&body)?;
    let query = request.query()?;
    let timeout = request.timeout(Duration::from_millis(state.config.plan_timeout_ms))?;
    let grid = resolve_map(&state, &mut request)?;
    let result = state
        .pool
        .run(grid, query.clone(), received + timeout)
        .await?;
    let stats = match &result {
        Ok(plan) => Some(plan.stats),
        Err(PlanError::NoPath(s) | PlanError::Timeout(s) | PlanError::Cancelled(s)) => Some(*s),
        Err(_) => None,
    };
    if let Some(stats) = stats {
        state.metrics.observe_search(query.algorithm.name(), &stats);
    }
    Ok(Json(PlanResponse::new(&query, result?, received)))
}

/// The grid the request names: a stored map, or its inline one.
fn resolve_map(state: &AppState, request: &mut CreatePlanRequest) -> Result<Arc<Grid>, ApiError> {
    match (request.map_id.take(), request.map.take()) {
        (Some(id), None) => state
            .store
            .get(&id)
            .map(|m| m.grid.clone())
            .ok_or(ApiError::MapNotFound(id)),
        (None, Some(map)) => Ok(Arc::new(map.into_grid(&state.limits())?.0)),
        _ => Err(ApiError::InvalidRequest(
            "give exactly one of `map_id` or `map`".into(),
        )),
    }
}
