//! `POST /table` with `motion` (issue 11): `durations`, each entry's timed itinerary's
//! `duration_s`, against `/plan`'s `stats.duration_s` for the same pair and options — in the
//! cell and the world frame, with and without a speed mask, for each method (whose path is the
//! one `/plan` finds with `algorithm` `jps` or `dijkstra`) — and the motion errors, which are
//! `/plan`'s.
//!
//! Run: `cargo test --test http_table_motion`.

mod common;

use common::*;
use serde_json::{json, Value};

const SOURCES: [(i64, i64); 4] = [(0, 0), (7, 3), (19, 8), (6, 2)];
const DESTINATIONS: [(i64, i64); 5] = [(0, 9), (12, 4), (19, 0), (15, 9), (0, 0)];

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(1.0)
}
const RESOLUTION: f64 = 0.1;

/// The centre of cell `(x, y)` in metres (origin 0, no yaw, 10 rows).
fn world((x, y): (i64, i64)) -> Value {
    json!({"x": RESOLUTION * (x as f64 + 0.5), "y": RESOLUTION * (9.5 - y as f64)})
}

fn located(cell: (i64, i64), frame: &str) -> Value {
    match frame {
        "world" => world(cell),
        _ => point(cell),
    }
}

async fn upload(api: &Api, body: &Value) -> String {
    let reply = api.post_json("/maps", body).await;
    reply.ok(201)["id"].as_str().expect("id").to_string()
}

/// The warehouse at 0.1 m a cell, and a speed mask of value 50 on its columns 3..12 (every row).
async fn map_and_mask(api: &Api) -> (String, String) {
    let map = json!({"rows": walled_warehouse_rows(), "resolution": RESOLUTION, "origin": [0.0, 0.0, 0.0]});
    let data: Vec<i64> = (0..200)
        .map(|i| if (3..12).contains(&(i % 20)) { 50 } else { 0 })
        .collect();
    let mask = json!({"info": {"width": 20, "height": 10, "resolution": RESOLUTION,
        "origin": {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                   "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}},
        "data": data});
    (upload(api, &map).await, upload(api, &mask).await)
}

/// `/plan`'s `stats.duration_s` from `s` to `d`, or `None` when it answers 422.
async fn planned(api: &Api, base: &Value, s: (i64, i64), d: (i64, i64)) -> Option<f64> {
    let frame = base["frame"].as_str().unwrap_or("cell");
    let mut body = base.clone();
    body["start"] = located(s, frame);
    body["goal"] = located(d, frame);
    let reply = api.plan(&body).await;
    if reply.status.as_u16() == 422 {
        return None;
    }
    let plan = reply.ok(200);
    Some(plan["stats"]["duration_s"].as_f64().expect("duration_s"))
}

#[tokio::test]
async fn a_duration_is_what_plan_answers_for_the_same_pair() {
    let api = Api::default_config();
    let (map, mask) = map_and_mask(&api).await;
    let cell_motion = json!({"max_speed": 2.0, "max_acceleration": 1.0, "max_yaw_rate": 1.5});
    let world_motion = json!({"max_speed": 0.2, "max_acceleration": 0.1, "max_yaw_rate": 1.5});
    let speed_mask = json!({"map_id": mask, "type": "percent"});
    let inflation = json!({"inflation_radius": 0.3, "cost_scaling_factor": 3.0});
    // (frame, motion, speed mask, method, inflation)
    let cases = [
        ("cell", &cell_motion, None, "jps", None),
        ("cell", &cell_motion, None, "dijkstra", None),
        ("cell", &cell_motion, Some(&speed_mask), "jps", None),
        ("cell", &cell_motion, Some(&speed_mask), "dijkstra", None),
        ("world", &world_motion, None, "jps", None),
        ("world", &world_motion, Some(&speed_mask), "dijkstra", None),
        ("world", &world_motion, Some(&speed_mask), "auto", None),
        ("cell", &cell_motion, None, "dijkstra", Some(&inflation)),
    ];
    let mut compared = 0;
    for (frame, motion, speed_mask, method, inflation) in cases {
        let case = format!("{frame} {motion} {speed_mask:?} {method} {inflation:?}");
        let mut options = json!({"method": method, "motion": motion});
        let mut plan = json!({"map_id": map, "frame": frame, "motion": motion});
        if let Some(mask) = speed_mask {
            options["speed_mask"] = mask.clone();
            plan["speed_mask"] = mask.clone();
        }
        if let Some(inflation) = inflation {
            options["inflation"] = inflation.clone();
            plan["inflation"] = inflation.clone();
        }
        let side =
            |cells: &[(i64, i64)]| -> Value { cells.iter().map(|&c| located(c, frame)).collect() };
        let body = json!({"map_id": map, "frame": frame, "sources": side(&SOURCES),
            "destinations": side(&DESTINATIONS), "options": options});
        let table = api.post_json("/table", &body).await.ok(200);
        // The method says whose path each entry has.
        plan["algorithm"] = match table["method"].as_str() {
            Some("jps_per_pair") => json!("jps"),
            Some("dijkstra_per_source") => json!("dijkstra"),
            other => panic!("{case}: method {other:?}"),
        };
        for (i, &s) in SOURCES.iter().enumerate() {
            for (j, &d) in DESTINATIONS.iter().enumerate() {
                let duration = &table["durations"][i][j];
                match planned(&api, &plan, s, d).await {
                    None => {
                        assert!(duration.is_null(), "{case} {s:?} -> {d:?}: {duration}");
                        assert!(table["costs"][i][j].is_null(), "{case} {s:?} -> {d:?}");
                    }
                    Some(expected) => {
                        assert_eq!(
                            duration.as_f64(),
                            Some(expected),
                            "{case} {s:?} -> {d:?}: the table's duration against /plan's"
                        );
                        compared += 1;
                    }
                }
            }
        }
    }
    // (6, 2) and (15, 9) are wall cells: their row and column are null; the other pairs are
    // reachable.
    assert_eq!(compared, 8 * 3 * 4, "pairs compared");
}

#[tokio::test]
async fn the_mask_slows_the_trips_through_it_and_a_trip_to_itself_takes_no_time() {
    let api = Api::default_config();
    let (map, mask) = map_and_mask(&api).await;
    let body = |speed_mask: Option<Value>| {
        let mut options = json!({"motion": {"max_speed": 1.0}});
        if let Some(mask) = speed_mask {
            options["speed_mask"] = mask;
        }
        json!({"map_id": map, "sources": [point((0, 0)), point((15, 0))],
            "destinations": [point((0, 0)), point((19, 0))], "options": options})
    };
    let plain = api.post_json("/table", &body(None)).await.ok(200);
    // Without acceleration or turns a trip takes its length at 1 cell/s.
    assert_eq!(plain["durations"], plain["lengths"]);
    assert_eq!(plain["durations"][0][0], 0.0);
    let masked = api
        .post_json(
            "/table",
            &body(Some(json!({"map_id": mask, "type": "percent"}))),
        )
        .await
        .ok(200);
    // Along row 0, columns 3..12 (x from 2.5 to 11.5, 9 cells) at half speed: 9 s more.
    let duration = |i: usize, j: usize| masked["durations"][i][j].as_f64().unwrap();
    assert!(close(duration(0, 1), 19.0 + 9.0), "{masked}");
    // From (15, 0) to (19, 0) the mask is never entered.
    assert!(close(duration(1, 1), 4.0), "{masked}");
    assert_eq!(masked["costs"], plain["costs"]);
}

#[tokio::test]
async fn without_motion_there_are_no_durations_and_with_it_dijkstra_runs_from_the_sources() {
    let api = Api::default_config();
    let (map, _) = map_and_mask(&api).await;
    let sources: Vec<Value> = SOURCES.iter().map(|&c| point(c)).collect();
    let mut body = json!({"map_id": map, "sources": sources, "destinations": [point((12, 4))],
        "options": {"method": "dijkstra"}});
    let table = api.post_json("/table", &body).await.ok(200);
    assert!(table.get("durations").is_none(), "{table}");
    assert_eq!(table["method"], "dijkstra_per_destination");
    body["options"]["motion"] = json!({"max_speed": 1.0});
    let timed = api.post_json("/table", &body).await.ok(200);
    assert_eq!(timed["method"], "dijkstra_per_source");
    assert_eq!(timed["costs"], table["costs"]);
    assert_eq!(timed["durations"][3][0], Value::Null, "the blocked source");
}

#[tokio::test]
async fn motion_errors_are_plans() {
    let api = Api::default_config();
    let (map, mask) = map_and_mask(&api).await;
    let plain = api.upload(&walled_warehouse_rows()).await;
    let table = |map: &str, frame: &str, options: Value| {
        json!({"map_id": map, "frame": frame, "sources": [located((0, 0), frame)],
            "options": options})
    };
    let bad = [
        (
            table(&map, "cell", json!({"motion": {"max_speed": 0}})),
            400,
            "invalid_request",
            "motion.max_speed must be a finite number above 0",
        ),
        (
            table(
                &map,
                "cell",
                json!({"motion": {"max_speed": 1, "max_yaw_rate": -1}}),
            ),
            400,
            "invalid_request",
            "motion.max_yaw_rate",
        ),
        (
            table(
                &map,
                "cell",
                json!({"speed_mask": {"map_id": mask, "type": "percent"}}),
            ),
            400,
            "invalid_request",
            "speed_mask needs motion",
        ),
        (
            table(
                &map,
                "cell",
                json!({"motion": {"max_speed": 1}, "speed_mask": {"map_id": mask, "type": "fast"}}),
            ),
            400,
            "invalid_request",
            "speed_mask.type",
        ),
        (
            table(
                &map,
                "cell",
                json!({"motion": {"max_speed": 1}, "speed_mask": {"map_id": "nope", "type": "percent"}}),
            ),
            404,
            "map_not_found",
            "nope",
        ),
        (
            table(
                &plain,
                "cell",
                json!({"motion": {"max_speed": 1}, "speed_mask": {"map_id": mask, "type": "percent"}}),
            ),
            422,
            "mask_mismatch",
            "speed mask",
        ),
        (
            table(
                &map,
                "cell",
                json!({"motion": {"max_speed": 1, "top_speed": 2}}),
            ),
            400,
            "invalid_request",
            "unknown field",
        ),
    ];
    for (body, status, code, words) in bad {
        let error = api.post_json("/table", &body).await.error(status, code);
        let message = error["message"].as_str().unwrap();
        assert!(message.contains(words), "{body}: {message}");
        // The same settings on /plan answer the same.
        let mut plan =
            json!({"map_id": body["map_id"], "start": point((0, 0)), "goal": point((1, 0))});
        for (k, v) in body["options"].as_object().unwrap() {
            plan[k] = v.clone();
        }
        let plan_error = api.plan(&plan).await.error(status, code);
        let plan_message = plan_error["message"].as_str().unwrap();
        match message.split_once(" at line ") {
            // Malformed JSON: the position is in another body.
            Some((what, _)) => assert!(plan_message.starts_with(what), "{plan_message}"),
            None => assert_eq!(plan_message, message, "{body}"),
        }
    }
}
