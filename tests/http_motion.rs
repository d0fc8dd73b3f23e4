//! Timed itineraries over HTTP (issue 11): `motion` and `speed_mask` on `POST /plan`.
//!
//! Every duration is checked against its closed form, worked out by hand in the test: a
//! straight piece of length L at top speed v takes L / v without an acceleration limit,
//! L / v + v / a with one when it reaches v (a trapezoid), 2·√(L / a) when it does not (a
//! triangle); a turn in place by θ takes θ / ω. A speed mask at 50 % doubles the time spent in
//! its cells. Then every error: 400 for bad limits, 404 for an unknown mask, 422 for a mask that
//! does not lie on the map.
//!
//! Run: `cargo test --test http_motion`.

mod common;

use common::*;
use serde_json::{json, Value};
use std::f64::consts::PI;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// Asserts `body`'s itinerary: the points `(x, y, t)` and the duration (the last `t`).
fn assert_itinerary(body: &Value, expected: &[(f64, f64, f64)]) {
    let itinerary = body["itinerary"].as_array().expect("an itinerary");
    let got: Vec<(f64, f64, f64)> = itinerary
        .iter()
        .map(|p| {
            let n = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("{k} in {p}"));
            (n("x"), n("y"), n("t"))
        })
        .collect();
    let same = got.len() == expected.len()
        && got
            .iter()
            .zip(expected)
            .all(|(g, e)| close(g.0, e.0) && close(g.1, e.1) && close(g.2, e.2));
    assert!(same, "itinerary {got:?}, expected {expected:?}");
    let duration = body["stats"]["duration_s"].as_f64().expect("duration_s");
    assert!(close(duration, expected.last().unwrap().2), "{duration}");
}

/// An open OccupancyGrid of `width` × 5 cells at 0.1 m a cell, `value` in every cell of the
/// columns `zone` (all rows, so the row order of ROS data does not matter), `origin_x` m.
fn occupancy_grid(width: usize, zone: std::ops::Range<usize>, value: i64, origin_x: f64) -> Value {
    let data: Vec<i64> = (0..5 * width)
        .map(|i| {
            if zone.contains(&(i % width)) {
                value
            } else {
                0
            }
        })
        .collect();
    json!({"info": {"width": width, "height": 5, "resolution": 0.1,
        "origin": {"position": {"x": origin_x, "y": 0.0, "z": 0.0},
                   "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}},
        "data": data})
}

async fn upload_json(api: &Api, map: &Value) -> String {
    let reply = api.post_json("/maps", map).await;
    assert!(
        reply.status.is_success(),
        "upload: {} {}",
        reply.status,
        reply.text()
    );
    reply.json()["id"].as_str().expect("id").to_string()
}

/// The open 30 × 5 map and a mask of value 50 in its columns 10..20, both uploaded.
async fn open_map_and_mask(api: &Api) -> (String, String) {
    let map = upload_json(api, &occupancy_grid(30, 0..0, 0, 0.0)).await;
    let mask = upload_json(api, &occupancy_grid(30, 10..20, 50, 0.0)).await;
    (map, mask)
}

/// Along row 2 of the open map, from column 0 to column 29.
fn across(map: &str, motion: Value) -> Value {
    json!({"map_id": map, "start": point((0, 2)), "goal": point((29, 2)), "motion": motion})
}

#[tokio::test]
async fn a_straight_piece_takes_its_closed_form_time() {
    let api = Api::default_config();
    let (map, _) = open_map_and_mask(&api).await;
    let plain = api
        .plan(&json!({"map_id": map, "start": point((0, 2)), "goal": point((29, 2))}))
        .await
        .ok(200);
    assert!(plain.get("itinerary").is_none() && plain["stats"].get("duration_s").is_none());
    // 29 cells at 2 cells/s.
    let body = api
        .plan(&across(&map, json!({"max_speed": 2.0})))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 14.5)]);
    assert!(
        body["itinerary"][0].get("t_depart").is_none(),
        "no yaw rate"
    );
    // A trapezoid: L / v + v / a.
    let body = api
        .plan(&across(
            &map,
            json!({"max_speed": 2.0, "max_acceleration": 1.0}),
        ))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 16.5)]);
    // A triangle: the robot never reaches 10 cells/s within 29 cells.
    let body = api
        .plan(&across(
            &map,
            json!({"max_speed": 10.0, "max_acceleration": 1.0}),
        ))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 2.0 * 29f64.sqrt())]);
    // In metres: 2.9 m at 0.2 m/s, cell centres at 0.05 + 0.1·column and, row 2 of 5 from
    // the top, y = 0.25 m.
    let world = json!({"map_id": map, "frame": "world", "start": {"x": 0.05, "y": 0.25},
        "goal": {"x": 2.95, "y": 0.25}, "motion": {"max_speed": 0.2, "max_acceleration": 0.1}});
    let body = api.plan(&world).await.ok(200);
    assert_itinerary(&body, &[(0.05, 0.25, 0.0), (2.95, 0.25, 14.5 + 2.0)]);
}

#[tokio::test]
async fn an_l_shaped_path_adds_its_turn() {
    let api = Api::default_config();
    // A corridor along the top row and down the last column: the only path turns once.
    let mut rows = vec![".".repeat(30)];
    rows.extend((0..4).map(|_| format!("{}.", "@".repeat(29))));
    let map = api.upload(&rows).await;
    let request = |motion: Value| json!({"map_id": map, "start": point((0, 0)), "goal": point((29, 4)), "motion": motion});
    let body = api.plan(&request(json!({"max_speed": 1.0}))).await.ok(200);
    assert_itinerary(
        &body,
        &[(0.0, 0.0, 0.0), (29.0, 0.0, 29.0), (29.0, 4.0, 33.0)],
    );
    let body = api
        .plan(&request(json!({"max_speed": 1.0, "max_yaw_rate": 0.5})))
        .await
        .ok(200);
    assert_itinerary(
        &body,
        &[(0.0, 0.0, 0.0), (29.0, 0.0, 29.0), (29.0, 4.0, 33.0 + PI)],
    );
    let departs: Vec<f64> = body["itinerary"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["t_depart"].as_f64().unwrap())
        .collect();
    assert!(close(departs[0], 0.0) && close(departs[1], 29.0 + PI) && close(departs[2], 33.0 + PI));
    // Both limits: 29 + 1/0.5 and 4 + 1/0.5, and the quarter turn.
    let body = api
        .plan(&request(
            json!({"max_speed": 1.0, "max_acceleration": 0.5, "max_yaw_rate": 0.5}),
        ))
        .await
        .ok(200);
    assert_itinerary(
        &body,
        &[(0.0, 0.0, 0.0), (29.0, 0.0, 31.0), (29.0, 4.0, 37.0 + PI)],
    );
}

#[tokio::test]
async fn a_mask_at_half_speed_doubles_the_time_spent_in_it() {
    let api = Api::default_config();
    let (map, mask) = open_map_and_mask(&api).await;
    let masked = |motion: Value, filter: Value| {
        let mut filter = filter;
        filter["map_id"] = json!(mask);
        with(&across(&map, motion), "speed_mask", filter)
    };
    let percent = json!({"type": "percent"});
    // Columns 10..19 are 10 cells (x from 9.5 to 19.5) of the 29: 19 / 2 + 10 / 1.
    let body = api
        .plan(&masked(json!({"max_speed": 2.0}), percent.clone()))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 9.5 + 10.0)]);
    // Nav2's bringup filter info reads 50 as 100 − 50 %: the same.
    let bringup = json!({"type": "percent", "base": 100.0, "multiplier": -1.0});
    let body = api
        .plan(&masked(json!({"max_speed": 2.0}), bringup))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 19.5)]);
    // Absolute: 50 · 0.01 = 0.5 cells/s in the zone; 1000 cells/s is capped at max_speed.
    let absolute = json!({"type": "absolute", "multiplier": 0.01});
    let body = api
        .plan(&masked(json!({"max_speed": 2.0}), absolute))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 9.5 + 20.0)]);
    let fast = json!({"type": "absolute", "multiplier": 20.0});
    let body = api
        .plan(&masked(json!({"max_speed": 2.0}), fast))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 14.5)]);
    // With a = 1: up to 2 and down to 1 before the zone (2 s + 1 s, 3.5 cells, then 6 cells
    // in 3 s), 10 s through it, up to 2 and down to 0 after it (1 s + 2 s and 3 s): 22 s.
    let body = api
        .plan(&masked(
            json!({"max_speed": 2.0, "max_acceleration": 1.0}),
            percent,
        ))
        .await
        .ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 22.0)]);
}

#[tokio::test]
async fn unknown_mask_cells_keep_the_limit_and_free_ones_lift_it() {
    let api = Api::default_config();
    let map = upload_json(&api, &occupancy_grid(30, 0..0, 0, 0.0)).await;
    // 50 in columns 10..15, unknown in 15..20: Nav2 keeps the 50 % through the unknown cells.
    let mut grid = occupancy_grid(30, 10..20, 50, 0.0);
    for (i, v) in grid["data"].as_array_mut().unwrap().iter_mut().enumerate() {
        if (15..20).contains(&(i % 30)) {
            *v = json!(-1);
        }
    }
    let mask = upload_json(&api, &grid).await;
    let body = with(
        &across(&map, json!({"max_speed": 2.0})),
        "speed_mask",
        json!({"map_id": mask, "type": "percent"}),
    );
    let body = api.plan(&body).await.ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 19.5)]);
    // Unknown first (columns 10..15), then 50: no limit in force yet, so only 5 cells are slow.
    let mut grid = occupancy_grid(30, 10..20, 50, 0.0);
    for (i, v) in grid["data"].as_array_mut().unwrap().iter_mut().enumerate() {
        if (10..15).contains(&(i % 30)) {
            *v = json!(-1);
        }
    }
    let mask = upload_json(&api, &grid).await;
    let body = with(
        &across(&map, json!({"max_speed": 2.0})),
        "speed_mask",
        json!({"map_id": mask, "type": "percent"}),
    );
    let body = api.plan(&body).await.ok(200);
    assert_itinerary(&body, &[(0.0, 2.0, 0.0), (29.0, 2.0, 24.0 / 2.0 + 5.0)]);
}

#[tokio::test]
async fn routes_are_timed_through_their_via_points() {
    let api = Api::default_config();
    let (map, _) = open_map_and_mask(&api).await;
    // Out to column 10 and back to 5: the robot turns round (π) at the via point.
    let body = json!({"map_id": map, "start": point((0, 2)), "via": [point((10, 2))],
        "goal": point((5, 2)), "motion": {"max_speed": 2.0, "max_yaw_rate": 1.0}});
    let body = api.plan(&body).await.ok(200);
    assert_itinerary(
        &body,
        &[
            (0.0, 2.0, 0.0),
            (10.0, 2.0, 5.0),
            (5.0, 2.0, 5.0 + PI + 2.5),
        ],
    );
    // A via point on the straight line is still reached, from rest to rest: 2 × (10/2 + 2/1).
    let body = json!({"map_id": map, "start": point((0, 2)), "via": [point((10, 2))],
        "goal": point((20, 2)), "motion": {"max_speed": 2.0, "max_acceleration": 1.0}});
    let body = api.plan(&body).await.ok(200);
    assert_itinerary(
        &body,
        &[(0.0, 2.0, 0.0), (10.0, 2.0, 7.0), (20.0, 2.0, 14.0)],
    );
}

#[tokio::test]
async fn bad_motion_settings_are_refused_with_their_names() {
    let api = Api::default_config();
    let (map, mask) = open_map_and_mask(&api).await;
    let base = json!({"map_id": map, "start": point((0, 2)), "goal": point((29, 2))});
    let motion = |m: Value| with(&base, "motion", m);
    let masked = |filter: Value| with(&motion(json!({"max_speed": 1.0})), "speed_mask", filter);
    for (body, words) in [
        (motion(json!({"max_speed": 0})), "motion.max_speed"),
        (motion(json!({"max_speed": -1.5})), "motion.max_speed"),
        (motion(json!({})), "max_speed"),
        (motion(json!({"max_speed": "fast"})), "invalid type"),
        (motion(json!(2.0)), "invalid type"),
        (
            motion(json!({"max_speed": 1, "max_sped": 2})),
            "unknown field",
        ),
        (
            motion(json!({"max_speed": 1, "max_acceleration": 0})),
            "motion.max_acceleration",
        ),
        (
            motion(json!({"max_speed": 1, "max_acceleration": -2})),
            "motion.max_acceleration",
        ),
        (
            motion(json!({"max_speed": 1, "max_yaw_rate": 0.0})),
            "motion.max_yaw_rate",
        ),
        // Finite, but 29 cells over it is not.
        (motion(json!({"max_speed": 1e-308})), "overflow"),
        (
            with(
                &base,
                "speed_mask",
                json!({"map_id": mask, "type": "percent"}),
            ),
            "speed_mask needs motion",
        ),
        (
            masked(json!({"map_id": mask, "type": "relative"})),
            "speed_mask.type",
        ),
        (masked(json!({"map_id": mask})), "type"),
        (masked(json!({"type": "percent"})), "map_id"),
        (masked(json!(mask)), "invalid type"),
        (
            masked(json!({"map_id": mask, "type": "percent", "base": "x"})),
            "invalid type",
        ),
        (
            masked(json!({"map_id": mask, "type": "percent", "scale": 2})),
            "unknown field",
        ),
    ] {
        let e = api.plan(&body).await.error(400, "invalid_request");
        let message = e["message"].as_str().unwrap();
        assert!(message.contains(words), "{body}: {message}");
    }
    // JSON has no infinity or NaN: a number too large for f64, or a bare word, is refused as
    // malformed JSON before the limits are looked at.
    for raw in ["1e999", "NaN", "Infinity"] {
        let motion = format!("{{\"motion\": {{\"max_speed\": {raw}}}, ");
        let body = base.to_string().replacen('{', &motion, 1);
        let e = api
            .post("/plan", Some("application/json"), body)
            .await
            .error(400, "invalid_request");
        let message = e["message"].as_str().unwrap();
        assert!(message.contains("invalid JSON"), "{raw}: {message}");
    }
    let e = api
        .plan(&masked(
            json!({"map_id": "no-such-mask", "type": "percent"}),
        ))
        .await
        .error(404, "map_not_found");
    assert!(e["message"].as_str().unwrap().contains("no-such-mask"));
    // Another size; the same size 1 m away; the same cells without a frame.
    let small = upload_json(&api, &occupancy_grid(10, 0..5, 50, 0.0)).await;
    let moved = upload_json(&api, &occupancy_grid(30, 10..20, 50, 1.0)).await;
    let frameless = api.upload(&vec![".".repeat(30); 5]).await;
    for (id, words) in [
        (small, "the speed mask is 10 x 5 cells, the map 30 x 5"),
        (moved, "the speed mask's frame"),
        (frameless, "the speed mask's frame"),
    ] {
        let e = api
            .plan(&masked(json!({"map_id": id, "type": "percent"})))
            .await
            .error(422, "mask_mismatch");
        let message = e["message"].as_str().unwrap();
        assert!(message.contains(words), "{message}");
    }
}
