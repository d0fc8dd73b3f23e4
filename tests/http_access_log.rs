//! The access log as an operator reads it: one INFO line per request, in JSON mode (as
//! `--log-format json` writes it, through the server's own subscriber) a JSON object with the
//! request id, method, route template, status, error code, latency as a number and, for plans,
//! the map, algorithm and expanded nodes; none with `--access-log=false`.

mod common;

use common::*;
use gridplan::config::{LogFormat, ServeConfig};
use serde_json::{json, Value};
use std::sync::{Arc, Mutex};

/// A log sink the test reads back.
#[derive(Clone, Default)]
struct Captured(Arc<Mutex<Vec<u8>>>);

impl std::io::Write for Captured {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Captured {
    /// The JSON lines written so far whose target is the access log.
    fn access_lines(&self) -> Vec<Value> {
        let text = String::from_utf8(self.0.lock().unwrap().clone()).unwrap();
        text.lines()
            .map(|l| serde_json::from_str::<Value>(l).unwrap_or_else(|e| panic!("{e}: {l}")))
            .filter(|l| l["target"] == "gridplan::access")
            .collect()
    }
}

/// Runs `requests` against a server with `config`, logging through the server's JSON subscriber
/// at the default level (`info`) into a buffer; the access lines written.
async fn access_lines(config: ServeConfig, requests: impl AsyncFnOnce(&Api)) -> Vec<Value> {
    let sink = Captured::default();
    let writer = sink.clone();
    let subscriber = gridplan::server::log_subscriber(
        LogFormat::Json,
        tracing_subscriber::EnvFilter::new("info"),
        move || writer.clone(),
        false,
    );
    // The test runtime runs the handlers on this thread: the default subscriber sees them.
    let _guard = tracing::subscriber::set_default(subscriber);
    let api = Api::new(config);
    requests(&api).await;
    sink.access_lines()
}

/// One test for the whole file: `tracing` caches per call site whether anyone listens, and tests
/// on other threads with other (or no) subscribers would race with that cache.
#[tokio::test]
async fn every_request_gets_one_json_access_line_unless_turned_off() {
    every_request_gets_one_json_access_line().await;
    the_access_line_can_be_turned_off().await;
}

async fn every_request_gets_one_json_access_line() {
    let lines = access_lines(ServeConfig::default(), async |api| {
        let id = api.upload(&demo()).await;
        let plan = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2},
            "algorithm": "dijkstra"});
        let found = api.plan(&plan).await.ok(200);
        assert!(found["stats"]["expanded_nodes"].as_u64().unwrap() > 0);
        api.get_with_request_id(&format!("/maps/{id}"), "trace-42")
            .await
            .ok(200);
        api.plan(&with(&plan, "goal", json!({"x": 3, "y": 2})))
            .await
            .error(422, "goal_blocked");
        api.get("/maps/nope").await.error(404, "map_not_found");
        api.post_json("/plan", &json!({"start": 1}))
            .await
            .error(400, "invalid_request");
    })
    .await;
    assert_eq!(lines.len(), 6, "one line per request: {lines:#?}");
    for line in &lines {
        assert_eq!(line["level"], "INFO", "{line}");
        assert!(
            line["request_id"].as_str().is_some_and(|id| !id.is_empty()),
            "{line}"
        );
        assert!(
            line["latency_ms"].is_f64(),
            "latency_ms is a number: {line}"
        );
        assert!(line["status"].is_u64(), "{line}");
        // Its own fields, not the request span's again.
        assert!(
            line.get("span").is_none() && line.get("spans").is_none(),
            "{line}"
        );
    }
    let upload = &lines[0];
    assert_eq!(
        (upload["method"].as_str(), upload["route"].as_str()),
        (Some("POST"), Some("/maps"))
    );
    assert_eq!(upload["status"], 201);
    assert!(
        upload.get("code").is_none(),
        "no code on a success: {upload}"
    );

    let plan = &lines[1];
    assert_eq!(plan["route"], "/plan");
    assert_eq!(plan["status"], 200);
    assert!(
        plan["map_id"].as_str().is_some_and(|m| !m.is_empty()),
        "{plan}"
    );
    assert_eq!(plan["algorithm"], "dijkstra");
    assert!(
        plan["expanded_nodes"].as_u64().is_some_and(|n| n > 0),
        "{plan}"
    );

    let map = &lines[2];
    // The route template, never the raw path with the id.
    assert_eq!(map["route"], "/maps/{id}");
    assert_eq!(map["request_id"], "trace-42");
    assert!(map.get("algorithm").is_none(), "{map}");

    let blocked = &lines[3];
    assert_eq!(
        (blocked["status"].as_u64(), blocked["code"].as_str()),
        (Some(422), Some("goal_blocked"))
    );
    assert_eq!(blocked["map_id"], plan["map_id"]);
    assert_eq!(
        (lines[4]["status"].as_u64(), lines[4]["code"].as_str()),
        (Some(404), Some("map_not_found"))
    );
    // A body the handler refused before it looked for a map: no plan fields.
    let refused = &lines[5];
    assert_eq!(
        (refused["status"].as_u64(), refused["code"].as_str()),
        (Some(400), Some("invalid_request"))
    );
    assert!(
        refused.get("map_id").is_none() && refused.get("expanded_nodes").is_none(),
        "{refused}"
    );
}

async fn the_access_line_can_be_turned_off() {
    let config = ServeConfig {
        access_log: false,
        ..ServeConfig::default()
    };
    let lines = access_lines(config, async |api| {
        api.get("/healthz").await.ok(200);
        api.get("/maps/nope").await.error(404, "map_not_found");
    })
    .await;
    assert!(lines.is_empty(), "{lines:#?}");
}
