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
    let branches = |field: &str| {
        fields[field]["oneOf"]
            .as_array()
            .cloned()
            .unwrap_or_default()
    };
    let neighborhood = branches("neighborhood");
    assert_eq!(neighborhood[0]["type"], "integer");
    assert_eq!(neighborhood[0]["enum"], serde_json::json!([4, 8, 16]));
    assert_eq!(
        neighborhood[1]["enum"],
        serde_json::json!(["4", "8", "16", "16-8"])
    );
    let weight = branches("heuristic_weight");
    assert_eq!(weight[0]["minimum"], 0);
    assert_eq!(weight[1]["enum"], serde_json::json!(["adaptive"]));
    let algorithm = branches("algorithm");
    assert_eq!(
        algorithm[0]["enum"],
        serde_json::json!(["astar", "dijkstra", "improved_astar", "jps", "theta_star"])
    );
}

/// Every `example` in the document, with the JSON pointer of the schema it illustrates.
fn examples(
    value: &serde_json::Value,
    pointer: String,
    out: &mut Vec<(String, serde_json::Value)>,
) {
    let escape = |key: &str| key.replace('~', "~0").replace('/', "~1");
    match value {
        serde_json::Value::Object(map) => {
            // A media type or parameter has its example beside its `schema`; a schema holds its
            // own.
            let schema = match map.contains_key("schema") {
                true => format!("{pointer}/schema"),
                false => pointer.clone(),
            };
            if let Some(example) = map.get("example") {
                out.push((schema.clone(), example.clone()));
            }
            match map.get("examples") {
                // JSON Schema's `examples` (a list) or OpenAPI's (named Example objects).
                Some(serde_json::Value::Array(list)) => {
                    out.extend(list.iter().map(|e| (schema.clone(), e.clone())));
                }
                Some(serde_json::Value::Object(named)) => {
                    out.extend(
                        named
                            .values()
                            .filter_map(|e| Some((schema.clone(), e.get("value")?.clone()))),
                    );
                }
                _ => {}
            }
            for (key, child) in map {
                if key != "example" && key != "examples" {
                    examples(child, format!("{pointer}/{}", escape(key)), out);
                }
            }
        }
        serde_json::Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                examples(child, format!("{pointer}/{i}"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn every_example_in_the_document_validates_against_its_schema() {
    let doc: serde_json::Value = serde_json::from_str(COMMITTED).unwrap();
    let mut found = Vec::new();
    examples(&doc, String::new(), &mut found);
    assert!(found.len() > 50, "only {} examples found", found.len());
    let mut wrong = Vec::new();
    for (pointer, example) in &found {
        // The document itself is the root, so that `#/components/schemas/…` resolves.
        let mut root = doc.clone();
        // A URI fragment: `{id}` percent-encoded.
        let fragment = pointer
            .replace('%', "%25")
            .replace('{', "%7B")
            .replace('}', "%7D");
        root["$ref"] = serde_json::Value::String(format!("#{fragment}"));
        let validator = jsonschema::draft202012::new(&root)
            .unwrap_or_else(|e| panic!("{pointer} is not a schema: {e}"));
        if let Err(error) = validator.validate(example) {
            wrong.push(format!("{pointer}: {error} (example {example})"));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} examples do not validate:\n{}",
        wrong.len(),
        found.len(),
        wrong.join("\n")
    );
}

#[test]
fn the_error_code_enum_lists_every_code_with_its_status() {
    let doc: serde_json::Value = serde_json::from_str(COMMITTED).unwrap();
    let schema = &doc["components"]["schemas"]["ErrorCode"];
    let listed: Vec<&str> = schema["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    let codes: Vec<&str> = gridplan::http::error::ERROR_CODES
        .iter()
        .map(|(code, _, _)| *code)
        .collect();
    assert_eq!(listed, codes);
    let description = schema["description"].as_str().unwrap();
    for (code, status, _) in gridplan::http::error::ERROR_CODES {
        assert!(
            description.contains(&format!("`{code}` ({status})")),
            "{code}"
        );
    }
    assert_eq!(
        doc["components"]["schemas"]["ErrorBody"]["properties"]["code"]["$ref"],
        "#/components/schemas/ErrorCode"
    );
}
