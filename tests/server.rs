//! The service on a real socket: `gridplan::server::run` on a `TcpListener` bound to
//! 127.0.0.1:0, with a maps folder made for each test, driven by minimal HTTP/1.1 written by
//! hand (the crate has no HTTP client).
//!
//! Covers what `oneshot` cannot: preloading and readiness, graceful shutdown with a plan in
//! flight, a bad map file stopping the server, and a disconnecting client freeing its worker.
//!
//! Run: `cargo test --release --test server`.

mod common;

use common::*;
use gridplan::config::ServeConfig;
use gridplan::http::AppState;
use serde_json::{json, Value};
use std::io;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

/// How long any wait in these tests may last before it counts as a hang.
const PATIENCE: Duration = Duration::from_secs(20);

/// One HTTP answer.
#[derive(Debug)]
struct HttpReply {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl HttpReply {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }

    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "body is not JSON ({e}): {}",
                String::from_utf8_lossy(&self.body)
            )
        })
    }

    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    fn ok(&self, status: u16) -> Value {
        assert_eq!(self.status, status, "body: {}", self.text());
        self.json()
    }
}

/// The bytes of a request; `Connection: close` makes the server end the stream after answering.
fn request_bytes(method: &str, path: &str, body: Option<(&str, &[u8])>, close: bool) -> Vec<u8> {
    let mut head = format!("{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n");
    if close {
        head.push_str("Connection: close\r\n");
    }
    if let Some((content_type, bytes)) = body {
        head.push_str(&format!(
            "Content-Type: {content_type}\r\nContent-Length: {}\r\n",
            bytes.len()
        ));
    }
    head.push_str("\r\n");
    let mut out = head.into_bytes();
    if let Some((_, bytes)) = body {
        out.extend_from_slice(bytes);
    }
    out
}

async fn write_all(stream: &TcpStream, mut bytes: &[u8]) -> io::Result<()> {
    while !bytes.is_empty() {
        stream.writable().await?;
        match stream.try_write(bytes) {
            Ok(n) => bytes = &bytes[n..],
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

async fn read_to_end(stream: &TcpStream) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut buf = vec![0u8; 64 * 1024];
    loop {
        stream.readable().await?;
        match stream.try_read(&mut buf) {
            Ok(0) => return Ok(out),
            Ok(n) => out.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(e),
        }
    }
}

/// Parses a complete HTTP/1.1 response (status line, headers, a sized or chunked body).
fn parse_response(raw: &[u8]) -> HttpReply {
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no end of headers in {:?}", String::from_utf8_lossy(raw)));
    let head = std::str::from_utf8(&raw[..split]).expect("ASCII head");
    let rest = &raw[split + 4..];
    let mut lines = head.split("\r\n");
    let status_line = lines.next().expect("status line");
    let mut parts = status_line.splitn(3, ' ');
    assert_eq!(parts.next(), Some("HTTP/1.1"), "{status_line}");
    let status: u16 = parts
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("bad status line {status_line:?}"));
    let headers: Vec<(String, String)> = lines
        .map(|l| {
            let (name, value) = l.split_once(':').expect("header line");
            (name.trim().to_ascii_lowercase(), value.trim().to_string())
        })
        .collect();
    let reply = HttpReply {
        status,
        headers,
        body: Vec::new(),
    };
    let body = if reply
        .header("transfer-encoding")
        .is_some_and(|t| t.eq_ignore_ascii_case("chunked"))
    {
        decode_chunked(rest)
    } else if let Some(length) = reply.header("content-length") {
        let length: usize = length.parse().expect("content-length");
        assert!(rest.len() >= length, "truncated body");
        rest[..length].to_vec()
    } else {
        rest.to_vec()
    };
    HttpReply { body, ..reply }
}

fn decode_chunked(mut rest: &[u8]) -> Vec<u8> {
    let mut body = Vec::new();
    loop {
        let end = rest
            .windows(2)
            .position(|w| w == b"\r\n")
            .expect("chunk size line");
        let size_line = std::str::from_utf8(&rest[..end]).expect("chunk size");
        let size = usize::from_str_radix(size_line.split(';').next().unwrap().trim(), 16)
            .expect("hex chunk size");
        rest = &rest[end + 2..];
        if size == 0 {
            return body;
        }
        body.extend_from_slice(&rest[..size]);
        rest = &rest[size + 2..];
    }
}

/// Sends one request on a fresh connection and reads the whole answer.
async fn http(
    addr: SocketAddr,
    method: &str,
    path: &str,
    body: Option<(&str, &[u8])>,
) -> HttpReply {
    let exchange = async {
        let stream = TcpStream::connect(addr).await?;
        write_all(&stream, &request_bytes(method, path, body, true)).await?;
        read_to_end(&stream).await
    };
    let raw = tokio::time::timeout(PATIENCE, exchange)
        .await
        .unwrap_or_else(|_| panic!("{method} {path} did not answer within {PATIENCE:?}"))
        .unwrap_or_else(|e| panic!("{method} {path}: {e}"));
    parse_response(&raw)
}

async fn get(addr: SocketAddr, path: &str) -> HttpReply {
    http(addr, "GET", path, None).await
}

async fn post_json(addr: SocketAddr, path: &str, body: &Value) -> HttpReply {
    let bytes = body.to_string().into_bytes();
    http(addr, "POST", path, Some(("application/json", &bytes))).await
}

/// A maps folder of its own under the system temp folder, removed on drop.
struct MapsDir(PathBuf);

impl MapsDir {
    fn new(test: &str, files: &[(&str, &str)]) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "gridplan-server-test-{}-{test}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("creating the maps folder");
        for (name, text) in files {
            std::fs::write(dir.join(name), text).expect("writing a map file");
        }
        Self(dir)
    }
}

impl Drop for MapsDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A running server: its address, the trigger of its shutdown future and its task.
struct Server {
    addr: SocketAddr,
    shutdown: Option<oneshot::Sender<()>>,
    task: JoinHandle<io::Result<()>>,
    _dir: MapsDir,
}

impl Server {
    async fn start(dir: MapsDir, config: ServeConfig) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").await.expect("bind");
        let addr = listener.local_addr().unwrap();
        let state = AppState::new(ServeConfig {
            maps_dir: dir.0.clone(),
            ..config
        });
        let (shutdown, triggered) = oneshot::channel::<()>();
        let task = tokio::spawn(gridplan::server::run(listener, state, async move {
            let _ = triggered.await;
        }));
        Self {
            addr,
            shutdown: Some(shutdown),
            task,
            _dir: dir,
        }
    }

    /// Polls `/readyz` until it answers 200.
    async fn wait_ready(&self) {
        let began = Instant::now();
        loop {
            let reply = get(self.addr, "/readyz").await;
            if reply.status == 200 {
                assert_eq!(reply.json()["status"], "ready");
                return;
            }
            assert_eq!(reply.status, 503, "readyz: {}", reply.text());
            assert_eq!(reply.json()["code"], "not_ready");
            assert!(began.elapsed() < PATIENCE, "never became ready");
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }

    /// The `gridplan_plans_in_flight` gauge.
    async fn in_flight(&self) -> u64 {
        let text = get(self.addr, "/metrics").await.text();
        text.lines()
            .find_map(|l| l.strip_prefix("gridplan_plans_in_flight "))
            .unwrap_or_else(|| panic!("no gridplan_plans_in_flight in\n{text}"))
            .trim()
            .parse()
            .expect("a whole number")
    }

    /// Polls the in-flight gauge until it equals `n`; returns whether it did within `within`.
    async fn wait_in_flight(&self, n: u64, within: Duration) -> bool {
        let began = Instant::now();
        while began.elapsed() < within {
            if self.in_flight().await == n {
                return true;
            }
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        false
    }

    /// Triggers the shutdown future and returns what `run` returned.
    async fn stop(mut self) -> io::Result<()> {
        let _ = self.shutdown.take().expect("not stopped yet").send(());
        self.join().await
    }

    /// Waits for `run` to return.
    async fn join(&mut self) -> io::Result<()> {
        tokio::time::timeout(PATIENCE, &mut self.task)
            .await
            .expect("run returns")
            .expect("run does not panic")
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn preloaded_maps_are_served_once_ready_and_plans_work_over_the_socket() {
    let map = demo();
    let text = movingai(&map, "\r\n");
    let dir = MapsDir::new(
        "ready",
        &[
            ("warehouse-a.map", &text),
            ("notes.txt", "not a map, and not named *.map, so ignored"),
        ],
    );
    let server = Server::start(dir, ServeConfig::default()).await;
    server.wait_ready().await;
    assert_eq!(get(server.addr, "/healthz").await.ok(200)["maps"], 1);

    let info = get(server.addr, "/maps/warehouse-a").await.ok(200);
    assert_eq!(info["id"], "warehouse-a");
    assert_eq!(info["pinned"], true);
    assert_eq!(
        (info["width"].as_u64(), info["height"].as_u64()),
        (Some(5), Some(3))
    );
    assert_eq!(info["free_cells"], 12);
    let list = get(server.addr, "/maps").await.ok(200);
    assert_eq!(list["maps"].as_array().map(Vec::len), Some(1), "{list}");

    let reply = post_json(
        server.addr,
        "/plan",
        &json!({"map_id": "warehouse-a", "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}}),
    )
    .await;
    assert!(reply
        .header("x-request-id")
        .is_some_and(|id| !id.is_empty()));
    let body = reply.ok(200);
    let path = path_cells(&body["path"]);
    let cost = check_path(&map, &path, (0, 0), (4, 2), 8);
    let reference = reference_distances(&map, (0, 0), 8)[2][4].expect("reachable");
    assert!(
        (cost - reference).abs() < TOLERANCE,
        "{cost} vs {reference}"
    );

    // Uploads work over the socket too, and a preloaded map is never replaced by one.
    let bytes = movingai(&open_rows(4), "\n").into_bytes();
    let upload = http(server.addr, "POST", "/maps", Some(("text/plain", &bytes))).await;
    assert_eq!(upload.ok(201)["pinned"], false);

    server.stop().await.expect("run returns Ok after shutdown");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn graceful_shutdown_lets_the_plan_in_flight_finish() {
    let n = 3000;
    let dir = MapsDir::new("graceful", &[("open.map", &movingai(&open_rows(n), "\n"))]);
    let server = Server::start(
        dir,
        ServeConfig {
            max_concurrent_plans: Some(1),
            ..ServeConfig::default()
        },
    )
    .await;
    server.wait_ready().await;
    let addr = server.addr;

    // Dijkstra corner to corner expands the whole 9-million-cell map: long enough to catch.
    let far = n as i64 - 1;
    let request = json!({"map_id": "open", "start": {"x": 0, "y": 0},
        "goal": {"x": far, "y": far}, "algorithm": "dijkstra", "timeout_ms": 60_000});
    let plan = tokio::spawn(async move { post_json(addr, "/plan", &request).await });
    assert!(
        server.wait_in_flight(1, PATIENCE).await,
        "the plan never started"
    );

    let stopped = tokio::spawn(server.stop());
    let reply = tokio::time::timeout(PATIENCE, plan)
        .await
        .expect("the plan in flight is answered")
        .unwrap();
    let body = reply.ok(200);
    assert_eq!(body["algorithm"], "dijkstra");
    let path = path_cells(&body["path"]);
    assert_eq!(path.len(), n);
    let cost = body["stats"]["path_cost"].as_f64().unwrap();
    assert!((cost - far as f64 * std::f64::consts::SQRT_2).abs() < TOLERANCE);

    stopped
        .await
        .unwrap()
        .expect("run returns Ok after a graceful shutdown");
    // The listener is gone.
    assert!(TcpStream::connect(addr).await.is_err());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_map_file_makes_run_fail() {
    let dir = MapsDir::new(
        "bad",
        &[
            ("a-good.map", &movingai(&demo(), "\n")),
            (
                "b-bad.map",
                "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n",
            ),
        ],
    );
    let mut server = Server::start(dir, ServeConfig::default()).await;
    // The shutdown trigger stays alive: only the bad file can stop the server.
    let error = server
        .join()
        .await
        .expect_err("run fails on a bad map file");
    let message = error.to_string();
    assert!(message.contains("b-bad.map"), "{message}");
    drop(server);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_disconnects_frees_its_worker() {
    let n = 4000;
    let dir = MapsDir::new(
        "disconnect",
        &[("open.map", &movingai(&open_rows(n), "\n"))],
    );
    let server = Server::start(
        dir,
        ServeConfig {
            max_concurrent_plans: Some(1),
            plan_queue: 8,
            ..ServeConfig::default()
        },
    )
    .await;
    server.wait_ready().await;

    // Four corner-to-corner Dijkstra searches of 16 million cells each, one at a time: run to
    // the end they would keep the single worker busy for several seconds.
    let far = n as i64 - 1;
    let body = json!({"map_id": "open", "start": {"x": 0, "y": 0},
        "goal": {"x": far, "y": far}, "algorithm": "dijkstra", "timeout_ms": 60_000})
    .to_string()
    .into_bytes();
    let mut clients = Vec::new();
    for _ in 0..4 {
        let stream = TcpStream::connect(server.addr).await.unwrap();
        let request = request_bytes("POST", "/plan", Some(("application/json", &body)), false);
        write_all(&stream, &request).await.unwrap();
        clients.push(stream);
    }
    assert!(
        server.wait_in_flight(4, PATIENCE).await,
        "the four plans were never all in flight"
    );
    let dropped = Instant::now();
    drop(clients);
    assert!(
        server.wait_in_flight(0, Duration::from_secs(3)).await,
        "plans of disconnected clients still hold the worker after {:?}",
        dropped.elapsed()
    );

    // The worker answers a new plan at once.
    let quick = post_json(
        server.addr,
        "/plan",
        &json!({"map_id": "open", "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 5}}),
    )
    .await;
    assert_eq!(quick.ok(200)["stats"]["path_nodes"], 6);
    server.stop().await.expect("run returns Ok");
}
