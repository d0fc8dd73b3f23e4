//! The service on a real socket: `gridplan::server::run` on a `TcpListener` bound to
//! 127.0.0.1:0, with a maps folder made for each test, driven by the harness's socket client
//! (`tests/common/socket.rs`).
//!
//! Covers what `oneshot` cannot: preloading and readiness, graceful shutdown with a plan in
//! flight, a bad map file stopping the server, and a disconnecting client freeing its worker.
//!
//! Run: `cargo test --release --test server`.

mod common;

use axum::http::StatusCode;
use common::*;
use gridplan::config::ServeConfig;
use gridplan::http::AppState;
use serde_json::json;
use std::io;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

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
    socket: Socket,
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
            socket: Socket(addr),
            shutdown: Some(shutdown),
            task,
            _dir: dir,
        }
    }

    /// Polls `/readyz` until it answers 200.
    async fn wait_ready(&self) {
        let began = Instant::now();
        loop {
            let reply = self.socket.get("/readyz").await;
            if reply.status == StatusCode::OK {
                assert_eq!(reply.json()["status"], "ready");
                return;
            }
            assert_eq!(
                reply.status,
                StatusCode::SERVICE_UNAVAILABLE,
                "readyz: {}",
                reply.text()
            );
            assert_eq!(reply.json()["code"], "not_ready");
            assert!(began.elapsed() < PATIENCE, "never became ready");
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }

    /// The `gridplan_plans_in_flight` gauge.
    async fn in_flight(&self) -> u64 {
        let text = self.socket.get("/metrics").await.text();
        let gauge = parse_metrics(&text)
            .get("gridplan_plans_in_flight")
            .copied()
            .unwrap_or_else(|| panic!("no gridplan_plans_in_flight in\n{text}"));
        assert_eq!(gauge.fract(), 0.0, "a whole number: {gauge}");
        gauge as u64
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
    let text = map_text(&map, "\r\n");
    let dir = MapsDir::new(
        "ready",
        &[
            ("warehouse-a.map", &text),
            ("notes.txt", "not a map, and not named *.map, so ignored"),
        ],
    );
    let server = Server::start(dir, ServeConfig::default()).await;
    server.wait_ready().await;
    assert_eq!(server.socket.get("/healthz").await.ok(200)["maps"], 1);

    let info = server.socket.get("/maps/warehouse-a").await.ok(200);
    assert_eq!(info["id"], "warehouse-a");
    assert_eq!(info["pinned"], true);
    assert_eq!(
        (info["width"].as_u64(), info["height"].as_u64()),
        (Some(5), Some(3))
    );
    assert_eq!(info["free_cells"], 12);
    let list = server.socket.get("/maps").await.ok(200);
    assert_eq!(list["maps"].as_array().map(Vec::len), Some(1), "{list}");

    let request = json!({"map_id": "warehouse-a", "start": {"x": 0, "y": 0},
        "goal": {"x": 4, "y": 2}});
    let reply = server.socket.plan(&request).await;
    assert!(reply
        .header("x-request-id")
        .is_some_and(|id| !id.is_empty()));
    let body = reply.ok(200);
    let path = path_cells(&body["path"]);
    let cost = check_path(&map, &path, (0, 0), (4, 2), 8).expect("a legal path");
    let reference = reference_distances(&map, (0, 0), 8)[2][4].expect("reachable");
    assert!(
        (cost - reference).abs() < TOLERANCE,
        "{cost} vs {reference}"
    );

    // Uploads work over the socket too, and a preloaded map is never replaced by one.
    let upload = server
        .socket
        .post_text("/maps", &map_text(&open_rows(4), "\n"))
        .await;
    assert_eq!(upload.ok(201)["pinned"], false);

    server.stop().await.expect("run returns Ok after shutdown");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn graceful_shutdown_lets_the_plan_in_flight_finish() {
    let n = 3000;
    let dir = MapsDir::new("graceful", &[("open.map", &map_text(&open_rows(n), "\n"))]);
    let server = Server::start(
        dir,
        ServeConfig {
            max_concurrent_plans: Some(1),
            // However slow the build, the plan in flight finishes before the grace is over.
            shutdown_grace_ms: 120_000,
            ..ServeConfig::default()
        },
    )
    .await;
    server.wait_ready().await;
    let socket = server.socket;

    // Dijkstra corner to corner expands the whole 9-million-cell map: long enough to catch.
    let far = n as i64 - 1;
    let request = json!({"map_id": "open", "start": {"x": 0, "y": 0},
        "goal": {"x": far, "y": far}, "algorithm": "dijkstra", "timeout_ms": 60_000});
    let plan = tokio::spawn(async move { socket.plan(&request).await });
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
    assert!(TcpStream::connect(socket.0).await.is_err());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_map_file_makes_run_fail() {
    let dir = MapsDir::new(
        "bad",
        &[
            ("a-good.map", &map_text(&demo(), "\n")),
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
        &[("open.map", &map_text(&open_rows(n), "\n"))],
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
        let stream = server
            .socket
            .open("POST", "/plan", Some(("application/json", &body)))
            .await;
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
    let request = json!({"map_id": "open", "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 5}});
    let quick = server.socket.plan(&request).await;
    assert_eq!(quick.ok(200)["stats"]["path_nodes"], 6);
    server.stop().await.expect("run returns Ok");
}
