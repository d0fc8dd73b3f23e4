//! The committed OpenAPI document must match what the code generates, and `/openapi.json` must
//! serve it.

use gridplan::http::openapi::document_json;

const COMMITTED: &str = include_str!("../openapi/openapi.json");

#[test]
fn committed_document_matches_the_code() {
    let generated = document_json();
    if generated != COMMITTED {
        let line = generated
            .lines()
            .zip(COMMITTED.lines())
            .position(|(a, b)| a != b)
            .map_or(
                generated.lines().count().min(COMMITTED.lines().count()),
                |i| i,
            )
            + 1;
        panic!(
            "openapi/openapi.json is out of date (first difference at line {line}).\n\
             Regenerate it with: cargo run --release -- openapi > openapi/openapi.json"
        );
    }
}

#[test]
fn document_is_openapi_3_1_and_covers_every_endpoint() {
    let doc: serde_json::Value = serde_json::from_str(COMMITTED).unwrap();
    assert!(doc["openapi"].as_str().unwrap().starts_with("3.1"));
    for (path, method) in [
        ("/maps", "post"),
        ("/maps", "get"),
        ("/maps/{id}", "get"),
        ("/maps/{id}", "delete"),
        ("/plan", "post"),
        ("/healthz", "get"),
        ("/readyz", "get"),
        ("/metrics", "get"),
    ] {
        assert!(
            doc["paths"][path][method].is_object(),
            "{method} {path} is not documented"
        );
    }
    for schema in [
        "CreatePlanRequest",
        "PlanResponse",
        "PlanStats",
        "ErrorBody",
        "MapInfo",
    ] {
        assert!(
            doc["components"]["schemas"][schema].is_object(),
            "{schema} missing"
        );
    }
    // Field docs become descriptions, with the paper references of the options.
    let fields = &doc["components"]["schemas"]["CreatePlanRequest"]["properties"];
    for (field, phrase) in [
        ("corner_rule", "Figure 5"),
        ("neighborhood", "16-8"),
        ("heuristic_weight", "Eq. 9"),
        ("turn_penalty", "Eq. 13"),
        ("smoothing", "Eq. 15"),
        ("meeting", "first_meeting"),
        ("open_list", "Table 3"),
        ("inflate", "Section 2"),
        ("preset", "balanced"),
    ] {
        let description = fields[field]["description"].as_str().unwrap_or_default();
        assert!(description.contains(phrase), "{field}: {description:?}");
    }
    // Options that take a number or a name say so in the schema, with exactly the values the
    // server takes.
    let branches = |field: &str| fields[field]["oneOf"].as_array().cloned().unwrap_or_default();
    let neighborhood = branches("neighborhood");
    assert_eq!(neighborhood[0]["type"], "integer");
    assert_eq!(neighborhood[0]["enum"], serde_json::json!([4, 8, 16]));
    assert_eq!(neighborhood[1]["enum"], serde_json::json!(["4", "8", "16", "16-8"]));
    let weight = branches("heuristic_weight");
    assert_eq!(weight[0]["minimum"], 0);
    assert_eq!(weight[1]["enum"], serde_json::json!(["adaptive"]));
    let algorithm = branches("algorithm");
    assert_eq!(
        algorithm[0]["enum"],
        serde_json::json!(["astar", "dijkstra", "improved_astar", "jps", "theta_star"])
    );
}
