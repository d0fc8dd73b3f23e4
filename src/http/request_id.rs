//! Request ids: taken from `x-request-id` when the client sends one, generated otherwise, put on
//! the request's tracing span and echoed back in the response; and what the span logs when a
//! request fails.

use axum::http::{HeaderName, Request, StatusCode};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tower_http::classify::ServerErrorsFailureClass;
use tower_http::request_id::{MakeRequestId, RequestId};
use tracing::Span;

/// The header that carries the id.
pub const HEADER: HeaderName = HeaderName::from_static("x-request-id");

/// Generates ids `<process prefix>-<counter>`: unique within a process, and the prefix (from
/// the start time and process id) keeps replicas apart in merged logs.
#[derive(Clone)]
pub struct MakeId {
    prefix: Arc<str>,
    next: Arc<AtomicU64>,
}

impl Default for MakeId {
    fn default() -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let seed = nanos ^ (std::process::id() as u64).rotate_left(32);
        Self {
            prefix: format!("{:08x}", (seed ^ seed >> 29) as u32).into(),
            next: Arc::new(AtomicU64::new(1)),
        }
    }
}

impl MakeRequestId for MakeId {
    fn make_request_id<B>(&mut self, _request: &Request<B>) -> Option<RequestId> {
        let n = self.next.fetch_add(1, Ordering::Relaxed);
        format!("{}-{n}", self.prefix)
            .parse()
            .ok()
            .map(RequestId::new)
    }
}

/// The span of one request.
///
/// At INFO, so that whatever is logged while a request is served — a server error, a worker
/// panic, an upload or an eviction — carries its request id, method and path. That costs about
/// 8% of a small plan's instructions (the log formatter renders the fields when the span opens);
/// where throughput matters more than those ids, `RUST_LOG=info,gridplan::http::request_id=warn`
/// turns the span off and leaves the error lines on.
pub fn make_span<B>(request: &Request<B>) -> Span {
    let id = request
        .headers()
        .get(HEADER)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("-");
    tracing::info_span!("request", request_id = %id, method = %request.method(), path = %request.uri().path())
}

/// Logs a server error (5xx, or a failed response body) at ERROR, inside the request's span.
///
/// Except 503: shedding (`overloaded`, `shutting_down`) is the designed answer to more load than
/// the planners can take, and `gridplan_rejections_total` counts it. An ERROR line per refused
/// request would flood the log and cost CPU exactly when there is none to spare, so those go to
/// DEBUG.
pub fn log_failure(failure: ServerErrorsFailureClass, latency: Duration, _span: &Span) {
    let latency_ms = latency.as_secs_f64() * 1e3;
    match failure {
        ServerErrorsFailureClass::StatusCode(StatusCode::SERVICE_UNAVAILABLE) => {
            tracing::debug!(status = 503, latency_ms, "request shed");
        }
        failure => tracing::error!(classification = %failure, latency_ms, "response failed"),
    }
}
