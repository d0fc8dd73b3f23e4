//! The HTTP API end to end, through `tower::ServiceExt::oneshot` on `router(state)`: every
//! route, every error code and its body shape, the probes, metrics, request ids, shutdown and
//! overload behaviour.
//!
//! Paths are checked move by move against the map text and their costs against a plain
//! reference Dijkstra (`tests/common`), so nothing here trusts the crate's own search code.
//!
//! Run: `cargo test --release --test http_api`.

mod common;

use axum::body::{Body, Bytes};
use axum::http::{header, HeaderMap, Method, Request, StatusCode};
use common::*;
use gridplan::config::ServeConfig;
use gridplan::http::{router, AppService, AppState};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use tower::ServiceExt;

/// One answer, fully read.
struct Reply {
    status: StatusCode,
    headers: HeaderMap,
    body: Bytes,
}

impl Reply {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "body is not JSON ({e}): {}",
                String::from_utf8_lossy(&self.body)
            )
        })
    }

    fn text(&self) -> String {
        String::from_utf8(self.body.to_vec()).expect("UTF-8 body")
    }

    fn header(&self, name: &str) -> Option<&str> {
        self.headers.get(name).and_then(|v| v.to_str().ok())
    }

    /// Asserts a 2xx-or-other success status and returns the JSON body.
    fn ok(&self, status: u16) -> Value {
        assert_eq!(
            self.status.as_u16(),
            status,
            "unexpected status; body: {}",
            String::from_utf8_lossy(&self.body)
        );
        self.json()
    }

    /// Asserts an error answer: status, JSON content type and the standard body shape.
    fn error(&self, status: u16, code: &str) -> Value {
        assert_eq!(
            self.status.as_u16(),
            status,
            "expected {status} {code}; body: {}",
            String::from_utf8_lossy(&self.body)
        );
        assert!(
            self.header("content-type")
                .is_some_and(|t| t.starts_with("application/json")),
            "error content type: {:?}",
            self.header("content-type")
        );
        let body = self.json();
        assert_error_shape(&body, code);
        body
    }
}

/// A router on fresh state.
struct Api {
    state: AppState,
    app: AppService,
}

impl Api {
    fn new(config: ServeConfig) -> Self {
        let state = AppState::new(config);
        let app = router(state.clone());
        Self { state, app }
    }

    fn default_config() -> Self {
        Self::new(ServeConfig::default())
    }

    async fn send(&self, request: Request<Body>) -> Reply {
        let response = self.app.clone().oneshot(request).await.expect("infallible");
        let (parts, body) = response.into_parts();
        let body = body.collect().await.expect("body").to_bytes();
        Reply {
            status: parts.status,
            headers: parts.headers,
            body,
        }
    }

    async fn get(&self, uri: &str) -> Reply {
        self.send(request(Method::GET, uri, None, Body::empty()))
            .await
    }

    async fn post_json(&self, uri: &str, body: &Value) -> Reply {
        self.send(request(
            Method::POST,
            uri,
            Some("application/json"),
            Body::from(body.to_string()),
        ))
        .await
    }

    async fn post_text(&self, uri: &str, text: impl Into<Body>) -> Reply {
        self.send(request(Method::POST, uri, Some("text/plain"), text.into()))
            .await
    }

    async fn plan(&self, body: &Value) -> Reply {
        self.post_json("/plan", body).await
    }

    /// Uploads `rows` as `.map` text and returns the id.
    async fn upload(&self, rows: &[String]) -> String {
        let reply = self.post_text("/maps", movingai(rows, "\n")).await;
        assert!(
            reply.status == StatusCode::CREATED || reply.status == StatusCode::OK,
            "upload failed: {} {}",
            reply.status,
            reply.text()
        );
        reply.json()["id"].as_str().expect("id").to_string()
    }
}

fn request(method: Method, uri: &str, content_type: Option<&str>, body: Body) -> Request<Body> {
    let mut builder = Request::builder().method(method).uri(uri);
    if let Some(t) = content_type {
        builder = builder.header(header::CONTENT_TYPE, t);
    }
    builder.body(body).expect("request")
}

fn point((x, y): (i64, i64)) -> Value {
    json!({"x": x, "y": y})
}

/// The 3000 × 3000 walled map as `.map` text, built once.
fn walled_3000_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| movingai(&walled_rows(3000), "\n"))
}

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
    let cost = check_path(rows, &path, start, goal, neighborhood);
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
async fn upload_is_idempotent_across_formats_and_maps_can_be_listed_and_deleted() {
    let api = Api::default_config();
    let map = demo();

    let created = api.post_text("/maps", movingai(&map, "\n")).await;
    let info = created.ok(201);
    let id = info["id"].as_str().expect("id").to_string();
    assert!(!id.is_empty());
    assert_eq!(info["width"], 5);
    assert_eq!(info["height"], 3);
    assert_eq!(info["free_cells"], 12);
    assert_eq!(info["blocked_cells"], 3);
    assert_eq!(info["pinned"], false);

    // The same grid again, in every accepted form: 200 with the same id.
    let again = api.post_text("/maps", movingai(&map, "\n")).await;
    assert_eq!(again.ok(200), info);
    let crlf = api
        .send(request(
            Method::POST,
            "/maps",
            Some("text/plain; charset=utf-8"),
            Body::from(movingai(&map, "\r\n")),
        ))
        .await;
    assert_eq!(crlf.ok(200)["id"], id);
    let by_rows = api.post_json("/maps", &json!({ "rows": map })).await;
    assert_eq!(by_rows.ok(200)["id"], id);
    let by_cells = api
        .post_json("/maps", &json!({ "cells": cells(&map) }))
        .await;
    assert_eq!(by_cells.ok(200)["id"], id);
    // Other spellings of free (G, S) and blocked (O, T, W, #) are the same grid.
    let spelled = rows(&["G.S..", ".OT..", "..SW."]);
    let spelled = api.post_text("/maps", movingai(&spelled, "\n")).await;
    assert_eq!(spelled.ok(200)["id"], id);
    // Without a content type, the body is sniffed.
    let sniffed = api
        .send(request(
            Method::POST,
            "/maps",
            None,
            Body::from(json!({ "rows": map }).to_string()),
        ))
        .await;
    assert_eq!(sniffed.ok(200)["id"], id);
    let sniffed = api
        .send(request(
            Method::POST,
            "/maps",
            None,
            Body::from(movingai(&map, "\n")),
        ))
        .await;
    assert_eq!(sniffed.ok(200)["id"], id);

    // The id depends on the content only: a fresh server derives the same one from any form.
    let fresh = Api::default_config();
    let named = fresh
        .post_json("/maps", &json!({ "cells": cells(&map), "name": "demo" }))
        .await;
    let named = named.ok(201);
    assert_eq!(named["id"], id);
    assert_eq!(named["name"], "demo");
    // One changed cell is another map.
    let mut other = map.clone();
    other[0].replace_range(0..1, "@");
    let other = api.post_text("/maps", movingai(&other, "\n")).await;
    let other_id = other.ok(201)["id"].as_str().unwrap().to_string();
    assert_ne!(other_id, id);

    let list = api.get("/maps").await.ok(200);
    let listed = list["maps"].as_array().expect("maps array");
    assert_eq!(listed.len(), 2, "{list}");
    assert!(listed.contains(&info), "{list}");
    let ids: Vec<&str> = listed.iter().map(|m| m["id"].as_str().unwrap()).collect();
    assert!(ids.windows(2).all(|w| w[0] < w[1]), "sorted by id: {ids:?}");

    assert_eq!(api.get(&format!("/maps/{id}")).await.ok(200), info);

    let deleted = api
        .send(request(
            Method::DELETE,
            &format!("/maps/{id}"),
            None,
            Body::empty(),
        ))
        .await;
    assert_eq!(deleted.status, StatusCode::NO_CONTENT);
    assert!(deleted.body.is_empty());
    let gone = api.get(&format!("/maps/{id}")).await;
    let body = gone.error(404, "map_not_found");
    assert!(body["message"].as_str().unwrap().contains(&id), "{body}");
    let again = api
        .send(request(
            Method::DELETE,
            &format!("/maps/{id}"),
            None,
            Body::empty(),
        ))
        .await;
    again.error(404, "map_not_found");
    let plan = api
        .plan(&json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}))
        .await;
    plan.error(404, "map_not_found");
    let list = api.get("/maps").await.ok(200);
    assert_eq!(list["maps"].as_array().unwrap().len(), 1, "{list}");
    assert_eq!(list["maps"][0]["id"], other_id);
}

/// The `invalid_map` answer for an upload, with its `row` and `column` (absent = `None`).
fn invalid_map(reply: Reply) -> (Option<u64>, Option<u64>, String) {
    let body = reply.error(422, "invalid_map");
    (
        body.get("row").and_then(Value::as_u64),
        body.get("column").and_then(Value::as_u64),
        body["message"].as_str().unwrap().to_string(),
    )
}

#[tokio::test]
async fn invalid_maps_are_422_with_the_row_and_column_at_fault() {
    let api = Api::default_config();
    let text = |body: &str| api.post_text("/maps", body.to_string());

    // Ragged: row 1 is short; row 0 is long.
    let r = text("type octile\nheight 2\nwidth 3\nmap\n...\n..\n").await;
    let (row, column, _) = invalid_map(r);
    assert_eq!((row, column), (Some(1), None));
    let r = text("type octile\nheight 2\nwidth 3\nmap\n....\n...\n").await;
    assert_eq!(invalid_map(r).0, Some(0));

    // An unknown character, in LF and CRLF text.
    for eol in ["\n", "\r\n"] {
        let body = format!("type octile{eol}height 2{eol}width 3{eol}map{eol}...{eol}.x.{eol}");
        let (row, column, message) = invalid_map(text(&body).await);
        assert_eq!((row, column), (Some(1), Some(1)), "{message}");
        assert!(message.contains('x'), "{message}");
    }

    // Trailing blank lines are not rows, in either line ending.
    for (body, free) in [
        ("type octile\nheight 1\nwidth 3\nmap\n...\n\n\n", 3),
        (
            "type octile\r\nheight 1\r\nwidth 3\r\nmap\r\n.@.\r\n\r\n",
            2,
        ),
    ] {
        assert_eq!(text(body).await.ok(201)["free_cells"], free, "{body:?}");
    }

    // The header and the rows disagree.
    let r = text("type octile\nheight 3\nwidth 3\nmap\n...\n...\n").await;
    assert_eq!(invalid_map(r).0, Some(2));
    let r = text("type octile\nheight 1\nwidth 3\nmap\n...\n...\n").await;
    assert_eq!(invalid_map(r).0, Some(1));

    // Header problems have no row.
    for body in [
        "type octile\nheight 0\nwidth 3\nmap\n",
        "type octile\nheight 2\nwidth 0\nmap\n\n\n",
        "type octile\nheight 2\nmap\n...\n...\n",
        "type octile\nheight two\nwidth 3\nmap\n...\n...\n",
        "type octile\nheight 2\nwidth 3\n",
        "",
    ] {
        let (row, column, _) = invalid_map(text(body).await);
        assert_eq!((row, column), (None, None), "{body:?}");
    }

    // The JSON forms.
    let r = api
        .post_json("/maps", &json!({"rows": ["...", ".."]}))
        .await;
    assert_eq!(invalid_map(r).0, Some(1));
    let r = api
        .post_json("/maps", &json!({"rows": ["...", "..?"]}))
        .await;
    let (row, column, _) = invalid_map(r);
    assert_eq!((row, column), (Some(1), Some(2)));
    let r = api
        .post_json("/maps", &json!({"cells": [[0, 0], [0, 7]]}))
        .await;
    let (row, column, _) = invalid_map(r);
    assert_eq!((row, column), (Some(1), Some(1)));
    let r = api
        .post_json("/maps", &json!({"cells": [[0, 0], [0]]}))
        .await;
    assert_eq!(invalid_map(r).0, Some(1));
    for empty in [
        json!({"rows": []}),
        json!({"rows": [""]}),
        json!({"cells": []}),
    ] {
        let r = api.post_json("/maps", &empty).await;
        assert_eq!(invalid_map(r).0, None, "{empty}");
    }

    // Not a map request at all: 400.
    for body in [
        json!({"rows": ["."], "cells": [[0]]}),
        json!({}),
        json!({"rows": ["."], "colour": "red"}),
        json!({"rows": "...."}),
    ] {
        api.post_json("/maps", &body)
            .await
            .error(400, "invalid_request");
    }
    api.send(request(
        Method::POST,
        "/maps",
        Some("application/json"),
        Body::from("{\"rows\": [\"...\""),
    ))
    .await
    .error(400, "invalid_request");
    api.post_text("/maps", vec![0xffu8, 0xfe, b'\n'])
        .await
        .error(400, "invalid_request");

    // Only the two valid maps with trailing blank lines were stored.
    let list = api.get("/maps").await.ok(200);
    assert_eq!(list["maps"].as_array().map(Vec::len), Some(2), "{list}");
}

#[tokio::test]
async fn oversized_maps_are_413_decided_from_the_header() {
    let api = Api::new(ServeConfig {
        max_map_cells: 100,
        ..ServeConfig::default()
    });
    // Rows that are not a map at all: the size alone decides.
    let r = api
        .post_text(
            "/maps",
            "type octile\nheight 100\nwidth 100\nmap\nthese rows are never read\n",
        )
        .await;
    let body = r.error(413, "map_too_large");
    assert!(body["message"].as_str().unwrap().contains("100"), "{body}");
    let r = api
        .post_text(
            "/maps",
            "type octile\nheight 11\nwidth 10\nmap\n???\n".to_string(),
        )
        .await;
    r.error(413, "map_too_large");
    let garbage = vec!["?".repeat(10); 11];
    api.post_json("/maps", &json!({ "rows": garbage }))
        .await
        .error(413, "map_too_large");
    api.post_json("/maps", &json!({ "cells": vec![vec![9u8; 11]; 10] }))
        .await
        .error(413, "map_too_large");
    let inline = api
        .plan(&json!({"map": {"rows": garbage}, "start": {"x": 0, "y": 0},
            "goal": {"x": 1, "y": 0}}))
        .await;
    inline.error(413, "map_too_large");

    // Exactly at the limit is fine.
    let r = api.post_text("/maps", movingai(&open_rows(10), "\n")).await;
    assert_eq!(r.ok(201)["free_cells"], 100);
}

#[tokio::test]
async fn bodies_over_the_limit_are_413_payload_too_large() {
    let api = Api::new(ServeConfig {
        max_body_bytes: 1024,
        ..ServeConfig::default()
    });
    let big = movingai(&open_rows(40), "\n");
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
    api.post_text("/maps", movingai(&demo(), "\n"))
        .await
        .ok(201);
}

#[tokio::test]
async fn unsupported_content_types_are_415() {
    let api = Api::default_config();
    for content_type in ["image/png", "application/xml", "multipart/form-data"] {
        let r = api
            .send(request(
                Method::POST,
                "/maps",
                Some(content_type),
                Body::from(movingai(&demo(), "\n")),
            ))
            .await;
        let body = r.error(415, "unsupported_media_type");
        assert!(
            body["message"].as_str().unwrap().contains(content_type),
            "{body}"
        );
    }
    assert_eq!(api.get("/maps").await.ok(200), json!({"maps": []}));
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
    let raw = |body: &'static str| {
        api.send(request(
            Method::POST,
            "/plan",
            Some("application/json"),
            Body::from(body),
        ))
    };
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

fn with(base: &Value, key: &str, value: Value) -> Value {
    let mut v = base.clone();
    v[key] = value;
    v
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
    let ring = rows(&[".....", ".@@@.", ".@.@.", ".@@@.", "....."]);
    let body = api
        .plan(&json!({"map": {"rows": ring}, "start": {"x": 0, "y": 0},
            "goal": {"x": 2, "y": 2}}))
        .await
        .error(422, "no_path");
    // The 16 free cells of the outer ring are all expanded before giving up.
    assert_eq!(body["stats"]["expanded_nodes"], 16, "{body}");
    assert!(body["stats"]["generated_nodes"].as_u64().unwrap() >= 15);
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

#[tokio::test]
async fn request_ids_are_echoed_or_generated() {
    let api = Api::default_config();
    let given = api
        .send(
            Request::get("/healthz")
                .header("x-request-id", "robot-7-req-42")
                .body(Body::empty())
                .unwrap(),
        )
        .await;
    assert_eq!(given.status, StatusCode::OK);
    assert_eq!(given.header("x-request-id"), Some("robot-7-req-42"));
    let on_error = api
        .send(
            Request::get("/nope")
                .header("x-request-id", "abc")
                .body(Body::empty())
                .unwrap(),
        )
        .await;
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

/// Samples of a Prometheus text exposition: `name{labels}` → value. Panics on a malformed line.
fn parse_metrics(text: &str) -> BTreeMap<String, f64> {
    let mut samples = BTreeMap::new();
    for line in text.lines() {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (series, value) = line
            .rsplit_once(' ')
            .unwrap_or_else(|| panic!("malformed metrics line {line:?}"));
        let value: f64 = value
            .parse()
            .unwrap_or_else(|_| panic!("malformed value in {line:?}"));
        assert!(
            series.starts_with("gridplan_"),
            "metric without the gridplan_ prefix: {line:?}"
        );
        let previous = samples.insert(series.to_string(), value);
        assert!(previous.is_none(), "duplicate series {series}");
    }
    samples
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
    let ring = rows(&[".....", ".@@@.", ".@.@.", ".@@@.", "....."]);
    api.plan(&json!({"map": {"rows": ring}, "start": {"x": 0, "y": 0},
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
        api.post_text("/maps", movingai(&demo(), "\n")).await,
        api.get("/readyz").await,
        api.get("/nope").await,
        api.send(
            Request::get("/healthz")
                .header("x-request-id", "during-shutdown")
                .body(Body::empty())
                .unwrap(),
        )
        .await,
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
            let app = api.app.clone();
            let body = slow.to_string();
            tokio::spawn(async move {
                let response = app
                    .oneshot(request(
                        Method::POST,
                        "/plan",
                        Some("application/json"),
                        Body::from(body),
                    ))
                    .await
                    .unwrap();
                let (parts, body) = response.into_parts();
                Reply {
                    status: parts.status,
                    headers: parts.headers,
                    body: body.collect().await.unwrap().to_bytes(),
                }
            })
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
    // The pool is free again.
    let small = api.upload(&demo()).await;
    api.plan(&json!({"map_id": small, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}}))
        .await
        .ok(200);
}
