//! Robot maps over HTTP: uploads with a frame, in Nav2's bundle and `OccupancyGrid` forms,
//! what `GET /maps/{id}` reports about them (three cell states, frame, format), exports, and
//! every way an upload can be refused without storing anything.
//!
//! Run: `cargo test --test http_robot_maps`.

mod common;

use common::*;
use serde_json::json;

#[tokio::test]
async fn a_json_map_with_a_frame_reports_it_and_gets_another_id() {
    let api = Api::default_config();
    let rows = json!(["....@", ".@@..", "....."]);
    let plain = api
        .post_json("/maps", &json!({ "rows": rows }))
        .await
        .ok(201);
    assert_eq!(plain["format"], "json");
    assert_eq!(plain["unknown_cells"], 0);
    assert!(plain.get("frame").is_none(), "{plain}");

    let framed = json!({"rows": rows, "resolution": 0.05, "origin": [2.0, -3.5, 1.0]});
    let info = api.post_json("/maps", &framed).await.ok(201);
    assert_ne!(info["id"], plain["id"], "the frame is part of the id");
    assert_eq!(
        info["frame"],
        json!({"resolution": 0.05, "origin": {"x": 2.0, "y": -3.5, "yaw": 1.0}})
    );
    let again = api.post_json("/maps", &framed).await.ok(200);
    assert_eq!(again["id"], info["id"]);
    let elsewhere = json!({"rows": rows, "resolution": 0.1, "origin": [2.0, -3.5, 1.0]});
    let other = api.post_json("/maps", &elsewhere).await.ok(201);
    assert_ne!(other["id"], info["id"], "another resolution is another map");
    let fetched = api
        .get(&format!("/maps/{}", info["id"].as_str().unwrap()))
        .await;
    assert_eq!(fetched.ok(200), info);
}

#[tokio::test]
async fn a_bad_json_frame_is_an_invalid_map_naming_the_key() {
    let api = Api::default_config();
    let rows = json!(["...", "..."]);
    for (frame, key) in [
        (
            json!({"resolution": 0.05}),
            "`resolution` is given without `origin`",
        ),
        (
            json!({"origin": [0, 0, 0]}),
            "`origin` is given without `resolution`",
        ),
        (
            json!({"resolution": 0, "origin": [0, 0, 0]}),
            "`resolution` must be",
        ),
        (
            json!({"resolution": -1.5, "origin": [0, 0, 0]}),
            "`resolution` must be",
        ),
        (
            json!({"resolution": "0.05", "origin": [0, 0, 0]}),
            "`resolution` must be",
        ),
        (
            json!({"resolution": 0.05, "origin": [0, 0]}),
            "`origin` must be three numbers",
        ),
        (
            json!({"resolution": 0.05, "origin": [0, 0, "x"]}),
            "`origin` must be three numbers",
        ),
        (
            json!({"resolution": 0.05, "origin": {"x": 0}}),
            "`origin` must be three numbers",
        ),
    ] {
        let mut body = frame.clone();
        body["rows"] = rows.clone();
        let error = api
            .post_json("/maps", &body)
            .await
            .error(422, "invalid_map");
        let message = error["message"].as_str().unwrap();
        assert!(message.starts_with(key), "{frame}: {message}");
    }
    assert_eq!(api.state.store.usage().0, 0, "nothing was stored");
}

#[tokio::test]
async fn an_inline_map_on_plan_may_carry_a_frame() {
    let api = Api::default_config();
    let body = json!({
        "map": {"rows": ["...", "..."], "resolution": 0.05, "origin": [0, 0, 0]},
        "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 1}
    });
    api.plan(&body).await.ok(200);
    let bad = with(&body, "map", json!({"rows": ["..."], "resolution": 0.05}));
    api.plan(&bad).await.error(422, "invalid_map");
}
