//! `POST /plan` with the paper's options (issue 3): presets, every option's wire form and its
//! errors, the response additions, and the SVG picture; through the harness's in-process
//! client (`tests/common/api.rs`).

mod common;

use axum::body::Body;
use axum::http::{header, Request, StatusCode};
use common::Api;
use gridplan::config::ServeConfig;
use serde_json::{json, Value};

/// A ready service with one plan worker.
fn app() -> Api {
    let api = Api::new(ServeConfig {
        max_concurrent_plans: Some(1),
        ..ServeConfig::default()
    });
    api.state.set_ready();
    api
}

/// A 30 × 30 map with scattered obstacles and free corners.
fn map() -> Value {
    let rows: Vec<String> = (0..30)
        .map(|y| {
            (0..30)
                .map(|x| {
                    let corner = (x < 2 && y < 2) || (x > 27 && y > 27);
                    if !corner && (x * 7 + y * 13) % 11 == 0 {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    json!({ "rows": rows })
}

fn request(extra: Value) -> Value {
    let mut body = json!({"map": map(), "start": {"x": 0, "y": 0}, "goal": {"x": 29, "y": 29}});
    for (k, v) in extra.as_object().unwrap() {
        body[k] = v.clone();
    }
    body
}

#[tokio::test]
async fn improved_astar_paper_preset_reports_everything() {
    let app = app();
    let reply = app
        .plan(&request(json!({"algorithm": "improved_astar"})))
        .await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text());
    let v = reply.json();
    assert_eq!(v["algorithm"], "improved_astar");
    assert_eq!(v["optimal"], false);
    let stats = &v["stats"];
    assert!(stats["meeting_node"]["x"].is_u64());
    let forward = stats["expanded_forward"].as_u64().unwrap();
    let backward = stats["expanded_backward"].as_u64().unwrap();
    assert_eq!(
        forward + backward,
        stats["expanded_nodes"].as_u64().unwrap()
    );
    assert_eq!(stats["fallback_used"], false);
    assert!(v["waypoints"].as_array().unwrap().len() <= v["path"].as_array().unwrap().len());
    let curve = v["smoothed"].as_array().unwrap();
    assert_eq!(curve.first().unwrap(), &json!({"x": 0.0, "y": 0.0}));
    assert_eq!(curve.last().unwrap(), &json!({"x": 29.0, "y": 29.0}));
    assert!(stats["smoothed_length"].as_f64().unwrap() > 0.0);
}

#[tokio::test]
async fn balanced_preset_and_explicit_options_override_the_preset() {
    let app = app();
    let reply = app
        .plan(&request(
            json!({"algorithm": "improved_astar", "preset": "balanced"}),
        ))
        .await;
    assert_eq!(reply.status, StatusCode::OK);
    let balanced = reply.json();
    assert!(balanced["stats"].get("meeting_node").is_none());
    // The paper preset without bidirectional search and without smoothing.
    let reply = app
        .plan(&request(
            json!({"algorithm": "improved_astar", "bidirectional": false, "smoothing": "none"}),
        ))
        .await;
    assert_eq!(reply.status, StatusCode::OK);
    let v = reply.json();
    assert!(v["stats"].get("meeting_node").is_none());
    assert!(v.get("smoothed").is_none() && v.get("waypoints").is_none());
}

#[tokio::test]
async fn every_option_is_accepted_with_astar() {
    let app = app();
    for extra in [
        json!({"neighborhood": 16}),
        json!({"neighborhood": "16-8"}),
        json!({"corner_rule": "paper"}),
        json!({"open_list": "list"}),
        json!({"heuristic_weight": 1.5}),
        json!({"heuristic_weight": "adaptive", "adaptive_formula": "exp_l_minus_p_then_plus_v"}),
        json!({"turn_penalty": true}),
        json!({"turn_penalty": "heading"}),
        json!({"bidirectional": true, "meeting": "optimal"}),
        json!({"smoothing": "collinear"}),
        json!({"smoothing": "bezier"}),
    ] {
        let reply = app.plan(&request(extra.clone())).await;
        assert_eq!(reply.status, StatusCode::OK, "{extra}: {}", reply.text());
    }
    // Optimal modes stay optimal and agree.
    let cost = |v: &Value| v["stats"]["path_cost"].as_f64().unwrap();
    let a = app.plan(&request(json!({}))).await.json();
    let b = app
        .plan(&request(
            json!({"bidirectional": true, "meeting": "optimal"}),
        ))
        .await
        .json();
    assert_eq!(b["optimal"], true);
    assert!((cost(&a) - cost(&b)).abs() < 1e-9);
}

#[tokio::test]
async fn bad_option_values_are_invalid_requests() {
    let app = app();
    for extra in [
        json!({"neighborhood": 6}),
        json!({"neighborhood": "16-4"}),
        json!({"corner_rule": "sometimes"}),
        json!({"open_list": "tree"}),
        json!({"heuristic_weight": -1}),
        json!({"heuristic_weight": "heavy"}),
        json!({"adaptive_formula": "exp_l_minus_p_plus_v"}),
        json!({"turn_penalty": "left"}),
        json!({"meeting": "optimal"}),
        json!({"smoothing": "spline"}),
        json!({"preset": "paper"}),
        json!({"algorithm": "improved_astar", "preset": "fast"}),
        json!({"inflate": 1000}),
    ] {
        let reply = app.plan(&request(extra.clone())).await;
        assert_eq!(reply.status, StatusCode::BAD_REQUEST, "{extra}");
        assert_eq!(reply.json()["code"], "invalid_request", "{extra}");
    }
}

#[tokio::test]
async fn inflation_blocks_cells_near_obstacles() {
    let app = app();
    // A cell next to an obstacle is free on the map but blocked after inflating by 1; one
    // diagonally off it (distance √2) stays free.
    let rows = json!({"rows": [".....", ".@...", ".....", "....."]});
    let body =
        json!({"map": rows, "start": {"x": 1, "y": 0}, "goal": {"x": 4, "y": 3}, "inflate": 1});
    let reply = app.plan(&body).await;
    assert_eq!(reply.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(reply.json()["code"], "start_blocked");
    let body =
        json!({"map": rows, "start": {"x": 0, "y": 3}, "goal": {"x": 4, "y": 0}, "inflate": 1});
    let reply = app.plan(&body).await;
    assert_eq!(reply.status, StatusCode::OK);
    let v = reply.json();
    for p in v["path"].as_array().unwrap() {
        let (x, y) = (p["x"].as_i64().unwrap(), p["y"].as_i64().unwrap());
        assert!(
            (x - 1).pow(2) + (y - 1).pow(2) > 1,
            "({x}, {y}) is within 1 of the obstacle"
        );
    }
}

#[tokio::test]
async fn svg_pictures_by_query_or_accept_header() {
    let app = app();
    let reply = app
        .post_json(
            "/plan?format=svg",
            &request(json!({"algorithm": "improved_astar"})),
        )
        .await;
    assert_eq!(reply.status, StatusCode::OK);
    assert_eq!(reply.header("content-type"), Some("image/svg+xml"));
    let text = reply.text();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    let reply = app
        .send(
            Request::post("/plan")
                .header(header::ACCEPT, "image/svg+xml")
                .body(Body::from(request(json!({})).to_string()))
                .unwrap(),
        )
        .await;
    assert_eq!(reply.header("content-type"), Some("image/svg+xml"));
    for bad in ["/plan?format=png", "/plan?format=svg&colour=red"] {
        let reply = app.post_json(bad, &request(json!({}))).await;
        assert_eq!(reply.status, StatusCode::BAD_REQUEST, "{bad}");
    }
    let reply = app
        .post_json("/plan?format=svg&format=json", &request(json!({})))
        .await;
    assert!(reply
        .header("content-type")
        .is_some_and(|t| t.starts_with("application/json")));
}

#[tokio::test]
async fn jps_plans_optimally_and_refuses_options_it_cannot_honour() {
    let app = app();
    let reply = app.plan(&request(json!({"algorithm": "jps"}))).await;
    assert_eq!(reply.status, StatusCode::OK);
    let jps = reply.json();
    let astar = app.plan(&request(json!({}))).await.json();
    assert_eq!(jps["optimal"], true);
    let cost = |v: &Value| v["stats"]["path_cost"].as_f64().unwrap();
    assert!((cost(&jps) - cost(&astar)).abs() < 1e-9);
    for extra in [
        json!({"algorithm": "jps", "neighborhood": 16}),
        json!({"algorithm": "jps", "corner_rule": "paper"}),
        json!({"algorithm": "jps", "heuristic": "zero"}),
        json!({"algorithm": "jps", "bidirectional": true}),
    ] {
        let reply = app.plan(&request(extra.clone())).await;
        assert_eq!(reply.status, StatusCode::BAD_REQUEST, "{extra}");
    }
    let reply = app
        .plan(&request(json!({"algorithm": "jps", "smoothing": "bezier"})))
        .await;
    assert_eq!(reply.status, StatusCode::OK);
}
