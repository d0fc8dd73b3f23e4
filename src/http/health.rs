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
    /// With `--store`, on `/readyz`: `up` when the shared map store answers and this replica
    /// listens for deletes, `unavailable` otherwise. The replica stays ready either way: it
    /// still plans on the maps it caches, and taking every replica out of the load balancer
    /// for a Redis outage would stop those plans too; uploads, deletes and cache misses answer
    /// 503 `store_unavailable` meanwhile.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(example = "up")]
    pub store: Option<&'static str>,
}

/// Liveness: the process answers.
#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "Alive", body = Health)))]
pub async fn healthz(State(state): State<AppState>) -> Json<Health> {
    Json(Health {
        status: "ok",
        maps: state.store.usage().0,
        store: None,
    })
}

/// Readiness: the preloaded maps are in and the server is not shutting down; with `--store`,
/// the shared store's state too (reported, not required: see `store`).
#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "Ready", body = Health),
        (status = 503, description = "`not_ready`: still loading maps", body = ErrorBody),
    ))]
pub async fn readyz(
    State(state): State<AppState>,
) -> Result<Json<Health>, (StatusCode, Json<ErrorBody>)> {
    if state.ready.load(Ordering::SeqCst) {
        let store = match &state.shared {
            Some(shared) if shared.ping().await && shared.is_subscribed() => Some("up"),
            Some(_) => Some("unavailable"),
            None => None,
        };
        Ok(Json(Health {
            status: "ready",
            maps: state.store.usage().0,
            store,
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
