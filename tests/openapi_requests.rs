//! Requests are as strict as the OpenAPI document says (issue 13): a body is a JSON object,
//! never an array of its fields; a point is `{"x", "y"}`, never `[x, y]`; and no message shows
//! a Rust type name. A whole number written as a float (`3.0`) is still a cell.
//!
//! Run: `cargo test --test openapi_requests`.

mod common;

use common::*;
use serde_json::{json, Value};

/// The Rust names of the wire types, which serde would put in its messages.
const TYPE_NAMES: [&str; 12] = [
    "CreatePlanRequest",
    "BatchPlanRequest",
    "ComparePlansRequest",
    "CreateTableRequest",
    "RequestPoint",
    "Point",
    "MapJson",
    "NumberOrName",
    "FlagOrName",
    "InflationJson",
    "MotionJson",
    "Fields",
];

fn assert_no_type_name(message: &str) {
    for name in TYPE_NAMES {
        assert!(!message.contains(name), "{name} in {message:?}");
    }
    assert!(!message.contains("struct "), "{message:?}");
    assert!(!message.contains("enum "), "{message:?}");
}

#[tokio::test]
async fn a_body_is_an_object_never_an_array() {
    let api = Api::default_config();
    let eighteen: Vec<Value> = (0..18).map(|_| Value::Null).collect();
    for uri in ["/plan", "/plan/batch", "/plan/compare", "/table", "/maps"] {
        for body in [
            json!([]),
            json!(eighteen),
            json!([{"x": 0, "y": 0}]),
            json!(3),
        ] {
            let error = api
                .post_json(uri, &body)
                .await
                .error(400, "invalid_request");
            let message = error["message"].as_str().unwrap();
            assert!(
                message.contains("expected a JSON object"),
                "{uri} {body}: {message}"
            );
            assert_no_type_name(message);
        }
    }
}

#[tokio::test]
async fn a_point_is_an_object_and_a_whole_float_is_a_cell() {
    let api = Api::default_config();
    let id = api.upload(&["....".into(), "....".into()]).await;
    let base = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 1}});
    for (key, value) in [
        ("start", json!([0, 0])),
        ("goal", json!([3, 1])),
        ("via", json!([[1, 1]])),
    ] {
        let error = api
            .plan(&with(&base, key, value))
            .await
            .error(400, "invalid_request");
        let message = error["message"].as_str().unwrap();
        assert!(
            message.contains("expected a JSON object"),
            "{key}: {message}"
        );
        assert_no_type_name(message);
    }
    let table = json!({"map_id": id, "sources": [[0, 0]]});
    let error = api
        .post_json("/table", &table)
        .await
        .error(400, "invalid_request");
    assert_no_type_name(error["message"].as_str().unwrap());
    // JSON does not tell 3 from 3.0.
    let floats = with(&base, "goal", json!({"x": 3.0, "y": 1.0}));
    let plan = api.plan(&floats).await.ok(200);
    assert_eq!(
        plan["path"].as_array().unwrap().last().unwrap(),
        &json!({"x": 3, "y": 1})
    );
    api.plan(&with(&base, "goal", json!({"x": 2.5, "y": 1})))
        .await
        .error(400, "invalid_request");
}

#[tokio::test]
async fn mistyped_options_are_named_without_type_names() {
    let api = Api::default_config();
    let id = api.upload(&["....".into(), "....".into()]).await;
    let base = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 1}});
    for (key, value) in [
        ("neighborhood", json!([8])),
        ("heuristic_weight", json!({"w": 1})),
        ("turn_penalty", json!(3)),
        ("inflation", json!([0.5, 1.0, 0.1])),
        ("motion", json!("fast")),
        ("map", json!([["."]])),
        ("start", json!("0,0")),
    ] {
        let error = api
            .plan(&with(&base, key, value.clone()))
            .await
            .error(400, "invalid_request");
        assert_no_type_name(error["message"].as_str().unwrap());
    }
}

#[tokio::test]
async fn each_json_map_form_has_its_own_media_type() {
    let api = Api::default_config();
    let grid = json!({"rows": ["..", ".@"]}).to_string();
    let info = api
        .post(
            "/maps",
            Some("application/vnd.gridplan.grid+json"),
            grid.clone(),
        )
        .await
        .ok(201);
    assert_eq!(info["format"], "json");
    // A media type takes its own form only.
    for other in [
        "application/vnd.gridplan.nav2-bundle+json",
        "application/vnd.gridplan.occupancy-grid+json",
    ] {
        let error = api
            .post("/maps", Some(other), grid.clone())
            .await
            .error(400, "invalid_request");
        assert!(
            error["message"]
                .as_str()
                .unwrap()
                .contains("unknown field `rows`"),
            "{error}"
        );
    }
}

/// The plan body's schema and the server agree on which options combine: a body the document
/// allows is never a 400, one it forbids always is.
#[tokio::test]
async fn the_document_and_the_server_agree_on_which_options_combine() {
    let document: Value = serde_json::from_str(include_str!("../openapi/openapi.json")).unwrap();
    let mut root = document.clone();
    root["$ref"] = json!("#/components/schemas/CreatePlanRequest");
    let schema = jsonschema::draft202012::new(&root).unwrap();
    let api = Api::default_config();
    let id = api.upload(&["....".into(), "....".into()]).await;
    let base = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 1}});
    let cases = [
        json!({}),
        json!({"meeting": "optimal"}),
        json!({"meeting": "optimal", "bidirectional": true}),
        json!({"algorithm": "improved_astar", "meeting": "optimal"}),
        json!({"algorithm": "improved_astar", "meeting": "optimal", "bidirectional": false}),
        json!({"adaptive_formula": "exp_l_over_p_plus_v"}),
        json!({"adaptive_formula": "exp_l_over_p_plus_v", "heuristic_weight": "adaptive"}),
        json!({"adaptive_formula": "exp_l_over_p_plus_v", "heuristic_weight": 1.5}),
        json!({"algorithm": "improved_astar", "adaptive_formula": "exp_l_over_p_plus_v"}),
        json!({"algorithm": "improved_astar", "preset": "balanced", "meeting": "optimal"}),
        json!({"algorithm": "improved_astar", "preset": "balanced", "neighborhood": 4}),
        json!({"algorithm": "improved_astar", "preset": "balanced", "use_map_costs": true}),
        json!({"preset": "paper"}),
        json!({"algorithm": "astar", "preset": null}),
        json!({"algorithm": "jps", "neighborhood": 4}),
        json!({"algorithm": "jps", "neighborhood": "8", "smoothing": "bezier"}),
        json!({"algorithm": "jps", "heuristic_weight": 1}),
        json!({"algorithm": "jps", "turn_penalty": false}),
        json!({"algorithm": "jps", "use_map_costs": true}),
        json!({"algorithm": "theta_star", "use_map_costs": true, "w_euc_cost": 2}),
        json!({"algorithm": "theta_star", "bidirectional": true}),
        json!({"w_traversal_cost": 1}),
        json!({"speed_mask": {"map_id": id, "type": "percent"}}),
        json!({"neighborhood": "16-8", "heuristic": "euclidean", "turn_penalty": "heading"}),
        json!({"map": {"rows": ["...."]}}),
        json!({"start": {"x": 1.5, "y": 0}}),
        json!({"start": {"x": 1.0, "y": 0}}),
    ];
    for extra in cases {
        let mut body = base.clone();
        for (key, value) in extra.as_object().unwrap() {
            body[key] = value.clone();
        }
        let allowed = schema.is_valid(&body);
        let status = api.plan(&body).await.status;
        assert_eq!(
            allowed,
            status != 400,
            "{extra}: the document says {allowed}, the server {status}"
        );
    }
}
