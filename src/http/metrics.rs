//! Prometheus metrics, rendered in the text exposition format at `GET /metrics`.
//!
//! A handful of counters and one histogram family do not justify a metrics framework: each is a
//! small map behind a std `Mutex` touched once per request, and rendering walks them.

use super::error::ErrorCode;
use super::AppState;
use crate::search::SearchStats;
use axum::extract::State;
use axum::http::{header, Method};
use axum::response::{IntoResponse, Response};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::Mutex;

/// Upper bounds (seconds) of the plan latency histogram buckets.
const LATENCY_BUCKETS: [f64; 12] = [
    0.000_05, 0.000_1, 0.000_25, 0.000_5, 0.001, 0.002_5, 0.005, 0.01, 0.025, 0.1, 1.0, 10.0,
];

#[derive(Debug, Default, Clone)]
struct Histogram {
    buckets: [u64; LATENCY_BUCKETS.len()],
    count: u64,
    sum: f64,
}

/// The answers to one route, method and status.
#[derive(Debug)]
struct RequestCount {
    route: String,
    method: Method,
    status: u16,
    n: u64,
}

#[derive(Debug, Default)]
struct Searches {
    latency: Histogram,
    expanded: u64,
}

/// The service's counters.
#[derive(Debug, Default)]
pub struct Metrics {
    /// Answers by route, method and status: a short list searched in place, so counting
    /// allocates only the first time a combination is seen.
    requests: Mutex<Vec<RequestCount>>,
    searches: Mutex<BTreeMap<&'static str, Searches>>,
    errors: Mutex<BTreeMap<&'static str, u64>>,
    /// Open connections, evictions and timeouts, kept by the server.
    pub connections: super::connection_metrics::ConnectionMetrics,
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Metrics {
    /// Records one search (found or not) of `algorithm`.
    pub fn observe_search(&self, algorithm: &'static str, stats: &SearchStats) {
        let seconds = stats.search_time.as_secs_f64();
        let mut searches = lock(&self.searches);
        let entry = searches.entry(algorithm).or_default();
        let h = &mut entry.latency;
        for (bucket, bound) in h.buckets.iter_mut().zip(LATENCY_BUCKETS) {
            if seconds <= bound {
                *bucket += 1;
            }
        }
        h.count += 1;
        h.sum += seconds;
        entry.expanded += stats.counts.expanded;
    }

    /// Counts one answer to `method` on `route` (the matched path, or `unmatched`), by status
    /// and, for errors, by code.
    pub fn count(&self, route: &str, method: &Method, response: &Response) {
        let status = response.status().as_u16();
        {
            let mut counts = lock(&self.requests);
            match counts
                .iter_mut()
                .find(|c| c.status == status && c.method == method && c.route == route)
            {
                Some(c) => c.n += 1,
                None => counts.push(RequestCount {
                    route: route.to_string(),
                    method: method.clone(),
                    status,
                    n: 1,
                }),
            }
        }
        if let Some(code) = response.extensions().get::<ErrorCode>() {
            *lock(&self.errors).entry(code.0).or_default() += 1;
        }
    }

    /// The exposition text; `maps`, `bytes`, `in_flight` and `scratch` are read by the caller.
    fn render(&self, maps: usize, bytes: usize, in_flight: usize, scratch: usize) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# HELP gridplan_http_requests_total HTTP requests by route, method and status.\n# TYPE gridplan_http_requests_total counter");
        let counts = lock(&self.requests);
        let mut rows: Vec<&RequestCount> = counts.iter().collect();
        rows.sort_unstable_by_key(|c| (c.route.as_str(), c.method.as_str(), c.status));
        for c in rows {
            let _ = writeln!(
                out,
                "gridplan_http_requests_total{{route=\"{}\",method=\"{}\",status=\"{}\"}} {}",
                c.route, c.method, c.status, c.n
            );
        }
        drop(counts);
        let _ = writeln!(out, "# HELP gridplan_errors_total Error answers by code.\n# TYPE gridplan_errors_total counter");
        for (code, n) in lock(&self.errors).iter() {
            let _ = writeln!(out, "gridplan_errors_total{{code=\"{code}\"}} {n}");
        }
        let _ = writeln!(out, "# HELP gridplan_rejections_total Requests shed without planning (overload or shutdown).\n# TYPE gridplan_rejections_total counter");
        let errors = lock(&self.errors);
        for reason in ["overloaded", "shutting_down"] {
            let n = errors.get(reason).copied().unwrap_or(0);
            let _ = writeln!(out, "gridplan_rejections_total{{reason=\"{reason}\"}} {n}");
        }
        drop(errors);
        let searches = lock(&self.searches);
        let _ = writeln!(out, "# HELP gridplan_plan_search_seconds Time spent in the search, by algorithm.\n# TYPE gridplan_plan_search_seconds histogram");
        for (algorithm, s) in searches.iter() {
            let h = &s.latency;
            for (bound, n) in LATENCY_BUCKETS.iter().zip(h.buckets) {
                let _ = writeln!(out, "gridplan_plan_search_seconds_bucket{{algorithm=\"{algorithm}\",le=\"{bound}\"}} {n}");
            }
            let _ = writeln!(
                out,
                "gridplan_plan_search_seconds_bucket{{algorithm=\"{algorithm}\",le=\"+Inf\"}} {}",
                h.count
            );
            let _ = writeln!(
                out,
                "gridplan_plan_search_seconds_sum{{algorithm=\"{algorithm}\"}} {}",
                h.sum
            );
            let _ = writeln!(
                out,
                "gridplan_plan_search_seconds_count{{algorithm=\"{algorithm}\"}} {}",
                h.count
            );
        }
        let _ = writeln!(out, "# HELP gridplan_plan_expanded_nodes_total Nodes expanded by searches, by algorithm.\n# TYPE gridplan_plan_expanded_nodes_total counter");
        for (algorithm, s) in searches.iter() {
            let _ = writeln!(
                out,
                "gridplan_plan_expanded_nodes_total{{algorithm=\"{algorithm}\"}} {}",
                s.expanded
            );
        }
        drop(searches);
        let _ = writeln!(out, "# HELP gridplan_maps_cached Maps in the cache.\n# TYPE gridplan_maps_cached gauge\ngridplan_maps_cached {maps}");
        let _ = writeln!(out, "# HELP gridplan_map_cache_bytes Bytes used by cached maps.\n# TYPE gridplan_map_cache_bytes gauge\ngridplan_map_cache_bytes {bytes}");
        let _ = writeln!(out, "# HELP gridplan_plans_in_flight Plans running or queued.\n# TYPE gridplan_plans_in_flight gauge\ngridplan_plans_in_flight {in_flight}");
        let _ = writeln!(out, "# HELP gridplan_worker_scratch_bytes Search memory the planning workers keep between jobs.\n# TYPE gridplan_worker_scratch_bytes gauge\ngridplan_worker_scratch_bytes {scratch}");
        self.connections.render(&mut out);
        out
    }
}

/// Prometheus metrics in text format.
#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses((status = 200, description = "Prometheus text exposition format", body = String, content_type = "text/plain")))]
pub async fn metrics(State(state): State<AppState>) -> impl IntoResponse {
    let (maps, bytes) = state.store.usage();
    let mut body = state.metrics.render(
        maps,
        bytes,
        state.pool.in_flight(),
        state.pool.scratch_bytes(),
    );
    // The shared store's counters (`--store`), kept by the store itself.
    if let Some(shared) = &state.shared {
        for (name, help, value) in shared.counters() {
            body.push_str(&format!(
                "# HELP {name} {help}\n# TYPE {name} counter\n{name} {value}\n"
            ));
        }
    }
    ([(header::CONTENT_TYPE, "text/plain; version=0.0.4")], body)
}
