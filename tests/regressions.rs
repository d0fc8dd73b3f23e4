//! Regressions of issue 12 ("Wrong answers and a panic"), each checked where a client sees it:
//! over HTTP, through `tower::ServiceExt::oneshot` on `router(state)`.
//!
//! - JPS (and the `balanced` preset, which runs it) answered `no_path` on maps taller than the
//!   jump table's 16-bit distances reach.
//! - `start == goal` answered `"path_cost": -0.0`.
//! - A Moving AI header with a repeated `height`/`width` line, or a `type` other than `octile`,
//!   was accepted.
//!
//! Run: `cargo test --release --test regressions`. The client is the harness's (`tests/common/`).

mod common;

use common::*;
use gridplan::grid::{parse_rows, Cell, MapLimits};
use gridplan::path::path_cost;
use gridplan::search::{plan, Algorithm, Query, Scratch, Stop};
use serde_json::{json, Value};

/// A single open column of 65 537 rows: vertical jumps of 65 536 steps, more than an `i16`
/// holds. Every planner must find the straight path of cost 65 536.
#[tokio::test]
async fn jps_plans_on_a_column_taller_than_sixteen_bit_distances() {
    let api = Api::default_config();
    let rows = vec![".".to_string(); 65_537];
    let id = api.upload(&rows).await;
    let request = |extra: Value| {
        let mut body = json!({"map_id": id, "start": point((0, 0)), "goal": point((0, 65_536))});
        body.as_object_mut()
            .unwrap()
            .extend(extra.as_object().unwrap().clone());
        body
    };
    for extra in [
        json!({"algorithm": "astar"}),
        json!({"algorithm": "jps"}),
        json!({"algorithm": "improved_astar", "preset": "balanced"}),
    ] {
        let body = api.plan(&request(extra.clone())).await.ok(200);
        assert_eq!(
            body["stats"]["path_cost"].as_f64(),
            Some(65_536.0),
            "{extra}: {}",
            body["stats"]
        );
        assert_eq!(body["stats"]["path_nodes"], 65_537, "{extra}");
    }
    // And back up, north, from the far end.
    let body = api
        .post_json(
            "/plan",
            &json!({"map_id": id, "start": point((0, 65_536)), "goal": point((0, 0)),
                    "algorithm": "jps"}),
        )
        .await
        .ok(200);
    assert_eq!(body["stats"]["path_cost"].as_f64(), Some(65_536.0));
}

/// `start == goal` costs exactly `0.0`, never `-0.0` (an empty `f64` sum is `-0.0`): in the core,
/// for every algorithm, ...
#[test]
fn start_equal_goal_costs_positive_zero_in_the_core() {
    let grid = parse_rows(&["...", ".@."], &MapLimits::default()).unwrap();
    let here = Cell::new(2, 1);
    assert!(path_cost(&[here]).is_sign_positive());
    for algorithm in [
        Algorithm::AStar,
        Algorithm::Dijkstra,
        Algorithm::Jps,
        Algorithm::ImprovedAStar,
    ] {
        let query = Query {
            algorithm,
            ..Query::new(here, here)
        };
        let plan = plan(&grid, &query, &mut Scratch::default(), &Stop::never()).unwrap();
        assert_eq!(plan.path, [here]);
        assert!(
            plan.cost == 0.0 && plan.cost.is_sign_positive(),
            "{algorithm:?}: {:?}",
            plan.cost
        );
    }
}

/// ... and on the wire.
#[tokio::test]
async fn start_equal_goal_costs_positive_zero_over_http() {
    let api = Api::default_config();
    for algorithm in ["astar", "dijkstra", "jps", "improved_astar"] {
        let reply = api
            .plan(
                &json!({"map": {"rows": ["...", ".@."]}, "start": point((2, 1)),
                          "goal": point((2, 1)), "algorithm": algorithm}),
            )
            .await;
        let body = reply.ok(200);
        let cost = body["stats"]["path_cost"].as_f64().expect("path_cost");
        assert!(
            cost == 0.0 && cost.is_sign_positive(),
            "{algorithm}: path_cost {cost:?} in {}",
            reply.text()
        );
        assert!(
            reply.text().contains(r#""path_cost":0.0"#),
            "{algorithm}: {}",
            reply.text()
        );
        // Bezier smoothing (the improved preset) measures its one-point curve the same way.
        if let Some(length) = body["stats"]["smoothed_length"].as_f64() {
            assert!(
                length == 0.0 && length.is_sign_positive(),
                "{algorithm}: {length:?}"
            );
            assert!(
                !reply.text().contains("-0.0"),
                "{algorithm}: {}",
                reply.text()
            );
        }
    }
}

/// The `invalid_map` answer for a `.map` upload: its message.
async fn invalid_map(api: &Api, text: &str) -> String {
    let body = api
        .post_text("/maps", text.to_string())
        .await
        .error(422, "invalid_map");
    body["message"].as_str().expect("message").to_string()
}

#[tokio::test]
async fn repeated_size_lines_are_invalid_maps() {
    let api = Api::default_config();
    let message = invalid_map(&api, "type octile\nheight 2\nheight 1\nwidth 3\nmap\n...\n").await;
    assert!(message.contains("`height` more than once"), "{message}");
    let message = invalid_map(&api, "type octile\nwidth 3\nheight 1\nwidth 2\nmap\n...\n").await;
    assert!(message.contains("`width` more than once"), "{message}");
    // Repeating the same value is still a repeat.
    invalid_map(&api, "type octile\nheight 1\nheight 1\nwidth 3\nmap\n...\n").await;
}

#[tokio::test]
async fn map_types_other_than_octile_are_invalid_maps() {
    let api = Api::default_config();
    for kind in ["octagonal", "Octile", "tile", "octile-corner"] {
        let text = format!("type {kind}\nheight 1\nwidth 3\nmap\n...\n");
        let message = invalid_map(&api, &text).await;
        assert!(
            message.contains(&format!("map type \"{kind}\" is not supported")),
            "{kind}: {message}"
        );
    }
    // What every Moving AI file says is still fine.
    let reply = api
        .post_text(
            "/maps",
            "type octile\nheight 1\nwidth 3\nmap\n...\n".to_string(),
        )
        .await;
    assert!(reply.status.is_success(), "{}", reply.text());
}
