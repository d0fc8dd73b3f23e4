//! Access control over HTTP, through the harness's in-process client: API keys and roles
//! (`--api-keys`), rate limits (`--rate-limit`, `--rate-burst`) and CORS (`--cors-origin`).
//!
//! `oneshot` carries no peer address, so without keys every request here shares the rate
//! limiter's one fixed budget for unknown clients.
//!
//! Run: `cargo test --test http_auth`.

mod common;

use axum::body::Body;
use axum::http::{header, Method, Request};
use common::*;
use gridplan::config::ServeConfig;
use gridplan::http::AppState;
use serde_json::json;
use std::path::PathBuf;

const KEYS: &str = "# the fleet\n\
    robots read key-read-1\n\
    \n\
    ops write key-write-2\n\
    root admin key-admin-3\n";

/// Writes `text` to a keys file unique to `test` and returns its path.
fn keys_file(test: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("gridplan-keys-{}-{test}", std::process::id()));
    std::fs::write(&path, text).expect("write the keys file");
    path
}

fn with_keys(test: &str) -> Api {
    Api::new(ServeConfig {
        api_keys: Some(keys_file(test, KEYS)),
        ..ServeConfig::default()
    })
}

/// A request with `Authorization: Bearer key` (when given).
fn authed(
    method: Method,
    uri: &str,
    key: Option<&str>,
    content_type: Option<&str>,
    body: Body,
) -> Request<Body> {
    let mut r = request(method, uri, content_type, body);
    if let Some(key) = key {
        let value = format!("Bearer {key}").parse().expect("header value");
        r.headers_mut().insert(header::AUTHORIZATION, value);
    }
    r
}

async fn get_as(api: &Api, uri: &str, key: Option<&str>) -> Reply {
    api.send(authed(Method::GET, uri, key, None, Body::empty()))
        .await
}

async fn upload_as(api: &Api, key: Option<&str>) -> Reply {
    let text = map_text(&demo(), "\n");
    api.send(authed(
        Method::POST,
        "/maps",
        key,
        Some("text/plain"),
        text.into(),
    ))
    .await
}

async fn plan_as(api: &Api, id: &str, key: Option<&str>) -> Reply {
    let body = json!({"map_id": id, "start": point((0, 0)), "goal": point((1, 0))});
    api.send(authed(
        Method::POST,
        "/plan",
        key,
        Some("application/json"),
        body.to_string().into(),
    ))
    .await
}

async fn delete_as(api: &Api, id: &str, key: Option<&str>) -> Reply {
    api.send(authed(
        Method::DELETE,
        &format!("/maps/{id}"),
        key,
        None,
        Body::empty(),
    ))
    .await
}

#[tokio::test]
async fn without_a_key_every_endpoint_but_the_probes_is_401() {
    let api = with_keys("no-key");
    for uri in ["/maps", "/maps/abc", "/metrics", "/openapi.json"] {
        let reply = get_as(&api, uri, None).await;
        let body = reply.error(401, "unauthorized");
        assert!(
            body["message"].as_str().unwrap().contains("Bearer"),
            "{body}"
        );
        assert_eq!(reply.header("www-authenticate"), Some("Bearer"), "{uri}");
    }
    upload_as(&api, None).await.error(401, "unauthorized");
    plan_as(&api, "abc", None).await.error(401, "unauthorized");
    delete_as(&api, "abc", None)
        .await
        .error(401, "unauthorized");
    // The probes stay open.
    get_as(&api, "/healthz", None).await.ok(200);
    assert_ne!(get_as(&api, "/readyz", None).await.status.as_u16(), 401);
}

#[tokio::test]
async fn a_wrong_or_malformed_key_is_401() {
    let api = with_keys("bad-key");
    for key in ["key-read-", "key-read-11", "nope", "robots"] {
        let reply = get_as(&api, "/maps", Some(key)).await;
        reply.error(401, "unauthorized");
        assert_eq!(reply.header("www-authenticate"), Some("Bearer"));
        // The presented key is never echoed.
        assert!(!reply.text().contains(key), "{}", reply.text());
    }
    let mut basic = request(Method::GET, "/maps", None, Body::empty());
    basic
        .headers_mut()
        .insert(header::AUTHORIZATION, "Basic key-read-1".parse().unwrap());
    api.send(basic).await.error(401, "unauthorized");
}

#[tokio::test]
async fn a_read_key_plans_and_reads_but_may_not_upload_or_delete() {
    let api = with_keys("read-role");
    let id = upload_as(&api, Some("key-write-2")).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    let read = Some("key-read-1");
    get_as(&api, "/maps", read).await.ok(200);
    get_as(&api, &format!("/maps/{id}"), read).await.ok(200);
    plan_as(&api, &id, read).await.ok(200);
    let body = upload_as(&api, read).await.error(403, "forbidden");
    assert!(
        body["message"].as_str().unwrap().contains("robots"),
        "{body}"
    );
    delete_as(&api, &id, read).await.error(403, "forbidden");
    get_as(&api, "/metrics", read).await.error(403, "forbidden");
    // The map is still there.
    get_as(&api, &format!("/maps/{id}"), read).await.ok(200);
}

#[tokio::test]
async fn a_write_key_uploads_and_deletes_and_admin_reads_metrics() {
    let api = with_keys("write-role");
    let write = Some("key-write-2");
    let id = upload_as(&api, write).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    plan_as(&api, &id, write).await.ok(200);
    get_as(&api, "/metrics", write)
        .await
        .error(403, "forbidden");
    assert_eq!(delete_as(&api, &id, write).await.status.as_u16(), 204);
    get_as(&api, &format!("/maps/{id}"), write)
        .await
        .error(404, "map_not_found");
    let admin = Some("key-admin-3");
    let metrics = get_as(&api, "/metrics", admin).await;
    assert_eq!(metrics.status.as_u16(), 200);
    let counters = parse_metrics(&metrics.text());
    assert!(
        counters.keys().any(|k| k.contains("forbidden")),
        "the 403s are counted: {counters:?}"
    );
    let id = upload_as(&api, admin).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(delete_as(&api, &id, admin).await.status.as_u16(), 204);
}

#[tokio::test]
async fn public_metrics_need_no_key() {
    let api = Api::new(ServeConfig {
        api_keys: Some(keys_file("public-metrics", KEYS)),
        public_metrics: true,
        ..ServeConfig::default()
    });
    assert_eq!(get_as(&api, "/metrics", None).await.status.as_u16(), 200);
    get_as(&api, "/maps", None).await.error(401, "unauthorized");
}

#[tokio::test]
async fn without_keys_everything_stays_open() {
    let api = Api::default_config();
    let id = upload_as(&api, None).await.ok(201)["id"]
        .as_str()
        .unwrap()
        .to_string();
    plan_as(&api, &id, None).await.ok(200);
    assert_eq!(get_as(&api, "/metrics", None).await.status.as_u16(), 200);
    assert_eq!(delete_as(&api, &id, None).await.status.as_u16(), 204);
}

#[test]
fn a_malformed_keys_file_stops_start_up_naming_the_line() {
    let path = keys_file("malformed", "# ok\nrobots read k1\nops superuser k2\n");
    let error = AppState::try_new(ServeConfig {
        api_keys: Some(path),
        ..ServeConfig::default()
    })
    .err()
    .expect("refused");
    let message = error.to_string();
    assert!(message.contains("line 3"), "{message}");
    assert!(!message.contains("k2"), "the key leaked: {message}");
    let missing = AppState::try_new(ServeConfig {
        api_keys: Some(PathBuf::from("/nonexistent/gridplan-keys")),
        ..ServeConfig::default()
    });
    assert!(missing.is_err());
}

#[tokio::test]
async fn a_burst_then_429_with_retry_after_and_separate_budgets_per_key() {
    let api = Api::new(ServeConfig {
        api_keys: Some(keys_file("rate", KEYS)),
        rate_limit: 1,
        rate_burst: 3,
        ..ServeConfig::default()
    });
    let read = Some("key-read-1");
    for _ in 0..3 {
        get_as(&api, "/maps", read).await.ok(200);
    }
    let refused = get_as(&api, "/maps", read).await;
    refused.error(429, "rate_limited");
    let retry: u64 = refused
        .header("retry-after")
        .expect("Retry-After")
        .parse()
        .expect("whole seconds");
    assert!(retry >= 1, "{retry}");
    // Another key has its own budget.
    get_as(&api, "/maps", Some("key-write-2")).await.ok(200);
    // The probes are not limited.
    get_as(&api, "/healthz", None).await.ok(200);
}

#[tokio::test]
async fn without_keys_the_rate_limit_is_per_client() {
    let api = Api::new(ServeConfig {
        rate_limit: 1,
        rate_burst: 2,
        ..ServeConfig::default()
    });
    get_as(&api, "/maps", None).await.ok(200);
    get_as(&api, "/maps", None).await.ok(200);
    get_as(&api, "/maps", None).await.error(429, "rate_limited");
    // Off by default: many requests pass.
    let open = Api::default_config();
    for _ in 0..20 {
        get_as(&open, "/maps", None).await.ok(200);
    }
}

fn preflight(origin: &str) -> Request<Body> {
    Request::builder()
        .method(Method::OPTIONS)
        .uri("/plan")
        .header(header::ORIGIN, origin)
        .header(header::ACCESS_CONTROL_REQUEST_METHOD, "POST")
        .header(
            header::ACCESS_CONTROL_REQUEST_HEADERS,
            "authorization,content-type",
        )
        .body(Body::empty())
        .unwrap()
}

#[tokio::test]
async fn cors_preflight_only_with_cors_origin() {
    let origin = "https://fleet.example.com";
    let closed = Api::default_config();
    let reply = closed.send(preflight(origin)).await;
    assert!(
        reply.header("access-control-allow-origin").is_none(),
        "{:?}",
        reply.headers
    );

    let open = Api::new(ServeConfig {
        api_keys: Some(keys_file("cors", KEYS)),
        cors_origin: vec![origin.to_string()],
        ..ServeConfig::default()
    });
    let reply = open.send(preflight(origin)).await;
    assert_eq!(reply.status.as_u16(), 200, "the preflight needs no key");
    assert_eq!(reply.header("access-control-allow-origin"), Some(origin));
    let methods = reply
        .header("access-control-allow-methods")
        .unwrap_or_default()
        .to_string();
    for m in ["GET", "POST", "DELETE"] {
        assert!(methods.contains(m), "{methods}");
    }
    let headers = reply
        .header("access-control-allow-headers")
        .unwrap_or_default()
        .to_ascii_lowercase();
    assert!(
        headers.contains("authorization") && headers.contains("content-type"),
        "{headers}"
    );
    // Another origin is not allowed.
    let other = open.send(preflight("https://evil.example.com")).await;
    assert!(other.header("access-control-allow-origin").is_none());
    // A real request from the allowed origin carries the header too.
    let mut get = authed(
        Method::GET,
        "/maps",
        Some("key-read-1"),
        None,
        Body::empty(),
    );
    get.headers_mut()
        .insert(header::ORIGIN, origin.parse().unwrap());
    let reply = open.send(get).await;
    assert_eq!(reply.status.as_u16(), 200);
    assert_eq!(reply.header("access-control-allow-origin"), Some(origin));
}

#[tokio::test]
async fn on_a_socket_the_budget_is_the_client_address() {
    let maps = std::env::temp_dir().join(format!("gridplan-auth-maps-{}", std::process::id()));
    std::fs::create_dir_all(&maps).unwrap();
    let state = AppState::new(ServeConfig {
        maps_dir: maps,
        rate_limit: 1,
        rate_burst: 2,
        ..ServeConfig::default()
    });
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let socket = Socket(listener.local_addr().unwrap());
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(gridplan::server::run(listener, state.clone(), async move {
        let _ = stopped.await;
    }));
    socket.get("/maps").await.ok(200);
    socket.get("/maps").await.ok(200);
    socket.get("/maps").await.error(429, "rate_limited");
    // A request without a peer address (in process) has its own budget, so the socket's was
    // keyed by the client's address.
    let in_process = Api {
        app: gridplan::http::router(state.clone()),
        state,
    };
    get_as(&in_process, "/maps", None).await.ok(200);
    let _ = stop.send(());
    server.await.unwrap().unwrap();
}
