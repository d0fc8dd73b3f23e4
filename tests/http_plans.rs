//! `POST /plan` over HTTP, through the harness's in-process client (`tests/common/api.rs`):
//! plans on uploaded and inline maps, every optimal algorithm and heuristic, both
//! neighbourhoods, malformed and unplannable requests, and the plan timeout.
//!
//! Paths are checked move by move against the map text and their costs against a plain
//! reference Dijkstra (`tests/common/check.rs`), so nothing here trusts the crate's own search
//! code.
//!
//! Run: `cargo test --release --test http_plans`.

mod common;

use axum::http::StatusCode;
use common::*;
use gridplan::config::ServeConfig;
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// Cells a no-path search from the left half of the walled 3000 map must expand.
const WALLED_3000_LEFT_HALF: u64 = 1500 * 3000;

/// A random 30 × 20 map with a start and the farthest cell reachable from it.
fn maze() -> (Vec<String>, (i64, i64), (i64, i64), f64) {
    let rows = random_rows(30, 20, 28, 7);
    let start = (0..20)
        .flat_map(|y| (0..30).map(move |x| (x, y)))
        .find(|&(x, y)| free(&rows, x, y))
        .expect("a free cell");
    let (goal, cost) = farthest_reachable(&rows, start);
    assert!(cost > 15.0, "the test map should give a long path: {cost}");
    (rows, start, goal, cost)
}

/// Checks a successful plan answer: shape, path legality, metrics consistent with the path.
/// Returns the path's cost.
fn check_plan(
    body: &Value,
    rows: &[String],
    start: (i64, i64),
    goal: (i64, i64),
    neighborhood: u8,
) -> f64 {
    let obj = body.as_object().expect("object");
    for key in ["algorithm", "optimal", "path", "stats"] {
        assert!(obj.contains_key(key), "no {key} in {body}");
    }
    assert!(body["algorithm"].is_string());
    assert!(body["optimal"].is_boolean());
    let stats = body["stats"].as_object().expect("stats object");
    for key in [
        "path_cost",
        "path_nodes",
        "inflection_nodes",
        "expanded_nodes",
        "generated_nodes",
        "search_time_us",
        "total_time_us",
    ] {
        assert!(stats.contains_key(key), "no stats.{key} in {body}");
    }
    let path = path_cells(&body["path"]);
    let cost = check_path(rows, &path, start, goal, neighborhood).expect("a legal path");
    let reported = stats["path_cost"].as_f64().expect("path_cost number");
    assert!(
        (reported - cost).abs() < TOLERANCE,
        "path_cost {reported} but the path is {cost} long"
    );
    assert_eq!(stats["path_nodes"].as_u64(), Some(path.len() as u64));
    assert_eq!(
        stats["inflection_nodes"].as_u64(),
        Some(direction_changes(&path) as u64)
    );
    let expanded = stats["expanded_nodes"].as_u64().expect("expanded_nodes");
    let generated = stats["generated_nodes"].as_u64().expect("generated_nodes");
    // Every path cell but the goal was expanded; every expanded cell but the start was generated.
    assert!(expanded + 1 >= path.len() as u64, "{body}");
    assert!(generated + 1 >= expanded, "{body}");
    let search = stats["search_time_us"].as_f64().expect("search_time_us");
    let total = stats["total_time_us"].as_f64().expect("total_time_us");
    assert!(search >= 0.0 && total >= search, "{body}");
    cost
}

fn assert_close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() < TOLERANCE, "{what}: {a} != {b}");
}

#[tokio::test]
async fn plans_on_uploaded_and_inline_maps_are_legal_and_shortest() {
    let api = Api::default_config();
    let (map, start, goal, shortest) = maze();
    let id = api.upload(&map).await;

    let stored = api
        .plan(&json!({"map_id": id, "start": point(start), "goal": point(goal)}))
        .await
        .ok(200);
    assert_eq!(stored["algorithm"], "astar");
    assert_eq!(stored["optimal"], true);
    let cost = check_plan(&stored, &map, start, goal, 8);
    assert_close(cost, shortest, "A* on an uploaded map vs the reference");

    // Inline, in both forms: the same path and not stored.
    let fresh = Api::default_config();
    for inline in [json!({ "rows": map }), json!({ "cells": cells(&map) })] {
        let body = fresh
            .plan(&json!({"map": inline, "start": point(start), "goal": point(goal)}))
            .await
            .ok(200);
        check_plan(&body, &map, start, goal, 8);
        assert_eq!(body["path"], stored["path"]);
    }
    assert_eq!(fresh.get("/maps").await.ok(200), json!({"maps": []}));

    // Every optimal algorithm/heuristic pair finds a path of the same cost.
    for (algorithm, heuristic) in [
        ("dijkstra", None),
        ("astar", Some("octile")),
        ("astar", Some("euclidean")),
        ("astar", Some("chebyshev")),
        ("astar", Some("zero")),
        ("dijkstra", Some("manhattan")), // Dijkstra ignores the heuristic
    ] {
        let mut request = json!({"map_id": id, "start": point(start), "goal": point(goal),
            "algorithm": algorithm, "neighborhood": 8});
        if let Some(h) = heuristic {
            request["heuristic"] = json!(h);
        }
        let body = api.plan(&request).await.ok(200);
        assert_eq!(body["algorithm"], algorithm);
        assert_eq!(body["optimal"], true, "{algorithm} {heuristic:?}");
        let cost = check_plan(&body, &map, start, goal, 8);
        assert_close(cost, shortest, &format!("{algorithm} {heuristic:?}"));
    }

    // Manhattan overestimates on 8 neighbours: a legal path, not promised shortest.
    let body = api
        .plan(
            &json!({"map_id": id, "start": point(start), "goal": point(goal),
            "heuristic": "manhattan"}),
        )
        .await
        .ok(200);
    assert_eq!(body["optimal"], false);
    let cost = check_plan(&body, &map, start, goal, 8);
    assert!(cost >= shortest - TOLERANCE);
}

#[tokio::test]
async fn four_neighbour_plans_take_only_straight_steps() {
    let api = Api::default_config();
    let (map, start, _, _) = maze();
    let id = api.upload(&map).await;
    let distances = reference_distances(&map, start, 4);
    let (goal, shortest) = distances
        .iter()
        .enumerate()
        .flat_map(|(y, row)| {
            row.iter()
                .enumerate()
                .filter_map(move |(x, d)| d.map(|d| ((x as i64, y as i64), d)))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(shortest > 10.0);
    let mut costs = Vec::new();
    for (algorithm, heuristic) in [
        ("astar", None),
        ("astar", Some("manhattan")),
        ("astar", Some("octile")),
        ("dijkstra", None),
    ] {
        let mut request = json!({"map_id": id, "start": point(start), "goal": point(goal),
            "algorithm": algorithm, "neighborhood": 4});
        if let Some(h) = heuristic {
            request["heuristic"] = json!(h);
        }
        let body = api.plan(&request).await.ok(200);
        // Manhattan is exact on an open 4-grid and never overestimates there.
        assert_eq!(body["optimal"], true, "{algorithm} {heuristic:?}");
        let cost = check_plan(&body, &map, start, goal, 4);
        assert_eq!(cost.fract(), 0.0, "4-neighbour costs are whole numbers");
        costs.push(cost);
    }
    for cost in costs {
        assert_close(cost, shortest, "4-neighbour path vs the reference");
    }
}

#[tokio::test]
async fn diagonal_steps_never_cut_corners_and_start_equal_goal_is_one_cell() {
    let api = &Api::default_config();
    let plan = |rows: Vec<String>, goal: (i64, i64)| {
        let request =
            json!({"map": {"rows": rows}, "start": {"x": 0, "y": 0}, "goal": point(goal)});
        async move { api.plan(&request).await }
    };
    // Open 2 × 2: one diagonal step.
    let body = plan(rows(&["..", ".."]), (1, 1)).await.ok(200);
    assert_eq!(path_cells(&body["path"]), [(0, 0), (1, 1)]);
    assert_close(
        body["stats"]["path_cost"].as_f64().unwrap(),
        std::f64::consts::SQRT_2,
        "one diagonal",
    );
    // One orthogonal neighbour blocked: the diagonal would cut its corner, so go around.
    let map = rows(&["..", "@."]);
    let body = plan(map.clone(), (1, 1)).await.ok(200);
    assert_eq!(path_cells(&body["path"]), [(0, 0), (1, 0), (1, 1)]);
    assert_eq!(check_plan(&body, &map, (0, 0), (1, 1), 8), 2.0);
    // Both blocked: no way through.
    plan(rows(&[".@", "@."]), (1, 1))
        .await
        .error(422, "no_path");

    // Start == goal.
    let body = plan(demo(), (0, 0)).await.ok(200);
    assert_eq!(path_cells(&body["path"]), [(0, 0)]);
    assert_eq!(body["stats"]["path_cost"].as_f64(), Some(0.0));
    assert_eq!(body["stats"]["path_nodes"], 1);
    assert_eq!(body["stats"]["inflection_nodes"], 0);
    check_plan(&body, &demo(), (0, 0), (0, 0), 8);
}

#[tokio::test]
async fn bad_plan_requests_are_400_invalid_request() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    let raw = |body: &'static str| api.post("/plan", Some("application/json"), body);
    for body in ["", "{", "{\"map_id\": ", "[]", "null", "not json"] {
        let reply = raw(body).await;
        assert_eq!(reply.status, StatusCode::BAD_REQUEST, "for {body:?}");
        reply.error(400, "invalid_request");
    }
    let valid = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
    api.plan(&valid).await.ok(200);

    // Each case: a change to the valid request, and a word the message must contain.
    let cases: Vec<(Value, &str)> = vec![
        (json!({"map_id": id, "goal": {"x": 4, "y": 2}}), "start"),
        (json!({"map_id": id, "start": {"x": 0, "y": 0}}), "goal"),
        (
            json!({"map_id": id, "start": {"x": "0", "y": 0}, "goal": {"x": 4, "y": 2}}),
            "",
        ),
        (
            json!({"map_id": id, "start": {"x": -1, "y": 0}, "goal": {"x": 4, "y": 2}}),
            "",
        ),
        (
            json!({"map_id": id, "start": {"x": 0.5, "y": 0}, "goal": {"x": 4, "y": 2}}),
            "",
        ),
        (
            json!({"map_id": id, "start": {"x": 0}, "goal": {"x": 4, "y": 2}}),
            "y",
        ),
        (
            json!({"map_id": 7, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}}),
            "",
        ),
        (with(&valid, "neighborhood", json!("eight")), ""),
        (with(&valid, "timeout_ms", json!("soon")), ""),
        (with(&valid, "speed", json!(3)), "speed"),
        (
            json!({"map_id": id, "start": {"x": 0, "y": 0, "z": 1}, "goal": {"x": 4, "y": 2}}),
            "z",
        ),
        (with(&valid, "algorithm", json!("bfs")), "astar"),
        (with(&valid, "algorithm", json!("bfs")), "dijkstra"),
        (with(&valid, "algorithm", json!("AStar")), "astar"),
        (with(&valid, "heuristic", json!("taxicab")), "octile"),
        (with(&valid, "neighborhood", json!(6)), "6"),
        (with(&valid, "neighborhood", json!(0)), ""),
        (with(&valid, "timeout_ms", json!(-5)), "-5"),
        (with(&valid, "map", json!({"rows": demo()})), "map_id"),
        (
            json!({"start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}}),
            "map_id",
        ),
    ];
    for (body, word) in cases {
        let reply = api.plan(&body).await;
        assert_eq!(reply.status, StatusCode::BAD_REQUEST, "for {body}");
        let error = reply.error(400, "invalid_request");
        let message = error["message"].as_str().unwrap();
        assert!(
            message.contains(word),
            "message for {body} should mention {word:?}: {message}"
        );
    }
}

#[tokio::test]
async fn unplannable_requests_have_their_own_codes() {
    let api = &Api::default_config();
    let id = api.upload(&demo()).await; // ".....", ".@@..", "...@."
    let plan = |start: (i64, i64), goal: (i64, i64)| {
        let request = json!({"map_id": id, "start": point(start), "goal": point(goal)});
        async move { api.plan(&request).await }
    };
    let body = api
        .plan(&json!({"map_id": "no-such-map", "start": {"x": 0, "y": 0},
            "goal": {"x": 1, "y": 0}}))
        .await
        .error(404, "map_not_found");
    assert!(body["message"].as_str().unwrap().contains("no-such-map"));

    plan((5, 0), (0, 0)).await.error(422, "start_out_of_bounds");
    plan((0, 3), (0, 0)).await.error(422, "start_out_of_bounds");
    plan((4_294_967_295, 4_294_967_295), (0, 0))
        .await
        .error(422, "start_out_of_bounds");
    plan((0, 0), (5, 2)).await.error(422, "goal_out_of_bounds");
    plan((0, 0), (0, 3)).await.error(422, "goal_out_of_bounds");
    plan((1, 1), (0, 0)).await.error(422, "start_blocked");
    plan((0, 0), (3, 2)).await.error(422, "goal_blocked");

    // An enclosed goal: the search runs, fails, and reports its work.
    let body = api
        .plan(&json!({"map": {"rows": ring()}, "start": {"x": 0, "y": 0},
            "goal": {"x": 2, "y": 2}}))
        .await
        .error(422, "no_path");
    // The 16 free cells of the outer ring are all expanded before giving up.
    assert_eq!(body["stats"]["expanded_nodes"], 16, "{body}");
    assert!(body["stats"]["generated_nodes"].as_u64().unwrap() >= 15);
}

#[tokio::test]
async fn plan_timeout_stops_the_search_early_and_reports_its_work() {
    let api = Api::default_config();
    let upload = api.post_text("/maps", walled_3000_text()).await.ok(201);
    let id = upload["id"].as_str().unwrap().to_string();
    let across = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 2999, "y": 0},
        "timeout_ms": 1});
    let began = Instant::now();
    let body = api.plan(&across).await.error(422, "plan_timeout");
    assert!(
        began.elapsed() < Duration::from_secs(5),
        "{:?}",
        began.elapsed()
    );
    let expanded = body["stats"]["expanded_nodes"].as_u64().unwrap();
    assert!(
        expanded < WALLED_3000_LEFT_HALF,
        "a timed-out search expands less than the whole reachable region: {body}"
    );

    // The server's cap applies when the request asks for more.
    let capped = Api::new(ServeConfig {
        plan_timeout_ms: 1,
        ..ServeConfig::default()
    });
    let id = capped.post_text("/maps", walled_3000_text()).await.ok(201)["id"].clone();
    let mut request = with(&across, "timeout_ms", json!(600_000));
    request["map_id"] = id;
    let body = capped.plan(&request).await.error(422, "plan_timeout");
    assert!(body["stats"]["expanded_nodes"].as_u64().unwrap() < WALLED_3000_LEFT_HALF);

    // With time enough, the same search ends in no_path having expanded every reachable cell.
    let body = api
        .plan(&with(&across, "timeout_ms", json!(60_000)))
        .await
        .error(422, "no_path");
    assert_eq!(
        body["stats"]["expanded_nodes"].as_u64(),
        Some(WALLED_3000_LEFT_HALF),
        "{body}"
    );
}
