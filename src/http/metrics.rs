//! Prometheus metrics at `GET /metrics`, kept and rendered by the Prometheus project's Rust
//! client, `prometheus-client`, in the text exposition format (0.0.4) every scraper reads.
//!
//! Counters and histograms are atomics (a histogram takes a short lock) touched once per request
//! or search; values that only matter when scraped — the cache, the queue, the connections, the
//! process — are read then by [`Collector`]s, so the request path never pays for them.
//!
//! # Adding metrics
//! Everything is registered in [`Metrics::new`], the one place to look: a field for a metric the
//! code updates (counters, families and histograms are cheap handles onto shared atomics), or a
//! [`Collector`] for values read at scrape time. A component built after the state (e.g. a
//! store's own counters) can register through [`Metrics::registry_mut`] before the state is
//! shared.

use super::connection_metrics::ConnectionMetrics;
use super::error::ErrorCode;
use super::process_metrics::ProcessMetrics;
use super::AppState;
use crate::exec::PlanPool;
use crate::maps::MapStore;
use crate::search::SearchStats;
use crate::store::SharedStore;
use axum::extract::State;
use axum::http::{header, Method};
use axum::response::{IntoResponse, Response};
use prometheus_client::collector::Collector;
use prometheus_client::encoding::{DescriptorEncoder, EncodeLabelSet, EncodeMetric};
use prometheus_client::metrics::counter::{ConstCounter, Counter};
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::ConstGauge;
use prometheus_client::metrics::histogram::Histogram;
use prometheus_client::registry::Registry;
use std::sync::{Arc, RwLock};
use std::time::Duration;

/// Upper bounds (seconds) of the search-time buckets: 1, 2.5 and 5 per decade from 10 µs to
/// 10 s, so that a 15 µs plan and a 4 s one both land in a bucket of their own size.
const SEARCH_BUCKETS: [f64; 19] = [
    0.000_01, 0.000_025, 0.000_05, 0.000_1, 0.000_25, 0.000_5, 0.001, 0.002_5, 0.005, 0.01, 0.025,
    0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0,
];

/// Upper bounds (seconds) of the request-latency buckets: a request is never faster than its
/// HTTP work (tens of µs), so they start at 50 µs.
const REQUEST_BUCKETS: [f64; 17] = [
    0.000_05, 0.000_1, 0.000_25, 0.000_5, 0.001, 0.002_5, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
    1.0, 2.5, 5.0, 10.0,
];

/// Most distinct route labels kept; past it (it cannot happen with the router's fixed routes,
/// but a label must never grow without bound) routes count as `other`.
const MAX_ROUTES: usize = 64;

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RequestLabels {
    route: &'static str,
    method: &'static str,
    status: u16,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct LatencyLabels {
    route: &'static str,
    /// `2xx`, `4xx`, `5xx`, …: what alerts are written on.
    status_class: &'static str,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct CodeLabels {
    code: &'static str,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct ReasonLabels {
    reason: &'static str,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct AlgorithmLabels {
    algorithm: &'static str,
}

type HistogramFamily<L> = Family<L, Histogram, fn() -> Histogram>;

fn search_histogram() -> Histogram {
    Histogram::new(SEARCH_BUCKETS)
}

fn request_histogram() -> Histogram {
    Histogram::new(REQUEST_BUCKETS)
}

/// The service's metrics and the registry that renders them.
#[derive(Debug)]
pub struct Metrics {
    registry: Registry,
    requests: Family<RequestLabels, Counter>,
    request_seconds: HistogramFamily<LatencyLabels>,
    errors: Family<CodeLabels, Counter>,
    rejections: Family<ReasonLabels, Counter>,
    search_seconds: HistogramFamily<AlgorithmLabels>,
    expanded: Family<AlgorithmLabels, Counter>,
    routes: RouteNames,
    /// Open connections, evictions and timeouts, kept by the server.
    pub connections: Arc<ConnectionMetrics>,
}

impl Metrics {
    /// Every metric of the service, registered: those counted here, and collectors that read
    /// `store`, `pool`, the connections and the process when scraped.
    pub fn new(store: Arc<MapStore>, pool: PlanPool, shared: Option<Arc<SharedStore>>) -> Self {
        let mut registry = Registry::default();
        let requests = Family::<RequestLabels, Counter>::default();
        registry.register(
            "gridplan_http_requests",
            "HTTP requests by route, method and status",
            requests.clone(),
        );
        let request_seconds = HistogramFamily::new_with_constructor(request_histogram as fn() -> _);
        registry.register(
            "gridplan_http_request_duration_seconds",
            "Time from the request head to the answer, by matched route and status class",
            request_seconds.clone(),
        );
        let errors = Family::<CodeLabels, Counter>::default();
        registry.register("gridplan_errors", "Error answers by code", errors.clone());
        let rejections = Family::<ReasonLabels, Counter>::default();
        for reason in ["overloaded", "shutting_down"] {
            let _ = rejections.get_or_create(&ReasonLabels { reason });
        }
        registry.register(
            "gridplan_rejections",
            "Requests shed without planning (overload or shutdown)",
            rejections.clone(),
        );
        let search_seconds = HistogramFamily::new_with_constructor(search_histogram as fn() -> _);
        registry.register(
            "gridplan_plan_search_seconds",
            "Time spent in the search, by algorithm",
            search_seconds.clone(),
        );
        let expanded = Family::<AlgorithmLabels, Counter>::default();
        registry.register(
            "gridplan_plan_expanded_nodes",
            "Nodes expanded by searches, by algorithm",
            expanded.clone(),
        );
        let connections = Arc::new(ConnectionMetrics::default());
        registry.register_collector(Box::new(connections.clone()));
        registry.register_collector(Box::new(ServiceGauges { store, pool }));
        registry.register_collector(Box::new(ProcessMetrics));
        if let Some(shared) = shared {
            registry.register_collector(Box::new(StoreCounters(shared)));
        }
        Self {
            registry,
            requests,
            request_seconds,
            errors,
            rejections,
            search_seconds,
            expanded,
            routes: RouteNames::default(),
            connections,
        }
    }

    /// The registry, to add metrics before the state is shared (see the module documentation).
    pub fn registry_mut(&mut self) -> &mut Registry {
        &mut self.registry
    }

    /// Records one search (found or not) of `algorithm`.
    pub fn observe_search(&self, algorithm: &'static str, stats: &SearchStats) {
        let labels = AlgorithmLabels { algorithm };
        self.search_seconds
            .get_or_create(&labels)
            .observe(stats.search_time.as_secs_f64());
        self.expanded
            .get_or_create(&labels)
            .inc_by(stats.counts.expanded);
    }

    /// Counts one answer to `method` on `route` (the matched path, or `unmatched`) that took
    /// `latency`: by status, by status class, and for errors by code.
    pub fn count(&self, route: &str, method: &Method, response: &Response, latency: Duration) {
        let route = self.routes.intern(route);
        let status = response.status().as_u16();
        self.requests
            .get_or_create(&RequestLabels {
                route,
                method: method_label(method),
                status,
            })
            .inc();
        self.request_seconds
            .get_or_create(&LatencyLabels {
                route,
                status_class: status_class(status),
            })
            .observe(latency.as_secs_f64());
        if let Some(ErrorCode(code)) = response.extensions().get::<ErrorCode>() {
            self.errors.get_or_create(&CodeLabels { code }).inc();
            if matches!(*code, "overloaded" | "shutting_down") {
                self.rejections
                    .get_or_create(&ReasonLabels { reason: code })
                    .inc();
            }
        }
    }

    /// The exposition text.
    pub fn render(&self) -> String {
        let mut out = String::with_capacity(16 * 1024);
        // Writing into a `String` cannot fail, and every metric here encodes.
        let _ = prometheus_client::encoding::prometheus_text::encode(&mut out, &self.registry);
        out
    }
}

/// The standard method names as labels; any other method is `other`, so a client cannot grow
/// the label set.
fn method_label(method: &Method) -> &'static str {
    match *method {
        Method::GET => "GET",
        Method::POST => "POST",
        Method::DELETE => "DELETE",
        Method::PUT => "PUT",
        Method::PATCH => "PATCH",
        Method::HEAD => "HEAD",
        Method::OPTIONS => "OPTIONS",
        _ => "other",
    }
}

fn status_class(status: u16) -> &'static str {
    match status / 100 {
        1 => "1xx",
        2 => "2xx",
        3 => "3xx",
        4 => "4xx",
        _ => "5xx",
    }
}

/// The route templates seen, as `&'static str` labels: the router has a fixed set of routes
/// (matched paths such as `/maps/{id}`, never raw paths), so each is leaked once and looked up
/// under a read lock thereafter, and a label costs no allocation per request.
#[derive(Debug, Default)]
struct RouteNames(RwLock<Vec<&'static str>>);

impl RouteNames {
    fn intern(&self, route: &str) -> &'static str {
        let known = |names: &[&'static str]| names.iter().copied().find(|n| *n == route);
        if let Some(name) = known(&self.0.read().unwrap_or_else(|e| e.into_inner())) {
            return name;
        }
        let mut names = self.0.write().unwrap_or_else(|e| e.into_inner());
        if let Some(name) = known(&names) {
            return name;
        }
        if names.len() >= MAX_ROUTES {
            return "other";
        }
        let name: &'static str = Box::leak(route.to_owned().into_boxed_str());
        names.push(name);
        name
    }
}

/// Gauges of the map cache and the planning pool, and the plans it refused: read when scraped.
struct ServiceGauges {
    store: Arc<MapStore>,
    pool: PlanPool,
}

impl std::fmt::Debug for ServiceGauges {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ServiceGauges").finish_non_exhaustive()
    }
}

impl Collector for ServiceGauges {
    fn encode(&self, mut encoder: DescriptorEncoder) -> Result<(), std::fmt::Error> {
        let (maps, bytes) = self.store.usage();
        let gauges = [
            ("gridplan_maps_cached", "Maps in the cache", maps),
            (
                "gridplan_map_cache_bytes",
                "Bytes used by cached maps",
                bytes,
            ),
            (
                "gridplan_plans_in_flight",
                "Plans running or queued",
                self.pool.in_flight(),
            ),
            (
                "gridplan_plan_queue_depth",
                "Plans waiting for a planning worker",
                self.pool.queued(),
            ),
            (
                "gridplan_worker_scratch_bytes",
                "Search memory the planning workers keep between jobs",
                self.pool.scratch_bytes(),
            ),
        ];
        for (name, help, value) in gauges {
            let gauge = ConstGauge::new(value as i64);
            gauge.encode(encoder.encode_descriptor(name, help, None, gauge.metric_type())?)?;
        }
        let rejected = self.pool.rejected();
        let counter = ConstCounter::new(0u64);
        let mut family = encoder.encode_descriptor(
            "gridplan_plans_rejected",
            "Plans the planning pool refused (answered 503 overloaded), by reason: queue_full (every worker busy, the queue full) or queue_timeout (not started within --queue-timeout-ms)",
            None,
            counter.metric_type(),
        )?;
        for (reason, n) in [
            ("queue_full", rejected.queue_full),
            ("queue_timeout", rejected.queue_timeout),
        ] {
            let labels = ReasonLabels { reason };
            ConstCounter::new(n as u64).encode(family.encode_family(&labels)?)?;
        }
        Ok(())
    }
}

/// The shared store's counters (`--store`), kept by the store itself and read when scraped.
struct StoreCounters(Arc<SharedStore>);

impl std::fmt::Debug for StoreCounters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StoreCounters").finish_non_exhaustive()
    }
}

impl Collector for StoreCounters {
    fn encode(&self, mut encoder: DescriptorEncoder) -> Result<(), std::fmt::Error> {
        for (name, help, value) in self.0.counters() {
            // The encoder appends `_total` to a counter's name itself.
            let name = name.strip_suffix("_total").unwrap_or(name);
            let counter = ConstCounter::new(value);
            counter.encode(encoder.encode_descriptor(
                name,
                help,
                None,
                counter.metric_type(),
            )?)?;
        }
        Ok(())
    }
}

/// Prometheus metrics in text format.
#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses((status = 200, description = "Prometheus text exposition format", body = String, content_type = "text/plain")))]
pub async fn metrics(State(state): State<AppState>) -> impl IntoResponse {
    (
        [(
            header::CONTENT_TYPE,
            prometheus_client::encoding::prometheus_text::CONTENT_TYPE,
        )],
        state.metrics.render(),
    )
}
