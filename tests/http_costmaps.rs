//! Costmaps over HTTP (issue 10): Nav2's inflation, the map's own costs and a keep-out mask on
//! Nav2's depot, planned on by `astar`, `improved_astar` and `theta_star`.
//!
//! Each answer is checked against the test's own reading of the map and its own brute-force
//! Nav2 costs of the path's cells (nearest obstacle centre by scanning), never against the
//! crate's cost layer: legal moves, no cell at or above the lethal cost, and `path_cost`,
//! `max_cost`, `mean_cost` and `min_clearance` recomputed.
//!
//! Run: `cargo test --release --test http_costmaps`.

mod common;

use common::*;
use gridplan::grid::{Cell, Grid, MapData, MapLimits};
use gridplan::maps::load_nav2_file;
use serde_json::{json, Value};
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/robot-maps");
/// Depot: 5 cm a cell.
const RESOLUTION: f64 = 0.05;

fn load(yaml: &str) -> MapData {
    load_nav2_file(&Path::new(DIR).join(yaml), &MapLimits::default()).expect("the map loads")
}

/// The test's Nav2 inflation: the cost of `cell` on `grid` (obstacles = blocked cells) with
/// radius `radius` m, factor `k` and inscribed radius `inscribed` m, from the nearest obstacle
/// centre found by scanning a window — the formula of Nav2's `InflationLayer::computeCost`.
struct Nav2 {
    radius: f64,
    k: f64,
    inscribed: f64,
}

impl Nav2 {
    /// Distance in cells to the nearest blocked cell within `reach` cells, else `None`.
    fn nearest(grid: &Grid, (x, y): (i64, i64), reach: i64) -> Option<f64> {
        let mut best: Option<i64> = None;
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                let (cx, cy) = (x + dx, y + dy);
                let on = (0..grid.width() as i64).contains(&cx)
                    && (0..grid.height() as i64).contains(&cy);
                if on && !grid.is_free(Cell::new(cx as u32, cy as u32)) {
                    let d2 = dx * dx + dy * dy;
                    best = Some(best.map_or(d2, |b| b.min(d2)));
                }
            }
        }
        best.map(|d2| (d2 as f64).sqrt())
    }

    fn cost(&self, grid: &Grid, cell: (i64, i64)) -> u8 {
        let cells = (self.radius / RESOLUTION).ceil();
        match Self::nearest(grid, cell, cells as i64) {
            None => 0,
            Some(d) if d > cells => 0,
            Some(0.0) => 254,
            Some(d) if d * RESOLUTION <= self.inscribed => 253,
            Some(d) => (252.0 * (-self.k * (d * RESOLUTION - self.inscribed)).exp()) as u8,
        }
    }
}

fn cells_of(path: &Value) -> Vec<(i64, i64)> {
    path.as_array()
        .expect("a path")
        .iter()
        .map(|p| (p["x"].as_i64().unwrap(), p["y"].as_i64().unwrap()))
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Checks a cost-aware answer on the depot against the test's own costs: legal, below
/// `lethal`, and every reported cost statistic recomputed. Returns the path.
fn check_costed(
    body: &Value,
    grid: &Grid,
    nav2: &Nav2,
    start: (i64, i64),
    goal: (i64, i64),
    multiplier: f64,
) -> Vec<(i64, i64)> {
    let path = cells_of(&body["path"]);
    let length = check_path(grid, &path, start, goal, 8).expect("a legal path");
    let costs: Vec<u8> = path.iter().map(|&c| nav2.cost(grid, c)).collect();
    let stats = &body["stats"];
    assert!(
        costs.iter().all(|&c| c < 253),
        "a path cell at or above 253"
    );
    let objective: f64 = path
        .windows(2)
        .zip(&costs[1..])
        .map(|(pair, &c)| {
            let (dx, dy) = (pair[1].0 - pair[0].0, pair[1].1 - pair[0].1);
            (((dx * dx + dy * dy) as f64).sqrt()) * (1.0 + multiplier * f64::from(c) / 252.0)
        })
        .sum();
    assert!(
        close(stats["path_cost"].as_f64().unwrap(), objective),
        "{stats}"
    );
    assert!(close(stats["length"].as_f64().unwrap(), length), "{stats}");
    assert_eq!(
        stats["max_cost"].as_u64().unwrap(),
        u64::from(*costs.iter().max().unwrap())
    );
    let mean = costs.iter().map(|&c| f64::from(c)).sum::<f64>() / costs.len() as f64;
    assert!(close(stats["mean_cost"].as_f64().unwrap(), mean), "{stats}");
    let clearance = path
        .iter()
        .map(|&c| Nav2::nearest(grid, c, 60).unwrap_or(f64::INFINITY))
        .fold(f64::INFINITY, f64::min);
    if clearance.is_finite() {
        assert!(
            close(stats["min_clearance"].as_f64().unwrap(), clearance),
            "{stats}"
        );
    }
    path
}

async fn depot_api() -> (Api, String, Grid) {
    let api = Api::default_config();
    let id = api.post_robot_map("depot.yaml").await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    (api, id, load("depot.yaml").grid().clone())
}

/// Free cells of the depot used as endpoints: the open floor's far corners and the middle.
const PAIRS: [((i64, i64), (i64, i64)); 3] = [
    ((40, 260), (560, 40)),
    ((40, 40), (560, 260)),
    ((300, 150), (40, 260)),
];

#[tokio::test]
async fn inflation_costs_match_nav2_and_keep_paths_off_the_walls() {
    let (api, id, grid) = depot_api().await;
    let nav2 = Nav2 {
        radius: 0.55,
        k: 3.0,
        inscribed: 0.2,
    };
    let (mut with, mut without) = (Vec::new(), Vec::new());
    for (start, goal) in PAIRS {
        assert!(grid.is_free(Cell::new(start.0 as u32, start.1 as u32)));
        assert!(grid.is_free(Cell::new(goal.0 as u32, goal.1 as u32)));
        let clearance = |m: f64| {
            let body = json!({"map_id": id, "start": point(start), "goal": point(goal),
                "inflation": {"inflation_radius": 0.55, "cost_scaling_factor": 3.0},
                "robot_radius": 0.2, "cost_travel_multiplier": m});
            (body, m)
        };
        for (request, m) in [clearance(2.0), clearance(0.0)] {
            let body = api.plan(&request).await.ok(200);
            assert_eq!(body["optimal"], true);
            check_costed(&body, &grid, &nav2, start, goal, m);
            let c = body["stats"]["min_clearance"].as_f64().unwrap();
            if m > 0.0 {
                with.push(c)
            } else {
                without.push(c)
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "depot, 3 pairs: mean min_clearance {:.2} cells with inflation (multiplier 2), {:.2} \
         cells geometric (multiplier 0)",
        mean(&with),
        mean(&without)
    );
    assert!(
        mean(&with) > mean(&without) + 1.0,
        "inflation keeps more clearance: {with:?} vs {without:?}"
    );
    // A route through a via point runs every leg on the same layer.
    let (start, goal) = PAIRS[0];
    let route = json!({"map_id": id, "start": point(start), "goal": point(goal),
        "via": [point(PAIRS[2].0)], "inflation": {"inflation_radius": 0.55, "cost_scaling_factor": 3.0},
        "robot_radius": 0.2});
    let body = api.plan(&route).await.ok(200);
    // The joined path's statistics are the whole path's: the junction cell counted once.
    check_costed(&body, &grid, &nav2, start, goal, 2.0);
    let legs = body["legs"].as_array().expect("legs");
    assert_eq!(legs.len(), 2);
    for leg in legs {
        let path = cells_of(&leg["path"]);
        assert!(path.iter().all(|&c| nav2.cost(&grid, c) < 253));
        assert!(
            leg["stats"]["max_cost"].as_u64().is_some(),
            "{}",
            leg["stats"]
        );
    }
}

#[tokio::test]
async fn theta_star_and_improved_astar_plan_on_the_cost_layer() {
    let (api, id, grid) = depot_api().await;
    let nav2 = Nav2 {
        radius: 1.0,
        k: 3.0,
        inscribed: 0.2,
    };
    // The README's depot plan.
    let (start, goal) = ((40, 260), (586, 220));
    let costed = json!({"map_id": id, "start": point(start), "goal": point(goal),
        "inflation": {"inflation_radius": 1.0, "cost_scaling_factor": 3.0, "inscribed_radius": 0.2}});
    let body = api
        .plan(&with(&costed, "algorithm", json!("theta_star")))
        .await
        .ok(200);
    assert_eq!(body["algorithm"], "theta_star");
    assert_eq!(body["optimal"], false);
    let path = cells_of(&body["path"]);
    let length = check_path(&grid, &path, start, goal, 8).expect("a legal raster");
    let corners = cells_of(&body["waypoints"]);
    assert_eq!((corners[0], *corners.last().unwrap()), (start, goal));
    let polyline: f64 = corners
        .windows(2)
        .map(|w| (((w[1].0 - w[0].0).pow(2) + (w[1].1 - w[0].1).pow(2)) as f64).sqrt())
        .sum();
    let stats = &body["stats"];
    assert!(close(stats["length"].as_f64().unwrap(), polyline));
    assert!(
        polyline <= length + 1e-9,
        "any-angle is no longer than its raster"
    );
    assert!(path.iter().all(|&c| nav2.cost(&grid, c) < 253));
    assert_eq!(
        stats["inflection_nodes"].as_u64().unwrap() as usize,
        corners.len() - 2
    );
    // No corner sits between two others on the same row or column: skipping it costs nothing.
    for w in corners.windows(3) {
        let row = w[0].1 == w[1].1 && w[1].1 == w[2].1;
        let column = w[0].0 == w[1].0 && w[1].0 == w[2].0;
        assert!(
            !row && !column,
            "a needless corner at {:?} in {corners:?}",
            w[1]
        );
    }

    let body = api
        .plan(&with(&costed, "algorithm", json!("improved_astar")))
        .await
        .ok(200);
    let path = cells_of(&body["path"]);
    assert!(path.iter().all(|&c| nav2.cost(&grid, c) < 253));
    assert!(body["stats"]["max_cost"].as_u64().is_some());
    // The balanced preset runs jps, which needs uniform costs: astar runs instead.
    let body = api
        .plan(&with(
            &with(&costed, "algorithm", json!("improved_astar")),
            "preset",
            json!("balanced"),
        ))
        .await
        .ok(200);
    assert_eq!(body["algorithm"], "astar");
    assert!(body["smoothed"].is_array());
    check_costed(&body, &grid, &nav2, start, goal, 2.0);
}

#[tokio::test]
async fn keepout_cells_are_never_entered() {
    let (api, id, grid) = depot_api().await;
    let mask_id = api.post_robot_map("depot_keepout.yaml").await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let mask = load("depot_keepout.yaml");
    let in_zone = |(x, y): (i64, i64)| {
        let cell = Cell::new(x as u32, y as u32);
        !mask.grid().is_free(cell) && !mask.unknown().is_some_and(|u| u.contains(cell))
    };
    let mut detours = 0;
    // Across the vertical strips, across the large block, and one whose goal is in the zone.
    for (start, goal) in [((300, 100), (590, 120)), ((300, 220), (585, 220)), PAIRS[0]] {
        let plain = json!({"map_id": id, "start": point(start), "goal": point(goal)});
        let masked = with(&plain, "keepout_mask", json!(mask_id));
        let free = |p: (i64, i64)| !in_zone(p);
        if !free(start) || !free(goal) {
            let e = api.plan(&masked).await;
            assert!(e.status == 422, "an endpoint in the zone is blocked");
            continue;
        }
        let before = cells_of(&api.plan(&plain).await.ok(200)["path"]);
        let body = api.plan(&masked).await.ok(200);
        let path = cells_of(&body["path"]);
        check_path(&grid, &path, start, goal, 8).expect("a legal path");
        assert!(
            path.iter().all(|&c| free(c)),
            "a path cell in the keep-out zone"
        );
        detours += usize::from(before.iter().any(|&c| in_zone(c)));
    }
    assert!(detours > 0, "the zone lies across at least one plain path");
}

#[tokio::test]
async fn map_costs_come_from_grey_levels_only_when_asked() {
    let api = Api::default_config();
    let id = api.post_robot_map("depot_speed.yaml").await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let data = load("depot_speed.yaml");
    let graded = data.graded().expect("a scale-mode map has grey levels");
    let (start, goal) = PAIRS[1];
    let plain = json!({"map_id": id, "start": point(start), "goal": point(goal)});
    let body = api.plan(&plain).await.ok(200);
    assert!(
        body["stats"].get("max_cost").is_none(),
        "no cost layer asked"
    );
    let body = api
        .plan(&with(&plain, "use_map_costs", json!(true)))
        .await
        .ok(200);
    let path = cells_of(&body["path"]);
    let cost = |(x, y): (i64, i64)| {
        graded
            .get(Cell::new(x as u32, y as u32))
            .map_or(0, |v| (f64::from(v) / 100.0 * 254.0) as u8)
    };
    let max = path.iter().map(|&c| cost(c)).max().unwrap();
    assert_eq!(body["stats"]["max_cost"].as_u64().unwrap(), u64::from(max));
    let objective: f64 = path
        .windows(2)
        .map(|w| {
            let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            (((dx * dx + dy * dy) as f64).sqrt()) * (1.0 + 2.0 * f64::from(cost(w[1])) / 252.0)
        })
        .sum();
    assert!(close(
        body["stats"]["path_cost"].as_f64().unwrap(),
        objective
    ));
}

#[tokio::test]
async fn bad_costmap_settings_are_refused_with_their_names() {
    let (api, id, _) = depot_api().await;
    let base = json!({"map_id": id, "start": point(PAIRS[0].0), "goal": point(PAIRS[0].1)});
    let inflation = |v: Value| with(&base, "inflation", v);
    for (body, field) in [
        (
            inflation(json!({"inflation_radius": -0.1})),
            "inflation_radius",
        ),
        (
            inflation(json!({"cost_scaling_factor": -1})),
            "cost_scaling_factor",
        ),
        (
            inflation(json!({"cost_scaling_factor": 1001})),
            "cost_scaling_factor",
        ),
        (
            inflation(json!({"inscribed_radius": 0.6})),
            "inscribed_radius",
        ),
        (inflation(json!({"radius": 0.6})), "unknown field"),
        (
            with(&inflation(json!({})), "robot_radius", json!(0.7)),
            "robot_radius",
        ),
        (
            with(&base, "cost_travel_multiplier", json!(1000.5)),
            "cost_travel_multiplier",
        ),
        (
            with(&base, "cost_travel_multiplier", json!(-1)),
            "cost_travel_multiplier",
        ),
        (with(&base, "lethal_cost", json!(0)), "lethal_cost"),
        (with(&base, "lethal_cost", json!(255)), "lethal_cost"),
        (with(&base, "w_euc_cost", json!(2.0)), "theta_star"),
        (
            with(
                &with(&base, "algorithm", json!("theta_star")),
                "w_euc_cost",
                json!(0),
            ),
            "w_euc_cost",
        ),
        (
            with(&inflation(json!({})), "algorithm", json!("jps")),
            "astar",
        ),
    ] {
        let e = api.plan(&body).await.error(400, "invalid_request");
        let message = e["message"].as_str().unwrap();
        assert!(message.contains(field), "{body}: {message}");
    }
    // Too many cells at this map's resolution: the map decides, so 422.
    let e = api
        .plan(&inflation(json!({"inflation_radius": 12.9})))
        .await
        .error(422, "radius_too_large");
    assert!(e["message"].as_str().unwrap().contains("256 cells"), "{e}");
    let e = api
        .plan(&with(&base, "keepout_mask", json!("no-such-mask")))
        .await
        .error(404, "map_not_found");
    assert!(e["message"].as_str().unwrap().contains("no-such-mask"));
    // A mask of another size, and the depot's own mask moved by 1 m.
    let ten = api.post_robot_map("TenByTen.yaml").await.ok(201)["id"].clone();
    let e = api
        .plan(&with(&base, "keepout_mask", ten))
        .await
        .error(422, "mask_mismatch");
    assert!(e["message"].as_str().unwrap().contains("10 x 10"), "{e}");
    let yaml =
        robot_text("depot_keepout.yaml").replace("origin: [0.0, 0.0, 0]", "origin: [1.0, 0.0, 0]");
    assert!(yaml.contains("[1.0, 0.0, 0]"));
    let moved = api
        .post_bundle(&yaml, &robot_file("depot_keepout.pgm"))
        .await
        .ok(201)["id"]
        .clone();
    api.plan(&with(&base, "keepout_mask", moved))
        .await
        .error(422, "mask_mismatch");
}

#[tokio::test]
async fn pictures_shade_the_cost_layer() {
    let (api, id, _) = depot_api().await;
    let body = json!({"map_id": id, "start": point(PAIRS[0].0), "goal": point(PAIRS[0].1),
        "inflation": {"inflation_radius": 0.55, "cost_scaling_factor": 3.0, "inscribed_radius": 0.2}});
    let svg = api.post_json("/plan?format=svg", &body).await.ok_text(200);
    let plain = api
        .post_json("/plan?format=svg", &with(&body, "inflation", Value::Null))
        .await
        .ok_text(200);
    let legend = |svg: &str, item: &str| svg.contains(&format!(">{item}</text>"));
    assert!(legend(&svg, "cost"), "the legend names the cost shading");
    assert!(!legend(&plain, "cost") && !legend(&plain, "inscribed"));
    assert!(svg.len() > plain.len());
    // Inscribed cells are blocked at the default lethal cost; at 254 the robot's centre may
    // enter them, and the picture shows them.
    assert!(!legend(&svg, "inscribed"));
    let entering = api
        .post_json("/plan?format=svg", &with(&body, "lethal_cost", json!(254)))
        .await
        .ok_text(200);
    assert!(legend(&entering, "inscribed"));
}

/// The README's two pictures of one depot plan, without and with inflation, are what the
/// service draws today: regenerate them with `UPDATE_PICTURES=1 cargo test --release --test
/// http_costmaps readme_pictures`.
#[tokio::test]
async fn readme_pictures_are_current() {
    let (api, id, _) = depot_api().await;
    let plain = json!({"map_id": id, "start": point((40, 260)), "goal": point((585, 220)),
        "robot_radius": 0.2});
    let inflated = with(
        &plain,
        "inflation",
        json!({"inflation_radius": 1.0, "cost_scaling_factor": 3.0}),
    );
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/pictures");
    for (name, body) in [("depot_plain.svg", plain), ("depot_inflated.svg", inflated)] {
        let svg = api.post_json("/plan?format=svg", &body).await.ok_text(200);
        let path = folder.join(name);
        if std::env::var_os("UPDATE_PICTURES").is_some() {
            std::fs::create_dir_all(&folder).unwrap();
            std::fs::write(&path, &svg).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == svg,
            "{name} differs from what the service draws; regenerate it (see this test's doc)"
        );
    }
}
