//! Every way a robot-map upload is refused over HTTP — each with its stable code, a message
//! naming the key, part or value at fault, and nothing stored.
//!
//! Run: `cargo test --test http_robot_map_errors`.

mod common;

use common::*;
use gridplan::config::ServeConfig;
use serde_json::json;

/// Nav2's testmap YAML with `from` replaced by `to` (the first occurrence).
fn testmap_yaml(from: &str, to: &str) -> String {
    let yaml = robot_text("testmap.yaml");
    assert!(yaml.contains(from), "{from:?} not in the test YAML");
    yaml.replacen(from, to, 1)
}

/// Asserts a 422 `invalid_map` whose message starts with `start`.
fn assert_invalid(reply: &Reply, start: &str) {
    let body = reply.error(422, "invalid_map");
    let message = body["message"].as_str().unwrap();
    assert!(
        message.starts_with(start),
        "expected {start:?}, got {message:?}"
    );
}

#[tokio::test]
async fn every_yaml_fault_is_an_invalid_map_naming_the_key() {
    let api = Api::default_config();
    let png = robot_file("testmap.png");
    let cases = [
        (
            testmap_yaml("origin: [2.0, 3.0, 1.0]", "origin: [2.0, 3.0"),
            "the map YAML does not parse",
        ),
        (
            testmap_yaml("resolution: 0.1\n", ""),
            "the map YAML lacks `resolution`",
        ),
        (
            testmap_yaml("origin: [2.0, 3.0, 1.0]\n", ""),
            "the map YAML lacks `origin`",
        ),
        (
            testmap_yaml("occupied_thresh: 0.65\n", ""),
            "the map YAML lacks `occupied_thresh`",
        ),
        (
            testmap_yaml("free_thresh: 0.196\n", ""),
            "the map YAML lacks `free_thresh`",
        ),
        (
            testmap_yaml("negate: 0\n", ""),
            "the map YAML lacks `negate`",
        ),
        (
            testmap_yaml("[2.0, 3.0, 1.0]", "[2.0, 3.0]"),
            "`origin` must be three numbers",
        ),
        (
            testmap_yaml("[2.0, 3.0, 1.0]", "[2.0, 3.0, 1.0, 4.0]"),
            "`origin` must be three numbers",
        ),
        (
            testmap_yaml("[2.0, 3.0, 1.0]", "[a, b, c]"),
            "`origin` must be three numbers",
        ),
        (
            testmap_yaml("resolution: 0.1", "resolution: 0"),
            "`resolution` must be",
        ),
        (
            testmap_yaml("resolution: 0.1", "resolution: -0.05"),
            "`resolution` must be",
        ),
        (
            testmap_yaml("resolution: 0.1", "resolution: .nan"),
            "`resolution` must be",
        ),
        (
            testmap_yaml("resolution: 0.1", "resolution: .inf"),
            "`resolution` must be",
        ),
        (
            testmap_yaml("occupied_thresh: 0.65", "occupied_thresh: 1.2"),
            "`occupied_thresh` must be a number from 0 to 1",
        ),
        (
            testmap_yaml("free_thresh: 0.196", "free_thresh: -0.1"),
            "`free_thresh` must be a number from 0 to 1",
        ),
        (
            testmap_yaml("free_thresh: 0.196", "free_thresh: 0.7"),
            "`free_thresh` (0.7) must be below `occupied_thresh` (0.65)",
        ),
        (
            testmap_yaml("mode: \"trinary\"", "mode: fancy"),
            "unknown `mode` \"fancy\"",
        ),
    ];
    for (yaml, start) in &cases {
        assert_invalid(&api.post_bundle(yaml, &png).await, start);
        // The same fault in the JSON form.
        assert_invalid(
            &api.post_json("/maps", &bundle_json(yaml, &png)).await,
            start,
        );
    }
    assert_eq!(
        api.state.store.usage().0,
        0,
        "a refused upload stores nothing"
    );
}

#[tokio::test]
async fn every_image_fault_is_refused_before_anything_is_stored() {
    let small = ServeConfig {
        max_map_cells: 99,
        ..ServeConfig::default()
    };
    let api = Api::new(small);
    let yaml = robot_text("testmap.yaml");
    // Not an image, an unknown format, a truncated one, an empty one.
    assert_invalid(
        &api.post_bundle(&yaml, b"hello").await,
        "the image is not a PGM, PNG or BMP file (it starts with bytes [0x68, 0x65, 0x6c, 0x6c])",
    );
    assert_invalid(
        &api.post_bundle(&yaml, b"GIF89a\x01\x00\x01\x00").await,
        "the image is not a PGM, PNG or BMP",
    );
    let png = robot_file("testmap.png");
    assert_invalid(
        &api.post_bundle(&yaml, &png[..png.len() / 2]).await,
        "the image does not decode",
    );
    assert_invalid(
        &api.post_bundle(&yaml, b"P5\n0 0\n255\n").await,
        "the image is empty (0 x 0 pixels)",
    );
    // 10 x 10 = 100 cells over a limit of 99: from the header, whatever follows it.
    let too_large = api
        .post_bundle(&yaml, &png)
        .await
        .error(413, "map_too_large");
    assert!(
        too_large["message"]
            .as_str()
            .unwrap()
            .contains("10 x 10 = 100 cells"),
        "{too_large}"
    );
    let header_only = api.post_bundle(&yaml, b"P5\n100000 100000\n255\n").await;
    header_only.error(413, "map_too_large");
    // A bad base64 image.
    let mut body = bundle_json(&yaml, &png);
    body["image_base64"] = json!("not*base64");
    assert_invalid(
        &api.post_json("/maps", &body).await,
        "`image_base64` is not base64",
    );
    assert_eq!(api.state.store.usage().0, 0);
}

#[tokio::test]
async fn a_multipart_upload_needs_its_two_parts_and_no_others() {
    let api = Api::default_config();
    let yaml = robot_text("testmap.yaml");
    let png = robot_file("testmap.png");
    let send = |parts: Vec<(&'static str, Option<&'static str>, Vec<u8>)>| {
        let api = api.clone();
        async move {
            let borrowed: Vec<_> = parts
                .iter()
                .map(|(n, f, b)| (*n, *f, b.as_slice()))
                .collect();
            let (content_type, body) = multipart(&borrowed);
            api.post("/maps", Some(&content_type), body).await
        }
    };
    let needs = "a multipart Nav2 bundle needs the parts `yaml`";
    assert_invalid(
        &send(vec![("yaml", None, yaml.clone().into_bytes())]).await,
        needs,
    );
    assert_invalid(
        &send(vec![("image", Some("m.png"), png.clone())]).await,
        needs,
    );
    assert_invalid(&send(vec![]).await, needs);
    let twice = vec![
        ("yaml", None, yaml.clone().into_bytes()),
        ("yaml", None, yaml.clone().into_bytes()),
        ("image", None, png.clone()),
    ];
    assert_invalid(
        &send(twice).await,
        "the multipart part `yaml` is given twice",
    );
    let extra = vec![
        ("yaml", None, yaml.clone().into_bytes()),
        ("image", None, png.clone()),
        ("picture", None, png.clone()),
    ];
    assert_invalid(&send(extra).await, "unexpected multipart part \"picture\"");
    let not_text = vec![
        ("yaml", None, vec![0xff, 0xfe]),
        ("image", None, png.clone()),
    ];
    assert_invalid(
        &send(not_text).await,
        "the multipart part `yaml` is not UTF-8",
    );
    // Not multipart at all behind the header: a malformed request.
    api.post("/maps", Some("multipart/form-data; boundary=x"), "garbage")
        .await
        .error(400, "invalid_request");
    api.post("/maps", Some("multipart/form-data"), "garbage")
        .await
        .error(400, "invalid_request");
    // A name part is kept.
    let named = vec![
        ("yaml", None, yaml.clone().into_bytes()),
        ("image", None, png.clone()),
        ("name", None, b"lab".to_vec()),
    ];
    let info = send(named).await.ok(201);
    assert_eq!(info["name"], "lab");
    assert_eq!(api.state.store.usage().0, 1);
}

#[tokio::test]
async fn occupancy_grid_faults_name_the_value_at_fault() {
    let api = Api::default_config();
    let grid = |width: u64, height: u64, data: serde_json::Value| {
        json!({
            "info": {"width": width, "height": height, "resolution": 0.05,
                "origin": {"position": {"x": 0.0, "y": 0.0}, "orientation": {"w": 1.0}}},
            "data": data
        })
    };
    assert_invalid(
        &api.post_json("/maps", &grid(2, 2, json!([0, 0, 0]))).await,
        "`data` has 3 values; `info.width` × `info.height` is 2 × 2 = 4",
    );
    let bad = api
        .post_json("/maps", &grid(2, 2, json!([0, 0, 0, 101])))
        .await;
    let body = bad.error(422, "invalid_map");
    // data[3] is the right cell of the bottom ROS row: cell (1, 0) from the top-left.
    assert_eq!(
        (body["row"].clone(), body["column"].clone()),
        (json!(0), json!(1))
    );
    assert!(
        body["message"]
            .as_str()
            .unwrap()
            .contains("`data[3]` is 101"),
        "{body}"
    );
    assert_invalid(
        &api.post_json("/maps", &grid(2, 2, json!([-2, 0, 0, 0])))
            .await,
        "row 1, column 0: `data[0]` is -2",
    );
    assert_invalid(
        &api.post_json("/maps", &grid(0, 2, json!([]))).await,
        "`info.width` and `info.height` must be above 0",
    );
    let mut zero_resolution = grid(1, 1, json!([0]));
    zero_resolution["info"]["resolution"] = json!(0.0);
    assert_invalid(
        &api.post_json("/maps", &zero_resolution).await,
        "`info.resolution` must be",
    );
    let mut threshold = grid(1, 1, json!([0]));
    threshold["lethal_threshold"] = json!(101);
    assert_invalid(
        &api.post_json("/maps", &threshold).await,
        "`lethal_threshold` must be from 1 to 100",
    );
    let huge = api
        .post_json("/maps", &grid(100_000, 100_000, json!([])))
        .await;
    huge.error(413, "map_too_large");
    // A missing or mistyped field is a malformed request, as for every JSON body.
    let mut no_info = grid(1, 1, json!([0]));
    no_info.as_object_mut().unwrap().remove("info");
    api.post_json("/maps", &no_info)
        .await
        .error(400, "invalid_request");
    api.post_json("/maps", &grid(1, 1, json!(["x"])))
        .await
        .error(400, "invalid_request");
    assert_eq!(api.state.store.usage().0, 0);
}

#[tokio::test]
async fn json_bodies_are_told_apart_by_their_keys_and_other_media_refused() {
    let api = Api::default_config();
    let mixed = json!({"rows": ["..."], "yaml": "resolution: 1", "image_base64": ""});
    let error = api
        .post_json("/maps", &mixed)
        .await
        .error(400, "invalid_request");
    assert!(
        error["message"]
            .as_str()
            .unwrap()
            .contains("mixes the keys of a grid (`rows` or `cells`) and a Nav2 bundle"),
        "{error}"
    );
    let mixed = json!({"cells": [[0]], "info": {}, "data": []});
    api.post_json("/maps", &mixed)
        .await
        .error(400, "invalid_request");
    let none = api.post_json("/maps", &json!({"name": "nothing"})).await;
    let error = none.error(400, "invalid_request");
    assert!(
        error["message"]
            .as_str()
            .unwrap()
            .starts_with("the JSON body is not a map"),
        "{error}"
    );
    api.post_json("/maps", &json!([1, 2]))
        .await
        .error(400, "invalid_request");
    for content_type in [
        "image/png",
        "application/x-yaml",
        "image/x-portable-graymap",
    ] {
        let reply = api
            .post("/maps", Some(content_type), robot_file("testmap.png"))
            .await;
        let error = reply.error(415, "unsupported_media_type");
        assert!(
            error["message"]
                .as_str()
                .unwrap()
                .contains("multipart/form-data"),
            "{error}"
        );
    }
    assert_eq!(api.state.store.usage().0, 0);
}
