//! The service edge over HTTP, through the harness's in-process client
//! (`tests/common/api.rs`): the body limit, unknown routes and wrong methods, request ids, and
//! the Prometheus metrics.
//!
//! Run: `cargo test --test http_operations`.

mod common;

use axum::body::Body;
use axum::http::{Method, StatusCode};
use common::*;
use gridplan::config::ServeConfig;
use serde_json::json;

#[tokio::test]
async fn bodies_over_the_limit_are_413_payload_too_large() {
    let api = Api::new(ServeConfig {
        max_body_bytes: 1024,
        ..ServeConfig::default()
    });
    let big = map_text(&open_rows(40), "\n");
    assert!(big.len() > 1024);
    let body = api
        .post_text("/maps", big)
        .await
        .error(413, "payload_too_large");
    assert!(body["message"].as_str().unwrap().contains("1024"), "{body}");
    let big_plan = json!({"map": {"rows": open_rows(40)}, "start": {"x": 0, "y": 0},
        "goal": {"x": 1, "y": 0}});
    api.plan(&big_plan).await.error(413, "payload_too_large");
    // A small one still works.
    api.post_text("/maps", map_text(&demo(), "\n"))
        .await
        .ok(201);
}

#[tokio::test]
async fn unknown_routes_are_404_and_wrong_methods_405() {
    let api = Api::default_config();
    for uri in ["/", "/nope", "/maps/a/b", "/plans"] {
        let body = api.get(uri).await.error(404, "not_found");
        assert!(body["message"].as_str().unwrap().contains(uri), "{body}");
    }
    // A 405 names the methods the route does take (RFC 9110 requires `Allow`).
    for (method, uri, allowed) in [
        (Method::PUT, "/maps", &["GET", "POST"][..]),
        (Method::DELETE, "/maps", &["GET", "POST"]),
        (Method::GET, "/plan", &["POST"]),
        (Method::PUT, "/plan", &["POST"]),
        (Method::POST, "/maps/abc", &["GET", "DELETE"]),
        (Method::POST, "/healthz", &["GET"]),
        (Method::DELETE, "/metrics", &["GET"]),
    ] {
        let reply = api
            .send(request(method.clone(), uri, None, Body::empty()))
            .await;
        reply.error(405, "method_not_allowed");
        let allow = reply.header("allow").unwrap_or_default();
        for m in allowed {
            assert!(
                allow.split(',').any(|a| a.trim() == *m),
                "{method} {uri}: Allow {allow:?} lacks {m}"
            );
        }
        assert!(
            !allow.split(',').any(|a| a.trim() == method.as_str()),
            "{method} {uri}: Allow {allow:?} lists the refused method"
        );
    }
}

#[tokio::test]
async fn request_ids_are_echoed_or_generated() {
    let api = Api::default_config();
    let given = api.get_with_request_id("/healthz", "robot-7-req-42").await;
    assert_eq!(given.status, StatusCode::OK);
    assert_eq!(given.header("x-request-id"), Some("robot-7-req-42"));
    let on_error = api.get_with_request_id("/nope", "abc").await;
    assert_eq!(on_error.status, StatusCode::NOT_FOUND);
    assert_eq!(on_error.header("x-request-id"), Some("abc"));

    let first = api.get("/healthz").await;
    let second = api.get("/maps").await;
    let a = first.header("x-request-id").expect("generated id");
    let b = second.header("x-request-id").expect("generated id");
    assert!(!a.is_empty() && !b.is_empty());
    assert_ne!(a, b, "generated ids are unique");
}

#[tokio::test]
async fn metrics_count_requests_searches_and_gauges() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    api.upload(&demo()).await;
    api.get(&format!("/maps/{id}")).await.ok(200);
    api.get("/maps/unknown-id")
        .await
        .error(404, "map_not_found");
    let plan = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
    api.plan(&plan).await.ok(200);
    api.plan(&with(&plan, "algorithm", json!("dijkstra")))
        .await
        .ok(200);
    api.plan(&with(&plan, "goal", json!({"x": 3, "y": 2})))
        .await
        .error(422, "goal_blocked");
    api.plan(&json!({"map": {"rows": ring()}, "start": {"x": 0, "y": 0},
        "goal": {"x": 2, "y": 2}}))
        .await
        .error(422, "no_path");
    api.get("/no/such/route").await.error(404, "not_found");

    let reply = api.get("/metrics").await;
    assert_eq!(reply.status, StatusCode::OK);
    assert!(
        reply
            .header("content-type")
            .is_some_and(|t| t.starts_with("text/plain")),
        "{:?}",
        reply.header("content-type")
    );
    let text = reply.text();
    for line in [
        "# TYPE gridplan_http_requests_total counter",
        "# TYPE gridplan_plan_search_seconds histogram",
        "# TYPE gridplan_maps_cached gauge",
        "# TYPE gridplan_plans_in_flight gauge",
        "# TYPE gridplan_rejections_total counter",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing {line:?} in\n{text}"
        );
    }
    let samples = parse_metrics(&text);
    let get = |series: &str| {
        *samples
            .get(series)
            .unwrap_or_else(|| panic!("missing {series} in\n{text}"))
    };
    let requests = |route: &str, method: &str, status: u16| {
        get(&format!(
            "gridplan_http_requests_total{{route=\"{route}\",method=\"{method}\",status=\"{status}\"}}"
        ))
    };
    assert_eq!(requests("/maps", "POST", 201), 1.0);
    assert_eq!(requests("/maps", "POST", 200), 1.0);
    // Labelled by the route template, not the id.
    assert_eq!(requests("/maps/{id}", "GET", 200), 1.0);
    assert_eq!(requests("/maps/{id}", "GET", 404), 1.0);
    assert_eq!(requests("/plan", "POST", 200), 2.0);
    assert_eq!(requests("/plan", "POST", 422), 2.0);
    assert!(
        !text.contains("/no/such/route") && !text.contains(&id),
        "raw paths must not become labels:\n{text}"
    );
    // Three searches ran: two astar (one found nothing), one dijkstra; goal_blocked never searched.
    let astar_count = get("gridplan_plan_search_seconds_count{algorithm=\"astar\"}");
    assert_eq!(astar_count, 2.0);
    assert_eq!(
        get("gridplan_plan_search_seconds_count{algorithm=\"dijkstra\"}"),
        1.0
    );
    assert_eq!(
        get("gridplan_plan_search_seconds_bucket{algorithm=\"astar\",le=\"+Inf\"}"),
        astar_count
    );
    let buckets: Vec<f64> = samples
        .iter()
        .filter(|(k, _)| k.starts_with("gridplan_plan_search_seconds_bucket{algorithm=\"astar\""))
        .map(|(_, v)| *v)
        .collect();
    assert!(buckets.len() >= 2, "{text}");
    assert!(buckets.iter().all(|&b| b <= astar_count), "{text}");
    assert!(get("gridplan_plan_search_seconds_sum{algorithm=\"astar\"}") >= 0.0);
    assert_eq!(get("gridplan_maps_cached"), 1.0);
    assert_eq!(get("gridplan_plans_in_flight"), 0.0);
    assert_eq!(get("gridplan_rejections_total{reason=\"overloaded\"}"), 0.0);
    assert_eq!(
        get("gridplan_rejections_total{reason=\"shutting_down\"}"),
        0.0
    );
    assert_eq!(get("gridplan_errors_total{code=\"no_path\"}"), 1.0);
    assert_eq!(get("gridplan_errors_total{code=\"map_not_found\"}"), 1.0);
    assert_eq!(get("gridplan_errors_total{code=\"not_found\"}"), 1.0);
}
