//! `POST /plan/batch`: many plans on one map in one request, e.g. to re-plan a whole fleet
//! when its map changed.
//!
//! Each item is `defaults` with the item's own keys on top (a shallow merge: an item's key
//! replaces the default's whole), then exactly `/plan`'s rules ([`super::plan_items`]): its
//! `plan` is what `/plan` would answer for it, its `error` what `/plan` would fail with. The
//! answer is written by splicing each item's `/plan` body in as it came, so nothing is parsed
//! or serialised twice.

use super::body::{parse_json, read_body};
use super::error::{ApiError, ErrorBody};
use super::plan::{locate, wants_svg, PlanResponse};
use super::plan_items::{answer_all, json_answer, merged, refuse_batch_keys, write_json};
use super::types::{micros, MapJson};
use super::AppState;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use axum::routing::post;
use axum::Router;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::time::Instant;
use utoipa::ToSchema;

/// The `/plan/batch` route.
pub fn router() -> Router<AppState> {
    Router::new().route("/plan/batch", post(create_batch))
}

/// Longest item `id` echoed back, in characters.
const MAX_ID_CHARS: usize = 100;

/// Many plans on one map.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"map_id": "random-50x50", "defaults": {"algorithm": "jps"},
    "items": [{"id": "robot-1", "start": {"x": 0, "y": 0}, "goal": {"x": 49, "y": 49}},
              {"id": "robot-2", "start": {"x": 3, "y": 0}, "goal": {"x": 20, "y": 30},
               "algorithm": "astar", "smoothing": "bezier"}]}))]
pub struct BatchPlanRequest {
    /// Id of a stored map. Give this or `map`.
    pub map_id: Option<String>,
    /// An inline map, parsed once for all the items; it is not stored.
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub map: Option<MapJson>,
    /// Any `POST /plan` option, for every item (not `map_id` or `map`).
    #[schema(value_type = Object)]
    pub defaults: Option<Map<String, Value>>,
    /// The plans, 1 to `--max-batch` (default 1000): each a `POST /plan` body without the map
    /// (`start`, `goal`, `via`, any option), plus an optional `id` (a string of at most 100
    /// characters, or an integer) echoed in its answer. Its keys replace the defaults' keys
    /// whole.
    #[schema(value_type = Vec<Object>)]
    pub items: Vec<Map<String, Value>>,
}

/// One item's answer.
#[derive(Debug, Serialize, ToSchema)]
pub struct BatchItem {
    /// The item's `id`, or its index in `items` when it had none.
    #[schema(value_type = Object, example = "robot-1")]
    pub id: Value,
    /// The status `POST /plan` answers for this item alone: 200 with `plan`, else the
    /// error's (400, 404, 422, ...) with `error`.
    #[schema(example = 200)]
    pub status: u16,
    /// `POST /plan`'s answer.
    pub plan: Option<PlanResponse>,
    /// `POST /plan`'s error, with its usual code (`no_path`, `goal_blocked`, ...) and, for
    /// failed searches, `stats`.
    pub error: Option<ErrorBody>,
}

/// What the batch took.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"items": 2, "succeeded": 1, "failed": 1, "search_time_us": 61.2,
    "total_time_us": 402.7}))]
pub struct BatchStats {
    /// Items in the batch.
    pub items: usize,
    /// Items answered with a plan.
    pub succeeded: usize,
    /// Items answered with an error.
    pub failed: usize,
    /// Microseconds of search over all items, failed searches included.
    pub search_time_us: f64,
    /// Microseconds from receiving the request to building the answer.
    pub total_time_us: f64,
}

/// The answers, in request order.
#[derive(Debug, Serialize, ToSchema)]
pub struct BatchPlanResponse {
    /// One per item, in the order of `items`.
    pub items: Vec<BatchItem>,
    /// Counts and times.
    pub stats: BatchStats,
}

/// Plan many paths on one map.
///
/// Every item is `defaults` merged with the item (shallow: the item's keys replace the
/// defaults' keys whole), then answered exactly as `POST /plan` would answer it: its `status`
/// and its `plan` or `error` are `/plan`'s. A failed item does not fail the batch; a problem
/// of the batch itself (malformed body, unknown map) is a single error as for `/plan`. Items
/// run in parallel on the planning pool, but at most twice as many batch items as there are
/// workers are queued or running at once, whatever the number of batches, so single `/plan`
/// requests are never starved. The whole batch is cancelled when the client goes away.
#[utoipa::path(post, path = "/plan/batch", tag = "plan",
    request_body = BatchPlanRequest,
    responses(
        (status = 200, description = "Every item answered, each with its own status", body = BatchPlanResponse,
            example = json!({"items": [
                {"id": "robot-1", "status": 200, "plan": {"algorithm": "jps", "optimal": true,
                    "path": [{"x": 0, "y": 0}, {"x": 1, "y": 1}], "stats": {"path_cost": 1.41,
                    "path_nodes": 2, "inflection_nodes": 0, "expanded_nodes": 1, "generated_nodes": 1,
                    "search_time_us": 2.1, "total_time_us": 40.3, "fallback_used": false}}},
                {"id": "robot-2", "status": 422, "error": {"code": "goal_blocked",
                    "message": "goal (20, 30) is a blocked cell"}}],
                "stats": {"items": 2, "succeeded": 1, "failed": 1, "search_time_us": 2.1,
                    "total_time_us": 61.0}})),
        (status = 400, description = "`invalid_request`: malformed JSON, no `items` or an empty list, `map_id` or `map` in `defaults` or an item (the map is given once), an `id` that is not an integer or a string of at most 100 characters, both or neither of `map_id` and `map`, a query parameter other than `format=json`", body = ErrorBody,
            example = json!({"code": "invalid_request", "message": "items must hold at least one item"})),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 413, description = "`batch_too_large`: more items than `--max-batch`; or `payload_too_large`, `map_too_large` for an inline map", body = ErrorBody,
            example = json!({"code": "batch_too_large", "message": "the batch has 1500 items; the limit is 1000 (--max-batch)"})),
        (status = 422, description = "`invalid_map` (inline map)", body = ErrorBody),
        (status = 503, description = "`overloaded` (with `Retry-After`): the planning queue refused an item; the batch stops; or `shutting_down`", body = ErrorBody),
        (status = 507, description = "`cache_full`: with `--data-dir`, the map is on disk but the cache cannot hold it now", body = ErrorBody),
    ))]
pub async fn create_batch(
    State(state): State<AppState>,
    RawQuery(raw_query): RawQuery,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let received = Instant::now();
    if wants_svg(raw_query.as_deref(), &HeaderMap::new())? {
        return Err(ApiError::InvalidRequest(
            "/plan/batch answers JSON only; ask /plan?format=svg for a picture".into(),
        ));
    }
    let body = read_body(body, state.config.max_body_bytes)?;
    let request: BatchPlanRequest = parse_json(&body)?;
    let count = request.items.len();
    if count == 0 {
        return Err(ApiError::InvalidRequest(
            "items must hold at least one item".into(),
        ));
    }
    if count > state.config.max_batch {
        return Err(ApiError::BatchTooLarge {
            items: count,
            limit: state.config.max_batch,
        });
    }
    let defaults = request.defaults.unwrap_or_default();
    refuse_batch_keys(&defaults, "defaults")?;
    if defaults.contains_key("id") {
        return Err(ApiError::InvalidRequest(
            "defaults may not set `id`: an id names one item".into(),
        ));
    }
    let mut ids = Vec::with_capacity(count);
    let mut requests = Vec::with_capacity(count);
    for (index, mut item) in request.items.into_iter().enumerate() {
        refuse_batch_keys(&item, &format!("items[{index}]"))?;
        ids.push(item_id(item.remove("id"), index)?);
        requests.push(merged(&defaults, item));
    }
    let map = locate(&state, request.map_id, request.map).await?;
    let answers = answer_all(&state, &map, requests, received).await?;

    let mut out = Vec::with_capacity(answers.iter().map(|a| a.body.len() + 64).sum());
    let mut stats = BatchStats {
        items: count,
        succeeded: 0,
        failed: 0,
        search_time_us: 0.0,
        total_time_us: 0.0,
    };
    out.extend_from_slice(b"{\"items\":[");
    for (i, (id, answer)) in ids.iter().zip(&answers).enumerate() {
        if i > 0 {
            out.push(b',');
        }
        out.extend_from_slice(b"{\"id\":");
        write_json(&mut out, id);
        let field = if answer.succeeded() { "plan" } else { "error" };
        let head = format!(",\"status\":{},\"{field}\":", answer.status.as_u16());
        out.extend_from_slice(head.as_bytes());
        out.extend_from_slice(&answer.body);
        out.push(b'}');
        stats.succeeded += usize::from(answer.succeeded());
        stats.search_time_us += answer.search_time_us;
    }
    stats.failed = count - stats.succeeded;
    stats.search_time_us = super::plan_response::round_micros(stats.search_time_us);
    stats.total_time_us = micros(received.elapsed());
    out.extend_from_slice(b"],\"stats\":");
    write_json(&mut out, &stats);
    out.push(b'}');
    Ok(json_answer(out))
}

/// The item's `id` as given (an integer, or a string of at most [`MAX_ID_CHARS`]
/// characters), or its index.
fn item_id(id: Option<Value>, index: usize) -> Result<Value, ApiError> {
    match id {
        None => Ok(Value::from(index)),
        Some(Value::Number(n)) if n.is_i64() || n.is_u64() => Ok(Value::Number(n)),
        Some(Value::String(s)) if s.chars().count() <= MAX_ID_CHARS => Ok(Value::String(s)),
        Some(_) => Err(ApiError::InvalidRequest(format!(
            "items[{index}].id must be an integer or a string of at most {MAX_ID_CHARS} \
             characters"
        ))),
    }
}
