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
