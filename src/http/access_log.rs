//! The access log: one INFO line per request, written when its answer is ready, with what an
//! operator greps or queries for.
//!
//! Fields (the line is a root event, outside the request span, so they are not repeated from
//! it): `request_id`, `method`, `route` (the matched route template such as `/maps/{id}`,
//! never the raw path, so lines group by endpoint and carry no client input), `status`, `code`
//! (the error code, on errors only), `latency_ms` (a number: from the request head to the
//! answer), and for plans `map_id` (absent for an inline map), `algorithm` and
//! `expanded_nodes`. With `--log-format json` each is a top-level key of the line's JSON object.
//!
//! The line goes to the target `gridplan::access`, so `RUST_LOG=info,gridplan::access=off`
//! silences it like `--access-log=false`; the latter also skips collecting the fields.
//!
//! The plan fields are known deep inside the handler, after the search; rather than threading a
//! value through every handler, the middleware opens a task-local [`PlanNote`] around the
//! request and the plan handler writes into it ([`note_map`], [`note_search`]). Without the
//! access log there is no note and those calls do nothing.

use super::error::ErrorCode;
use axum::http::{HeaderValue, Method};
use axum::response::Response;
use std::cell::RefCell;
use std::future::Future;
use std::time::Duration;

/// The log target of the access lines.
pub const TARGET: &str = "gridplan::access";

/// What the plan handler tells the access line.
#[derive(Debug, Default, Clone)]
pub struct PlanNote {
    /// The stored map's id; `None` for an inline map.
    pub map_id: Option<String>,
    /// The algorithm the search ran.
    pub algorithm: Option<&'static str>,
    /// Nodes the searches expanded (summed over a batch's or a route's searches).
    pub expanded_nodes: Option<u64>,
}

tokio::task_local! {
    static NOTE: RefCell<PlanNote>;
}

/// Runs `request` (the rest of the stack) with an empty note open, and gives back its answer
/// with what the handler noted.
pub async fn with_note<F: Future<Output = Response>>(request: F) -> (Response, PlanNote) {
    NOTE.scope(RefCell::new(PlanNote::default()), async move {
        let response = request.await;
        let note = NOTE.with(|n| n.take());
        (response, note)
    })
    .await
}

/// Notes the map a plan runs on (the first one, for a batch).
pub fn note_map(map_id: Option<&str>) {
    let _ = NOTE.try_with(|n| {
        let mut n = n.borrow_mut();
        if n.map_id.is_none() {
            n.map_id = map_id.map(str::to_owned);
        }
    });
}

/// Notes a search that ran: its algorithm (the first one's, for a batch or a comparison) and
/// the nodes it expanded (added up).
pub fn note_search(algorithm: &'static str, expanded: u64) {
    let _ = NOTE.try_with(|n| {
        let mut n = n.borrow_mut();
        n.algorithm.get_or_insert(algorithm);
        *n.expanded_nodes.get_or_insert(0) += expanded;
    });
}

/// Writes the access line of one answered request.
pub fn log(
    request_id: Option<&HeaderValue>,
    method: &Method,
    route: &str,
    response: &Response,
    latency: Duration,
    note: &PlanNote,
) {
    let request_id = request_id.and_then(|v| v.to_str().ok()).unwrap_or("-");
    let code = response.extensions().get::<ErrorCode>().map(|c| c.0);
    // Rounded to the microsecond: the clock's noise past that is no information.
    let latency_ms = (latency.as_secs_f64() * 1e6).round() / 1e3;
    // A root event (`parent: None`): the line carries the request's id, method and route itself,
    // so the request span's fields, which the formatter would print again before it, are left
    // out — a shorter line, formatted faster.
    tracing::info!(
        target: TARGET,
        parent: None,
        request_id,
        method = method.as_str(),
        route,
        status = response.status().as_u16(),
        code,
        latency_ms,
        map_id = note.map_id.as_deref(),
        algorithm = note.algorithm,
        expanded_nodes = note.expanded_nodes,
        "request"
    );
}
