//! Limits on what one request may make the service hold or spend: the search memory a
//! planning worker keeps between jobs (`--max-scratch-bytes`), the inline map cell limit
//! (`--max-inline-cells`), the time a plan may wait for a worker (`--queue-timeout-ms`) apart
//! from its own search time (`timeout_ms`), and inflation held to that search time.
//!
//! Run: `cargo test --test http_limits`.

mod common;

use common::*;
use gridplan::config::ServeConfig;
use serde_json::{json, Value};

/// `gridplan_worker_scratch_bytes` from `/metrics`.
async fn scratch_bytes(api: &Api) -> u64 {
    let text = api.get("/metrics").await.text();
    text.lines()
        .find_map(|l| l.strip_prefix("gridplan_worker_scratch_bytes "))
        .expect("the scratch gauge")
        .parse()
        .expect("a number")
}

/// An open `width` × `height` inline-map plan from corner to corner.
fn open_plan(width: usize, height: usize) -> Value {
    json!({
        "map": {"rows": vec![".".repeat(width); height]},
        "start": point((0, 0)),
        "goal": point((width as i64 - 1, height as i64 - 1)),
        "algorithm": "astar",
    })
}

#[tokio::test]
async fn a_worker_frees_scratch_over_the_cap_after_the_job() {
    let config = ServeConfig {
        max_concurrent_plans: Some(1),
        max_scratch_bytes: 100_000,
        ..ServeConfig::default()
    };
    let api = Api::new(config);
    api.plan(&open_plan(20, 20)).await.ok(200);
    let small = scratch_bytes(&api).await;
    assert!(small > 0, "a small map's scratch is kept");
    assert!(small <= 100_000, "{small}");
    // 400 × 400 cells need about 1.6 MB of scratch: used, then freed.
    api.plan(&open_plan(400, 400)).await.ok(200);
    assert_eq!(scratch_bytes(&api).await, 0);
}

#[tokio::test]
async fn without_a_tight_cap_a_worker_keeps_its_scratch() {
    let config = ServeConfig {
        max_concurrent_plans: Some(1),
        ..ServeConfig::default()
    };
    let api = Api::new(config);
    api.plan(&open_plan(400, 400)).await.ok(200);
    assert!(scratch_bytes(&api).await > 400 * 400 * 10);
}

#[tokio::test]
async fn inline_maps_have_their_own_cell_limit() {
    let config = ServeConfig {
        max_inline_cells: 100,
        ..ServeConfig::default()
    };
    let api = Api::new(config);
    api.plan(&open_plan(10, 10)).await.ok(200);
    let error = api
        .plan(&open_plan(11, 10))
        .await
        .error(413, "map_too_large");
    let message = error["message"].as_str().expect("a message");
    assert!(message.contains("limit of 100 cells"), "{message}");
    // The same map is fine stored: the store's limit is `--max-map-cells`.
    let id = api.upload(&vec![".".repeat(11); 10]).await;
    api.plan(&json!({"map_id": id, "start": point((0, 0)), "goal": point((10, 9))}))
        .await
        .ok(200);
}

/// One worker holding a walled 3000² map; the plan across the wall searches for `timeout_ms`.
async fn one_busy_worker(queue_timeout_ms: u64) -> (Api, Value) {
    let api = Api::new(ServeConfig {
        max_concurrent_plans: Some(1),
        queue_timeout_ms,
        ..ServeConfig::default()
    });
    let id = api.post_text("/maps", walled_3000_text()).await.ok(201)["id"].clone();
    let across = json!({"map_id": id, "start": point((0, 0)), "goal": point((2999, 0)),
        "algorithm": "astar"});
    (api, across)
}

/// The blocking plan's own answer: it searches the 3000² map's left half, which a release
/// build finishes (`no_path`) within its deadline and a debug build may not (`plan_timeout`).
/// Either way it held the only worker; what it answered is not what these tests are about.
fn assert_blocker_ended(reply: Reply) {
    let code = reply.json()["code"].clone();
    assert_eq!(reply.status.as_u16(), 422, "{}", reply.text());
    assert!(code == "no_path" || code == "plan_timeout", "{code}");
}

/// A walled 200² map's plan across the wall: no path after expanding its 100 × 200 left half.
fn small_no_path(timeout_ms: u64) -> Value {
    json!({"map": {"rows": walled_rows(200)}, "start": point((0, 0)), "goal": point((199, 0)),
        "algorithm": "astar", "timeout_ms": timeout_ms})
}

#[tokio::test]
async fn time_in_the_queue_does_not_count_against_timeout_ms() {
    let (api, across) = one_busy_worker(600_000).await;
    let long = tokio::spawn({
        let api = api.clone();
        async move { api.plan(&with(&across, "timeout_ms", json!(1000))).await }
    });
    while api.state.pool.in_flight() == 0 {
        tokio::task::yield_now().await;
    }
    // Queued behind the 1 s search (one worker, first in first out), this plan waits longer
    // than its own 200 ms and still searches to the end.
    let body = api.plan(&small_no_path(200)).await.error(422, "no_path");
    assert_eq!(body["stats"]["expanded_nodes"], 100 * 200, "{body}");
    assert_blocker_ended(long.await.unwrap());
}

#[tokio::test]
async fn a_plan_waiting_past_the_queue_timeout_is_shed_unrun() {
    let (api, across) = one_busy_worker(50).await;
    let long = tokio::spawn({
        let api = api.clone();
        async move { api.plan(&with(&across, "timeout_ms", json!(2000))).await }
    });
    while api.state.pool.in_flight() == 0 {
        tokio::task::yield_now().await;
    }
    let reply = api.plan(&small_no_path(60_000)).await;
    reply.error(503, "overloaded");
    assert!(reply.header("retry-after").is_some(), "Retry-After");
    assert_blocker_ended(long.await.unwrap());
    // The shed plan never ran: only the long search was observed.
    let metrics = api.get("/metrics").await.text();
    let searches: Vec<&str> = metrics
        .lines()
        .filter(|l| l.starts_with("gridplan_plan_search_seconds_count"))
        .collect();
    assert_eq!(
        searches,
        ["gridplan_plan_search_seconds_count{algorithm=\"astar\"} 1"]
    );
    // The worker drops the abandoned job when it next looks at the queue.
    for _ in 0..500 {
        if api.state.pool.in_flight() == 0 {
            return;
        }
        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
    }
    panic!("the shed plan is still counted in flight");
}

#[tokio::test]
async fn inflation_counts_against_the_deadline_and_a_stopped_one_is_not_cached() {
    let api = Api::default_config();
    let id = api.post_text("/maps", walled_3000_text()).await.ok(201)["id"].clone();
    let before = api.state.store.usage();
    // Radius 64 on 3000² cells is billions of steps: far past 10 ms however fast the machine.
    let big = json!({"map_id": id, "start": point((0, 0)), "goal": point((100, 0)),
        "inflate": 64, "timeout_ms": 10});
    let body = api.plan(&big).await.error(422, "plan_timeout");
    assert_eq!(
        body["stats"]["expanded_nodes"], 0,
        "stopped before searching: {body}"
    );
    assert_eq!(
        api.state.store.usage(),
        before,
        "a stopped inflation is not cached"
    );

    // Inline maps are inflated on the worker under the same deadline.
    let inline = json!({"map": {"rows": walled_rows(1500)}, "start": point((0, 0)),
        "goal": point((100, 0)), "inflate": 64, "timeout_ms": 1});
    api.plan(&inline).await.error(422, "plan_timeout");
}

#[tokio::test]
async fn a_finished_inflation_is_planned_on_and_cached() {
    let api = Api::default_config();
    let id = api.upload(&walled_rows(40)).await;
    let before = api.state.store.usage();
    // Radius 2 closes the two columns either side of the wall at x = 20: x = 18 is blocked.
    let plan = json!({"map_id": id, "start": point((0, 0)), "goal": point((18, 0)),
        "inflate": 2});
    api.plan(&plan).await.error(422, "goal_blocked");
    let ok = with(&plan, "goal", point((10, 39)));
    api.plan(&ok).await.ok(200);
    let after = api.state.store.usage();
    assert_eq!(after.0, before.0, "variants are not listed as maps");
    assert!(
        after.1 > before.1,
        "the inflated copy is cached: {before:?} -> {after:?}"
    );
}
