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

/// Nav2's testmap as an OccupancyGrid: `g_valid_image_content` (lower-left first) with the
/// pose ROS gives a yaw of 1.0.
fn testmap_occupancy_grid() -> serde_json::Value {
    json!({
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "map"},
        "info": {
            "map_load_time": {"sec": 0, "nanosec": 0},
            // A float32 in ROS, printed in full.
            "resolution": 0.10000000149011612,
            "width": 10, "height": 10,
            "origin": {
                "position": {"x": 2.0, "y": 3.0, "z": 0.0},
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.5f64.sin(), "w": 0.5f64.cos()}
            }
        },
        "data": NAV2_TESTMAP.iter().map(|&v| i64::from(v)).collect::<Vec<_>>(),
    })
}

#[tokio::test]
async fn the_test_map_has_one_id_in_every_form() {
    let api = Api::default_config();
    let yaml = robot_text("testmap.yaml");
    let info = api
        .post_bundle(&yaml, &robot_file("testmap.png"))
        .await
        .ok(201);
    assert_eq!(info["format"], "nav2");
    assert_eq!(
        (info["width"].clone(), info["height"].clone()),
        (json!(10), json!(10))
    );
    assert_eq!(info["free_cells"], 71);
    assert_eq!(info["blocked_cells"], 29);
    assert_eq!(info["unknown_cells"], 0);
    assert_eq!(
        info["frame"],
        json!({"resolution": 0.1, "origin": {"x": 2.0, "y": 3.0, "yaw": 1.0}})
    );
    let id = info["id"].clone();
    for image in ["testmap.pgm", "testmap.bmp"] {
        let again = api.post_bundle(&yaml, &robot_file(image)).await.ok(200);
        assert_eq!(again["id"], id, "{image}");
    }
    let json_form = bundle_json(&yaml, &robot_file("testmap.png"));
    assert_eq!(api.post_json("/maps", &json_form).await.ok(200)["id"], id);
    let ros = api
        .post_json("/maps", &testmap_occupancy_grid())
        .await
        .ok(200);
    assert_eq!(ros["id"], id, "the OccupancyGrid of the same map");
    assert_eq!(
        ros["format"], "nav2",
        "the map keeps the format it was first stored in"
    );
    // Its export, uploaded again.
    let exported_yaml = api
        .get(&format!("/maps/{}/yaml", id.as_str().unwrap()))
        .await;
    assert_eq!(
        exported_yaml.ok_text(200),
        format!(
            "image: {id}.pgm\nmode: trinary\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\n",
            id = id.as_str().unwrap()
        )
    );
    for format in ["pgm", "png"] {
        let image = api
            .get(&format!(
                "/maps/{}/image?format={format}",
                id.as_str().unwrap()
            ))
            .await;
        assert_eq!(image.status, 200);
        let back = api
            .post_bundle(&exported_yaml.text(), &image.body)
            .await
            .ok(200);
        assert_eq!(back["id"], id, "{format} export");
    }
}

#[tokio::test]
async fn an_occupancy_grid_reports_three_states_and_keeps_graded_values() {
    let api = Api::default_config();
    let grid = json!({
        "info": {"width": 3, "height": 2, "resolution": 0.05,
            "origin": {"position": {"x": -1.0, "y": 2.0}, "orientation": {"w": 1.0}}},
        "data": [0, 0, 100, -1, 0, 42],
        "name": "from ROS"
    });
    let info = api.post_json("/maps", &grid).await.ok(201);
    assert_eq!(info["format"], "occupancy_grid");
    assert_eq!(info["name"], "from ROS");
    assert_eq!(
        (info["free_cells"].clone(), info["blocked_cells"].clone()),
        (json!(4), json!(1))
    );
    assert_eq!(info["unknown_cells"], 1);
    // Lower-left first: the first row of `data` is the map's bottom row, drawn last.
    let id = info["id"].as_str().unwrap().to_string();
    let raw = api.get(&format!("/maps/{id}/image?mode=raw")).await;
    assert_eq!(raw.header("content-type"), Some("image/x-portable-graymap"));
    assert!(
        raw.body.ends_with(&[255, 0, 42, 0, 0, 100]),
        "{:?}",
        raw.body
    );
    let trinary = api.get(&format!("/maps/{id}/image")).await;
    assert!(trinary.body.ends_with(&[205, 254, 254, 254, 254, 0]));
    // A graded value makes the trinary export another map; the raw export is the same one.
    let yaml = api.get(&format!("/maps/{id}/yaml")).await.text();
    let other = api.post_bundle(&yaml, &trinary.body).await.ok(201);
    assert_ne!(other["id"], info["id"]);
    let raw_yaml = api.get(&format!("/maps/{id}/yaml?mode=raw")).await.text();
    assert!(raw_yaml.contains("mode: raw"), "{raw_yaml}");
    assert_eq!(
        api.post_bundle(&raw_yaml, &raw.body).await.ok(200)["id"],
        info["id"]
    );
    // A stricter lethal threshold is another map.
    let mut strict = grid.clone();
    strict["lethal_threshold"] = json!(40);
    let strict = api.post_json("/maps", &strict).await.ok(201);
    assert_eq!(strict["blocked_cells"], 2);
}

#[tokio::test]
async fn real_maps_upload_with_their_counts_and_export_to_the_same_id() {
    let api = Api::default_config();
    for (yaml, free, occupied, unknown) in [
        ("tb3_sandbox.yaml", 7903, 870, 138683),
        ("turtlebot3_world/map.yaml", 7939, 795, 138722),
        ("depot_speed.yaml", 123746 + 57947, 3735, 0),
    ] {
        let info = api.post_robot_map(yaml).await.ok(201);
        assert_eq!(
            (
                info["free_cells"].clone(),
                info["blocked_cells"].clone(),
                info["unknown_cells"].clone()
            ),
            (json!(free), json!(occupied), json!(unknown)),
            "{yaml}"
        );
        let id = info["id"].as_str().unwrap();
        let yaml_export = api
            .get(&format!("/maps/{id}/yaml?mode=raw&format=png"))
            .await
            .text();
        assert!(
            yaml_export.starts_with(&format!("image: {id}.png\n")),
            "{yaml_export}"
        );
        let image = api
            .get(&format!("/maps/{id}/image?mode=raw&format=png"))
            .await;
        assert_eq!(image.header("content-type"), Some("image/png"));
        assert_eq!(
            image.header("content-disposition"),
            Some(format!("attachment; filename=\"{id}.png\"").as_str())
        );
        assert_eq!(
            api.post_bundle(&yaml_export, &image.body).await.ok(200)["id"],
            id
        );
    }
}

#[tokio::test]
async fn exports_answer_for_a_map_without_a_frame_only_with_an_image() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    let image = api.get(&format!("/maps/{id}/image?format=png")).await;
    assert_eq!(image.status, 200);
    api.get(&format!("/maps/{id}/yaml"))
        .await
        .error(422, "no_frame");
    api.get("/maps/nope/yaml").await.error(404, "map_not_found");
    api.get(&format!("/maps/{id}/image?format=gif"))
        .await
        .error(400, "invalid_request");
    api.get(&format!("/maps/{id}/image?mode=scale"))
        .await
        .error(400, "invalid_request");
    api.get(&format!("/maps/{id}/image?colour=red"))
        .await
        .error(400, "invalid_request");
}

/// A fresh folder under the system temp dir, removed when dropped.
struct Folder(std::path::PathBuf);

impl Folder {
    fn new(tag: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("gridplan-robot-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        Self(path)
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[tokio::test]
async fn maps_dir_serves_bundles_under_their_yaml_stem_and_refuses_a_bad_one() {
    use gridplan::maps::load_dir;
    let folder = Folder::new("maps-dir");
    std::fs::write(folder.0.join("lab.yaml"), robot_text("testmap.yaml")).unwrap();
    std::fs::write(folder.0.join("testmap.png"), robot_file("testmap.png")).unwrap();
    std::fs::write(folder.0.join("grid.map"), map_text(&demo(), "\n")).unwrap();
    let api = Api::default_config();
    let limits = api.state.limits();
    let ids = load_dir(&api.state.store, &folder.0, &limits).unwrap();
    assert_eq!(ids, ["grid", "lab"]);
    let lab = api.get("/maps/lab").await.ok(200);
    assert_eq!(
        (lab["pinned"].clone(), lab["format"].clone()),
        (json!(true), json!("nav2"))
    );
    assert_eq!(lab["frame"]["origin"]["yaw"], 1.0);
    assert_eq!(api.get("/maps/grid").await.ok(200)["format"], "movingai");
    api.delete("/maps/lab").await.error(409, "map_pinned");

    // A bundle whose image is missing (Nav2's own invalid_image.yaml) fails the whole load.
    std::fs::write(
        folder.0.join("broken.yaml"),
        robot_text("invalid_image.yaml"),
    )
    .unwrap();
    let error = load_dir(&Api::default_config().state.store, &folder.0, &limits).unwrap_err();
    assert!(error.to_string().contains("invalid.png"), "{error}");
    std::fs::remove_file(folder.0.join("broken.yaml")).unwrap();
    // So does a bundle whose YAML is wrong, and two files for one id.
    std::fs::write(folder.0.join("bad.yaml"), "resolution: 0.1\n").unwrap();
    let error = load_dir(&Api::default_config().state.store, &folder.0, &limits).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("bad.yaml: the map YAML lacks `origin`"),
        "{error}"
    );
    std::fs::remove_file(folder.0.join("bad.yaml")).unwrap();
    std::fs::write(folder.0.join("lab.map"), map_text(&demo(), "\n")).unwrap();
    let error = load_dir(&Api::default_config().state.store, &folder.0, &limits).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("would both be served as map \"lab\""),
        "{error}"
    );
}

#[tokio::test]
async fn a_durable_robot_map_comes_back_after_a_restart_with_its_id() {
    use gridplan::maps::{reload, DataDir};
    let folder = Folder::new("durable");
    let before = Api::default_config();
    before
        .state
        .store
        .attach_data_dir(DataDir::new(folder.0.clone()));
    let sandbox = before.post_robot_map("tb3_sandbox.yaml").await.ok(201);
    let mut ros = testmap_occupancy_grid();
    ros["name"] = json!("from ROS");
    ros["data"][0] = json!(-1);
    ros["data"][1] = json!(37);
    let graded = before.post_json("/maps", &ros).await.ok(201);

    // A new process on the same folder.
    let after = Api::default_config();
    let limits = after.state.limits();
    let count = reload(&after.state.store, &DataDir::new(folder.0.clone()), &limits).unwrap();
    assert_eq!(count, 2);
    for info in [sandbox, graded] {
        let id = info["id"].as_str().unwrap();
        let mut back = after.get(&format!("/maps/{id}")).await.ok(200);
        let mut expected = info.clone();
        for key in ["memory_bytes", "jump_table_ms"] {
            back.as_object_mut().unwrap().remove(key);
            expected.as_object_mut().unwrap().remove(key);
        }
        assert_eq!(
            back, expected,
            "frame, unknown cells, format and name survive"
        );
    }
    let raw = after
        .get(&format!("/maps/{}/image?mode=raw", ros_id(&after).await))
        .await;
    // ROS's first row is the picture's bottom row: unknown and graded values kept.
    assert!(
        raw.body.ends_with(&[255, 37, 0, 0, 0, 0, 0, 0, 0, 0]),
        "{:?}",
        raw.body
    );
}

/// The id of the one OccupancyGrid map in the store.
async fn ros_id(api: &Api) -> String {
    let list = api.get("/maps").await.ok(200);
    list["maps"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["format"] == "occupancy_grid")
        .expect("an OccupancyGrid map")["id"]
        .as_str()
        .unwrap()
        .to_string()
}

/// The Moving AI text may carry the frame too (`resolution` and `origin` header lines): the same
/// cells and frame get the same id as the JSON form, and a half or bad frame is refused.
#[tokio::test]
async fn a_text_map_may_carry_a_frame_with_the_json_forms_id() {
    let api = Api::default_config();
    let text = "type octile\nheight 3\nwidth 5\nresolution 0.05\norigin 2.0 -3.5 1.0\nmap\n....@\n.@@..\n.....\n";
    let from_text = api.post_text("/maps", text).await.ok(201);
    assert_eq!(from_text["format"], "movingai");
    assert_eq!(
        from_text["frame"],
        json!({"resolution": 0.05, "origin": {"x": 2.0, "y": -3.5, "yaw": 1.0}})
    );
    let json_form = json!({"rows": ["....@", ".@@..", "....."], "resolution": 0.05, "origin": [2.0, -3.5, 1.0]});
    let from_json = api.post_json("/maps", &json_form).await.ok(200);
    assert_eq!(from_json["id"], from_text["id"]);
    // A plan in metres on it.
    let plan = api
        .plan(&json!({"map_id": from_text["id"], "frame": "world",
            "start": {"x": 2.0 + 0.025 * 1.0_f64.cos() - 0.125 * 1.0_f64.sin(),
                      "y": -3.5 + 0.025 * 1.0_f64.sin() + 0.125 * 1.0_f64.cos()},
            "goal": {"x": 2.0 + 0.225 * 1.0_f64.cos() - 0.025 * 1.0_f64.sin(),
                     "y": -3.5 + 0.225 * 1.0_f64.sin() + 0.025 * 1.0_f64.cos()}}))
        .await
        .ok(200);
    assert_eq!(plan["path"][0], json!({"x": 0, "y": 0}));
    assert_eq!(
        plan["path"].as_array().unwrap().last().unwrap(),
        &json!({"x": 4, "y": 2})
    );

    for (header, fault) in [
        ("resolution 0.05\n", "both `resolution` and `origin`"),
        ("origin 0 0 0\n", "both `resolution` and `origin`"),
        ("resolution 0\norigin 0 0 0\n", "`resolution` must be"),
        (
            "resolution 0.05\norigin 0 0\n",
            "`origin` takes three numbers",
        ),
        (
            "resolution 0.05\norigin 0 0 x\n",
            "`origin` must be a number",
        ),
        (
            "resolution 0.05\nresolution 0.1\norigin 0 0 0\n",
            "more than once",
        ),
    ] {
        let text = format!("type octile\nheight 1\nwidth 2\n{header}map\n..\n");
        let error = api.post_text("/maps", text).await.error(422, "invalid_map");
        let message = error["message"].as_str().unwrap();
        assert!(message.contains(fault), "{header:?}: {message}");
    }
}
