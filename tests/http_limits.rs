//! Limits on what one request may make the service hold or spend: the search memory a
//! planning worker keeps between jobs (`--max-scratch-bytes`), the inline map cell limit
//! (`--max-inline-cells`).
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
