//! Liveness and readiness probes.

use super::error::ErrorBody;
use super::AppState;
use axum::extract::State;
use axum::http::StatusCode;
use axum::routing::get;
use axum::{Json, Router};
use serde::Serialize;
use std::sync::atomic::Ordering;
use utoipa::ToSchema;

/// The probe routes.
pub fn router() -> Router<AppState> {
    Router::new()
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
}

/// A probe's answer.
#[derive(Debug, Serialize, ToSchema)]
pub struct Health {
    /// `ok` (liveness) or `ready`.
    #[schema(example = "ok")]
    pub status: &'static str,
    /// Maps in the cache.
    pub maps: usize,
}

/// Liveness: the process answers.
#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "Alive", body = Health)))]
pub async fn healthz(State(state): State<AppState>) -> Json<Health> {
    Json(Health {
        status: "ok",
        maps: state.store.usage().0,
    })
}

/// Readiness: the preloaded maps are in and the server is not shutting down.
#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "Ready", body = Health),
        (status = 503, description = "`not_ready`: still loading maps", body = ErrorBody),
    ))]
pub async fn readyz(
    State(state): State<AppState>,
) -> Result<Json<Health>, (StatusCode, Json<ErrorBody>)> {
    if state.ready.load(Ordering::SeqCst) {
        Ok(Json(Health {
            status: "ready",
            maps: state.store.usage().0,
        }))
    } else {
        Err((
            StatusCode::SERVICE_UNAVAILABLE,
            Json(ErrorBody {
                code: "not_ready",
                message: "the preloaded maps are still loading".into(),
                stats: None,
                row: None,
                column: None,
                last_reached_index: None,
                reason: None,
            }),
        ))
    }
}
