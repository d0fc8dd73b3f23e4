//! `POST /plan/compare`: the paper's tables as an API — one start, goal and map, several
//! option sets side by side, each variant's plan and its change against the first in the
//! paper's five metrics ([`PaperMetrics`], as `gridplan paper` counts them).
//!
//! Each variant is answered by `/plan`'s own code ([`super::plan_items`]), its `plan` or
//! `error` exactly `/plan`'s; `?format=svg` draws every variant's path over one map picture
//! ([`crate::draw::compare_svg`]).

use super::body::{parse_json, read_body};
use super::error::{ApiError, ErrorBody};
use super::plan::{locate, wants_svg, PlanResponse};
use super::plan_items::{answer_all, json_answer, merged, refuse_batch_keys, write_json, PlanBody};
use super::types::{MapJson, Point};
use super::world::RequestPoint;
use super::AppState;
use crate::draw::{compare_svg, ComparedPath};
use crate::exec::run_blocking;
use crate::grid::{shorten, Cell, Grid};
use crate::search::{Change, PaperDelta, PaperMetrics};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use axum::Router;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::time::Instant;
use utoipa::ToSchema;

/// The `/plan/compare` route.
pub fn router() -> Router<AppState> {
    Router::new().route("/plan/compare", post(compare_plans))
}

/// Fewest and most variants in one comparison.
const MIN_VARIANTS: usize = 2;
const MAX_VARIANTS: usize = 16;
/// Longest variant name, in characters (it is echoed and drawn in the legend).
const MAX_NAME_CHARS: usize = 100;

/// Keys of the shared request that a variant's options may not set.
const SHARED_KEYS: [&str; 2] = ["start", "goal"];

/// One start and goal on one map, planned with each variant's options.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"map_id": "random-50x50", "start": {"x": 0, "y": 0},
    "goal": {"x": 49, "y": 49}, "variants": [
        {"name": "traditional", "options": {"algorithm": "astar", "heuristic": "manhattan",
            "corner_rule": "paper", "open_list": "list"}},
        {"name": "improved", "options": {"algorithm": "improved_astar"}}]}))]
pub struct ComparePlansRequest {
    /// Id of a stored map. Give this or `map`.
    pub map_id: Option<String>,
    /// An inline map, parsed once for all the variants; it is not stored.
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub map: Option<MapJson>,
    /// Where every variant's path starts.
    #[schema(value_type = RequestPoint)]
    pub start: Option<Value>,
    /// Where every variant's path ends.
    #[schema(value_type = RequestPoint)]
    pub goal: Option<Value>,
    /// 2 to 16 option sets; the first is the baseline of every `delta`.
    pub variants: Vec<CompareVariant>,
}

/// One option set to compare.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CompareVariant {
    /// A name for the answer and the picture's legend: unique, 1 to 100 characters.
    #[schema(example = "improved")]
    pub name: String,
    /// Any `POST /plan` option (not `map_id`, `map`, `start` or `goal`, which are shared).
    #[schema(value_type = Object)]
    pub options: Option<Map<String, Value>>,
}

/// One metric's change against the first variant.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"difference": -38.0, "percent": -46.9}))]
pub struct ChangeJson {
    /// This variant's figure minus the first's.
    pub difference: f64,
    /// The difference in percent of the first's figure (the paper's Δ); `null` when that is 0.
    pub percent: Option<f64>,
}

/// The paper's five metrics, each against the first variant's.
#[derive(Debug, Serialize, ToSchema)]
pub struct CompareDelta {
    /// Of `stats.search_time_us`.
    pub search_time_us: ChangeJson,
    /// Of `stats.path_cost`.
    pub path_cost: ChangeJson,
    /// Of `stats.expanded_nodes`.
    pub expanded_nodes: ChangeJson,
    /// Of `stats.path_nodes`.
    pub path_nodes: ChangeJson,
    /// Of `stats.inflection_nodes`.
    pub inflection_nodes: ChangeJson,
}

/// One variant's answer.
#[derive(Debug, Serialize, ToSchema)]
pub struct ComparedVariant {
    /// The variant's name.
    pub name: String,
    /// The status `POST /plan` answers for this variant alone: 200 with `plan`, else the
    /// error's with `error`.
    pub status: u16,
    /// `POST /plan`'s answer.
    pub plan: Option<PlanResponse>,
    /// `POST /plan`'s error, with its usual code and, for failed searches, `stats`.
    pub error: Option<ErrorBody>,
    /// The change against the first variant (all zero for the first itself); `null` when
    /// this variant or the first has no plan.
    pub delta: Option<CompareDelta>,
}

/// The variants side by side, in request order.
#[derive(Debug, Serialize, ToSchema)]
pub struct ComparePlansResponse {
    /// One per variant, in the order of `variants`.
    pub variants: Vec<ComparedVariant>,
}

/// Compare option sets on one start, goal and map.
///
/// Every variant is answered exactly as `POST /plan` would answer its options with the shared
/// map, start and goal; `delta` gives its change against the first variant in the paper's
/// five metrics (search time, path cost, expanded nodes, path nodes, inflection nodes), as
/// `gridplan paper` tabulates them. A failed variant does not fail the comparison. With
/// `?format=svg` (or `Accept: image/svg+xml`) the answer is one picture of the map with every
/// variant's path in its own colour and a legend of the names (failed variants are named
/// "(no path)").
#[utoipa::path(post, path = "/plan/compare", tag = "plan",
    request_body = ComparePlansRequest,
    params(("format" = Option<String>, Query, description = "`svg` for a picture instead of JSON")),
    responses(
        (status = 200, description = "Every variant answered (JSON, or an SVG picture with `format=svg`)",
            content((ComparePlansResponse = "application/json"), (String = "image/svg+xml")),
            example = json!({"variants": [
                {"name": "astar", "status": 200, "plan": {"algorithm": "astar", "optimal": true,
                    "path": [{"x": 0, "y": 0}, {"x": 1, "y": 1}], "stats": {"path_cost": 1.41,
                    "path_nodes": 2, "inflection_nodes": 0, "expanded_nodes": 1, "generated_nodes": 8,
                    "search_time_us": 3.0, "total_time_us": 50.2, "fallback_used": false}},
                 "delta": {"search_time_us": {"difference": 0.0, "percent": 0.0},
                    "path_cost": {"difference": 0.0, "percent": 0.0},
                    "expanded_nodes": {"difference": 0.0, "percent": 0.0},
                    "path_nodes": {"difference": 0.0, "percent": 0.0},
                    "inflection_nodes": {"difference": 0.0, "percent": null}}}]})),
        (status = 400, description = "`invalid_request`: malformed JSON, fewer than 2 or more than 16 variants, a missing `start` or `goal`, an empty, over-long (100 characters) or repeated name, `map_id`, `map`, `start` or `goal` in a variant's options, both or neither of `map_id` and `map`, an unknown query parameter", body = ErrorBody,
            example = json!({"code": "invalid_request", "message": "variants must hold 2 to 16 variants, got 17"})),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 413, description = "`payload_too_large`, or `map_too_large` for an inline map", body = ErrorBody),
        (status = 422, description = "`invalid_map` (inline map)", body = ErrorBody),
        (status = 503, description = "`overloaded` (with `Retry-After`): the planning queue refused a variant; or `shutting_down`", body = ErrorBody),
        (status = 507, description = "`cache_full`: with `--data-dir`, the map is on disk but the cache cannot hold it now", body = ErrorBody),
    ))]
pub async fn compare_plans(
    State(state): State<AppState>,
    RawQuery(raw_query): RawQuery,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let received = Instant::now();
    let picture = wants_svg(raw_query.as_deref(), &headers)?;
    let body = read_body(body, state.config.max_body_bytes)?;
    let request: ComparePlansRequest = parse_json(&body)?;
    let (names, requests) = variant_requests(&request)?;
    let shared = (request.start, request.goal);
    let map = locate(&state, request.map_id, request.map).await?;
    let answers = answer_all(&state, &map, requests, received).await?;
    let plans: Vec<Option<Compared>> = answers
        .iter()
        .map(|a| {
            a.succeeded()
                .then(|| serde_json::from_slice(&a.body).ok())?
        })
        .collect();
    if picture {
        let ends = endpoints(&plans, (&shared.0, &shared.1), map.prepared().grid());
        let paths: Vec<(String, Vec<Cell>)> = names
            .iter()
            .zip(&plans)
            .map(|(name, plan)| match plan {
                Some(plan) => (name.clone(), plan.cells()),
                None => (format!("{name} (no path)"), Vec::new()),
            })
            .collect();
        let image = run_blocking(move || {
            let compared: Vec<ComparedPath> = paths
                .iter()
                .map(|(name, path)| ComparedPath { name, path })
                .collect();
            compare_svg(map.prepared().grid(), ends, &compared)
        })
        .await?;
        return Ok(([(header::CONTENT_TYPE, "image/svg+xml")], image).into_response());
    }
    let base = plans
        .first()
        .and_then(Option::as_ref)
        .map(Compared::metrics);
    let mut out = Vec::with_capacity(answers.iter().map(|a| a.body.len() + 512).sum());
    out.extend_from_slice(b"{\"variants\":[");
    for (i, ((name, answer), plan)) in names.iter().zip(&answers).zip(&plans).enumerate() {
        if i > 0 {
            out.push(b',');
        }
        out.extend_from_slice(b"{\"name\":");
        write_json(&mut out, name);
        let field = if answer.succeeded() { "plan" } else { "error" };
        let head = format!(",\"status\":{},\"{field}\":", answer.status.as_u16());
        out.extend_from_slice(head.as_bytes());
        out.extend_from_slice(&answer.body);
        out.extend_from_slice(b",\"delta\":");
        let delta = plan
            .as_ref()
            .zip(base.as_ref())
            .map(|(plan, base)| CompareDelta::from(plan.metrics().against(base)));
        write_json(&mut out, &delta);
        out.push(b'}');
    }
    out.extend_from_slice(b"]}");
    Ok(json_answer(out))
}

/// The variants' names and their `/plan` bodies (without the map), every rule of the
/// comparison checked (400).
fn variant_requests(
    request: &ComparePlansRequest,
) -> Result<(Vec<String>, Vec<PlanBody>), ApiError> {
    let count = request.variants.len();
    if !(MIN_VARIANTS..=MAX_VARIANTS).contains(&count) {
        return Err(ApiError::InvalidRequest(format!(
            "variants must hold {MIN_VARIANTS} to {MAX_VARIANTS} variants, got {count}"
        )));
    }
    let mut shared = Map::new();
    for (key, point) in [("start", &request.start), ("goal", &request.goal)] {
        match point {
            // Checked here, once: a bad point is the comparison's 400, not every variant's.
            Some(point) if !point.is_null() => {
                RequestPoint::deserialize(point).map_err(|e| {
                    ApiError::InvalidRequest(format!(
                        "invalid `{key}`: {}",
                        shorten(&e.to_string())
                    ))
                })?;
                shared.insert(key.into(), point.clone())
            }
            _ => return Err(ApiError::InvalidRequest(format!("missing field `{key}`"))),
        };
    }
    let mut names: Vec<String> = Vec::with_capacity(count);
    let mut requests = Vec::with_capacity(count);
    for (i, variant) in request.variants.iter().enumerate() {
        let name = &variant.name;
        if name.is_empty() || name.chars().count() > MAX_NAME_CHARS {
            return Err(ApiError::InvalidRequest(format!(
                "variants[{i}].name must be 1 to {MAX_NAME_CHARS} characters"
            )));
        }
        if names.contains(name) {
            return Err(ApiError::InvalidRequest(format!(
                "variants[{i}].name {:?} is used twice; names must be unique",
                shorten(name)
            )));
        }
        let options = variant.options.clone().unwrap_or_default();
        let what = format!("variants[{i}].options");
        refuse_batch_keys(&options, &what)?;
        if let Some(key) = SHARED_KEYS.iter().find(|k| options.contains_key(**k)) {
            return Err(ApiError::InvalidRequest(format!(
                "{what} may not set `{key}`: every variant plans from the same start to the \
                 same goal"
            )));
        }
        names.push(name.clone());
        requests.push(merged(&shared, options));
    }
    Ok((names, requests))
}

/// What a comparison reads back from a variant's `/plan` answer: its path and the paper's
/// metrics, as `/plan` reported them.
#[derive(Debug, Deserialize)]
struct Compared {
    path: Vec<Point>,
    stats: ComparedStats,
}

#[derive(Debug, Deserialize)]
struct ComparedStats {
    search_time_us: f64,
    path_cost: f64,
    expanded_nodes: u64,
    path_nodes: u64,
    inflection_nodes: u64,
}

impl Compared {
    fn metrics(&self) -> PaperMetrics {
        let s = &self.stats;
        PaperMetrics {
            time_us: s.search_time_us,
            path_cost: s.path_cost,
            expanded_nodes: s.expanded_nodes,
            path_nodes: s.path_nodes,
            inflection_nodes: s.inflection_nodes,
        }
    }

    fn cells(&self) -> Vec<Cell> {
        self.path.iter().map(|&p| Cell::from(p)).collect()
    }
}

/// Start and goal for the picture: the ends of the first path found (every variant plans
/// between the same cells, unless a tolerance snapped them), else the request's cells when it
/// gave cells on the map, else none.
fn endpoints(
    plans: &[Option<Compared>],
    request: (&Option<Value>, &Option<Value>),
    grid: &Grid,
) -> Option<(Cell, Cell)> {
    if let Some(path) = plans.iter().flatten().map(Compared::cells).next() {
        return path.first().copied().zip(path.last().copied());
    }
    let cell = |point: &Option<Value>| {
        let point: Point = serde_json::from_value(point.clone()?).ok()?;
        Some(Cell::from(point)).filter(|&c| grid.contains(c))
    };
    cell(request.0).zip(cell(request.1))
}

impl From<Change> for ChangeJson {
    fn from(c: Change) -> Self {
        Self {
            difference: c.difference,
            percent: c.percent,
        }
    }
}

impl From<PaperDelta> for CompareDelta {
    fn from(d: PaperDelta) -> Self {
        Self {
            search_time_us: ChangeJson {
                // A difference of two rounded times, rounded again (no float noise).
                difference: super::plan_response::round_micros(d.time_us.difference),
                percent: d.time_us.percent,
            },
            path_cost: d.path_cost.into(),
            expanded_nodes: d.expanded_nodes.into(),
            path_nodes: d.path_nodes.into(),
            inflection_nodes: d.inflection_nodes.into(),
        }
    }
}
