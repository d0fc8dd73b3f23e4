//! Details of the plan answer a careful user trips over (issue 13's "small defects"): the
//! picture shows the search the JSON reports, timings carry no float noise, and a point that
//! only the inflation blocks says so.

mod common;

use common::*;
use gridplan::search::{plan, Algorithm, Query, Scratch, Stop};
use serde_json::{json, Value};

/// The number in the picture's title, `…: cost 12.34, 812 expanded…`.
fn pictured_expanded(svg: &str) -> u64 {
    let title = svg
        .split("<title>")
        .nth(1)
        .and_then(|t| t.split("</title>").next())
        .unwrap_or_else(|| panic!("no title in {}", &svg[..svg.len().min(300)]));
    let before = title
        .split(" expanded")
        .next()
        .unwrap_or_else(|| panic!("no expanded count in {title:?}"));
    before
        .rsplit(' ')
        .next()
        .and_then(|n| n.replace(',', "").parse().ok())
        .unwrap_or_else(|| panic!("no expanded count in {title:?}"))
}

/// The picture's count of expanded-cell markers: one `<circle` or `<use` per cell is not
/// guaranteed on large maps, so the title is what the test compares; this reads the JSON.
fn expanded(plan: &Value) -> u64 {
    plan["stats"]["expanded_nodes"]
        .as_u64()
        .expect("expanded_nodes")
}

#[tokio::test]
async fn the_picture_shows_the_search_the_json_reports() {
    let Some(text) = std::fs::read_to_string("../shared/movingai/Paris_1_512.map").ok() else {
        println!("skipped: ../shared/movingai/Paris_1_512.map is not here");
        return;
    };
    let api = Api::default_config();
    let id = api.post_text("/maps", text).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    // Queries where the general planner's tie-breaking expanded other cells (the first: 20
    // pictured against 18 reported before the fix), and long ones across the map.
    for (algorithm, start, goal) in [
        ("dijkstra", (314, 474), (315, 476)),
        ("astar", (3, 507), (508, 2)),
        ("astar", (0, 0), (511, 511)),
        ("astar", (20, 300), (480, 40)),
        ("dijkstra", (3, 507), (508, 2)),
    ] {
        let body = json!({"map_id": id, "algorithm": algorithm, "start": point(start),
            "goal": point(goal)});
        let reply = api.plan(&body).await;
        if reply.status.as_u16() != 200 {
            continue; // an endpoint on an obstacle: nothing to compare
        }
        let plan = reply.json();
        let svg = api.post_json("/plan?format=svg", &body).await.ok_text(200);
        assert_eq!(
            pictured_expanded(&svg),
            expanded(&plan),
            "{algorithm} {start:?} -> {goal:?}: the picture's search is not the JSON's"
        );
    }
}

/// The search behind a picture (`record_expanded`) is the one behind the JSON answer: the same
/// expanded count and cost, and exactly the expanded cells recorded, on Moving AI queries.
#[test]
fn recording_the_expanded_cells_does_not_change_the_search() {
    if !std::path::Path::new(movingai::DATA)
        .join("Paris_1_512.map")
        .exists()
    {
        println!("skipped: {} is not here", movingai::DATA);
        return;
    }
    let (grid, scenarios) = movingai::load("Paris_1_512");
    let mut scratch = Scratch::default();
    for scenario in movingai::spread(&scenarios, 60) {
        for algorithm in [Algorithm::AStar, Algorithm::Dijkstra] {
            let mut query = Query::new(scenario.start, scenario.goal);
            query.algorithm = algorithm;
            let json = plan(&grid, &query, &mut scratch, &Stop::never()).unwrap();
            query.record_expanded = true;
            let pictured = plan(&grid, &query, &mut scratch, &Stop::never()).unwrap();
            let what = format!("{algorithm:?} {:?} -> {:?}", scenario.start, scenario.goal);
            assert_eq!(pictured.stats.counts, json.stats.counts, "{what}");
            assert_eq!(pictured.path, json.path, "{what}");
            let recorded = pictured.expanded_cells[0].len() as u64;
            assert_eq!(recorded, json.stats.counts.expanded, "{what}");
        }
    }
}

/// Every `*_time_us` in `value`, with its path.
fn timings(value: &Value, at: &str, out: &mut Vec<(String, f64)>) {
    match value {
        Value::Object(map) => {
            for (key, v) in map {
                let here = format!("{at}.{key}");
                let timing = key.ends_with("_time_us")
                    || (at.ends_with("search_time_us") && key == "difference");
                if let (true, Some(us)) = (timing, v.as_f64()) {
                    out.push((here.clone(), us));
                }
                timings(v, &here, out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                timings(v, &format!("{at}[{i}]"), out);
            }
        }
        _ => {}
    }
}

#[tokio::test]
async fn timings_are_rounded_to_a_tenth_of_a_microsecond() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    let plan = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
    let item = json!({"start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
    let mut answers = Vec::new();
    for _ in 0..5 {
        answers.push(api.plan(&plan).await.ok(200));
    }
    answers.push(
        api.plan(
            &json!({"map": {"rows": ring()}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 2}}),
        )
        .await
        .error(422, "no_path"),
    );
    answers.push(
        api.post_json(
            "/plan/batch",
            &json!({"map_id": id, "items": [item, item, item]}),
        )
        .await
        .ok(200),
    );
    answers.push(
        api.post_json(
            "/plan/compare",
            &json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2},
                "variants": [{"name": "a"}, {"name": "d", "options": {"algorithm": "dijkstra"}}]}),
        )
        .await
        .ok(200),
    );
    let mut found = Vec::new();
    for answer in &answers {
        timings(answer, "", &mut found);
    }
    assert!(found.len() >= 20, "{found:?}");
    for (at, us) in found {
        let text = serde_json::to_string(&us).unwrap();
        let decimals = text.split_once('.').map_or(0, |(_, d)| d.len());
        assert!(decimals <= 1, "{at} = {text}: not rounded to 0.1 µs");
    }
}

/// A 10 × 10 free map with one obstacle at (5, 5).
fn one_obstacle() -> Vec<String> {
    (0..10)
        .map(|y| {
            (0..10)
                .map(|x| if (x, y) == (5, 5) { '@' } else { '.' })
                .collect()
        })
        .collect()
}

#[tokio::test]
async fn a_point_only_the_inflation_blocks_says_so() {
    let api = Api::default_config();
    let id = api.upload(&one_obstacle()).await;
    let plan =
        json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 6, "y": 5}, "inflate": 2});
    let body = api.plan(&plan).await.error(422, "goal_blocked");
    assert_eq!(body["reason"], "inflated", "{body}");
    let message = body["message"].as_str().unwrap();
    assert!(
        message.starts_with("goal (6, 5) is a free cell"),
        "{message}"
    );
    assert!(message.contains("within 2 cells"), "{message}");

    let body = api
        .plan(&with(
            &with(&plan, "goal", point((9, 9))),
            "start",
            point((5, 4)),
        ))
        .await
        .error(422, "start_blocked");
    assert_eq!(body["reason"], "inflated", "{body}");
    assert!(
        body["message"]
            .as_str()
            .unwrap()
            .starts_with("start (5, 4)"),
        "{body}"
    );

    let via = with(
        &with(&plan, "goal", point((9, 9))),
        "via",
        json!([{"x": 4, "y": 5}]),
    );
    let body = api.plan(&via).await.error(422, "via_blocked");
    assert_eq!(body["reason"], "inflated", "{body}");
    assert!(
        body["message"]
            .as_str()
            .unwrap()
            .starts_with("via[0] (4, 5) is a free cell"),
        "{body}"
    );

    // The obstacle itself is a blocked cell, inflated or not: no reason.
    let body = api
        .plan(&with(&plan, "goal", point((5, 5))))
        .await
        .error(422, "goal_blocked");
    assert!(body.get("reason").is_none(), "{body}");
    assert_eq!(body["message"], "goal (5, 5) is a blocked cell");
    // Without inflation the same goal plans.
    api.plan(&with(&plan, "inflate", json!(0))).await.ok(200);
}
