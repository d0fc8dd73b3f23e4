//! Issue 12's error items over HTTP: every error the application can see answers the standard
//! JSON body (including path rejections and our own URI and header limits), what hyper refuses
//! before routing is pinned down as it really is, echoed client input stays short, and preloaded
//! (pinned) maps cannot be deleted.
//!
//! Run: `cargo test --test http_errors`.

mod common;

use common::*;
use gridplan::config::ServeConfig;
use gridplan::grid::{parse_rows, MapLimits};
use gridplan::http::AppState;
use serde_json::{json, Value};
use std::path::PathBuf;
use tokio::net::TcpListener;

/// Error bodies that quote client input must stay under this many bytes: the shortened quote
/// (about 100 characters) plus our own words, of which serde's list of the plan request's 34
/// known fields is the longest (about 500 bytes).
const SHORT_BODY: usize = 800;

/// Asserts an error answer whose body is short, and returns the body.
fn short_error(reply: &Reply, status: u16, code: &str) -> Value {
    let body = reply.error(status, code);
    assert!(
        reply.body.len() < SHORT_BODY,
        "{code} body of {} bytes: {}…",
        reply.body.len(),
        String::from_utf8_lossy(&reply.body[..reply.body.len().min(300)])
    );
    body
}

/// A server on a real socket with an empty maps folder; the task ends with the test's runtime.
async fn serve(test: &str) -> (Socket, PathBuf) {
    let dir = std::env::temp_dir().join(format!(
        "gridplan-http-errors-{}-{test}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("maps folder");
    let listener = TcpListener::bind("127.0.0.1:0").await.expect("bind");
    let addr = listener.local_addr().unwrap();
    let state = AppState::new(ServeConfig {
        maps_dir: dir.clone(),
        ..ServeConfig::default()
    });
    tokio::spawn(gridplan::server::run(
        listener,
        state,
        std::future::pending(),
    ));
    (Socket(addr), dir)
}

/// A GET of `path` with `headers` (name, value) and `Connection: close`.
fn raw_get(path: &str, headers: &[(String, String)]) -> Vec<u8> {
    let mut head = format!("GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n");
    for (name, value) in headers {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    head.push_str("\r\n");
    head.into_bytes()
}

#[tokio::test]
async fn invalid_percent_encoding_in_a_map_path_is_400_json() {
    let api = Api::default_config();
    for path in ["/maps/%ff%fe", "/maps/%C3%28", "/maps/a%80b"] {
        let body = short_error(&api.get(path).await, 400, "invalid_request");
        assert!(
            body["message"].as_str().unwrap().contains("map id"),
            "{body}"
        );
        short_error(&api.delete(path).await, 400, "invalid_request");
    }
    // Valid percent-encoding still reaches the handler.
    api.get("/maps/no%20such").await.error(404, "map_not_found");
    let (socket, dir) = serve("percent").await;
    socket
        .get("/maps/%ff%fe")
        .await
        .error(400, "invalid_request");
    let _ = std::fs::remove_dir_all(dir);
}

#[tokio::test]
async fn uris_and_headers_over_our_limits_are_414_and_431_json() {
    let api = Api::default_config();
    let long_path = format!("/maps/{}", "a".repeat(10_000));
    short_error(&api.get(&long_path).await, 414, "uri_too_long");
    let long_query = format!("/plan?format={}", "s".repeat(10_000));
    short_error(
        &api.post_json(&long_query, &json!({})).await,
        414,
        "uri_too_long",
    );
    let mut request = request(
        axum::http::Method::GET,
        "/healthz",
        None,
        axum::body::Body::empty(),
    );
    let big = "v".repeat(40 * 1024).parse().unwrap();
    request.headers_mut().insert("x-padding", big);
    short_error(&api.send(request).await, 431, "headers_too_large");
    // Both are counted by code like every other error.
    let metrics = parse_metrics(&api.get("/metrics").await.text());
    for code in ["uri_too_long", "headers_too_large"] {
        let key = format!("gridplan_errors_total{{code=\"{code}\"}}");
        assert!(metrics.get(&key).is_some_and(|n| *n >= 1.0), "{key}");
    }

    // The same over a real socket: hyper lets these through, we answer them.
    let (socket, dir) = serve("limits").await;
    short_error(&socket.get(&long_path).await, 414, "uri_too_long");
    let padding = vec![("x-padding".to_string(), "v".repeat(40 * 1024))];
    let reply = socket.send_raw(&raw_get("/healthz", &padding)).await;
    short_error(&reply, 431, "headers_too_large");
    let _ = std::fs::remove_dir_all(dir);
}

/// Past hyper's own limits (a request target over 65 534 bytes; more than 100 headers, or a head
/// over about 400 KiB) hyper answers by itself while parsing, before any service runs: a bare
/// status line with an empty body, then it closes. Neither axum nor our middleware can change
/// that body; the README says so. This test pins that behaviour down.
#[tokio::test]
async fn past_hypers_own_limits_hyper_answers_a_bare_status() {
    let (socket, dir) = serve("hyper").await;
    let huge_path = format!("/maps/{}", "a".repeat(70_000));
    let reply = socket.send_raw(&raw_get(&huge_path, &[])).await;
    assert_eq!(reply.status.as_u16(), 414);
    assert!(reply.body.is_empty(), "{:?}", reply.body);
    assert_eq!(reply.header("content-type"), None);

    let many: Vec<_> = (0..101)
        .map(|i| (format!("x-h{i}"), "v".to_string()))
        .collect();
    let reply = socket.send_raw(&raw_get("/healthz", &many)).await;
    assert_eq!(reply.status.as_u16(), 431);
    assert!(reply.body.is_empty(), "{:?}", reply.body);
    // The server is still up for the next client.
    socket.get("/healthz").await.ok(200);
    let _ = std::fs::remove_dir_all(dir);
}

#[tokio::test]
async fn echoed_input_is_bounded() {
    let api = Api::default_config();
    let id = api.upload(&demo()).await;
    let huge = "m".repeat(1 << 20);
    let plan = |extra: (&str, Value)| {
        let mut plan = json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
        plan[extra.0] = extra.1;
        plan
    };

    // A 1 MB map id, in a plan and (within the URI limit) in a path.
    let body = short_error(
        &api.plan(&plan(("map_id", json!(huge)))).await,
        404,
        "map_not_found",
    );
    let message = body["message"].as_str().unwrap();
    assert!(message.starts_with("no map with id mmmm"), "{message}");
    assert!(
        message.contains(&format!("({} bytes)", 1 << 20)),
        "{message}"
    );
    let path = format!("/maps/{}", "m".repeat(5000));
    short_error(&api.get(&path).await, 404, "map_not_found");
    short_error(&api.delete(&path).await, 404, "map_not_found");
    // An unknown route of 5000 characters.
    short_error(
        &api.get(&format!("/{}", "r".repeat(5000))).await,
        404,
        "not_found",
    );

    // Unknown option names, long.
    for option in ["algorithm", "heuristic", "smoothing", "preset"] {
        let body = short_error(
            &api.plan(&plan((option, json!(huge)))).await,
            400,
            "invalid_request",
        );
        assert!(
            body["message"].as_str().unwrap().contains("known:"),
            "{body}"
        );
    }
    short_error(
        &api.plan(&plan(("heuristic_weight", json!(huge)))).await,
        400,
        "invalid_request",
    );
    short_error(
        &api.plan(&plan(("turn_penalty", json!(huge)))).await,
        400,
        "invalid_request",
    );

    // serde_json quotes strings and field names it cannot use.
    let unknown_field = json!({ huge.clone(): 1 });
    let body = short_error(&api.plan(&unknown_field).await, 400, "invalid_request");
    let message = body["message"].as_str().unwrap();
    assert!(message.contains("at line 1 column"), "{message}");
    short_error(
        &api.plan(&plan(("start", json!(huge)))).await,
        400,
        "invalid_request",
    );
    short_error(
        &api.post_json("/maps", &json!({ "rows": huge })).await,
        400,
        "invalid_request",
    );
    // An unknown query parameter and an unknown content type.
    short_error(
        &api.post_json(
            &format!("/plan?{}", "q".repeat(5000)),
            &plan(("x", json!(null))),
        )
        .await,
        400,
        "invalid_request",
    );
    let content_type = format!("text/{}", "c".repeat(20_000));
    short_error(
        &api.post("/maps", Some(&content_type), "x").await,
        415,
        "unsupported_media_type",
    );
}

#[tokio::test]
async fn a_huge_map_with_one_bad_character_gets_a_short_error() {
    let api = Api::default_config();
    let width = 2 << 20;
    let row = format!("{}x", ".".repeat(width - 1));
    let body = short_error(
        &api.post_json("/maps", &json!({ "rows": [row] })).await,
        422,
        "invalid_map",
    );
    assert_eq!(body["column"], width - 1);
    let text = format!("type octile\nheight 1\nwidth {width}\nmap\n{row}\n");
    let body = short_error(&api.post_text("/maps", text).await, 422, "invalid_map");
    assert_eq!(body["column"], width - 1);
    // A map of one 2 MB line is all header: the line is quoted, shortened.
    let body = short_error(
        &api.post_text("/maps", ".".repeat(width)).await,
        422,
        "invalid_map",
    );
    assert!(
        body["message"].as_str().unwrap().contains("bytes)"),
        "{body}"
    );
    for header in [
        format!("type {}\nheight 1\nwidth 1\nmap\n.\n", "t".repeat(width)),
        format!(
            "type octile\nheight {}\nwidth 1\nmap\n.\n",
            "h".repeat(width)
        ),
    ] {
        short_error(&api.post_text("/maps", header).await, 422, "invalid_map");
    }
}

#[tokio::test]
async fn pinned_maps_cannot_be_deleted_uploads_can() {
    let api = Api::default_config();
    let grid = parse_rows(&demo(), &MapLimits::default()).unwrap();
    api.state
        .store
        .insert(grid, Some("warehouse".into()), None, true)
        .unwrap();
    let body = api.delete("/maps/warehouse").await.error(409, "map_pinned");
    assert!(
        body["message"].as_str().unwrap().contains("warehouse"),
        "{body}"
    );
    // Still served, still plannable.
    assert_eq!(api.get("/maps/warehouse").await.ok(200)["pinned"], true);
    let plan = json!({"map_id": "warehouse", "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}});
    api.plan(&plan).await.ok(200);

    let id = api.upload(&ring()).await;
    assert_eq!(api.delete(&format!("/maps/{id}")).await.status, 204);
    api.get(&format!("/maps/{id}"))
        .await
        .error(404, "map_not_found");
    api.delete(&format!("/maps/{id}"))
        .await
        .error(404, "map_not_found");
    let metrics = parse_metrics(&api.get("/metrics").await.text());
    assert_eq!(
        metrics.get("gridplan_errors_total{code=\"map_pinned\"}"),
        Some(&1.0)
    );
}
