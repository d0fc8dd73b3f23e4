//! The HTTP edge: router, shared state, middleware, error mapping and the OpenAPI document.
//!
//! Handlers extract and validate, call the core through [`crate::exec`], and map the result to
//! wire types; nothing below this module knows about HTTP.

pub mod access_log;
pub mod auth;
mod batch;
mod body;
mod compare;
pub mod connection_metrics;
pub mod cost_request;
pub mod error;
mod health;
pub mod limits;
mod lookup;
pub mod map_export;
pub mod map_forms;
mod map_upload;
pub mod maps;
pub mod metrics;
pub mod motion_request;
pub mod openapi;
pub mod plan;
mod plan_items;
pub mod plan_request;
pub mod plan_response;
pub mod process_metrics;
pub mod rate_limit;
mod request_id;
pub mod types;
pub mod world;

// Cost tables and the nearest free cell (issue 11).
pub mod map_variant;
pub mod nearest_free;
pub mod table;

pub use body::BodyTimeout;

use crate::config::ServeConfig;
use crate::exec::PlanPool;
use crate::grid::MapLimits;
use crate::maps::MapStore;
use axum::extract::{ConnectInfo, DefaultBodyLimit, MatchedPath, Request, State};
use axum::http::{header, HeaderValue, Method};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use error::ApiError;
use std::convert::Infallible;
use std::net::SocketAddr;
use std::ops::Deref;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;
use tower::util::BoxCloneSyncService;
use tower::ServiceBuilder;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::{DefaultOnResponse, TraceLayer};
use tracing::Instrument;

/// Everything a handler needs.
pub struct App {
    /// The settings the server runs with.
    pub config: ServeConfig,
    /// The map cache.
    pub store: Arc<MapStore>,
    /// The planning workers.
    pub pool: PlanPool,
    /// Request, search, connection and process metrics: the one registry `/metrics` renders
    /// (more metrics are registered in [`metrics::Metrics::new`]).
    pub metrics: metrics::Metrics,
    /// Set once the preloaded maps are in; `/readyz` reports it.
    pub ready: AtomicBool,
    /// Set when shutdown begins; new requests then get 503 `shutting_down`.
    pub shutting_down: AtomicBool,

    // Access control.
    /// The keys of `--api-keys`; `None` leaves every endpoint open.
    pub keys: Option<auth::Keys>,
    /// The per-client budgets of `--rate-limit`; `None` when it is off.
    pub rate_limiter: Option<rate_limit::Limiter>,

    /// The shared map store of `--store`; `None` without one.
    pub shared: Option<Arc<crate::store::SharedStore>>,
}

/// Why the state could not be built from the configuration.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// The `--api-keys` file.
    #[error(transparent)]
    Keys(#[from] auth::KeysError),
    /// The `--store` URL.
    #[error(transparent)]
    Store(#[from] crate::store::StoreUrlError),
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
    ///
    /// # Panics
    /// When the `--api-keys` file cannot be read or parsed; the server uses [`Self::try_new`]
    /// to stop with the error instead.
    pub fn new(config: ServeConfig) -> Self {
        Self::try_new(config).unwrap_or_else(|e| panic!("{e}"))
    }

    /// As [`Self::new`], or why the `--api-keys` file or the `--store` URL was refused.
    pub fn try_new(config: ServeConfig) -> Result<Self, StartError> {
        let keys = config
            .api_keys
            .as_deref()
            .map(auth::Keys::load)
            .transpose()?;
        let rate_limiter = rate_limit::Limiter::new(config.rate_limit, config.rate_burst);
        let shared = config
            .store
            .as_deref()
            .map(|url| crate::store::SharedStore::open(url, config.store_password.as_deref()))
            .transpose()?
            .map(Arc::new);
        let pool = PlanPool::new(config.workers(), config.plan_queue)
            .with_max_scratch_bytes(config.max_scratch_bytes)
            .with_queue_timeout(std::time::Duration::from_millis(config.queue_timeout_ms));
        let store = Arc::new(MapStore::new(config.cache_bytes));
        Ok(Self(Arc::new(App {
            keys,
            rate_limiter,
            metrics: metrics::Metrics::new(store.clone(), pool.clone(), shared.clone()),
            shared,
            store,
            pool,
            ready: AtomicBool::new(false),
            shutting_down: AtomicBool::new(false),
            config,
        })))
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

/// The whole application: the routes behind their middleware, as one cheap-to-clone service.
///
/// Boxed once here so that callers (the server, tests with `oneshot`) need not spell out the
/// layered type.
pub type AppService = BoxCloneSyncService<Request, Response, Infallible>;

/// The application with its middleware.
///
/// Layers, outermost first: request id (set, then echoed back), the request span and access
/// log, the body limit, CORS (only with `--cors-origin`; it answers preflights itself, before
/// any key is asked for, since browsers send none) — all wrapped *around* the router, so each
/// request passes them once — then, inside the router because it needs the matched route, one
/// middleware that refuses requests during shutdown or over the head [`limits`], then without a
/// valid key for the route ([`auth`], 401/403), then over the client's [`rate_limit`] (429),
/// and counts every answer for the metrics. (Each `Router::layer` boxes every route again, and
/// every request clones that box and boxes its future: taking five layers out of the router saved
/// about 20 allocations and 7k instructions per request, so only the one that needs the route stays
/// inside.)
pub fn router(state: AppState) -> AppService {
    let body_limit = state.config.max_body_bytes;
    let cors = cors_layer(&state.config.cors_origin);
    let routes = Router::new()
        .merge(maps::router())
        .merge(map_export::router())
        .merge(plan::router())
        .merge(batch::router())
        .merge(compare::router())
        .merge(table::router())
        .merge(nearest_free::router())
        .merge(health::router())
        .route("/metrics", get(metrics::metrics))
        .route("/openapi.json", get(serve_openapi))
        .fallback(|request: Request| async move {
            ApiError::RouteNotFound(format!("{} {}", request.method(), request.uri().path()))
        })
        .method_not_allowed_fallback(|| async { ApiError::MethodNotAllowed })
        .layer(middleware::from_fn_with_state(
            state.clone(),
            gate_and_count,
        ))
        .with_state(state);
    let stack = ServiceBuilder::new()
        // The trace layer wraps the body to see its end; the boxed service has axum's body type.
        .map_response(|response: axum::http::Response<_>| response.map(axum::body::Body::new))
        .layer(SetRequestIdLayer::new(
            request_id::HEADER,
            request_id::MakeId::default(),
        ))
        .layer(PropagateRequestIdLayer::new(request_id::HEADER))
        .layer(
            // tower-http's own per-request line stays at DEBUG: the access line of
            // `gate_and_count` ([`access_log`]) is the INFO one, with the matched route, the
            // error code and the plan's fields. Server errors are logged at ERROR by the failure
            // hook.
            TraceLayer::new_for_http()
                .make_span_with(request_id::make_span)
                .on_response(DefaultOnResponse::new().level(tracing::Level::DEBUG))
                .on_failure(request_id::log_failure),
        )
        .layer(DefaultBodyLimit::max(body_limit))
        .option_layer(cors)
        .service(routes);
    BoxCloneSyncService::new(stack)
}

/// Refuses new requests once shutdown has begun, heads over our [`limits`], and those that do
/// not pass the access checks ([`admit`]); counts every answer by matched route, method,
/// status and error code, times it, and writes its [`access_log`] line.
async fn gate_and_count(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let started = Instant::now();
    // Cheap clones: the matched path is an `Arc<str>`, a standard method a small enum.
    let route = request.extensions().get::<MatchedPath>().cloned();
    let method = request.method().clone();
    let access = state.config.access_log
        && tracing::enabled!(target: access_log::TARGET, tracing::Level::INFO);
    let (response, note) = if access {
        // Set by the request-id layer outside; a header value clones by reference count.
        let id = request.headers().get(request_id::HEADER).cloned();
        let (response, note) = access_log::with_note(gate(&state, &route, request, next)).await;
        (response, Some((id, note)))
    } else {
        (gate(&state, &route, request, next).await, None)
    };
    let latency = started.elapsed();
    let route = route.as_ref().map_or("unmatched", |p| p.as_str());
    state.metrics.count(route, &method, &response, latency);
    if let Some((id, note)) = note {
        access_log::log(id.as_ref(), &method, route, &response, latency, &note);
    }
    response
}

/// The gates of [`gate_and_count`], then the handler.
async fn gate(
    state: &AppState,
    route: &Option<MatchedPath>,
    request: Request,
    next: Next,
) -> Response {
    if state.shutting_down.load(Ordering::Relaxed) {
        ApiError::ShuttingDown.into_response()
    } else if let Err(refused) = limits::check_head(&request) {
        refused.into_response()
    } else {
        match admit(state, route.as_ref().map(|p| p.as_str()), request) {
            Ok((request, Some(name))) => {
                // The key's name (never the key) goes into every log line of the request.
                let span = tracing::info_span!("key", key = %name);
                next.run(request).instrument(span).await
            }
            Ok((request, None)) => next.run(request).await,
            Err(refused) => refused.into_response(),
        }
    }
}

/// The access checks: a key of the role the route needs (with `--api-keys`), then the client's
/// rate budget (with `--rate-limit`). Gives back the request, with the key's [`KeyName`] in its
/// extensions, and the name.
fn admit(
    state: &AppState,
    route: Option<&str>,
    mut request: Request,
) -> Result<(Request, Option<String>), ApiError> {
    let need = auth::need(request.method(), route, state.config.public_metrics);
    let name = match &state.keys {
        Some(keys) => auth::check(keys, need, request.headers())?,
        None => None,
    };
    if let Some(limiter) = &state.rate_limiter {
        if need != auth::Need::Open {
            let client = match &name {
                Some(name) => format!("key:{name}"),
                None => request
                    .extensions()
                    .get::<ConnectInfo<SocketAddr>>()
                    .map_or_else(
                        || rate_limit::UNKNOWN_CLIENT.to_string(),
                        |ConnectInfo(peer)| format!("ip:{}", peer.ip()),
                    ),
            };
            limiter.check(&client)?;
        }
    }
    if let Some(name) = &name {
        request.extensions_mut().insert(KeyName(name.clone()));
    }
    Ok((request, name))
}

/// The name of the API key a request was admitted with, for handlers that log it.
#[derive(Debug, Clone)]
pub struct KeyName(pub String);

/// CORS for `origins`, or `None` (no CORS headers at all) when there are none.
fn cors_layer(origins: &[String]) -> Option<CorsLayer> {
    if origins.is_empty() {
        return None;
    }
    let origins: Vec<HeaderValue> = origins
        .iter()
        .filter_map(|o| match HeaderValue::from_str(o) {
            Ok(value) => Some(value),
            Err(_) => {
                tracing::warn!(origin = %o, "ignoring a --cors-origin that is no header value");
                None
            }
        })
        .collect();
    Some(
        CorsLayer::new()
            .allow_origin(AllowOrigin::list(origins))
            .allow_methods([Method::GET, Method::POST, Method::DELETE])
            .allow_headers([header::AUTHORIZATION, header::CONTENT_TYPE]),
    )
}

async fn serve_openapi() -> Json<utoipa::openapi::OpenApi> {
    Json(openapi::document())
}
