//! Plans in metres on real robot maps (`../shared/robot-maps/`): Nav2's depot, the TurtleBot3
//! world (mostly unknown space) and Nav2's 2000 × 2000 planner-benchmark map, uploaded as Nav2
//! bundles (`POST /maps`, YAML and base64 image) and planned on over HTTP.
//!
//! Each answer is checked move by move against the loaded cells, its cost against the
//! harness's textbook Dijkstra (on the two smaller maps), and its `path_world` against the
//! test's own reading of the map YAML (origin and resolution) — never against the crate's frame
//! code. The same query in cells must give the same path.
//!
//! Run: `cargo test --release --test http_robot_plans` (the 2000 × 2000 map is slow in debug).

mod common;

use common::*;
use gridplan::grid::{Cell, Grid, MapData, MapLimits};
use gridplan::maps::load_nav2_file;
use serde_json::{json, Value};
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/robot-maps");

/// A map as the test reads its YAML: resolution and origin `[x, y, yaw]`.
struct Placed {
    resolution: f64,
    origin: [f64; 3],
    height: i64,
}

impl Placed {
    fn read(yaml: &str, height: u32) -> Self {
        let text = std::fs::read_to_string(Path::new(DIR).join(yaml)).expect("the YAML");
        let value = |key: &str| {
            let line = text
                .lines()
                .find_map(|l| l.strip_prefix(key))
                .unwrap_or_else(|| panic!("{key} in {yaml}"));
            line.trim().to_string()
        };
        let resolution = value("resolution:").parse().expect("a resolution");
        let origin: Vec<f64> = value("origin:")
            .trim_matches(['[', ']'])
            .split(',')
            .map(|v| v.trim().parse().expect("an origin number"))
            .collect();
        Self {
            resolution,
            origin: [origin[0], origin[1], origin[2]],
            height: height.into(),
        }
    }

    /// The world centre of cell `(x, y)` (rows from the top), yaw 0 in all three maps.
    fn centre(&self, (x, y): (i64, i64)) -> (f64, f64) {
        assert_eq!(self.origin[2], 0.0, "these maps have no yaw");
        (
            self.origin[0] + (x as f64 + 0.5) * self.resolution,
            self.origin[1] + ((self.height - y) as f64 - 0.5) * self.resolution,
        )
    }
}

fn world_point((x, y): (f64, f64)) -> Value {
    json!({"x": x, "y": y})
}

/// Uploads the bundle `yaml` names; returns the map id, its cells (read by the Nav2 loader, which
/// tests/robot_maps.rs holds to Nav2's own expectations) and the test's placement.
async fn load(api: &Api, yaml: &str) -> (String, MapData, Placed) {
    use base64::Engine;
    let path = Path::new(DIR).join(yaml);
    let data =
        load_nav2_file(&path, &MapLimits::default()).unwrap_or_else(|e| panic!("{yaml}: {e}"));
    let placed = Placed::read(yaml, data.grid().height());
    let text = std::fs::read_to_string(&path).expect("the YAML");
    let image = text
        .lines()
        .find_map(|l| l.strip_prefix("image:"))
        .expect("an image key")
        .trim();
    let bytes = std::fs::read(path.parent().unwrap().join(image)).expect("the image");
    let body = json!({"yaml": text, "name": yaml,
        "image_base64": base64::engine::general_purpose::STANDARD.encode(bytes)});
    let reply = api.post_json("/maps", &body).await;
    let id = reply.ok(201)["id"].as_str().expect("an id").to_string();
    assert_eq!(
        id,
        data.content_id(),
        "{yaml}: the upload is the map the loader reads"
    );
    (id, data, placed)
}

/// The free cell nearest to `(x, y)` (in cells), scanning outward.
fn free_near(grid: &Grid, (x, y): (i64, i64)) -> (i64, i64) {
    (0..)
        .find_map(|r: i64| {
            (-r..=r)
                .flat_map(|dy| (-r..=r).map(move |dx| (x + dx, y + dy)))
                .find(|&(cx, cy)| Occupancy::is_free(grid, cx, cy))
        })
        .expect("a free cell")
}

/// Plans `start` → `goal` in metres (a little off the cell centres) and in cells; checks the
/// answer move by move, `path_world` pose by pose, and returns the body and the path's length.
async fn plan_in_metres(
    api: &Api,
    id: &str,
    grid: &Grid,
    placed: &Placed,
    start: (i64, i64),
    goal: (i64, i64),
) -> (Value, f64) {
    let nudge = |(x, y): (f64, f64)| (x + 0.3 * placed.resolution, y - 0.2 * placed.resolution);
    let metres = json!({"map_id": id, "frame": "world",
        "start": world_point(nudge(placed.centre(start))),
        "goal": world_point(nudge(placed.centre(goal)))});
    let body = api.plan(&metres).await.ok(200);
    let path = path_cells(&body["path"]);
    let cost = check_path(grid, &path, start, goal, 8).expect("a legal path");
    let reported = body["stats"]["path_cost"].as_f64().unwrap();
    assert!((reported - cost).abs() < TOLERANCE);
    let length = body["stats"]["length_m"].as_f64().unwrap();
    assert!((length - cost * placed.resolution).abs() < 1e-9);
    let poses = body["path_world"].as_array().expect("path_world");
    assert_eq!(poses.len(), path.len());
    for (i, (&cell, pose)) in path.iter().zip(poses).enumerate() {
        let (x, y) = placed.centre(cell);
        assert!((pose["x"].as_f64().unwrap() - x).abs() < 1e-9, "{pose}");
        assert!((pose["y"].as_f64().unwrap() - y).abs() < 1e-9, "{pose}");
        let (from, to) = match i + 1 < path.len() {
            true => (cell, path[i + 1]),
            false => (path[i - 1], cell),
        };
        let (fx, fy) = placed.centre(from);
        let (tx, ty) = placed.centre(to);
        let want = (ty - fy).atan2(tx - fx);
        let yaw = pose["yaw"].as_f64().unwrap();
        assert!((yaw - want).abs() < 1e-9, "pose {i}: {yaw} vs {want}");
    }
    let cells = json!({"map_id": id, "start": point(start), "goal": point(goal)});
    assert_eq!(api.plan(&cells).await.ok(200)["path"], body["path"]);
    (body, cost)
}

#[tokio::test]
async fn plans_in_metres_on_the_depot_and_the_turtlebot3_world() {
    let api = Api::default_config();
    for yaml in ["depot.yaml", "turtlebot3_world/map.yaml"] {
        let (id, data, placed) = load(&api, yaml).await;
        let grid = data.grid();
        let start = free_near(grid, (grid.width() as i64 / 2, grid.height() as i64 / 2));
        let (goal, best) = farthest_reachable(grid, start);
        assert!(best > 50.0, "{yaml}: a long plan, not {best}");
        let (_, cost) = plan_in_metres(&api, &id, grid, &placed, start, goal).await;
        assert!((cost - best).abs() < TOLERANCE, "{yaml}: {cost} vs {best}");
    }
}

#[tokio::test]
async fn unknown_space_is_refused_snapped_out_of_or_allowed() {
    let api = Api::default_config();
    let (id, data, placed) = load(&api, "turtlebot3_world/map.yaml").await;
    let grid = data.grid();
    let unknown = data.unknown().expect("unknown cells");
    let start = free_near(grid, (192, 192));
    // The nearest unknown cell to the start along its row, with known free space beside it.
    let goal = (start.0..)
        .map(|x| (x, start.1))
        .find(|&(x, y)| unknown.contains(Cell::new(x as u32, y as u32)))
        .expect("unknown space to the east");
    let plan = json!({"map_id": id, "frame": "world", "start": world_point(placed.centre(start)),
        "goal": world_point(placed.centre(goal))});
    api.plan(&plan).await.error(422, "goal_blocked");
    // One metre of tolerance: the reachable free cell nearest to it.
    let body = api
        .plan(&with(&plan, "goal_tolerance", json!(1.0)))
        .await
        .ok(200);
    let end = *path_cells(&body["path"]).last().unwrap();
    let snap = &body["snapped_goal"];
    assert_eq!(snap["cell"], point(end));
    let d = snap["distance"].as_f64().unwrap();
    assert!(d > 0.0 && d <= 1.0, "{snap}");
    let reach = reference_distances(grid, start, 8);
    for (y, row) in reach.iter().enumerate() {
        for (x, r) in row.iter().enumerate() {
            let (cx, cy) = placed.centre((x as i64, y as i64));
            let (gx, gy) = placed.centre(goal);
            if r.is_some() {
                assert!(
                    (cx - gx).hypot(cy - gy) >= d - 1e-9,
                    "({x}, {y}) is nearer than {d}"
                );
            }
        }
    }
    // Allowed, unknown space is planned through (Nav2's default).
    let open = with(&plan, "allow_unknown", json!(true));
    let body = api.plan(&open).await.ok(200);
    assert_eq!(path_cells(&body["path"]).last(), Some(&goal));
}

#[tokio::test]
async fn a_75_metre_plan_on_the_planner_benchmark_map() {
    let api = Api::default_config();
    let (id, data, placed) = load(&api, "100by100_10.yaml").await;
    let grid = data.grid();
    assert_eq!((grid.width(), grid.height()), (2000, 2000));
    // (12.5 m, 12.5 m) to (65.5 m, 65.5 m): 75 m as the crow flies.
    let cell = |(x, y): (f64, f64)| {
        let column = (x / placed.resolution) as i64;
        (column, placed.height - 1 - (y / placed.resolution) as i64)
    };
    let start = free_near(grid, cell((12.5, 12.5)));
    let goal = free_near(grid, cell((65.5, 65.5)));
    let (body, cost) = plan_in_metres(&api, &id, grid, &placed, start, goal).await;
    let metres = cost * placed.resolution;
    assert!((75.0..90.0).contains(&metres), "{metres} m");
    assert_eq!(body["optimal"], true);
}
