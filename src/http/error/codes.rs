//! The list of every error `code` with its HTTP status, and the OpenAPI `ErrorCode` enum made
//! from it, so that the document can only list the codes the server sends.

use utoipa::ToSchema;

/// Every `code` an error body may carry, with its HTTP status and when it is sent, in the order
/// of [`super::ApiError`]'s variants (plus `not_ready` of `/readyz`). The OpenAPI document's
/// `ErrorCode` enum is this list, and a test checks that every [`super::ApiError`] variant's code is in
/// it with the status the server sends.
pub const ERROR_CODES: &[(&str, u16, &str)] = &[
    ("invalid_request", 400, "malformed JSON or multipart, missing or mistyped fields, unknown option values, options that do not combine"),
    ("map_not_found", 404, "no map with the id given"),
    ("not_found", 404, "no such route"),
    ("map_pinned", 409, "a map preloaded from `--maps-dir` cannot be deleted"),
    ("method_not_allowed", 405, "the route does not take this method"),
    ("payload_too_large", 413, "the body exceeds `--max-body-bytes`"),
    ("uri_too_long", 414, "the request target is too long"),
    ("headers_too_large", 431, "the request headers are too large"),
    ("unsupported_media_type", 415, "a content type the route does not read"),
    ("request_timeout", 408, "the head or body did not arrive in time"),
    ("invalid_map", 422, "the map does not parse; `row` and `column` say where"),
    ("map_too_large", 413, "the map has more cells than `--max-map-cells`"),
    ("cache_full", 507, "the map does not fit the cache budget"),
    ("start_out_of_bounds", 422, "the start is off the map"),
    ("goal_out_of_bounds", 422, "the goal is off the map"),
    ("via_out_of_bounds", 422, "a via point is off the map"),
    ("start_blocked", 422, "the start is a blocked cell"),
    ("goal_blocked", 422, "the goal is a blocked cell"),
    ("via_blocked", 422, "a via point is a blocked cell"),
    ("no_path", 422, "no path joins the points; `stats` has the search's work"),
    ("plan_timeout", 422, "the search ran out of time; `stats` has its work"),
    ("cancelled", 499, "the client went away (for the access log: nobody reads it)"),
    ("no_frame", 422, "metres asked of a map without a frame"),
    ("mask_mismatch", 422, "a mask whose size or frame is not the map's"),
    ("radius_too_large", 422, "a radius in metres that is too many cells at the map's resolution"),
    ("batch_too_large", 413, "more batch items than `--max-batch`"),
    ("table_too_large", 413, "more table entries than `--max-table-cells`"),
    ("no_free_cell", 404, "no (reachable) free cell within `max_distance`"),
    ("overloaded", 503, "all planners are busy; `Retry-After` says when to retry"),
    ("shutting_down", 503, "the server is shutting down"),
    ("internal", 500, "an internal error (logged, never detailed)"),
    ("storage_failed", 507, "writing or removing a map in `--data-dir` failed"),
    ("store_unavailable", 503, "the shared map store (`--store`, Redis) cannot be reached: an upload or delete was not made, or a map this replica does not cache cannot be looked up"),
    ("unauthorized", 401, "with `--api-keys`: no key or an unknown key"),
    ("forbidden", 403, "with `--api-keys`: the key's role is too low"),
    ("rate_limited", 429, "with `--rate-limit`: the budget is spent; see `Retry-After`"),
    ("not_ready", 503, "`/readyz`: the preloaded maps are still loading"),
];

/// The OpenAPI schema of [`super::ErrorBody::code`]: a string enum of [`ERROR_CODES`], whose
/// description gives each code's status.
pub struct ErrorCodeSchema;

impl utoipa::PartialSchema for ErrorCodeSchema {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, Type};
        let mut description = String::from(
            "Stable machine-readable error code. Each code always comes with the same HTTP \
             status:\n",
        );
        for (code, status, when) in ERROR_CODES {
            description.push_str(&format!("- `{code}` ({status}): {when}\n"));
        }
        ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some(ERROR_CODES.iter().map(|(code, _, _)| *code)))
            .description(Some(description))
            .into()
    }
}

impl ToSchema for ErrorCodeSchema {
    fn name() -> std::borrow::Cow<'static, str> {
        "ErrorCode".into()
    }
}

#[cfg(test)]
mod tests {
    use super::super::ApiError;
    use super::ERROR_CODES;
    use crate::grid::{Cell, MapError};
    use crate::maps::{StorageError, StoreError};
    use crate::search::{PlanError, QueryError, SearchStats};
    use std::collections::BTreeMap;

    /// One error of every kind the edge sends. The `match` has no wildcard, so a new variant
    /// does not compile until it is added here, and then the test checks its code is listed.
    fn every_error() -> Vec<ApiError> {
        let cell = Cell::new(1, 2);
        let stats = SearchStats::default();
        let plans = [
            PlanError::StartOutOfBounds {
                cell,
                width: 1,
                height: 1,
            },
            PlanError::GoalOutOfBounds {
                cell,
                width: 1,
                height: 1,
            },
            PlanError::StartBlocked(cell),
            PlanError::GoalBlocked(cell),
            PlanError::NoPath(stats),
            PlanError::Timeout(stats),
            PlanError::Cancelled(stats),
            PlanError::InvalidQuery(QueryError::JpsSettings),
        ];
        let route = |error: PlanError, at_via| ApiError::Route {
            error,
            at_via,
            message: String::new(),
            last_reached_index: None,
        };
        let mut errors: Vec<ApiError> = vec![
            ApiError::InvalidRequest(String::new()),
            ApiError::MapNotFound(String::new()),
            ApiError::RouteNotFound(String::new()),
            ApiError::MapPinned(String::new()),
            ApiError::MethodNotAllowed,
            ApiError::PayloadTooLarge(1),
            ApiError::UriTooLong(1),
            ApiError::HeadersTooLarge(1),
            ApiError::UnsupportedMediaType(String::new()),
            ApiError::RequestTimeout {
                part: "body",
                ms: 1,
            },
            ApiError::Map(MapError::invalid("x")),
            ApiError::Map(MapError::TooLarge {
                width: 1,
                height: 1,
                cells: 1,
                max_cells: 1,
            }),
            ApiError::Store(StoreError::CacheFull {
                needed: 1,
                available: 0,
            }),
            ApiError::NoFrame(String::new()),
            ApiError::MaskMismatch(String::new()),
            ApiError::RadiusTooLarge(String::new()),
            ApiError::BatchTooLarge { items: 2, limit: 1 },
            ApiError::TableTooLarge {
                sources: 1,
                destinations: 1,
                entries: 1,
                max: 0,
            },
            ApiError::NoFreeCell(String::new()),
            ApiError::Overloaded,
            ApiError::ShuttingDown,
            ApiError::Internal(String::new()),
            ApiError::Storage(StorageError(std::io::Error::other("x"))),
            ApiError::StoreUnavailable(crate::store::StoreUnavailable),
            ApiError::Unauthorized,
            ApiError::Forbidden {
                name: String::new(),
                required: super::super::super::auth::Role::Admin,
            },
            ApiError::RateLimited(1),
        ];
        for which in [
            super::super::super::world::Endpoint::Start,
            super::super::super::world::Endpoint::Via(0),
            super::super::super::world::Endpoint::Goal,
        ] {
            errors.push(ApiError::OffMap {
                which,
                message: String::new(),
            });
        }
        for plan in plans {
            errors.push(route(plan.clone(), true));
            errors.push(route(plan.clone(), false));
            errors.push(ApiError::Plan(plan));
        }
        for code in ["start_blocked", "goal_blocked", "via_blocked"] {
            errors.push(ApiError::BlockedByInflation {
                code,
                message: String::new(),
            });
        }
        for error in &errors {
            // Exhaustive on purpose: see above.
            match error {
                ApiError::InvalidRequest(_)
                | ApiError::MapNotFound(_)
                | ApiError::RouteNotFound(_)
                | ApiError::MapPinned(_)
                | ApiError::MethodNotAllowed
                | ApiError::PayloadTooLarge(_)
                | ApiError::UriTooLong(_)
                | ApiError::HeadersTooLarge(_)
                | ApiError::UnsupportedMediaType(_)
                | ApiError::RequestTimeout { .. }
                | ApiError::Map(_)
                | ApiError::Store(_)
                | ApiError::Plan(_)
                | ApiError::NoFrame(_)
                | ApiError::MaskMismatch(_)
                | ApiError::RadiusTooLarge(_)
                | ApiError::OffMap { .. }
                | ApiError::Route { .. }
                | ApiError::BatchTooLarge { .. }
                | ApiError::TableTooLarge { .. }
                | ApiError::NoFreeCell(_)
                | ApiError::Overloaded
                | ApiError::ShuttingDown
                | ApiError::Internal(_)
                | ApiError::Storage(_)
                | ApiError::StoreUnavailable(_)
                | ApiError::BlockedByInflation { .. }
                | ApiError::Unauthorized
                | ApiError::Forbidden { .. }
                | ApiError::RateLimited(_) => {}
            }
        }
        errors
    }

    #[test]
    fn every_code_the_server_sends_is_listed_with_its_status() {
        let listed: BTreeMap<&str, u16> = ERROR_CODES
            .iter()
            .map(|(code, status, _)| (*code, *status))
            .collect();
        assert_eq!(listed.len(), ERROR_CODES.len(), "a code is listed twice");
        let mut sent = BTreeMap::new();
        for error in every_error() {
            let (code, status) = (error.code(), error.status().as_u16());
            assert_eq!(
                listed.get(code),
                Some(&status),
                "{code} ({status}) is not listed so"
            );
            sent.insert(code, status);
        }
        // `/readyz` builds its body itself.
        sent.insert("not_ready", 503);
        assert_eq!(sent, listed, "a listed code is never sent");
    }
}
