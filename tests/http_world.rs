//! Planning in metres over HTTP (issue 9, "One coordinate rule" and "Unknown space, tolerance,
//! footprint, via points"): world ↔ cell round trips with and without yaw, `path_world`
//! consistent with `path`, every new field of `POST /plan` and every error it adds.
//!
//! The expected metres come from the test's own formula for a ROS map frame (below), never from
//! `gridplan::grid::Frame`; paths are checked move by move against the map text.
//!
//! Run: `cargo test --test http_world`.

mod common;

use common::*;
use serde_json::{json, Value};

/// Metres per cell of the test maps.
const RES: f64 = 0.1;

/// A 20 × 12 map: a closed box (walls in columns 8–11, rows 2–5) around four free cells that
/// nothing outside can reach, and a wall along row 7 from column 2 to 7.
fn box_map() -> Vec<String> {
    rows(&[
        "....................",
        "....................",
        "........@@@@........",
        "........@..@........",
        "........@..@........",
        "........@@@@........",
        "....................",
        "..@@@@@@............",
        "....................",
        "....................",
        "....................",
        "....................",
    ])
}

/// The frame of a map: origin x, y, yaw; `RES` metres a cell; `height` rows.
#[derive(Clone, Copy)]
struct TestFrame {
    x: f64,
    y: f64,
    yaw: f64,
    height: i64,
}

impl TestFrame {
    /// The world point of continuous cell coordinates: ROS rows count from the bottom, the
    /// lower-left corner sits at the origin, the map turns by yaw about it.
    fn world(&self, cx: f64, cy: f64) -> (f64, f64) {
        let lx = (cx + 0.5) * RES;
        let ly = (self.height as f64 - cy - 0.5) * RES;
        let (s, c) = self.yaw.sin_cos();
        (self.x + c * lx - s * ly, self.y + s * lx + c * ly)
    }

    fn centre(&self, (x, y): (i64, i64)) -> (f64, f64) {
        self.world(x as f64, y as f64)
    }

    /// The world heading of a step `(dx, dy)` in cells (rows grow downwards).
    fn heading(&self, (dx, dy): (i64, i64)) -> f64 {
        (-dy as f64).atan2(dx as f64) + self.yaw
    }
}

async fn upload_framed(api: &Api, rows: &[String], frame: TestFrame) -> String {
    let body = json!({"rows": rows, "resolution": RES, "origin": [frame.x, frame.y, frame.yaw]});
    let reply = api.post_json("/maps", &body).await;
    assert!(reply.status.is_success(), "{}", reply.text());
    reply.json()["id"].as_str().expect("id").to_string()
}

fn world_point((x, y): (f64, f64)) -> Value {
    json!({"x": x, "y": y})
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// Checks `path_world` against `path` with the test's frame: each pose at its cell's centre,
/// heading to the next cell, the last keeping the heading before it.
fn check_path_world(body: &Value, frame: TestFrame) {
    let path = path_cells(&body["path"]);
    let poses = body["path_world"].as_array().expect("path_world");
    assert_eq!(poses.len(), path.len());
    for (i, (&cell, pose)) in path.iter().zip(poses).enumerate() {
        let (x, y) = frame.centre(cell);
        assert!(close(pose["x"].as_f64().unwrap(), x), "{pose} vs {x}");
        assert!(close(pose["y"].as_f64().unwrap(), y), "{pose} vs {y}");
        let step = if i + 1 < path.len() {
            (path[i + 1].0 - cell.0, path[i + 1].1 - cell.1)
        } else {
            (cell.0 - path[i - 1].0, cell.1 - path[i - 1].1)
        };
        let (yaw, want) = (pose["yaw"].as_f64().unwrap(), frame.heading(step));
        assert!(
            close(yaw.cos(), want.cos()) && close(yaw.sin(), want.sin()),
            "{pose}"
        );
        assert!(yaw > -std::f64::consts::PI && yaw <= std::f64::consts::PI);
    }
    let cost = body["stats"]["path_cost"].as_f64().unwrap();
    assert!(close(
        body["stats"]["length_m"].as_f64().unwrap(),
        cost * RES
    ));
}

#[tokio::test]
async fn metres_and_cells_plan_the_same_path_with_and_without_yaw() {
    let map = box_map();
    let pairs = [
        ((0, 0), (19, 11)),
        ((3, 6), (3, 8)),
        ((12, 3), (7, 4)),
        ((0, 11), (19, 0)),
    ];
    for yaw in [0.0, 1.0] {
        let api = Api::default_config();
        let frame = TestFrame {
            x: 2.0,
            y: 3.0,
            yaw,
            height: 12,
        };
        let id = upload_framed(&api, &map, frame).await;
        for (start, goal) in pairs {
            let cells = json!({"map_id": id, "start": point(start), "goal": point(goal)});
            let in_cells = api.plan(&cells).await.ok(200);
            for key in [
                "path_world",
                "waypoints_world",
                "smoothed_world",
                "partial",
                "legs",
            ] {
                assert!(in_cells.get(key).is_none(), "{key} in a cell-frame answer");
            }
            assert!(in_cells["stats"].get("length_m").is_none());
            // Anywhere inside the cells, not only their centres.
            let inside = |(x, y): (i64, i64), d: f64| frame.world(x as f64 + d, y as f64 - d);
            for offset in [0.0, 0.4, -0.45] {
                let metres = json!({"map_id": id, "frame": "world", "smoothing": "bezier",
                    "start": world_point(inside(start, offset)),
                    "goal": world_point(inside(goal, -offset))});
                let body = api.plan(&metres).await.ok(200);
                assert_eq!(
                    body["path"], in_cells["path"],
                    "yaw {yaw}: {start:?} -> {goal:?}"
                );
                check_path(&map, &path_cells(&body["path"]), start, goal, 8).unwrap();
                check_path_world(&body, frame);
                let waypoints = path_cells(&body["waypoints"]);
                let world = body["waypoints_world"].as_array().unwrap();
                assert_eq!(world.len(), waypoints.len());
                for (&cell, pose) in waypoints.iter().zip(world) {
                    let (x, y) = frame.centre(cell);
                    assert!(close(pose["x"].as_f64().unwrap(), x));
                    assert!(close(pose["y"].as_f64().unwrap(), y));
                }
                let smoothed = body["smoothed"].as_array().unwrap();
                let world = body["smoothed_world"].as_array().unwrap();
                assert_eq!(world.len(), smoothed.len());
                for (p, pose) in smoothed.iter().zip(world) {
                    let (x, y) = frame.world(p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap());
                    assert!(close(pose["x"].as_f64().unwrap(), x));
                    assert!(close(pose["y"].as_f64().unwrap(), y));
                }
                let length = body["stats"]["smoothed_length"].as_f64().unwrap();
                assert!(close(
                    body["stats"]["smoothed_length_m"].as_f64().unwrap(),
                    length * RES
                ));
            }
        }
        // A path of one cell: one pose, heading 0.
        let here = world_point(frame.centre((5, 5)));
        let body = api
            .plan(&json!({"map_id": id, "frame": "world", "start": here, "goal": here}))
            .await
            .ok(200);
        assert_eq!(body["path_world"].as_array().unwrap().len(), 1);
        assert_eq!(body["path_world"][0]["yaw"], 0.0);
    }
}

#[tokio::test]
async fn metres_need_a_frame_and_a_point_on_the_map() {
    let api = Api::default_config();
    let plain = api.upload(&box_map()).await;
    let frame = TestFrame {
        x: -1.0,
        y: -1.0,
        yaw: 0.0,
        height: 12,
    };
    let framed = upload_framed(&api, &box_map(), frame).await;
    let world = |id: &str, start: (f64, f64), goal: (f64, f64)| {
        json!({"map_id": id, "frame": "world", "start": world_point(start),
            "goal": world_point(goal)})
    };
    let inside = frame.centre((0, 0));
    let body = api.plan(&world(&plain, (0.0, 0.0), (0.1, 0.1))).await;
    assert!(body.error(422, "no_frame")["message"]
        .as_str()
        .unwrap()
        .contains("frame"));
    let radius = json!({"map_id": plain, "start": point((0, 0)), "goal": point((1, 1)),
        "robot_radius": 0.2});
    api.plan(&radius).await.error(422, "no_frame");
    // The map covers x in [-1, 1) and y in [-1, 0.2).
    let off = [(-1.01, -0.5), (1.0, -0.5), (0.0, 0.25), (0.0, -1.001)];
    for point in off {
        let body = api.plan(&world(&framed, point, inside)).await;
        let message = body.error(422, "start_out_of_bounds")["message"].clone();
        assert!(message.as_str().unwrap().contains("start"), "{message}");
        api.plan(&world(&framed, inside, point))
            .await
            .error(422, "goal_out_of_bounds");
        let mut via = world(&framed, inside, inside);
        via["via"] = json!([world_point(inside), world_point(point)]);
        let body = api.plan(&via).await.error(422, "via_out_of_bounds");
        assert!(
            body["message"].as_str().unwrap().contains("via[1]"),
            "{body}"
        );
    }
    // An inline map with a frame plans in metres too (and without one does not).
    let inline = json!({"map": {"rows": box_map(), "resolution": RES, "origin": [-1.0, -1.0, 0.0]},
        "frame": "world", "start": world_point(inside), "goal": world_point(frame.centre((19, 11)))});
    let body = api.plan(&inline).await.ok(200);
    check_path_world(&body, frame);
    let mut bare = inline.clone();
    bare["map"] = json!({"rows": box_map()});
    api.plan(&bare).await.error(422, "no_frame");
    // The same map in cells: its edge is where it was, and a cell off it keeps its code.
    let edge = world(&framed, frame.centre((19, 11)), frame.world(-0.49, -0.49));
    api.plan(&edge).await.ok(200);
    let cells = json!({"map_id": framed, "start": point((0, 0)), "goal": point((20, 0))});
    api.plan(&cells).await.error(422, "goal_out_of_bounds");
    let mut cells = json!({"map_id": framed, "start": point((0, 0)), "goal": point((1, 0))});
    cells["via"] = json!([point((0, 12))]);
    let body = api.plan(&cells).await.error(422, "via_out_of_bounds");
    assert!(body.get("last_reached_index").is_none(), "{body}");
}

#[tokio::test]
async fn every_new_field_refuses_bad_values_with_400() {
    let api = Api::default_config();
    let frame = TestFrame {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
        height: 12,
    };
    let id = upload_framed(&api, &box_map(), frame).await;
    let base = json!({"map_id": id, "start": point((0, 0)), "goal": point((19, 11))});
    api.plan(&base).await.ok(200);
    let many: Vec<Value> = (0..65).map(|i| point((i % 20, 0))).collect();
    let cases = [
        ("frame", json!("map"), "frame"),
        ("frame", json!(1), ""),
        ("on_unreachable", json!("nearest"), "on_unreachable"),
        ("goal_tolerance", json!(-0.5), "goal_tolerance"),
        ("goal_tolerance", json!("1"), ""),
        ("start_tolerance", json!(-1), "start_tolerance"),
        ("robot_radius", json!(-0.1), "robot_radius"),
        ("allow_unknown", json!("yes"), ""),
        ("via", json!(many), "at most 64"),
        ("via", json!([{"x": 1.5, "y": 0}]), "via[0].x"),
        ("via", json!([{"x": 1, "y": 0, "z": 0}]), ""),
        ("via", json!({"x": 1, "y": 0}), ""),
        ("start", json!({"x": 4294967296u64, "y": 0}), "start.x"),
        ("goal", json!({"x": 1, "y": -2}), "goal.y"),
    ];
    for (key, value, word) in cases {
        let body = api.plan(&with(&base, key, value.clone())).await;
        let body = body.error(400, "invalid_request");
        let message = body["message"].as_str().unwrap();
        assert!(message.contains(word), "{key}: {value} -> {message}");
    }
    // A radius of more cells than allowed at this map's resolution: the map decides, so 422.
    let radius = api.plan(&with(&base, "robot_radius", json!(6.45))).await;
    let radius = radius.error(422, "radius_too_large");
    assert!(
        radius["message"].as_str().unwrap().contains("64 cells"),
        "{radius}"
    );
    // A world coordinate must be a number; a huge one is simply off the map.
    let world = with(&base, "frame", json!("world"));
    let huge = with(&world, "start", json!({"x": 1e300, "y": 0.5}));
    api.plan(&huge).await.error(422, "start_out_of_bounds");
    let text = with(&world, "start", json!({"x": "1", "y": 0.5}));
    api.plan(&text).await.error(400, "invalid_request");
    // 64 via points are fine.
    let many: Vec<Value> = (0..64).map(|i| point((i % 20, 0))).collect();
    let body = api.plan(&with(&base, "via", json!(many))).await.ok(200);
    assert_eq!(body["legs"].as_array().unwrap().len(), 65);
}

#[tokio::test]
async fn tolerances_snap_to_the_nearest_reachable_free_cell_in_the_request_unit() {
    let api = Api::default_config();
    let frame = TestFrame {
        x: 2.0,
        y: 3.0,
        yaw: 1.0,
        height: 12,
    };
    let id = upload_framed(&api, &box_map(), frame).await;
    let world = |start: (i64, i64), goal: (i64, i64)| {
        json!({"map_id": id, "frame": "world", "start": world_point(frame.centre(start)),
            "goal": world_point(frame.centre(goal))})
    };
    let snapped_to = |body: &Value, key: &str, cell: (i64, i64), distance: f64| {
        let snap = &body[key];
        assert_eq!(snap["cell"], point(cell), "{body}");
        assert!(
            close(snap["distance"].as_f64().unwrap(), distance),
            "{snap}"
        );
        if let Some(w) = snap.get("world") {
            let (x, y) = frame.centre(cell);
            assert!(close(w["x"].as_f64().unwrap(), x) && close(w["y"].as_f64().unwrap(), y));
        }
    };
    // A goal in the box's wall: (8, 1) and (7, 2) are one cell away; the upper row wins.
    let wall = with(&world((0, 0), (8, 2)), "goal_tolerance", json!(0.15));
    let body = api.plan(&wall).await.ok(200);
    snapped_to(&body, "snapped_goal", (8, 1), RES);
    assert!(body["snapped_goal"].get("world").is_some());
    assert_eq!(path_cells(&body["path"]).last(), Some(&(8, 1)));
    check_path_world(&body, frame);
    let near = with(&world((0, 0), (8, 2)), "goal_tolerance", json!(0.05));
    let body = api.plan(&near).await.error(422, "goal_blocked");
    let message = body["message"].as_str().unwrap();
    assert!(message.contains("goal_tolerance of 0.05 m"), "{message}");
    // A goal inside the box: free but out of reach. Two cells to (9, 1) and (7, 3).
    let inside = with(&world((0, 0), (9, 3)), "goal_tolerance", json!(0.25));
    let body = api.plan(&inside).await.ok(200);
    snapped_to(&body, "snapped_goal", (9, 1), 2.0 * RES);
    let short = with(&world((0, 0), (9, 3)), "goal_tolerance", json!(0.15));
    let body = api.plan(&short).await.error(422, "no_path");
    let message = body["message"].as_str().unwrap();
    assert!(message.contains("reachable free cell"), "{message}");
    assert!(message.contains("goal_tolerance of 0.15 m"), "{message}");
    // A start in the row-7 wall: (3, 6) and (3, 8) are one cell away; the upper row wins.
    let start = with(&world((3, 7), (19, 11)), "start_tolerance", json!(0.1));
    let body = api.plan(&start).await.ok(200);
    snapped_to(&body, "snapped_start", (3, 6), RES);
    assert!(body.get("snapped_goal").is_none());
    let tight = with(&world((3, 7), (19, 11)), "start_tolerance", json!(0.09));
    let message = api.plan(&tight).await.error(422, "start_blocked")["message"].clone();
    assert!(message
        .as_str()
        .unwrap()
        .contains("start_tolerance of 0.09 m"));
    // In cells: distances in cells, no world point.
    let cells = json!({"map_id": id, "start": point((0, 0)), "goal": point((9, 3)),
        "goal_tolerance": 2});
    let body = api.plan(&cells).await.ok(200);
    snapped_to(&body, "snapped_goal", (9, 1), 2.0);
    assert!(body["snapped_goal"].get("world").is_none());
    assert!(body.get("path_world").is_none() && body.get("partial").is_none());
    // A free, reachable goal is never moved, whatever the tolerance.
    let free = with(&world((0, 0), (12, 3)), "goal_tolerance", json!(5.0));
    let body = api.plan(&free).await.ok(200);
    assert!(body.get("snapped_goal").is_none());
    assert_eq!(path_cells(&body["path"]).last(), Some(&(12, 3)));
}

#[tokio::test]
async fn closest_returns_a_partial_path_to_the_nearest_reachable_cell() {
    let api = Api::default_config();
    let map = box_map();
    let id = api.upload(&map).await;
    for algorithm in ["astar", "dijkstra", "jps", "improved_astar"] {
        let plan = json!({"map_id": id, "start": point((0, 0)), "goal": point((10, 4)),
            "algorithm": algorithm, "on_unreachable": "closest"});
        let body = api.plan(&plan).await.ok(200);
        assert_eq!(body["partial"], true, "{algorithm}: {body}");
        // (10, 4) is two cells from (10, 6) and (12, 4); the upper row wins.
        let path = path_cells(&body["path"]);
        let rules = match algorithm {
            // The paper's preset: 16 neighbours, a diagonal needs one side free.
            "improved_astar" => Rules {
                neighbours: 16,
                corners: Corners::OneSideFree,
            },
            _ => Rules::new(8),
        };
        check_path(&map, &path, (0, 0), (12, 4), rules).unwrap();
        assert_eq!(path.last(), Some(&(12, 4)), "{algorithm}");
        assert_eq!(body["snapped_goal"]["distance"], 2.0);
        assert!(body["stats"]["expanded_nodes"].as_u64().unwrap() > 0);
        let reachable = with(&plan, "goal", point((19, 11)));
        let body = api.plan(&reachable).await.ok(200);
        assert_eq!(body["partial"], false, "{algorithm}");
        assert!(body.get("snapped_goal").is_none());
    }
    // Without it, the same goal has no path.
    let plain = json!({"map_id": id, "start": point((0, 0)), "goal": point((10, 4))});
    api.plan(&plain).await.error(422, "no_path");
    // A blocked goal with closest: the nearest free reachable cell.
    let blocked = json!({"map_id": id, "start": point((0, 0)), "goal": point((4, 7)),
        "on_unreachable": "closest"});
    let body = api.plan(&blocked).await.ok(200);
    assert_eq!(path_cells(&body["path"]).last(), Some(&(4, 6)));
    assert_eq!(body["partial"], true);
}

#[tokio::test]
async fn via_points_give_legs_joined_once_at_each_junction() {
    let api = Api::default_config();
    let map = box_map();
    let frame = TestFrame {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
        height: 12,
    };
    let id = upload_framed(&api, &map, frame).await;
    let stops = [(0, 0), (15, 1), (15, 10), (15, 10), (0, 11)];
    let plan = json!({"map_id": id, "start": point(stops[0]), "goal": point(stops[4]),
        "via": [point(stops[1]), point(stops[2]), point(stops[3])]});
    let body = api.plan(&plan).await.ok(200);
    assert_eq!(body["last_reached_index"], -1);
    assert!(body.get("partial").is_none());
    let legs = body["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 4);
    let mut joined = vec![stops[0]];
    let mut cost = 0.0;
    for (leg, pair) in legs.iter().zip(stops.windows(2)) {
        let path = path_cells(&leg["path"]);
        let length = check_path(&map, &path, pair[0], pair[1], 8).unwrap();
        let best = reference_cost(&map, pair[0], pair[1], 8).unwrap();
        assert!(close(length, best) && close(leg["stats"]["path_cost"].as_f64().unwrap(), best));
        assert!(leg.get("path_world").is_none());
        joined.extend_from_slice(&path[1..]);
        cost += best;
    }
    assert_eq!(path_cells(&body["path"]), joined);
    assert!((body["stats"]["path_cost"].as_f64().unwrap() - cost).abs() < TOLERANCE);
    check_path(&map, &joined, stops[0], stops[4], 8).unwrap();
    // In metres: each leg has its poses, and the joined poses follow the joined path.
    let world = json!({"map_id": id, "frame": "world",
        "start": world_point(frame.centre(stops[0])), "goal": world_point(frame.centre(stops[4])),
        "via": [world_point(frame.centre(stops[1]))]});
    let body = api.plan(&world).await.ok(200);
    check_path_world(&body, frame);
    for leg in body["legs"].as_array().unwrap() {
        check_path_world(leg, frame);
    }
    // One deadline for the whole route.
    let late = with(&plan, "timeout_ms", json!(0));
    let body = api.plan(&late).await.error(422, "plan_timeout");
    assert_eq!(body["last_reached_index"], -1);
    // A leg that cannot reach its via point: the error says which, and how far it got.
    let inside = with(&plan, "via", json!([point((15, 1)), point((9, 3))]));
    let body = api.plan(&inside).await.error(422, "no_path");
    assert_eq!(body["last_reached_index"], 0);
    let message = body["message"].as_str().unwrap();
    assert!(
        message.contains("leg 2 of 3: via[1] cannot be reached from via[0]"),
        "{message}"
    );
    let wall = with(&plan, "via", json!([point((15, 1)), point((8, 2))]));
    let body = api.plan(&wall).await.error(422, "via_blocked");
    assert_eq!(body["last_reached_index"], 0);
    assert!(body["message"].as_str().unwrap().contains("via[1] (8, 2)"));
    let first = with(&plan, "via", json!([point((9, 3))]));
    assert_eq!(
        api.plan(&first).await.error(422, "no_path")["last_reached_index"],
        -1
    );
    let goal = with(&plan, "goal", point((10, 4)));
    let body = api.plan(&goal).await.error(422, "no_path");
    assert_eq!(body["last_reached_index"], 2);
    // The tolerance snaps a via point too; closest stops the route at the first it cannot reach.
    let snapped = with(&inside, "goal_tolerance", json!(2));
    let body = api.plan(&snapped).await.ok(200);
    assert_eq!(body["legs"][1]["snapped_goal"]["cell"], point((9, 1)));
    assert_eq!(body["last_reached_index"], -1);
    let closest = with(&inside, "on_unreachable", json!("closest"));
    let body = api.plan(&closest).await.ok(200);
    assert_eq!(
        (body["partial"].clone(), body["last_reached_index"].clone()),
        (json!(true), json!(0))
    );
    assert_eq!(body["legs"].as_array().unwrap().len(), 2);
    assert_eq!(path_cells(&body["path"]).last(), Some(&(9, 1)));
    assert!(
        body.get("snapped_goal").is_none(),
        "the goal was never reached: {body}"
    );
}

#[tokio::test]
async fn robot_radius_inflates_by_whole_cells_and_the_larger_radius_wins() {
    let api = Api::default_config();
    let map = box_map();
    let frame = TestFrame {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
        height: 12,
    };
    let id = upload_framed(&api, &map, frame).await;
    let plan = json!({"map_id": id, "start": point((2, 5)), "goal": point((19, 11))});
    let as_inflate = |n: u32| with(&plan, "inflate", json!(n));
    let as_radius = |r: f64| with(&plan, "robot_radius", json!(r));
    // (2, 5) is two cells above the wall: 0.2 m (2 cells) blocks it, 0.1 m (1 cell) does not.
    api.plan(&as_radius(0.2)).await.error(422, "start_blocked");
    api.plan(&as_inflate(2)).await.error(422, "start_blocked");
    let one = api.plan(&as_radius(0.1)).await.ok(200);
    assert_eq!(one["path"], api.plan(&as_inflate(1)).await.ok(200)["path"]);
    // 0.15 m is 1.5 cells: rounded up to 2.
    api.plan(&as_radius(0.15)).await.error(422, "start_blocked");
    // The larger of the two: a small robot radius does not undo `inflate`.
    let both = with(&as_radius(0.05), "inflate", json!(2));
    api.plan(&both).await.error(422, "start_blocked");
    let both = with(&as_radius(0.2), "inflate", json!(1));
    api.plan(&both).await.error(422, "start_blocked");
    // In the world frame too; a robot radius of 0 is no inflation.
    let world = json!({"map_id": id, "frame": "world", "robot_radius": 0.0,
        "start": world_point(frame.centre((2, 6))), "goal": world_point(frame.centre((19, 11)))});
    api.plan(&world).await.ok(200);
    api.plan(&with(&world, "robot_radius", json!(0.1)))
        .await
        .error(422, "start_blocked");
    // allow_unknown on a map without unknown cells changes nothing.
    let open = with(&plan, "allow_unknown", json!(true));
    assert_eq!(
        api.plan(&open).await.ok(200)["path"],
        api.plan(&plan).await.ok(200)["path"]
    );
}
