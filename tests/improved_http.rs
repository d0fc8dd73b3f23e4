//! `POST /plan` with the paper's options (issue 3): presets, every option's wire form and its
//! errors, the response additions, and the SVG picture.

use axum::body::Body;
use axum::http::{header, Request, StatusCode};
use gridplan::config::ServeConfig;
use gridplan::http::{router, AppService, AppState};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use tower::ServiceExt;

fn app() -> (AppState, AppService) {
    let state = AppState::new(ServeConfig {
        max_concurrent_plans: Some(1),
        ..ServeConfig::default()
    });
    state.set_ready();
    (state.clone(), router(state))
}

async fn post_plan(app: &AppService, uri: &str, body: Value) -> (StatusCode, String, Vec<u8>) {
    let response = app
        .clone()
        .oneshot(
            Request::post(uri)
                .header(header::CONTENT_TYPE, "application/json")
                .body(Body::from(body.to_string()))
                .unwrap(),
        )
        .await
        .unwrap();
    let status = response.status();
    let content_type = response
        .headers()
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    let bytes = response
        .into_body()
        .collect()
        .await
        .unwrap()
        .to_bytes()
        .to_vec();
    (status, content_type, bytes)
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
    let (_, app) = app();
    let (status, _, body) = post_plan(
        &app,
        "/plan",
        request(json!({"algorithm": "improved_astar"})),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{}", String::from_utf8_lossy(&body));
    let v: Value = serde_json::from_slice(&body).unwrap();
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
    let (_, app) = app();
    let (status, _, body) = post_plan(
        &app,
        "/plan",
        request(json!({"algorithm": "improved_astar", "preset": "balanced"})),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    let balanced: Value = serde_json::from_slice(&body).unwrap();
    assert!(balanced["stats"].get("meeting_node").is_none());
    // The paper preset without bidirectional search and without smoothing.
    let (status, _, body) = post_plan(
        &app,
        "/plan",
        request(
            json!({"algorithm": "improved_astar", "bidirectional": false, "smoothing": "none"}),
        ),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    let v: Value = serde_json::from_slice(&body).unwrap();
    assert!(v["stats"].get("meeting_node").is_none());
    assert!(v.get("smoothed").is_none() && v.get("waypoints").is_none());
}

#[tokio::test]
async fn every_option_is_accepted_with_astar() {
    let (_, app) = app();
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
        let (status, _, body) = post_plan(&app, "/plan", request(extra.clone())).await;
        assert_eq!(
            status,
            StatusCode::OK,
            "{extra}: {}",
            String::from_utf8_lossy(&body)
        );
    }
    // Optimal modes stay optimal and agree.
    let cost = |v: &Value| v["stats"]["path_cost"].as_f64().unwrap();
    let (_, _, a) = post_plan(&app, "/plan", request(json!({}))).await;
    let (_, _, b) = post_plan(
        &app,
        "/plan",
        request(json!({"bidirectional": true, "meeting": "optimal"})),
    )
    .await;
    let (a, b): (Value, Value) = (
        serde_json::from_slice(&a).unwrap(),
        serde_json::from_slice(&b).unwrap(),
    );
    assert_eq!(b["optimal"], true);
    assert!((cost(&a) - cost(&b)).abs() < 1e-9);
}

#[tokio::test]
async fn bad_option_values_are_invalid_requests() {
    let (_, app) = app();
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
        let (status, _, body) = post_plan(&app, "/plan", request(extra.clone())).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{extra}");
        let v: Value = serde_json::from_slice(&body).unwrap();
        assert_eq!(v["code"], "invalid_request", "{extra}");
    }
}

#[tokio::test]
async fn inflation_blocks_cells_near_obstacles() {
    let (_, app) = app();
    // A cell next to an obstacle is free on the map but blocked after inflating by 1; one
    // diagonally off it (distance √2) stays free.
    let rows = json!({"rows": [".....", ".@...", ".....", "....."]});
    let body =
        json!({"map": rows, "start": {"x": 1, "y": 0}, "goal": {"x": 4, "y": 3}, "inflate": 1});
    let (status, _, body) = post_plan(&app, "/plan", body).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    let v: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(v["code"], "start_blocked");
    let body =
        json!({"map": rows, "start": {"x": 0, "y": 3}, "goal": {"x": 4, "y": 0}, "inflate": 1});
    let (status, _, body) = post_plan(&app, "/plan", body).await;
    assert_eq!(status, StatusCode::OK);
    let v: Value = serde_json::from_slice(&body).unwrap();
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
    let (_, app) = app();
    let (status, content_type, body) = post_plan(
        &app,
        "/plan?format=svg",
        request(json!({"algorithm": "improved_astar"})),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(content_type, "image/svg+xml");
    let text = String::from_utf8(body).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    let response = app
        .clone()
        .oneshot(
            Request::post("/plan")
                .header(header::ACCEPT, "image/svg+xml")
                .body(Body::from(request(json!({})).to_string()))
                .unwrap(),
        )
        .await
        .unwrap();
    assert_eq!(response.headers()[header::CONTENT_TYPE], "image/svg+xml");
    for bad in ["/plan?format=png", "/plan?format=svg&colour=red"] {
        let (status, _, _) = post_plan(&app, bad, request(json!({}))).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{bad}");
    }
    let (_, content_type, _) =
        post_plan(&app, "/plan?format=svg&format=json", request(json!({}))).await;
    assert!(content_type.starts_with("application/json"));
}

#[tokio::test]
async fn jps_plans_optimally_and_refuses_options_it_cannot_honour() {
    let (_, app) = app();
    let (status, _, body) = post_plan(&app, "/plan", request(json!({"algorithm": "jps"}))).await;
    assert_eq!(status, StatusCode::OK);
    let jps: Value = serde_json::from_slice(&body).unwrap();
    let (_, _, body) = post_plan(&app, "/plan", request(json!({}))).await;
    let astar: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(jps["optimal"], true);
    let cost = |v: &Value| v["stats"]["path_cost"].as_f64().unwrap();
    assert!((cost(&jps) - cost(&astar)).abs() < 1e-9);
    for extra in [
        json!({"algorithm": "jps", "neighborhood": 16}),
        json!({"algorithm": "jps", "corner_rule": "paper"}),
        json!({"algorithm": "jps", "heuristic": "zero"}),
        json!({"algorithm": "jps", "bidirectional": true}),
    ] {
        let (status, _, _) = post_plan(&app, "/plan", request(extra.clone())).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{extra}");
    }
    let (status, _, _) = post_plan(
        &app,
        "/plan",
        request(json!({"algorithm": "jps", "smoothing": "bezier"})),
    )
    .await;
    assert_eq!(status, StatusCode::OK);
}
