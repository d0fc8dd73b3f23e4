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
    // Field docs become descriptions.
    assert!(
        doc["components"]["schemas"]["CreatePlanRequest"]["properties"]["neighborhood"]
            ["description"]
            .as_str()
            .is_some_and(|d| d.contains("corner"))
    );
}
