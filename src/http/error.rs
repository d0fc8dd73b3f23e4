//! The one error type of the HTTP edge and its JSON body.
//!
//! Every error answer has the same shape, `{"code", "message"}`, with a stable snake_case
//! `code` that clients can match on; failed searches add `"stats"`, invalid maps add `"row"` and
//! `"column"`. Internal details never reach a 5xx body: they are logged inside the request span.

use super::types::{FailedSearchStats, MapJsonError};
use crate::exec::ExecError;
use crate::grid::{shorten, MapError};
use crate::maps::{StorageError, StoreError};
use crate::search::{OptionsError, PlanError, UnknownName};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

mod codes;
pub use codes::{ErrorCodeSchema, ERROR_CODES};

/// The body of every error response.
#[derive(Debug, Serialize, ToSchema)]
pub struct ErrorBody {
    /// Stable machine-readable error code, e.g. `map_not_found`.
    #[schema(value_type = ErrorCodeSchema, example = "map_not_found")]
    pub code: &'static str,
    /// What went wrong, for people.
    #[schema(example = "no map with id 3f2a9c0e5b7d1a42")]
    pub message: String,
    /// For `no_path` and `plan_timeout`: the work the search did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stats: Option<FailedSearchStats>,
    /// For `invalid_map`: the 0-based row (y) of the first problem, when it is in a row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub row: Option<u32>,
    /// For `invalid_map`: the 0-based column (x) of the first problem, when it is at a cell.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub column: Option<u32>,
    /// For a failed leg of a request with `via`, as Nav2 counts: the index in `via` of the
    /// last via point reached, −1 when the first leg failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub last_reached_index: Option<i64>,
    /// For `start_blocked`, `goal_blocked` and `via_blocked`: `inflated` when the cell is free
    /// on the map and only the inflation (`inflate`, `robot_radius`) blocks it.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = "inflated")]
    pub reason: Option<&'static str>,
}

/// An error answer.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// 400 `invalid_request`: malformed JSON, missing or mistyped fields, unknown option values,
    /// options that do not combine.
    #[error("{0}")]
    InvalidRequest(String),
    /// 404 `map_not_found`.
    #[error("no map with id {}", shorten(.0))]
    MapNotFound(String),
    /// 404 `not_found`: no such route.
    #[error("no route for {}", shorten(.0))]
    RouteNotFound(String),
    /// 409 `map_pinned`: a map preloaded from `--maps-dir` cannot be deleted.
    #[error("map {} is preloaded from the maps folder and cannot be deleted", shorten(.0))]
    MapPinned(String),
    /// 405 `method_not_allowed`.
    #[error("method not allowed on this route")]
    MethodNotAllowed,
    /// 413 `payload_too_large`: the body exceeds `--max-body-bytes`.
    #[error("request body exceeds the limit of {0} bytes")]
    PayloadTooLarge(usize),
    /// 414 `uri_too_long`: the request target exceeds our limit (the bytes given).
    #[error("the request target is {0} bytes; the limit is {limit} bytes", limit = super::limits::MAX_URI_BYTES)]
    UriTooLong(usize),
    /// 431 `headers_too_large`: the headers together exceed our limit (the bytes given).
    #[error("the request headers are {0} bytes; the limit is {limit} bytes", limit = super::limits::MAX_HEADER_BYTES)]
    HeadersTooLarge(usize),
    /// 415 `unsupported_media_type`.
    #[error("{0}")]
    UnsupportedMediaType(String),
    /// 408 `request_timeout`: the request head or body (the part named) did not arrive within
    /// its time (the milliseconds given); the connection is closed after the answer.
    #[error("the request {part} did not arrive within {ms} ms")]
    RequestTimeout {
        /// `head` or `body`.
        part: &'static str,
        /// The timeout that ran out: `--header-timeout-ms` or `--body-timeout-ms`.
        ms: u64,
    },
    /// 422 `invalid_map` or 413 `map_too_large`.
    #[error(transparent)]
    Map(#[from] MapError),
    /// 507 `cache_full`: the map cannot fit the cache budget.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// 422 endpoint errors, `no_path`, `plan_timeout`; 499 `cancelled`; 400 `invalid_request`
    /// for a query no planner honours.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// 422 `no_frame`: metres (`"frame": "world"`, `robot_radius`) on a map without a frame.
    #[error("{0}")]
    NoFrame(String),
    /// 422 `mask_mismatch`: a keep-out or speed mask whose size or frame is not the map's.
    #[error("{0}")]
    MaskMismatch(String),
    /// 422 `radius_too_large`: a radius in metres (`robot_radius`, `inflation_radius`) that is
    /// more cells than allowed at this map's resolution: the map, not the request, decides.
    #[error("{0}")]
    RadiusTooLarge(String),
    /// 422 `start_out_of_bounds`, `via_out_of_bounds` or `goal_out_of_bounds`: a point in
    /// metres off the map.
    #[error("{message}")]
    OffMap {
        /// Which point.
        which: super::world::Endpoint,
        /// Says where it is and what the map covers.
        message: String,
    },
    /// A route (via points, tolerances, the closest cell) that failed: the codes of
    /// [`ApiError::Plan`], with `via_out_of_bounds` and `via_blocked` for a via point.
    #[error("{message}")]
    Route {
        /// What the failing leg's search said.
        error: PlanError,
        /// Whether it is about a via point.
        at_via: bool,
        /// The message, naming the via point and the tolerance.
        message: String,
        /// Nav2's `last_reached_index`, for requests with via points.
        last_reached_index: Option<i64>,
    },
    /// 422 `start_blocked`, `goal_blocked` or `via_blocked` (the code given) with the reason
    /// `inflated`: the point is a free cell of the map, blocked only by the inflation.
    #[error("{message}")]
    BlockedByInflation {
        /// The code of the error it explains.
        code: &'static str,
        /// Names the point, says it is free on the map and how far the inflation reached.
        message: String,
    },
    // Batches (`POST /plan/batch`).
    /// 413 `batch_too_large`: more items than `--max-batch`.
    #[error("the batch has {items} items; the limit is {limit} (--max-batch)")]
    BatchTooLarge {
        /// Items in the request.
        items: usize,
        /// `--max-batch`.
        limit: usize,
    },
    // Cost tables and the nearest free cell (`POST /table`, `GET /maps/{id}/nearest_free`).
    /// 413 `table_too_large`: more entries (sources × destinations) than `--max-table-cells`.
    #[error("the table has {entries} entries ({sources} sources x {destinations} destinations); the limit is {max}")]
    TableTooLarge {
        /// Sources.
        sources: usize,
        /// Destinations.
        destinations: usize,
        /// Their product.
        entries: usize,
        /// `--max-table-cells`.
        max: usize,
    },
    /// 404 `no_free_cell`: no (reachable) free cell within `max_distance`.
    #[error("{0}")]
    NoFreeCell(String),

    /// 503 `overloaded`.
    #[error("all planners are busy; retry shortly")]
    Overloaded,
    /// 503 `shutting_down`.
    #[error("the server is shutting down")]
    ShuttingDown,
    /// 500 `internal`; the detail is logged, never sent.
    #[error("internal error")]
    Internal(String),

    // Durable maps (`--data-dir`).
    /// 507 `storage_failed`: writing or removing a map in the data folder failed; the detail
    /// is logged where it happened, never sent.
    #[error(transparent)]
    Storage(#[from] StorageError),

    // Replicas (`--store`).
    /// 503 `store_unavailable`: the shared map store (Redis) cannot be reached, so an upload or
    /// a delete cannot be made for every replica, or a map this replica does not cache cannot
    /// be looked up; nothing was changed. Plans on maps this replica caches still work.
    #[error(transparent)]
    StoreUnavailable(#[from] crate::store::StoreUnavailable),

    // Access control (`--api-keys`, `--rate-limit`).
    /// 401 `unauthorized`: no `Authorization: Bearer KEY` header, or an unknown key; the answer
    /// carries `WWW-Authenticate: Bearer`.
    #[error("this endpoint needs an API key: send `Authorization: Bearer KEY`")]
    Unauthorized,
    /// 403 `forbidden`: a valid key whose role is too low for the endpoint.
    #[error("the key {name} may not do this; it needs the role {}", required.name())]
    Forbidden {
        /// The key's name (never the key).
        name: String,
        /// The role the endpoint needs.
        required: super::auth::Role,
    },
    /// 429 `rate_limited`: the client's request budget is spent; retry after the seconds given
    /// (also in `Retry-After`).
    #[error("too many requests; retry in {0} s")]
    RateLimited(u64),
}

impl From<UnknownName> for ApiError {
    fn from(e: UnknownName) -> Self {
        ApiError::InvalidRequest(e.to_string())
    }
}

impl From<OptionsError> for ApiError {
    fn from(e: OptionsError) -> Self {
        ApiError::InvalidRequest(e.to_string())
    }
}

impl From<MapJsonError> for ApiError {
    fn from(e: MapJsonError) -> Self {
        match e {
            MapJsonError::NotExactlyOne => ApiError::InvalidRequest(e.to_string()),
            MapJsonError::Map(e) => ApiError::Map(e),
        }
    }
}

impl From<ExecError> for ApiError {
    fn from(e: ExecError) -> Self {
        match e {
            ExecError::Overloaded => ApiError::Overloaded,
            ExecError::WorkerFailed => ApiError::Internal(e.to_string()),
        }
    }
}

/// The error code of a response, left in its extensions for the metrics middleware.
#[derive(Debug, Clone, Copy)]
pub struct ErrorCode(pub &'static str);

/// Seconds a client should wait before retrying a 503.
const RETRY_AFTER_SECONDS: &str = "1";

impl ApiError {
    /// The HTTP status and stable code of each error.
    fn status_and_code(&self) -> (StatusCode, &'static str) {
        use StatusCode as S;
        match self {
            ApiError::InvalidRequest(_) => (S::BAD_REQUEST, "invalid_request"),
            ApiError::MapNotFound(_) => (S::NOT_FOUND, "map_not_found"),
            ApiError::RouteNotFound(_) => (S::NOT_FOUND, "not_found"),
            ApiError::MapPinned(_) => (S::CONFLICT, "map_pinned"),
            ApiError::MethodNotAllowed => (S::METHOD_NOT_ALLOWED, "method_not_allowed"),
            ApiError::UriTooLong(_) => (S::URI_TOO_LONG, "uri_too_long"),
            ApiError::HeadersTooLarge(_) => {
                (S::REQUEST_HEADER_FIELDS_TOO_LARGE, "headers_too_large")
            }
            ApiError::PayloadTooLarge(_) => (S::PAYLOAD_TOO_LARGE, "payload_too_large"),
            ApiError::UnsupportedMediaType(_) => {
                (S::UNSUPPORTED_MEDIA_TYPE, "unsupported_media_type")
            }
            ApiError::RequestTimeout { .. } => (S::REQUEST_TIMEOUT, "request_timeout"),
            ApiError::Map(MapError::Invalid { .. }) => (S::UNPROCESSABLE_ENTITY, "invalid_map"),
            ApiError::Map(MapError::TooLarge { .. }) => (S::PAYLOAD_TOO_LARGE, "map_too_large"),
            ApiError::Store(StoreError::CacheFull { .. }) => {
                (S::INSUFFICIENT_STORAGE, "cache_full")
            }
            ApiError::NoFrame(_) => (S::UNPROCESSABLE_ENTITY, "no_frame"),
            ApiError::OffMap { which, .. } => (S::UNPROCESSABLE_ENTITY, which.out_of_bounds_code()),
            ApiError::Route {
                error: PlanError::GoalOutOfBounds { .. },
                at_via: true,
                ..
            } => (S::UNPROCESSABLE_ENTITY, "via_out_of_bounds"),
            ApiError::Route {
                error: PlanError::GoalBlocked(_),
                at_via: true,
                ..
            } => (S::UNPROCESSABLE_ENTITY, "via_blocked"),
            ApiError::MaskMismatch(_) => (S::UNPROCESSABLE_ENTITY, "mask_mismatch"),
            ApiError::BlockedByInflation { code, .. } => (S::UNPROCESSABLE_ENTITY, *code),
            ApiError::RadiusTooLarge(_) => (S::UNPROCESSABLE_ENTITY, "radius_too_large"),
            ApiError::Route { error, .. } => plan_status_and_code(error),
            ApiError::Plan(e) => plan_status_and_code(e),
            ApiError::BatchTooLarge { .. } => (S::PAYLOAD_TOO_LARGE, "batch_too_large"),
            ApiError::TableTooLarge { .. } => (S::PAYLOAD_TOO_LARGE, "table_too_large"),
            ApiError::NoFreeCell(_) => (S::NOT_FOUND, "no_free_cell"),
            ApiError::Overloaded => (S::SERVICE_UNAVAILABLE, "overloaded"),
            ApiError::ShuttingDown => (S::SERVICE_UNAVAILABLE, "shutting_down"),
            ApiError::Internal(_) => (S::INTERNAL_SERVER_ERROR, "internal"),

            // Durable maps (`--data-dir`).
            ApiError::Storage(_) => (S::INSUFFICIENT_STORAGE, "storage_failed"),

            // Replicas (`--store`).
            ApiError::StoreUnavailable(_) => (S::SERVICE_UNAVAILABLE, "store_unavailable"),

            // Access control (`--api-keys`, `--rate-limit`).
            ApiError::Unauthorized => (S::UNAUTHORIZED, "unauthorized"),
            ApiError::Forbidden { .. } => (S::FORBIDDEN, "forbidden"),
            ApiError::RateLimited(_) => (S::TOO_MANY_REQUESTS, "rate_limited"),
        }
    }

    /// The stable code, e.g. for metrics.
    pub fn code(&self) -> &'static str {
        self.status_and_code().1
    }

    /// The HTTP status of the answer.
    pub fn status(&self) -> StatusCode {
        self.status_and_code().0
    }
}

/// The status and code of a search's error.
fn plan_status_and_code(e: &PlanError) -> (StatusCode, &'static str) {
    use StatusCode as S;
    match e {
        PlanError::StartOutOfBounds { .. } => (S::UNPROCESSABLE_ENTITY, "start_out_of_bounds"),
        PlanError::GoalOutOfBounds { .. } => (S::UNPROCESSABLE_ENTITY, "goal_out_of_bounds"),
        PlanError::StartBlocked(_) => (S::UNPROCESSABLE_ENTITY, "start_blocked"),
        PlanError::GoalBlocked(_) => (S::UNPROCESSABLE_ENTITY, "goal_blocked"),
        PlanError::NoPath(_) => (S::UNPROCESSABLE_ENTITY, "no_path"),
        PlanError::Timeout(_) => (S::UNPROCESSABLE_ENTITY, "plan_timeout"),
        // Nobody is listening any more; the status is for the access log.
        PlanError::Cancelled(_) => (S::from_u16(499).unwrap_or(S::BAD_REQUEST), "cancelled"),
        PlanError::InvalidQuery(_) => (S::BAD_REQUEST, "invalid_request"),
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let (status, code) = self.status_and_code();
        let rate_limited_for = match &self {
            ApiError::RateLimited(seconds) => Some(*seconds),
            _ => None,
        };
        if let ApiError::Internal(detail) = &self {
            tracing::error!(%detail, "internal error");
        }
        let (row, column) = match &self {
            ApiError::Map(MapError::Invalid { row, column, .. }) => (*row, *column),
            _ => (None, None),
        };
        let stats = match &self {
            ApiError::Plan(
                PlanError::NoPath(s) | PlanError::Timeout(s) | PlanError::Cancelled(s),
            )
            | ApiError::Route {
                error: PlanError::NoPath(s) | PlanError::Timeout(s) | PlanError::Cancelled(s),
                ..
            } => Some(FailedSearchStats::from(s)),
            _ => None,
        };
        let last_reached_index = match &self {
            ApiError::Route {
                last_reached_index, ..
            } => *last_reached_index,
            _ => None,
        };
        let body = ErrorBody {
            code,
            message: self.to_string(),
            stats,
            row,
            column,
            last_reached_index,
            reason: matches!(self, ApiError::BlockedByInflation { .. }).then_some("inflated"),
        };
        let mut response = (status, Json(body)).into_response();
        response.extensions_mut().insert(ErrorCode(code));
        if status == StatusCode::SERVICE_UNAVAILABLE {
            response.headers_mut().insert(
                header::RETRY_AFTER,
                HeaderValue::from_static(RETRY_AFTER_SECONDS),
            );
        }
        if status == StatusCode::UNAUTHORIZED {
            response
                .headers_mut()
                .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        if let Some(seconds) = rate_limited_for {
            response
                .headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        response
    }
}
