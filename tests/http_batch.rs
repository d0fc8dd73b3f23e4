//! `POST /plan/batch` over HTTP: items answered exactly as `/plan` answers them (paths checked
//! move by move against the map text, bodies compared with `/plan`'s own), `defaults` merged
//! shallowly under each item, per-item errors that do not fail the batch, every batch-level
//! error, the batch lane that keeps single plans from waiting behind a whole batch, and
//! cancellation when the client goes away.
//!
//! Run: `cargo test --test http_batch`.

mod common;

use common::*;
use gridplan::config::ServeConfig;
use serde_json::{json, Value};
use std::time::Duration;

/// A cell as `(x, y)`.
type Xy = (i64, i64);

/// A random 30 × 20 map, its free cells in reading order, and a blocked cell.
fn maze() -> (Vec<String>, Vec<Xy>, Xy) {
    let rows = random_rows(30, 20, 25, 11);
    let cells: Vec<(i64, i64)> = (0..20).flat_map(|y| (0..30).map(move |x| (x, y))).collect();
    let free_cells: Vec<_> = cells
        .iter()
        .copied()
        .filter(|&(x, y)| free(&rows, x, y))
        .collect();
    let blocked = cells
        .into_iter()
        .find(|&(x, y)| !free(&rows, x, y))
        .expect("a blocked cell");
    (rows, free_cells, blocked)
}

/// `body` without the fields that time the request, which differ from run to run.
fn untimed(mut body: Value) -> Value {
    if let Some(stats) = body.get_mut("stats").and_then(Value::as_object_mut) {
        stats.remove("search_time_us");
        stats.remove("total_time_us");
    }
    body
}

/// Checks a batch item's plan move by move and returns its path.
fn check_item_plan(rows: &[String], plan: &Value, start: (i64, i64), goal: (i64, i64), moves: u8) {
    let path = path_cells(&plan["path"]);
    let cost = check_path(rows, &path, start, goal, moves).expect("a legal path");
    let reported = plan["stats"]["path_cost"].as_f64().expect("path_cost");
    assert!((reported - cost).abs() < TOLERANCE, "{reported} vs {cost}");
    assert_eq!(plan["stats"]["path_nodes"], path.len());
}

#[tokio::test]
async fn items_answer_exactly_what_plan_answers_for_them() {
    let api = Api::default_config();
    let (rows, free_cells, _) = maze();
    let id = api.upload(&rows).await;
    let pairs: Vec<((i64, i64), (i64, i64))> = (0..6)
        .map(|i| (free_cells[i * 7], free_cells[free_cells.len() - 1 - i * 5]))
        .collect();
    let mut items: Vec<Value> = pairs
        .iter()
        .enumerate()
        .map(
            |(i, &(s, g))| json!({"id": format!("robot-{i}"), "start": point(s), "goal": point(g)}),
        )
        .collect();
    // Overrides of every kind: another algorithm, another neighbourhood, a smoothing off.
    items[1]["algorithm"] = json!("astar");
    items[2]["neighborhood"] = json!(4);
    items[2]["algorithm"] = json!("dijkstra");
    items[3]["smoothing"] = json!("none");
    items[4].as_object_mut().unwrap().remove("id");
    items[5]["id"] = json!(42);
    let defaults = json!({"algorithm": "jps", "smoothing": "collinear"});
    let body = json!({"map_id": id, "defaults": defaults, "items": items});
    let answer = api.post_json("/plan/batch", &body).await.ok(200);

    let answered = answer["items"].as_array().expect("items");
    assert_eq!(answered.len(), 6);
    let ids: Vec<Value> = answered.iter().map(|a| a["id"].clone()).collect();
    assert_eq!(
        ids,
        [
            json!("robot-0"),
            json!("robot-1"),
            json!("robot-2"),
            json!("robot-3"),
            json!(4),
            json!(42)
        ],
        "ids as given, the index where none"
    );
    for (i, (item, &(start, goal))) in answered.iter().zip(&pairs).enumerate() {
        assert_eq!(item["status"], 200, "{item}");
        assert!(item.get("error").is_none(), "{item}");
        let plan = &item["plan"];
        let moves = if i == 2 { 4 } else { 8 };
        check_item_plan(&rows, plan, start, goal, moves);
        // The same request to /plan: defaults, then the item's keys.
        let mut single = defaults.clone();
        for (key, value) in items[i].as_object().unwrap() {
            if key != "id" {
                single[key] = value.clone();
            }
        }
        single["map_id"] = json!(id);
        let alone = api.plan(&single).await.ok(200);
        assert_eq!(untimed(plan.clone()), untimed(alone), "item {i}");
    }
    assert_eq!(answered[0]["plan"]["algorithm"], "jps");
    assert_eq!(answered[1]["plan"]["algorithm"], "astar");
    assert!(
        answered[0]["plan"]["waypoints"].is_array(),
        "the default smoothing"
    );
    assert!(
        answered[3]["plan"].get("waypoints").is_none(),
        "the item's smoothing"
    );

    let stats = &answer["stats"];
    assert_eq!(stats["items"], 6);
    assert_eq!(stats["succeeded"], 6);
    assert_eq!(stats["failed"], 0);
    let searched: f64 = answered
        .iter()
        .map(|a| a["plan"]["stats"]["search_time_us"].as_f64().unwrap())
        .sum();
    let reported = stats["search_time_us"].as_f64().unwrap();
    assert!(
        (reported - searched).abs() < 1e-6,
        "{reported} vs {searched}"
    );
    assert!(stats["total_time_us"].as_f64().unwrap() >= reported);
}

#[tokio::test]
async fn failed_items_carry_plans_errors_and_do_not_fail_the_batch() {
    let api = Api::default_config();
    let (rows, free_cells, blocked) = maze();
    let id = api.upload(&rows).await;
    let (s, g) = (free_cells[0], free_cells[free_cells.len() - 1]);
    // A ring with a free inside that nothing outside reaches.
    let ring_id = api.upload(&ring()).await;
    let items = json!([
        {"start": point(s), "goal": point(g)},
        {"start": point(s), "goal": point(blocked)},
        {"start": point(s), "goal": point((30, 0))},
        {"start": point(s), "goal": point(g), "algorithm": "nope"},
        {"start": point(s), "goal": point(g), "frame": "world"},
        {"start": point(s)},
    ]);
    let answer = api
        .post_json("/plan/batch", &json!({"map_id": id, "items": items}))
        .await
        .ok(200);
    let answered = answer["items"].as_array().unwrap();
    let expected = [
        (200, ""),
        (422, "goal_blocked"),
        (422, "goal_out_of_bounds"),
        (400, "invalid_request"),
        (422, "no_frame"),
        (400, "invalid_request"),
    ];
    for (i, (item, (status, code))) in answered.iter().zip(expected).enumerate() {
        assert_eq!(item["status"], status, "item {i}: {item}");
        if status == 200 {
            check_item_plan(&rows, &item["plan"], s, g, 8);
            continue;
        }
        assert!(item.get("plan").is_none(), "{item}");
        assert_error_shape(&item["error"], code);
        // The same error /plan gives for the item alone.
        let mut single = items[i].clone();
        single["map_id"] = json!(id);
        let alone = api.plan(&single).await.error(status, code);
        if i == 5 {
            // serde's message gives a column, which the added `map_id` moves.
            assert!(alone["message"]
                .as_str()
                .unwrap()
                .contains("missing field `goal`"));
            assert!(item["error"]["message"]
                .as_str()
                .unwrap()
                .contains("missing field `goal`"));
        } else {
            assert_eq!(item["error"], alone, "item {i}");
        }
    }
    assert_eq!(answer["stats"]["succeeded"], 1);
    assert_eq!(answer["stats"]["failed"], 5);

    // A search that finds nothing reports its stats, as /plan's `no_path` does.
    let body =
        json!({"map_id": ring_id, "items": [{"start": point((0, 0)), "goal": point((2, 2))}]});
    let answer = api.post_json("/plan/batch", &body).await.ok(200);
    let item = &answer["items"][0];
    assert_eq!(item["status"], 422, "{item}");
    assert_error_shape(&item["error"], "no_path");
    assert_eq!(
        item["error"]["stats"]["expanded_nodes"], 16,
        "the outer ring: {item}"
    );
    let searched = item["error"]["stats"]["search_time_us"].as_f64().unwrap();
    assert_eq!(
        answer["stats"]["search_time_us"].as_f64().unwrap(),
        searched
    );
}

#[tokio::test]
async fn an_items_key_replaces_the_defaults_key_whole() {
    let api = Api::default_config();
    let id = api.upload(&open_rows(12)).await;
    // `via` from the defaults, replaced by the item's empty list: a plain plan, no legs.
    let defaults = json!({"via": [point((6, 0))], "algorithm": "astar"});
    let items = json!([
        {"start": point((0, 0)), "goal": point((11, 11))},
        {"start": point((0, 0)), "goal": point((11, 11)), "via": []},
    ]);
    let answer = api
        .post_json(
            "/plan/batch",
            &json!({"map_id": id, "defaults": defaults, "items": items}),
        )
        .await
        .ok(200);
    let with_via = &answer["items"][0]["plan"];
    assert_eq!(
        with_via["legs"].as_array().map(Vec::len),
        Some(2),
        "{with_via}"
    );
    assert!(path_cells(&with_via["path"]).contains(&(6, 0)));
    let without = &answer["items"][1]["plan"];
    assert!(without.get("legs").is_none(), "{without}");
    check_item_plan(&open_rows(12), without, (0, 0), (11, 11), 8);
}

#[tokio::test]
async fn an_inline_map_serves_every_item() {
    let api = Api::default_config();
    let rows = demo();
    let items = json!([
        {"start": point((0, 0)), "goal": point((4, 2))},
        {"start": point((4, 2)), "goal": point((0, 0)), "neighborhood": 4},
    ]);
    let answer = api
        .post_json(
            "/plan/batch",
            &json!({"map": {"rows": rows}, "items": items}),
        )
        .await
        .ok(200);
    check_item_plan(&rows, &answer["items"][0]["plan"], (0, 0), (4, 2), 8);
    check_item_plan(&rows, &answer["items"][1]["plan"], (4, 2), (0, 0), 4);
}

#[tokio::test]
async fn batch_level_problems_are_single_errors() {
    let api = Api::new(ServeConfig {
        max_batch: 3,
        ..ServeConfig::default()
    });
    let id = api.upload(&demo()).await;
    let item = json!({"start": point((0, 0)), "goal": point((4, 2))});
    let post = |body: Value| {
        let api = api.clone();
        async move { api.post_json("/plan/batch", &body).await }
    };
    post(json!({"map_id": id, "items": []}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "items": [item, 3]}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "items": [item], "extra": 1}))
        .await
        .error(400, "invalid_request");
    let four = json!([item, item, item, item]);
    let body = post(json!({"map_id": id, "items": four}))
        .await
        .error(413, "batch_too_large");
    assert!(
        body["message"].as_str().unwrap().contains("limit is 3"),
        "{body}"
    );
    post(json!({"map_id": id, "items": [item, item, item]}))
        .await
        .ok(200);
    post(json!({"map_id": "nope", "items": [item]}))
        .await
        .error(404, "map_not_found");
    post(json!({"items": [item]}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "map": {"rows": demo()}, "items": [item]}))
        .await
        .error(400, "invalid_request");
    post(json!({"map": {"rows": ["..x"]}, "items": [item]}))
        .await
        .error(422, "invalid_map");
    for key in ["map_id", "map"] {
        let mut with_map = item.clone();
        with_map[key] = json!(id);
        let body = post(json!({"map_id": id, "items": [with_map]}))
            .await
            .error(400, "invalid_request");
        assert!(
            body["message"].as_str().unwrap().contains("items[0]"),
            "{body}"
        );
        let body = post(json!({"map_id": id, "defaults": {key: id}, "items": [item]}))
            .await
            .error(400, "invalid_request");
        assert!(
            body["message"].as_str().unwrap().contains("defaults"),
            "{body}"
        );
    }
    post(json!({"map_id": id, "defaults": {"id": 1}, "items": [item]}))
        .await
        .error(400, "invalid_request");
    for bad in [
        json!({"a": 1}),
        json!(1.5),
        json!("x".repeat(101)),
        json!(null),
    ] {
        let mut bad_id = item.clone();
        bad_id["id"] = bad;
        post(json!({"map_id": id, "items": [bad_id]}))
            .await
            .error(400, "invalid_request");
    }
    let mut long_id = item.clone();
    long_id["id"] = json!("é".repeat(100));
    post(json!({"map_id": id, "items": [long_id]}))
        .await
        .ok(200);
    let reply = api
        .post_json(
            "/plan/batch?format=svg",
            &json!({"map_id": id, "items": [item]}),
        )
        .await;
    reply.error(400, "invalid_request");
    api.post("/plan/batch", Some("application/json"), "{")
        .await
        .error(400, "invalid_request");
}

/// One worker, and a walled map whose plans across the wall search for a while.
async fn one_worker(queue_timeout_ms: u64) -> (Api, String) {
    let api = Api::new(ServeConfig {
        max_concurrent_plans: Some(1),
        queue_timeout_ms,
        ..ServeConfig::default()
    });
    let id = api.upload(&walled_rows(400)).await;
    (api, id)
}

/// A plan across the wall of the walled map: no path after its whole left half.
fn across() -> Value {
    json!({"start": point((0, 0)), "goal": point((399, 0)), "algorithm": "astar"})
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_refused_item_refuses_the_batch_with_retry_after() {
    let (api, id) = one_worker(50).await;
    let big = api.post_text("/maps", walled_3000_text()).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let blocker = tokio::spawn({
        let api = api.clone();
        let body = json!({"map_id": big, "start": point((0, 0)), "goal": point((2999, 0)),
            "timeout_ms": 2000});
        async move { api.plan(&body).await }
    });
    while api.state.pool.in_flight() == 0 {
        tokio::task::yield_now().await;
    }
    // The one worker is busy for 2 s; the batch's first item waits past the 50 ms queue timeout.
    let reply = api
        .post_json(
            "/plan/batch",
            &json!({"map_id": id, "items": [across(), across()]}),
        )
        .await;
    reply.error(503, "overloaded");
    assert!(reply.header("retry-after").is_some(), "Retry-After");
    let blocked = blocker.await.unwrap();
    assert_eq!(blocked.status.as_u16(), 422, "{}", blocked.text());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_single_plan_does_not_wait_behind_a_whole_batch() {
    let (api, id) = one_worker(60_000).await;
    // Items on the 3000 × 3000 map, each a search of its whole left half (a good part of a
    // second): the single plan waits behind at most two of them, so when it is answered at
    // least six remain, far more time than its answer takes to arrive. Items of a millisecond
    // (the 400 × 400 map) let an idle machine finish the whole batch in that time.
    let big = api.post_text("/maps", walled_3000_text()).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let far = json!({"start": point((0, 0)), "goal": point((2999, 0)), "algorithm": "astar"});
    let items: Vec<Value> = (0..8).map(|_| far.clone()).collect();
    let batch = tokio::spawn({
        let api = api.clone();
        let body = json!({"map_id": big, "items": items});
        async move { api.post_json("/plan/batch", &body).await }
    });
    let mut most = 0;
    while api.state.pool.in_flight() == 0 {
        tokio::task::yield_now().await;
    }
    // One worker: the lane lets two batch items be queued or running at once, not all eight.
    for _ in 0..50 {
        most = most.max(api.state.pool.in_flight());
        tokio::time::sleep(Duration::from_micros(200)).await;
    }
    assert!(most <= 2, "{most} batch jobs in the pool at once");
    let single = api.plan(&with(&across(), "map_id", json!(id))).await;
    single.error(422, "no_path");
    assert!(
        !batch.is_finished(),
        "the single plan was answered only after the batch's 8 items"
    );
    let answer = batch.await.unwrap().ok(200);
    assert_eq!(answer["stats"]["failed"], 8);
    for item in answer["items"].as_array().unwrap() {
        // A debug build may run out of the server's plan-time cap on these searches.
        let code = item["error"]["code"].as_str().unwrap_or_default();
        let expected = if code == "plan_timeout" {
            code
        } else {
            "no_path"
        };
        assert_error_shape(&item["error"], expected);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_batch_is_cancelled_as_a_whole_when_the_client_goes_away() {
    let (api, _) = one_worker(60_000).await;
    let big = api.post_text("/maps", walled_3000_text()).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let item = json!({"start": point((0, 0)), "goal": point((2999, 0)), "timeout_ms": 5000});
    let items: Vec<Value> = (0..10).map(|_| item.clone()).collect();
    let batch = tokio::spawn({
        let api = api.clone();
        let body = json!({"map_id": big, "items": items});
        async move { api.post_json("/plan/batch", &body).await }
    });
    while api.state.pool.in_flight() == 0 {
        tokio::task::yield_now().await;
    }
    tokio::time::sleep(Duration::from_millis(50)).await;
    batch.abort();
    // Ten searches of up to 5 s each would keep the pool busy for most of a minute; cancelled,
    // it is empty as soon as the running search sees its flag.
    let drained = async {
        while api.state.pool.in_flight() > 0 {
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    };
    tokio::time::timeout(Duration::from_secs(4), drained)
        .await
        .expect("the pool drains once the batch is dropped");
    tokio::time::sleep(Duration::from_millis(100)).await;
    assert_eq!(
        api.state.pool.in_flight(),
        0,
        "no item started after the cancel"
    );
    let samples = parse_metrics(&api.get("/metrics").await.text());
    let searches: f64 = samples
        .iter()
        .filter(|(k, _)| k.starts_with("gridplan_plan_search_seconds_count"))
        .map(|(_, v)| v)
        .sum();
    assert_eq!(searches, 0.0, "no item ran to an answer");
}
