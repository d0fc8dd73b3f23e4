//! `GET /maps/{id}/nearest_free` over HTTP: the nearest free cell against a scan of the whole
//! map, the nearest reachable one, the world frame, the map variants, and every error.
//!
//! Run: `cargo test --test http_nearest_free`.

mod common;

use common::*;
use serde_json::{json, Value};

/// A wall splits the map; the right room is closed, so from the left nothing right is reachable.
fn rooms() -> Vec<String> {
    rows(&[
        "......@.....",
        "......@.....",
        "......@.@@@@",
        "......@.@...",
        "......@.@...",
        "......@.@...",
    ])
}

/// The free cell nearest to `(px, py)` by a scan, ties to the upper row then the left column.
fn brute(
    rows: &[String],
    (px, py): (i64, i64),
    accept: impl Fn(i64, i64) -> bool,
) -> Option<((i64, i64), f64)> {
    let mut best: Option<((i64, i64), f64)> = None;
    for y in 0..rows.len() as i64 {
        for x in 0..rows[0].len() as i64 {
            if !free(rows, x, y) || !accept(x, y) {
                continue;
            }
            let d = ((x - px) as f64).hypot((y - py) as f64);
            if best.is_none_or(|(_, b)| d < b - 1e-9) {
                best = Some(((x, y), d));
            }
        }
    }
    best
}

fn cell(v: &Value) -> (i64, i64) {
    (
        v["cell"]["x"].as_i64().unwrap(),
        v["cell"]["y"].as_i64().unwrap(),
    )
}

#[tokio::test]
async fn the_nearest_free_cell_is_the_scans() {
    let api = Api::default_config();
    let map = rooms();
    let id = api.upload(&map).await;
    for y in 0..6 {
        for x in 0..12 {
            let got = api
                .get(&format!("/maps/{id}/nearest_free?x={x}&y={y}"))
                .await
                .ok(200);
            let (c, d) = brute(&map, (x, y), |_, _| true).unwrap();
            assert_eq!(cell(&got), c, "({x}, {y})");
            assert_eq!(got["distance"].as_f64().unwrap(), d);
            assert!(got.get("world").is_none());
            // Reachable from the left room's corner: nothing right of the wall counts.
            let got = api
                .get(&format!(
                    "/maps/{id}/nearest_free?x={x}&y={y}&from_x=0&from_y=0"
                ))
                .await
                .ok(200);
            let (c, _) = brute(&map, (x, y), |cx, _| cx < 6).unwrap();
            assert_eq!(cell(&got), c, "({x}, {y}) from (0, 0)");
        }
    }
    // A wall cell's nearest free cell, within and beyond a cap.
    let near = api
        .get(&format!("/maps/{id}/nearest_free?x=6&y=3&max_distance=1"))
        .await
        .ok(200);
    assert_eq!(
        (cell(&near), near["distance"].clone()),
        ((5, 3), json!(1.0))
    );
    let error = api
        .get(&format!("/maps/{id}/nearest_free?x=6&y=3&max_distance=0.5"))
        .await
        .error(404, "no_free_cell");
    assert_eq!(error["message"], "no free cell within 0.5 cells of (6, 3)");
    let error = api
        .get(&format!(
            "/maps/{id}/nearest_free?x=10&y=4&from_x=0&from_y=0&max_distance=2"
        ))
        .await
        .error(404, "no_free_cell");
    assert_eq!(
        error["message"],
        "no free cell reachable from (0, 0) within 2 cells of (10, 4)"
    );
    // Inflated by one cell: the cells beside the wall are no longer free.
    let inflated = api
        .get(&format!("/maps/{id}/nearest_free?x=6&y=3&inflate=1"))
        .await
        .ok(200);
    assert_eq!(cell(&inflated), (4, 3));
}

#[tokio::test]
async fn in_the_world_frame_distances_are_metres_and_the_centre_is_given() {
    let api = Api::default_config();
    let body = json!({"rows": rooms(), "resolution": 0.5, "origin": [10.0, 20.0, 0.0]});
    let id = api.post_json("/maps", &body).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    // Cell (6, 3), in the wall: centre (10 + 0.5·6.5, 20 + 0.5·(6 − 3 − 0.5)).
    let got = api
        .get(&format!(
            "/maps/{id}/nearest_free?frame=world&x=13.3&y=21.2&max_distance=0.5"
        ))
        .await
        .ok(200);
    assert_eq!(cell(&got), (5, 3));
    assert_eq!(got["distance"], 0.5);
    assert_eq!(got["world"], json!({"x": 12.75, "y": 21.25}));
    let error = api
        .get(&format!("/maps/{id}/nearest_free?frame=world&x=0&y=0"))
        .await
        .error(422, "start_out_of_bounds");
    assert!(
        error["message"]
            .as_str()
            .unwrap()
            .contains("outside the map"),
        "{error}"
    );
    let radius = api
        .get(&format!(
            "/maps/{id}/nearest_free?frame=world&x=13.3&y=21.2&robot_radius=0.5"
        ))
        .await
        .ok(200);
    assert_eq!(cell(&radius), (4, 3));
}

#[tokio::test]
async fn every_error_has_its_code() {
    let api = Api::default_config();
    let id = api.upload(&rooms()).await;
    let bad = [
        ("", "missing field `x`"),
        ("x=1", "missing field `y`"),
        ("x=a&y=1", "x must be a number"),
        ("x=1.5&y=1", "must be a whole number of cells"),
        ("x=-1&y=1", "must be a whole number of cells"),
        ("x=1&y=1&frame=map", "frame must be"),
        (
            "x=1&y=1&max_distance=-1",
            "max_distance must be a finite number of cells from 0",
        ),
        ("x=1&y=1&max_distance=abc", "max_distance"),
        ("x=1&y=1&from_x=0", "give both from_x and from_y"),
        ("x=1&y=1&inflate=65", "inflate must be at most 64"),
        ("x=1&y=1&robot_radius=-1", "robot_radius must be"),
        ("x=1&y=1&colour=red", "unknown field `colour`"),
    ];
    for (query, message) in bad {
        let error = api
            .get(&format!("/maps/{id}/nearest_free?{query}"))
            .await
            .error(400, "invalid_request");
        let text = error["message"].as_str().unwrap();
        assert!(text.contains(message), "{query}: {text}");
    }
    api.get("/maps/nope/nearest_free?x=1&y=1")
        .await
        .error(404, "map_not_found");
    let error = api
        .get(&format!("/maps/{id}/nearest_free?x=12&y=1"))
        .await
        .error(422, "start_out_of_bounds");
    assert_eq!(error["message"], "start (12, 1) is outside the 12 x 6 map");
    let error = api
        .get(&format!(
            "/maps/{id}/nearest_free?x=1&y=1&from_x=6&from_y=0"
        ))
        .await
        .error(422, "start_blocked");
    assert_eq!(error["message"], "start (6, 0) is a blocked cell");
    api.get(&format!("/maps/{id}/nearest_free?x=1&y=1&frame=world"))
        .await
        .error(422, "no_frame");
    api.get(&format!("/maps/{id}/nearest_free?x=1&y=1&robot_radius=0.2"))
        .await
        .error(422, "no_frame");
    let all_walls = api.upload(&rows(&["@@@", "@@@"])).await;
    let error = api
        .get(&format!("/maps/{all_walls}/nearest_free?x=1&y=1"))
        .await
        .error(404, "no_free_cell");
    assert_eq!(error["message"], "no free cell on the map");
}
