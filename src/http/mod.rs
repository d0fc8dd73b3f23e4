//! The HTTP edge: router, shared state, middleware, error mapping and the OpenAPI document.
//!
//! Handlers extract and validate, call the core through [`crate::exec`], and map the result to
//! wire types; nothing below this module knows about HTTP.

mod body;
pub mod error;
mod health;
pub mod maps;
pub mod metrics;
pub mod openapi;
pub mod plan;
pub mod plan_request;
mod request_id;

use crate::config::ServeConfig;
use crate::exec::PlanPool;
use crate::grid::MapLimits;
use crate::maps::MapStore;
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use error::ApiError;
use std::ops::Deref;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tower_http::request_id::{PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::{DefaultOnResponse, TraceLayer};

/// Everything a handler needs.
pub struct App {
    /// The settings the server runs with.
    pub config: ServeConfig,
    /// The map cache.
    pub store: Arc<MapStore>,
    /// The planning workers.
    pub pool: PlanPool,
    /// Request and search counters.
    pub metrics: metrics::Metrics,
    /// Set once the preloaded maps are in; `/readyz` reports it.
    pub ready: AtomicBool,
    /// Set when shutdown begins; new requests then get 503 `shutting_down`.
    pub shutting_down: AtomicBool,
}

/// Shared state: a cheap-to-clone handle on [`App`].
#[derive(Clone)]
pub struct AppState(pub Arc<App>);

impl Deref for AppState {
    type Target = App;

    fn deref(&self) -> &App {
        &self.0
    }
}

impl AppState {
    /// State for `config`, with an empty store and a started planning pool. Not ready yet.
    pub fn new(config: ServeConfig) -> Self {
        let pool = PlanPool::new(config.workers(), config.plan_queue);
        Self(Arc::new(App {
            store: Arc::new(MapStore::new(config.cache_bytes)),
            pool,
            metrics: metrics::Metrics::default(),
            ready: AtomicBool::new(false),
            shutting_down: AtomicBool::new(false),
            config,
        }))
    }

    /// The map parsing limits from the configuration.
    pub fn limits(&self) -> MapLimits {
        MapLimits {
            max_cells: self.config.max_map_cells,
        }
    }

    /// Marks the service ready (preloaded maps are in).
    pub fn set_ready(&self) {
        self.ready.store(true, Ordering::SeqCst);
    }

    /// Starts refusing new requests with 503 while in-flight ones finish.
    pub fn begin_shutdown(&self) {
        self.shutting_down.store(true, Ordering::SeqCst);
    }
}

/// The whole application router with its middleware.
///
/// Layers, outermost first: request id (set, then echoed back), the request span and access
/// log, metrics, the shutdown gate, and the body limit.
pub fn router(state: AppState) -> Router {
    let body_limit = state.config.max_body_bytes;
    Router::new()
        .merge(maps::router())
        .merge(plan::router())
        .merge(health::router())
        .route("/metrics", get(metrics::metrics))
        .route("/openapi.json", get(serve_openapi))
        .fallback(|request: Request| async move {
            ApiError::RouteNotFound(format!("{} {}", request.method(), request.uri().path()))
        })
        .method_not_allowed_fallback(|| async { ApiError::MethodNotAllowed })
        .layer(DefaultBodyLimit::max(body_limit))
        .layer(middleware::from_fn_with_state(
            state.clone(),
            refuse_when_shutting_down,
        ))
        .layer(middleware::from_fn_with_state(
            state.clone(),
            metrics::track,
        ))
        .layer(
            // The per-request line is DEBUG: at thousands of plans a second an INFO access log
            // costs more CPU than the search (formatting plus a write per request) and floods
            // the log; `/metrics` counts every answer instead. Server errors are still logged
            // at ERROR by the failure hook, and `RUST_LOG=info,tower_http=debug` brings the access
            // log back.
            TraceLayer::new_for_http()
                .make_span_with(request_id::make_span)
                .on_response(DefaultOnResponse::new().level(tracing::Level::DEBUG))
                .on_failure(request_id::log_failure),
        )
        .layer(PropagateRequestIdLayer::new(request_id::HEADER))
        .layer(SetRequestIdLayer::new(
            request_id::HEADER,
            request_id::MakeId::default(),
        ))
        .with_state(state)
}

async fn refuse_when_shutting_down(
    State(state): State<AppState>,
    request: Request,
    next: Next,
) -> Response {
    if state.shutting_down.load(Ordering::Relaxed) {
        return ApiError::ShuttingDown.into_response();
    }
    next.run(request).await
}

async fn serve_openapi() -> Json<utoipa::openapi::OpenApi> {
    Json(openapi::document())
}
