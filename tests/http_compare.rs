//! `POST /plan/compare` over HTTP: every variant answered exactly as `/plan` answers its
//! options (paths checked move by move against the map text), `delta` against the first
//! variant in the paper's five metrics, failed variants, the picture, and every error.
//!
//! Run: `cargo test --test http_compare`.

mod common;

use common::*;
use serde_json::{json, Value};

/// A random 40 × 30 map and two far-apart free cells connected by a path.
fn field() -> (Vec<String>, (i64, i64), (i64, i64)) {
    let rows = random_rows(40, 30, 22, 5);
    let start = (0..30)
        .flat_map(|y| (0..40).map(move |x| (x, y)))
        .find(|&(x, y)| free(&rows, x, y))
        .expect("a free cell");
    let (goal, _) = farthest_reachable(&rows, start);
    (rows, start, goal)
}

fn variants() -> Value {
    json!([
        {"name": "traditional", "options": {"algorithm": "astar", "heuristic": "manhattan",
            "corner_rule": "paper", "open_list": "list"}},
        {"name": "astar", "options": {"algorithm": "astar"}},
        {"name": "four", "options": {"algorithm": "astar", "neighborhood": 4}},
        {"name": "improved", "options": {"algorithm": "improved_astar"}},
    ])
}

/// The moves the `i`th of [`variants`] may take: the paper's corner rule (a diagonal may pass
/// one blocked cell) for the traditional A* and the improved one, whose 16-8 neighbourhood
/// takes knight moves too.
fn rules(i: usize) -> Rules {
    let paper = |neighbours| Rules {
        corners: Corners::OneSideFree,
        ..Rules::new(neighbours)
    };
    [paper(8), Rules::new(8), Rules::new(4), paper(16)][i]
}

/// `body` without the fields that time the request.
fn untimed(mut body: Value) -> Value {
    if let Some(stats) = body.get_mut("stats").and_then(Value::as_object_mut) {
        stats.remove("search_time_us");
        stats.remove("total_time_us");
    }
    body
}

/// The five metrics of a plan body, as `delta` counts them.
fn metrics(plan: &Value) -> [f64; 5] {
    let s = &plan["stats"];
    [
        "search_time_us",
        "path_cost",
        "expanded_nodes",
        "path_nodes",
        "inflection_nodes",
    ]
    .map(|k| {
        s[k].as_f64()
            .unwrap_or_else(|| panic!("stats.{k} in {plan}"))
    })
}

#[tokio::test]
async fn variants_answer_as_plan_does_with_deltas_against_the_first() {
    let api = Api::default_config();
    let (rows, start, goal) = field();
    let id = api.upload(&rows).await;
    let body =
        json!({"map_id": id, "start": point(start), "goal": point(goal), "variants": variants()});
    let answer = api.post_json("/plan/compare", &body).await.ok(200);
    let answered = answer["variants"].as_array().expect("variants");
    assert_eq!(answered.len(), 4);
    let base = metrics(&answered[0]["plan"]);
    for (i, (variant, asked)) in answered
        .iter()
        .zip(variants().as_array().unwrap())
        .enumerate()
    {
        assert_eq!(variant["name"], asked["name"]);
        assert_eq!(variant["status"], 200, "{variant}");
        let plan = &variant["plan"];
        let path = path_cells(&plan["path"]);
        let cost = check_path(&rows, &path, start, goal, rules(i)).expect("a legal path");
        let reported = plan["stats"]["path_cost"].as_f64().unwrap();
        assert!((cost - reported).abs() < TOLERANCE, "{variant}");
        // Exactly what /plan answers for the variant's options.
        let mut single = asked["options"].clone();
        single["map_id"] = json!(id);
        single["start"] = point(start);
        single["goal"] = point(goal);
        let alone = api.plan(&single).await.ok(200);
        assert_eq!(untimed(plan.clone()), untimed(alone), "variant {i}");

        let ours = metrics(plan);
        let delta = &variant["delta"];
        for (k, key) in [
            "search_time_us",
            "path_cost",
            "expanded_nodes",
            "path_nodes",
            "inflection_nodes",
        ]
        .iter()
        .enumerate()
        {
            let change = &delta[key];
            let difference = change["difference"].as_f64().expect("difference");
            assert!(
                (difference - (ours[k] - base[k])).abs() < 1e-6,
                "{key}: {delta}"
            );
            match change["percent"].as_f64() {
                Some(p) => assert!(
                    (p - (ours[k] / base[k] - 1.0) * 100.0).abs() < 1e-6,
                    "{key}: {delta}"
                ),
                None => assert_eq!(base[k], 0.0, "{key}: {delta}"),
            }
        }
    }
    // Four neighbours cannot be shorter than eight.
    assert!(
        answered[2]["delta"]["path_cost"]["difference"]
            .as_f64()
            .unwrap()
            >= 0.0
    );
    assert_eq!(answered[0]["delta"]["expanded_nodes"]["difference"], 0.0);
}

#[tokio::test]
async fn a_failed_variant_carries_its_error_and_no_delta() {
    let api = Api::default_config();
    let id = api.upload(&open_rows(10)).await;
    let body = json!({"map_id": id, "start": point((0, 0)), "goal": point((9, 9)), "variants": [
        {"name": "astar", "options": {"algorithm": "astar"}},
        {"name": "bad", "options": {"algorithm": "nope"}},
        {"name": "jps", "options": {"algorithm": "jps"}},
    ]});
    let answer = api.post_json("/plan/compare", &body).await.ok(200);
    let bad = &answer["variants"][1];
    assert_eq!(bad["status"], 400);
    assert_error_shape(&bad["error"], "invalid_request");
    assert!(bad["delta"].is_null() && bad.get("plan").is_none(), "{bad}");
    check_path(
        &open_rows(10),
        &path_cells(&answer["variants"][2]["plan"]["path"]),
        (0, 0),
        (9, 9),
        8,
    )
    .expect("a legal path");
    assert!(answer["variants"][2]["delta"].is_object());

    // When the first variant fails, nothing has a baseline.
    let body = json!({"map_id": id, "start": point((0, 0)), "goal": point((9, 9)), "variants": [
        {"name": "bad", "options": {"neighborhood": 5}},
        {"name": "astar"},
    ]});
    let answer = api.post_json("/plan/compare", &body).await.ok(200);
    assert_eq!(answer["variants"][1]["status"], 200);
    assert!(answer["variants"][1]["delta"].is_null());
}

#[tokio::test]
async fn the_picture_shows_every_variants_path_with_a_legend() {
    let api = Api::default_config();
    let (rows, start, goal) = field();
    let id = api.upload(&rows).await;
    let body =
        json!({"map_id": id, "start": point(start), "goal": point(goal), "variants": variants()});
    let json = api.post_json("/plan/compare", &body).await.ok(200);
    let reply = api.post_json("/plan/compare?format=svg", &body).await;
    let image = reply.ok_text(200);
    assert_eq!(reply.header("content-type"), Some("image/svg+xml"));
    assert!(image.starts_with("<svg"), "{image}");
    for (i, variant) in json["variants"].as_array().unwrap().iter().enumerate() {
        let name = variant["name"].as_str().unwrap();
        assert!(
            image.contains(&format!(">{name}</text>")),
            "legend names {name}"
        );
        // The drawn polyline runs through the centres of exactly the path's cells.
        let tag = format!(r#"id="variant-{i}""#);
        let at = image.find(&tag).unwrap_or_else(|| panic!("{tag} drawn"));
        let d = image[at..]
            .split(" d=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        let drawn: Vec<(i64, i64)> = d
            .trim_start_matches('M')
            .split('L')
            .map(|p| {
                let (x, y) = p.split_once(' ').unwrap();
                let c = |v: &str| (v.parse::<f64>().unwrap() - 0.5) as i64;
                (c(x), c(y))
            })
            .collect();
        assert_eq!(drawn, path_cells(&variant["plan"]["path"]), "variant {i}");
    }
    // The same with `Accept: image/svg+xml`.
    let mut request = request(
        axum::http::Method::POST,
        "/plan/compare",
        Some("application/json"),
        body.to_string().into(),
    );
    request
        .headers_mut()
        .insert("accept", "image/svg+xml".parse().unwrap());
    assert!(api.send(request).await.ok_text(200).starts_with("<svg"));
}

#[tokio::test]
async fn comparison_level_problems_are_single_errors() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    let (s, g) = (point((0, 0)), point((4, 2)));
    let variant = |name: &str| json!({"name": name, "options": {"algorithm": "astar"}});
    let post = |body: Value| {
        let api = api.clone();
        async move { api.post_json("/plan/compare", &body).await }
    };
    let many: Vec<Value> = (0..17).map(|i| variant(&format!("v{i}"))).collect();
    let body = post(json!({"map_id": id, "start": s, "goal": g, "variants": many}))
        .await
        .error(400, "invalid_request");
    assert!(
        body["message"].as_str().unwrap().contains("got 17"),
        "{body}"
    );
    post(json!({"map_id": id, "start": s, "goal": g, "variants": many[..16]}))
        .await
        .ok(200);
    post(json!({"map_id": id, "start": s, "goal": g, "variants": [variant("a")]}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "start": s, "goal": g, "variants": []}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "start": s, "goal": g}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "start": s, "variants": [variant("a"), variant("b")]}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "start": s, "goal": g, "variants": [variant("a"), variant("a")]}))
        .await
        .error(400, "invalid_request");
    post(json!({"map_id": id, "start": s, "goal": g, "variants": [variant(""), variant("b")]}))
        .await
        .error(400, "invalid_request");
    let long = "n".repeat(101);
    post(json!({"map_id": id, "start": s, "goal": g, "variants": [variant(&long), variant("b")]}))
        .await
        .error(400, "invalid_request");
    for key in ["start", "goal", "map_id", "map"] {
        let shared = json!({"name": "x", "options": {key: s}});
        let body =
            post(json!({"map_id": id, "start": s, "goal": g, "variants": [variant("a"), shared]}))
                .await
                .error(400, "invalid_request");
        assert!(body["message"].as_str().unwrap().contains(key), "{body}");
    }
    post(json!({"map_id": id, "start": s, "goal": g, "variants": [variant("a"), {"name": "b", "x": 1}]}))
        .await
        .error(400, "invalid_request");
    post(
        json!({"map_id": "nope", "start": s, "goal": g, "variants": [variant("a"), variant("b")]}),
    )
    .await
    .error(404, "map_not_found");
    post(json!({"start": s, "goal": g, "variants": [variant("a"), variant("b")]}))
        .await
        .error(400, "invalid_request");
    post(json!({"map": {"rows": [".x."]}, "start": s, "goal": g, "variants": [variant("a"), variant("b")]}))
        .await
        .error(422, "invalid_map");
    api.post_json(
        "/plan/compare?format=png",
        &json!({"map_id": id, "start": s, "goal": g, "variants": [variant("a"), variant("b")]}),
    )
    .await
    .error(400, "invalid_request");
    api.post("/plan/compare", Some("application/json"), "[")
        .await
        .error(400, "invalid_request");

    // An inline map serves every variant.
    let answer = post(json!({"map": {"rows": demo()}, "start": s, "goal": g,
        "variants": [variant("a"), {"name": "b", "options": {"neighborhood": 4}}]}))
    .await
    .ok(200);
    let path = path_cells(&answer["variants"][1]["plan"]["path"]);
    check_path(&demo(), &path, (0, 0), (4, 2), 4).expect("a legal 4-neighbour path");
}

/// The README's comparison picture (the paper's traditional A*, A*, JPS and the improved A*
/// on `maps/random-50x50.map`, corner to corner) is what the service draws today: regenerate
/// it with `UPDATE_PICTURES=1 cargo test --test http_compare readme_picture`.
#[tokio::test]
async fn readme_picture_is_current() {
    let api = Api::default_config();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("maps/random-50x50.map")).unwrap();
    let id = api.post_text("/maps", text).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let body = json!({"map_id": id, "start": point((0, 0)), "goal": point((49, 49)), "variants": [
        {"name": "traditional A*", "options": {"heuristic": "manhattan", "corner_rule": "paper",
            "open_list": "list"}},
        {"name": "astar"},
        {"name": "jps", "options": {"algorithm": "jps"}},
        {"name": "improved_astar", "options": {"algorithm": "improved_astar"}},
    ]});
    let svg = api
        .post_json("/plan/compare?format=svg", &body)
        .await
        .ok_text(200);
    let path = root.join("tests/pictures/compare_random_50x50.svg");
    if std::env::var_os("UPDATE_PICTURES").is_some() {
        std::fs::write(&path, &svg).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == svg,
        "compare_random_50x50.svg differs from what the service draws; regenerate it (see this \
         test's doc)"
    );
}
