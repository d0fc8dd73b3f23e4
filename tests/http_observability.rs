//! `/metrics` as an operator's scraper reads it: parsed by a strict Prometheus text-format
//! parser, with the request latency by route and status class, the search-time buckets, the
//! queue, refused plans and the standard process metrics.

mod common;

use common::*;
use prom_text_format_parser::{Metric, Sample, Scrape, Type, ValueType};
use serde_json::json;

/// The metric family `name` (a counter's with `_total`, a histogram's without `_bucket`).
fn family<'a>(scrape: &'a Scrape, name: &str) -> &'a Metric {
    scrape
        .metrics
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no {name} in\n{scrape}"))
}

fn label<'a>(sample: &'a Sample, key: &str) -> Option<&'a str> {
    sample
        .labels
        .iter()
        .find(|l| l.key == key)
        .map(|l| l.value.as_str())
}

/// The value of an unlabelled counter or gauge.
fn single_value(scrape: &Scrape, name: &str) -> f64 {
    match family(scrape, name).samples.as_slice() {
        [sample] => sample.value.value.as_f64(),
        other => panic!("{name}: {} samples", other.len()),
    }
}

/// A histogram's buckets (upper bound, cumulative count) and count, for the samples whose
/// labels include `labels`.
fn histogram(scrape: &Scrape, name: &str, labels: &[(&str, &str)]) -> (Vec<(f64, f64)>, f64) {
    let metric = family(scrape, name);
    assert_eq!(metric.kind, Type::Histogram, "{name}");
    let ours = metric
        .samples
        .iter()
        .filter(|s| labels.iter().all(|(k, v)| label(s, k) == Some(*v)));
    let mut buckets = Vec::new();
    let mut count = None;
    for sample in ours {
        let value = sample.value.value.as_f64();
        match sample.value.value_type {
            ValueType::Sample => {
                let le = label(sample, "le").expect("a bucket has `le`");
                let bound = if le == "+Inf" {
                    f64::INFINITY
                } else {
                    le.parse().unwrap()
                };
                buckets.push((bound, value));
            }
            ValueType::Count => count = Some(value),
            ValueType::Sum => {}
        }
    }
    (
        buckets,
        count.unwrap_or_else(|| panic!("no {name} {labels:?}")),
    )
}

#[tokio::test]
async fn metrics_parse_as_prometheus_text_with_latency_search_queue_and_process() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    let plan = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
    api.plan(&plan).await.ok(200);
    api.plan(&plan).await.ok(200);
    api.get("/maps/nope").await.error(404, "map_not_found");
    let text = api.get("/metrics").await.ok_text(200);
    let scrape = scrape_metrics(&text);

    // Request latency: a histogram per matched route and status class.
    let latency = "gridplan_http_request_duration_seconds";
    let (plans, count) = histogram(
        &scrape,
        latency,
        &[("route", "/plan"), ("status_class", "2xx")],
    );
    assert_eq!(count, 2.0);
    assert_eq!(plans.last(), Some(&(f64::INFINITY, 2.0)), "{plans:?}");
    assert!(
        plans.windows(2).all(|w| w[0].1 <= w[1].1),
        "cumulative: {plans:?}"
    );
    let (_, misses) = histogram(
        &scrape,
        latency,
        &[("route", "/maps/{id}"), ("status_class", "4xx")],
    );
    assert_eq!(misses, 1.0);

    // Search time: buckets from 10 µs to 10 s, at most 2.5 times apart.
    let (buckets, count) = histogram(
        &scrape,
        "gridplan_plan_search_seconds",
        &[("algorithm", "astar")],
    );
    assert_eq!(count, 2.0);
    let bounds: Vec<f64> = buckets.iter().map(|b| b.0).collect();
    assert_eq!(bounds.first(), Some(&0.000_01), "{bounds:?}");
    assert!(
        bounds.contains(&10.0) && bounds.last().unwrap().is_infinite(),
        "{bounds:?}"
    );
    let finite = &bounds[..bounds.len() - 1];
    assert!(
        finite.windows(2).all(|w| w[1] / w[0] <= 2.5 + 1e-9),
        "{bounds:?}"
    );

    // The queue and the plans it refused, and the standard process metrics.
    assert_eq!(single_value(&scrape, "gridplan_plan_queue_depth"), 0.0);
    let rejected = family(&scrape, "gridplan_plans_rejected_total");
    assert_eq!(rejected.kind, Type::Counter);
    let reasons: Vec<_> = rejected
        .samples
        .iter()
        .filter_map(|s| label(s, "reason"))
        .collect();
    assert_eq!(reasons, ["queue_full", "queue_timeout"], "{text}");
    assert!(
        single_value(&scrape, "process_resident_memory_bytes") > 1e6,
        "{text}"
    );
    assert!(single_value(&scrape, "process_open_fds") >= 3.0, "{text}");
    assert!(
        single_value(&scrape, "process_cpu_seconds_total") >= 0.0,
        "{text}"
    );
    assert!(
        single_value(&scrape, "process_start_time_seconds") > 1.6e9,
        "{text}"
    );
    // Every metric the README lists is still there, with its help text.
    for name in [
        "gridplan_http_requests_total",
        "gridplan_errors_total",
        "gridplan_rejections_total",
        "gridplan_plan_expanded_nodes_total",
        "gridplan_maps_cached",
        "gridplan_map_cache_bytes",
        "gridplan_plans_in_flight",
        "gridplan_worker_scratch_bytes",
        "gridplan_connections_open",
        "gridplan_connections_waiting",
        "gridplan_connections_accepted_total",
        "gridplan_connections_closed_total",
        "gridplan_accept_errors_total",
    ] {
        let metric = family(&scrape, name);
        assert!(!metric.samples.is_empty(), "no samples of {name}");
        assert!(
            metric.help_desc.as_ref().is_some_and(|h| !h.is_empty()),
            "no HELP for {name}"
        );
    }
}
