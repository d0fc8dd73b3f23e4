//! The service's life over HTTP, through the harness's in-process client
//! (`tests/common/api.rs`): liveness and readiness, refusing work once shutdown begins, and
//! shedding load past the plan queue. The real-socket side (preloading, graceful shutdown with
//! a plan in flight) is in `tests/server.rs`.
//!
//! Run: `cargo test --release --test http_lifecycle`.

mod common;

use axum::http::StatusCode;
use common::*;
use gridplan::config::ServeConfig;
use serde_json::json;
use std::time::Duration;

#[tokio::test]
async fn probes_report_liveness_and_readiness() {
    let api = Api::default_config();
    let health = api.get("/healthz").await.ok(200);
    assert_eq!(health["status"], "ok");
    assert_eq!(health["maps"], 0);

    let body = api.get("/readyz").await.error(503, "not_ready");
    assert!(!body["message"].as_str().unwrap().is_empty());
    api.state.set_ready();
    let ready = api.get("/readyz").await.ok(200);
    assert_eq!(ready["status"], "ready");

    api.upload(&demo()).await;
    assert_eq!(api.get("/healthz").await.ok(200)["maps"], 1);
    assert_eq!(api.get("/readyz").await.ok(200)["maps"], 1);
}

#[tokio::test]
async fn after_shutdown_begins_requests_get_503_with_retry_after() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    api.state.set_ready();
    api.state.begin_shutdown();
    let plan = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
    let replies = [
        api.plan(&plan).await,
        api.get("/maps").await,
        api.post_text("/maps", map_text(&demo(), "\n")).await,
        api.get("/readyz").await,
        api.get("/nope").await,
        api.get_with_request_id("/healthz", "during-shutdown").await,
    ];
    for reply in &replies {
        reply.error(503, "shutting_down");
        let retry = reply.header("retry-after").expect("Retry-After header");
        assert!(retry.parse::<u64>().is_ok_and(|s| s >= 1), "{retry}");
        assert!(reply.header("x-request-id").is_some());
    }
    assert_eq!(replies[5].header("x-request-id"), Some("during-shutdown"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn overload_sheds_with_503_and_every_request_completes() {
    let api = Api::new(ServeConfig {
        max_concurrent_plans: Some(1),
        plan_queue: 1,
        ..ServeConfig::default()
    });
    let id = api.post_text("/maps", walled_3000_text()).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let slow = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 2999, "y": 0},
        "timeout_ms": 5000});
    let tasks: Vec<_> = (0..6)
        .map(|_| {
            let (api, slow) = (api.clone(), slow.clone());
            tokio::spawn(async move { api.plan(&slow).await })
        })
        .collect();
    let all = async {
        let mut replies = Vec::new();
        for task in tasks {
            replies.push(task.await.unwrap());
        }
        replies
    };
    let replies = tokio::time::timeout(Duration::from_secs(60), all)
        .await
        .expect("every request completes");
    let mut overloaded = 0;
    let mut planned = 0;
    for reply in &replies {
        if reply.status == StatusCode::SERVICE_UNAVAILABLE {
            reply.error(503, "overloaded");
            let retry = reply.header("retry-after").expect("Retry-After on 503");
            assert!(retry.parse::<u64>().is_ok_and(|s| s >= 1), "{retry}");
            overloaded += 1;
        } else {
            let code = reply.json()["code"].as_str().unwrap_or("").to_string();
            assert!(
                code == "no_path" || code == "plan_timeout",
                "a planned request ends in no_path or plan_timeout: {}",
                reply.text()
            );
            reply.error(422, &code);
            planned += 1;
        }
    }
    assert!(
        overloaded >= 1,
        "one worker and one queue slot cannot take six plans"
    );
    assert!(planned >= 1, "the first plan runs");

    let samples = parse_metrics(&api.get("/metrics").await.text());
    assert_eq!(samples["gridplan_plans_in_flight"], 0.0);
    assert_eq!(
        samples["gridplan_rejections_total{reason=\"overloaded\"}"],
        overloaded as f64
    );
    // Each refused by the planning pool: at once, or after waiting its queue timeout.
    assert_eq!(
        samples["gridplan_plans_rejected_total{reason=\"queue_full\"}"]
            + samples["gridplan_plans_rejected_total{reason=\"queue_timeout\"}"],
        overloaded as f64
    );
    // The pool is free again.
    let small = api.upload(&demo()).await;
    api.plan(&json!({"map_id": small, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}}))
        .await
        .ok(200);
}
