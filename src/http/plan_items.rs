//! Many `/plan` requests on one map, for `POST /plan/batch` and `POST /plan/compare`: each
//! request's JSON object is parsed and answered by `/plan`'s own code
//! ([`plan_request`](super::plan::plan_request)), so an item answers exactly what `/plan`
//! would for it, and runs through the planning pool's [batch lane](crate::exec::BatchLane), so
//! that many items never crowd out single `/plan` requests.
//!
//! Items run on tokio tasks of a [`JoinSet`], at most one per lane slot: dropping the set (the
//! client went away) aborts them, and the pool's cancel flag stops the searches they started.

use super::body::parse_json;
use super::error::ApiError;
use super::plan::{plan_request, CreatePlanRequest, Located};
use super::AppState;
use axum::body::Bytes;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::{Map, Value};
use std::time::Instant;
use tokio::task::JoinSet;
use tracing::Instrument;

/// A `/plan` request body as a JSON object, before it is parsed.
pub(super) type PlanBody = Map<String, Value>;

/// Keys the batch or comparison sets once for all its requests, which an item may not set.
pub(super) const BATCH_LEVEL_KEYS: [&str; 2] = ["map_id", "map"];

/// One request's answer, as `/plan` gave it.
#[derive(Debug)]
pub(super) struct ItemAnswer {
    /// `/plan`'s status: 200 with a plan, else the error's.
    pub status: StatusCode,
    /// `/plan`'s JSON body: the plan, or the `{code, message, ...}` error.
    pub body: Bytes,
    /// Microseconds the item's searches took (`stats.search_time_us`; 0 when none ran).
    pub search_time_us: f64,
}

impl ItemAnswer {
    /// Whether the item planned.
    pub fn succeeded(&self) -> bool {
        self.status == StatusCode::OK
    }
}

/// `defaults` with `overrides` on top: each key of `overrides` replaces the same key of
/// `defaults` whole (a shallow merge: an `inflation` object given by an item replaces the
/// default's, it is not merged field by field).
pub(super) fn merged(
    defaults: &Map<String, Value>,
    overrides: Map<String, Value>,
) -> Map<String, Value> {
    let mut request = defaults.clone();
    request.extend(overrides);
    request
}

/// 400 when `object` (named `what` in the message) sets one of [`BATCH_LEVEL_KEYS`].
pub(super) fn refuse_batch_keys(object: &Map<String, Value>, what: &str) -> Result<(), ApiError> {
    match BATCH_LEVEL_KEYS.iter().find(|k| object.contains_key(**k)) {
        Some(key) => Err(ApiError::InvalidRequest(format!(
            "{what} may not set `{key}`: the map is given once, at the top level"
        ))),
        None => Ok(()),
    }
}

/// Answers every request of `requests` (plain `/plan` bodies without a map) on `map`, in
/// order. 503 `overloaded` when the pool refuses an item (its queue is full, or the item
/// waited past `--queue-timeout-ms`): the rest are then not run.
pub(super) async fn answer_all(
    state: &AppState,
    map: &Located,
    requests: Vec<PlanBody>,
    received: Instant,
) -> Result<Vec<ItemAnswer>, ApiError> {
    let lane = state.pool.batch_lane().clone();
    let mut answers: Vec<Option<ItemAnswer>> = Vec::with_capacity(requests.len());
    answers.resize_with(requests.len(), || None);
    let mut running = JoinSet::new();
    for (index, request) in requests.into_iter().enumerate() {
        let slot = lane.slot().await?;
        let (state, map) = (state.clone(), map.clone());
        let item = async move {
            let answer = answer_one(&state, &map, request, received).await;
            drop(slot);
            (index, answer)
        };
        running.spawn(item.in_current_span());
        while let Some(done) = running.try_join_next() {
            record(done, &mut answers)?;
        }
    }
    while let Some(done) = running.join_next().await {
        record(done, &mut answers)?;
    }
    answers
        .into_iter()
        .map(|a| a.ok_or_else(|| ApiError::Internal("a batch item without an answer".into())))
        .collect()
}

/// Files a finished item's answer, or stops the batch: the pool refused it (503), or its
/// task panicked (500).
fn record(
    done: Result<(usize, Result<ItemAnswer, ApiError>), tokio::task::JoinError>,
    answers: &mut [Option<ItemAnswer>],
) -> Result<(), ApiError> {
    let (index, answer) =
        done.map_err(|e| ApiError::Internal(format!("a batch item's task failed: {e}")))?;
    answers[index] = Some(answer?);
    Ok(())
}

/// One request, parsed and answered by `/plan`'s code; `Err` only for 503 `overloaded`, which
/// stops the batch.
async fn answer_one(
    state: &AppState,
    map: &Located,
    request: PlanBody,
    received: Instant,
) -> Result<ItemAnswer, ApiError> {
    // Through bytes and `parse_json`, so that a malformed item gets `/plan`'s own message.
    let bytes = serde_json::to_vec(&Value::Object(request))
        .map_err(|e| ApiError::Internal(format!("re-serialising an item: {e}")))?;
    let planned = match parse_json::<CreatePlanRequest>(&bytes) {
        Ok(request) => plan_request(state, request, Some(map), false, received).await,
        Err(e) => Err(e),
    };
    let response = match planned {
        Err(ApiError::Overloaded) => return Err(ApiError::Overloaded),
        Ok(response) => response,
        Err(e) => e.into_response(),
    };
    let status = response.status();
    // The body is one buffer already; collecting it copies nothing.
    let body = axum::body::to_bytes(response.into_body(), usize::MAX)
        .await
        .map_err(|e| ApiError::Internal(format!("reading an item's answer: {e}")))?;
    let search_time_us = search_time_us(&body);
    Ok(ItemAnswer {
        status,
        body,
        search_time_us,
    })
}

/// `stats.search_time_us` of a plan or failed-search body, or 0.
fn search_time_us(body: &[u8]) -> f64 {
    #[derive(Deserialize)]
    struct Timed {
        stats: Option<Stats>,
    }
    #[derive(Deserialize)]
    struct Stats {
        search_time_us: f64,
    }
    serde_json::from_slice::<Timed>(body)
        .ok()
        .and_then(|t| t.stats)
        .map_or(0.0, |s| s.search_time_us)
}

/// Writes `value` as JSON into `out`; values built from parsed JSON always serialise.
pub(super) fn write_json(out: &mut Vec<u8>, value: &impl serde::Serialize) {
    // Into memory, of ids and numbers: cannot fail.
    let _ = serde_json::to_writer(out, value);
}

/// `out` as a JSON answer.
pub(super) fn json_answer(out: Vec<u8>) -> Response {
    (
        [(axum::http::header::CONTENT_TYPE, "application/json")],
        out,
    )
        .into_response()
}
