//! Assertions on what the service sends: the error body shape, path points, and the Prometheus
//! text of `/metrics`.

use serde_json::Value;
use std::collections::BTreeMap;

/// Asserts that `body` is an error body: exactly a string `code` equal to `code`, a non-empty
/// string `message`, and only the optional fields documented for that code.
pub fn assert_error_shape(body: &Value, code: &str) {
    let obj = body
        .as_object()
        .unwrap_or_else(|| panic!("error body is not an object: {body}"));
    assert_eq!(
        obj.get("code").and_then(Value::as_str),
        Some(code),
        "error code in {body}"
    );
    let message = obj
        .get("message")
        .and_then(Value::as_str)
        .unwrap_or_else(|| panic!("error body has no string message: {body}"));
    assert!(!message.is_empty(), "empty error message: {body}");
    let optional: &[&str] = match code {
        "invalid_map" => &["row", "column"],
        // A failed leg of a route with via points says how far it got.
        "no_path" | "plan_timeout" | "cancelled" => &["stats", "last_reached_index"],
        "start_blocked" | "goal_blocked" | "via_blocked" => &["last_reached_index", "reason"],
        _ => &[],
    };
    for key in obj.keys() {
        assert!(
            key == "code" || key == "message" || optional.contains(&key.as_str()),
            "unexpected field {key:?} in a {code} error body: {body}"
        );
    }
    if matches!(code, "no_path" | "plan_timeout") {
        let stats = obj
            .get("stats")
            .and_then(Value::as_object)
            .unwrap_or_else(|| panic!("{code} needs a stats object: {body}"));
        assert!(stats["expanded_nodes"].is_u64());
        assert!(stats["generated_nodes"].is_u64());
        assert!(stats["search_time_us"].as_f64().is_some_and(|t| t >= 0.0));
    }
    for key in ["row", "column"] {
        if let Some(v) = obj.get(key) {
            assert!(v.is_u64(), "{key} must be a non-negative integer: {body}");
        }
    }
    if let Some(reason) = obj.get("reason") {
        assert_eq!(
            reason, "inflated",
            "the one reason of a blocked point: {body}"
        );
    }
    if let Some(v) = obj.get("last_reached_index") {
        assert!(
            v.as_i64().is_some_and(|i| i >= -1),
            "last_reached_index must be an integer from -1: {body}"
        );
    }
}

/// The `(x, y)` cells of a JSON path `[{"x":..,"y":..}, ...]`.
pub fn path_cells(path: &Value) -> Vec<(i64, i64)> {
    path.as_array()
        .expect("path is an array")
        .iter()
        .map(|p| {
            let obj = p.as_object().expect("path point is an object");
            assert_eq!(obj.len(), 2, "a path point has exactly x and y: {p}");
            (
                p["x"].as_i64().expect("x is an integer"),
                p["y"].as_i64().expect("y is an integer"),
            )
        })
        .collect()
}

/// The exposition text read by a strict Prometheus text-format parser
/// (`prom_text_format_parser`), which refuses any line it does not understand.
pub fn scrape_metrics(text: &str) -> prom_text_format_parser::Scrape {
    prom_text_format_parser::Scrape::parse(text)
        .unwrap_or_else(|e| panic!("not Prometheus text ({e:?}):\n{text}"))
}

/// Samples of a Prometheus text exposition: `name{labels}` → value, the labels as the server
/// wrote them. The text must first pass [`scrape_metrics`]; panics on a malformed line.
pub fn parse_metrics(text: &str) -> BTreeMap<String, f64> {
    let scrape = scrape_metrics(text);
    let mut samples = BTreeMap::new();
    for line in text.lines() {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (series, value) = line
            .rsplit_once(' ')
            .unwrap_or_else(|| panic!("malformed metrics line {line:?}"));
        let value: f64 = value
            .parse()
            .unwrap_or_else(|_| panic!("malformed value in {line:?}"));
        assert!(
            series.starts_with("gridplan_") || series.starts_with("process_"),
            "metric without the gridplan_ (or standard process_) prefix: {line:?}"
        );
        let previous = samples.insert(series.to_string(), value);
        assert!(previous.is_none(), "duplicate series {series}");
    }
    let parsed: usize = scrape.metrics.iter().map(|m| m.samples.len()).sum();
    assert_eq!(parsed, samples.len(), "the parser and the lines disagree");
    samples
}
