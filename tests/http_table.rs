//! `POST /table` over HTTP: the table against single `/plan` answers (costs and lengths, in
//! both frames and on a cost layer), the method forced and reported, blocked points as `null`,
//! and every error the endpoint can answer.
//!
//! Run: `cargo test --test http_table`.

mod common;

use common::*;
use gridplan::config::ServeConfig;
use serde_json::{json, Value};

fn points(cells: &[(i64, i64)]) -> Value {
    Value::Array(cells.iter().map(|&c| point(c)).collect())
}

const SOURCES: [(i64, i64); 4] = [(0, 0), (7, 3), (19, 8), (6, 2)];
const DESTINATIONS: [(i64, i64); 4] = [(0, 9), (12, 4), (19, 0), (15, 9)];

/// `/plan`'s `path_cost` and length for one pair with `options`, or `None` for 422.
async fn single(
    api: &Api,
    id: &str,
    s: (i64, i64),
    d: (i64, i64),
    options: &Value,
) -> Option<(f64, f64)> {
    let mut body = json!({"map_id": id, "start": point(s), "goal": point(d)});
    for (k, v) in options.as_object().unwrap() {
        body[k] = v.clone();
    }
    let reply = api.plan(&body).await;
    if reply.status.as_u16() == 422 {
        return None;
    }
    let plan = reply.ok(200);
    let cost = plan["stats"]["path_cost"].as_f64().unwrap();
    let length = plan["stats"]["length"].as_f64().unwrap_or(cost);
    Some((cost, length))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(1.0)
}

#[tokio::test]
async fn the_table_is_what_plan_answers_pair_by_pair() {
    let api = Api::default_config();
    let id = api.upload(&walled_warehouse_rows()).await;
    let cases = [
        json!({}),
        json!({"method": "dijkstra"}),
        json!({"method": "jps"}),
        json!({"neighborhood": 4}),
        json!({"inflate": 1}),
        json!({"inflation": {"inflation_radius": 3.0, "cost_scaling_factor": 1.0}}),
        json!({"inflation": {"inflation_radius": 3.0}, "cost_travel_multiplier": 10.0, "method": "dijkstra"}),
    ];
    let mut nulls = 0;
    for options in cases {
        let body = json!({"map_id": id, "sources": points(&SOURCES),
            "destinations": points(&DESTINATIONS), "options": options});
        let table = api.post_json("/table", &body).await.ok(200);
        let method = table["method"].as_str().unwrap();
        match options["method"].as_str() {
            Some("jps") => assert_eq!(method, "jps_per_pair"),
            Some("dijkstra") => assert_eq!(method, "dijkstra_per_source"),
            _ => assert!(
                ["dijkstra_per_source", "jps_per_pair"].contains(&method),
                "{method}"
            ),
        }
        // The map-variant options are /plan's, so /plan with the same ones is the reference.
        let mut plan_options = options.clone();
        plan_options.as_object_mut().unwrap().remove("method");
        for (i, &s) in SOURCES.iter().enumerate() {
            for (j, &d) in DESTINATIONS.iter().enumerate() {
                let (cost, length) = (&table["costs"][i][j], &table["lengths"][i][j]);
                match single(&api, &id, s, d, &plan_options).await {
                    None => {
                        assert!(cost.is_null() && length.is_null(), "{options} {s:?} {d:?}");
                        nulls += 1;
                    }
                    Some((c, l)) => {
                        let (tc, tl) = (cost.as_f64().unwrap(), length.as_f64().unwrap());
                        assert!(close(tc, c), "{options} {s:?} -> {d:?}: {tc} vs /plan {c}");
                        assert!(close(tl, l), "{options} {s:?} -> {d:?}: {tl} vs /plan {l}");
                    }
                }
            }
        }
        assert_eq!(table["stats"]["sources"], 4);
        assert_eq!(table["stats"]["destinations"], 4);
    }
    // (6, 2) is a wall cell: its row is null, and inflation blocks more.
    assert!(nulls >= 7 * 4, "{nulls}");
}

#[tokio::test]
async fn destinations_default_to_the_sources_and_a_reverse_search_runs_for_few_destinations() {
    let api = Api::default_config();
    let id = api.upload(&walled_warehouse_rows()).await;
    let body = json!({"map_id": id, "sources": points(&SOURCES[..3])});
    let table = api.post_json("/table", &body).await.ok(200);
    for i in 0..3 {
        assert_eq!(table["costs"][i][i], 0.0);
        for j in 0..3 {
            assert_eq!(
                table["costs"][i][j], table["costs"][j][i],
                "symmetric on a uniform map"
            );
        }
    }
    let body = json!({"map_id": id, "sources": points(&SOURCES), "destinations": points(&[(12, 4)]),
        "options": {"method": "dijkstra"}});
    let reverse = api.post_json("/table", &body).await.ok(200);
    assert_eq!(reverse["method"], "dijkstra_per_destination");
    let body = json!({"map_id": id, "sources": points(&SOURCES), "destinations": points(&[(12, 4)]),
        "options": {"method": "jps"}});
    let jps = api.post_json("/table", &body).await.ok(200);
    assert_eq!(reverse["costs"], jps["costs"]);
}

#[tokio::test]
async fn in_the_world_frame_lengths_are_metres() {
    let api = Api::default_config();
    let body =
        json!({"rows": walled_warehouse_rows(), "resolution": 0.05, "origin": [1.0, 2.0, 0.0]});
    let id = api.post_json("/maps", &body).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    // Cell (x, y) has its centre at (1 + 0.05 (x + 0.5), 2 + 0.05 (10 − y − 0.5)).
    let world = |(x, y): (i64, i64)| json!({"x": 1.0 + 0.05 * (x as f64 + 0.5), "y": 2.0 + 0.05 * (9.5 - y as f64)});
    let body = json!({"map_id": id, "frame": "world", "sources": [world((0, 0))],
        "destinations": [world((19, 0)), world((0, 9))], "options": {"robot_radius": 0.0}});
    let table = api.post_json("/table", &body).await.ok(200);
    assert_eq!(table["costs"][0][0], 19.0);
    assert!(close(table["lengths"][0][0].as_f64().unwrap(), 19.0 * 0.05));
    let far = json!({"x": 50.0, "y": 2.1});
    let body = json!({"map_id": id, "frame": "world", "sources": [world((0, 0))], "destinations": [world((0, 0)), far]});
    let error = api
        .post_json("/table", &body)
        .await
        .error(422, "goal_out_of_bounds");
    assert!(
        error["message"]
            .as_str()
            .unwrap()
            .starts_with("destinations[1] (50, 2.1) m"),
        "{error}"
    );
}

#[tokio::test]
async fn every_error_has_its_code() {
    let api = Api::new(ServeConfig {
        max_table_cells: 12,
        ..ServeConfig::default()
    });
    let id = api.upload(&walled_warehouse_rows()).await;
    let table = |body: Value| {
        let api = api.clone();
        async move { api.post_json("/table", &body).await }
    };
    let base = json!({"map_id": id, "sources": points(&SOURCES[..2])});
    let bad = [
        (
            with(&base, "sources", json!([])),
            "sources must hold at least one point",
        ),
        (
            with(&base, "destinations", json!([])),
            "destinations must hold at least one point",
        ),
        (
            with(&base, "sources", json!([{"x": -1, "y": 0}])),
            "sources[0].x must be a whole number",
        ),
        (
            with(&base, "sources", json!([{"x": 0.5, "y": 0}])),
            "sources[0].x must be a whole number",
        ),
        (with(&base, "frame", json!("map")), "frame must be"),
        (
            with(&base, "options", json!({"method": "fastest"})),
            "method must be",
        ),
        (
            with(&base, "options", json!({"neighborhood": 16})),
            "neighborhood 4 or 8",
        ),
        (
            with(&base, "options", json!({"neighborhood": 3})),
            "neighborhood",
        ),
        (
            with(
                &base,
                "options",
                json!({"method": "jps", "neighborhood": 4}),
            ),
            "method \"jps\" needs",
        ),
        (
            with(
                &base,
                "options",
                json!({"method": "jps", "use_map_costs": true}),
            ),
            "method \"jps\" needs",
        ),
        (
            with(&base, "options", json!({"timeout_ms": -1})),
            "timeout_ms must not be negative",
        ),
        (
            with(&base, "options", json!({"inflate": 65})),
            "inflate must be at most 64",
        ),
        (
            with(&base, "options", json!({"robot_radius": -0.1})),
            "robot_radius must be",
        ),
        (
            with(&base, "options", json!({"lethal_cost": 0})),
            "lethal_cost must be",
        ),
        (
            with(&base, "options", json!({"cost_travel_multiplier": 1001.0})),
            "cost_travel_multiplier must be",
        ),
        (
            with(&base, "options", json!({"algorithm": "astar"})),
            "unknown field `algorithm`",
        ),
        (with(&base, "via", json!([])), "unknown field `via`"),
        (
            json!({"sources": points(&SOURCES)}),
            "missing field `map_id`",
        ),
    ];
    for (body, message) in bad {
        let error = table(body.clone()).await.error(400, "invalid_request");
        let text = error["message"].as_str().unwrap();
        assert!(text.contains(message), "{body}: {text}");
    }
    let malformed = api
        .post("/table", Some("application/json"), "{\"map_id\": ")
        .await;
    malformed.error(400, "invalid_request");

    table(with(&base, "map_id", json!("nope")))
        .await
        .error(404, "map_not_found");
    let masked = with(&base, "options", json!({"keepout_mask": "nope"}));
    table(masked).await.error(404, "map_not_found");

    let error = table(with(&base, "destinations", points(&[(0, 0); 7])))
        .await
        .error(413, "table_too_large");
    assert_eq!(
        error["message"],
        "the table has 14 entries (2 sources x 7 destinations); the limit is 12"
    );
    let error = table(with(&base, "sources", points(&[(0, 0), (20, 1)])))
        .await
        .error(422, "start_out_of_bounds");
    assert_eq!(
        error["message"],
        "sources[1] (20, 1) is outside the 20 x 10 map"
    );
    let error = table(with(&base, "destinations", points(&[(0, 10)])))
        .await
        .error(422, "goal_out_of_bounds");
    assert_eq!(
        error["message"],
        "destinations[0] (0, 10) is outside the 20 x 10 map"
    );
    let world = json!({"map_id": id, "frame": "world", "sources": [{"x": 0.0, "y": 0.0}]});
    table(world).await.error(422, "no_frame");
    let radius = with(&base, "options", json!({"robot_radius": 0.3}));
    table(radius).await.error(422, "no_frame");
    let other = api.upload(&rows(&["...", "..."])).await;
    let mismatch = with(&base, "options", json!({"keepout_mask": other}));
    table(mismatch).await.error(422, "mask_mismatch");
    let big = api.upload(&open_rows(300)).await;
    let slow = json!({"map_id": big, "sources": points(&[(0, 0), (299, 299)]),
        "destinations": points(&[(299, 0), (0, 299)]), "options": {"method": "dijkstra", "timeout_ms": 0}});
    let error = table(slow).await.error(422, "plan_timeout");
    assert_eq!(
        error["message"],
        "the search hit its deadline before finding a path"
    );
}

#[tokio::test]
async fn a_full_pool_is_503_with_retry_after() {
    let api = Api::new(ServeConfig {
        max_concurrent_plans: Some(1),
        plan_queue: 1,
        ..ServeConfig::default()
    });
    let big = api.upload(&open_rows(600)).await;
    let slow = json!({"map_id": big, "sources": points(&[(0, 0), (599, 599)]),
        "destinations": points(&[(599, 0), (0, 599)]), "options": {"method": "dijkstra"}});
    // One table occupies the only worker with its rows (a flood of the whole map); of the
    // tables sent meanwhile one waits in the queue and the others find it full.
    let first = {
        let (api, body) = (api.clone(), slow.clone());
        tokio::spawn(async move { api.post_json("/table", &body).await })
    };
    tokio::time::sleep(std::time::Duration::from_millis(30)).await;
    let mut replies = futures_all((0..5).map(|_| {
        let api = api.clone();
        let body = slow.clone();
        async move { api.post_json("/table", &body).await }
    }))
    .await;
    replies.push(first.await.expect("a request"));
    let refused: Vec<&Reply> = replies
        .iter()
        .filter(|r| r.status.as_u16() == 503)
        .collect();
    assert!(
        !refused.is_empty(),
        "{:?}",
        replies.iter().map(|r| r.status).collect::<Vec<_>>()
    );
    for reply in refused {
        reply.error(503, "overloaded");
        assert_eq!(reply.header("retry-after"), Some("1"));
    }
}

/// Runs the futures at once on the test's runtime, in order of the answers' requests.
async fn futures_all<F: std::future::Future<Output = Reply> + Send + 'static>(
    futures: impl Iterator<Item = F>,
) -> Vec<Reply> {
    let handles: Vec<_> = futures.map(tokio::spawn).collect();
    let mut out = Vec::new();
    for h in handles {
        out.push(h.await.expect("a request"));
    }
    out
}
