//! Replicas sharing their maps through a real Redis (`--store`), and behind a real nginx.
//!
//! Each test starts its own `redis-server` (and `nginx`) on loopback ports it picks, with its
//! files in a temporary folder, and three `gridplan serve` children (the built binary) against
//! it; everything is killed when the test ends, passed or not. Without the binaries the tests
//! skip with a reason, unless `CI` is set: there `.ci/run` installs them, and their absence is a
//! failure.

mod common;

use common::*;
use serde_json::{json, Value};
use std::net::{SocketAddr, TcpListener};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long a server or Redis may take to start.
const START_PATIENCE: Duration = Duration::from_secs(60);
/// How soon every replica must have dropped a deleted map (the issue's second).
const DELETE_REACH: Duration = Duration::from_secs(1);
/// How long the replicas may take to find Redis again after it comes back.
const RECONNECT_PATIENCE: Duration = Duration::from_secs(20);

/// Whether `binary` is installed; if not, skips (prints why) or, under CI, fails.
fn have(binary: &str) -> bool {
    let found = Command::new("sh")
        .args(["-c", &format!("command -v {binary}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "{binary} is not installed; .ci/run installs it"
        );
        eprintln!("skipped: {binary} is not installed (apt-get install redis-server nginx)");
    }
    found
}

/// The `gridplan` binary the replicas run: this build's, or `GRIDPLAN_BIN` (the figures run a
/// release binary from a debug test build, which is quicker to build).
fn gridplan_bin() -> PathBuf {
    std::env::var_os("GRIDPLAN_BIN")
        .map_or_else(|| env!("CARGO_BIN_EXE_gridplan").into(), PathBuf::from)
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free loopback port")
        .port()
}

/// A test's folder, removed at the end.
struct Workspace(PathBuf);

impl Workspace {
    fn new(tag: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("gridplan-replicas-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(path.join("maps")).unwrap();
        Self(path)
    }
}

impl Drop for Workspace {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept the logs of the failed test in {}", self.0.display());
            return;
        }
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A child process killed on drop.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A `redis-server` on a loopback port, its append-only file in the workspace so that a restart
/// keeps the maps (as a production Redis would).
struct Redis {
    port: u16,
    dir: PathBuf,
    child: Option<Killed>,
}

impl Redis {
    fn start(ws: &Workspace) -> Self {
        let dir = ws.0.join("redis");
        std::fs::create_dir_all(&dir).unwrap();
        let mut redis = Self {
            port: free_port(),
            dir,
            child: None,
        };
        redis.restart();
        redis
    }

    fn url(&self) -> String {
        format!("redis://127.0.0.1:{}/0", self.port)
    }

    fn restart(&mut self) {
        self.restart_with(&[]);
    }

    fn restart_with(&mut self, extra: &[&str]) {
        self.stop();
        let log = std::fs::File::create(self.dir.join("redis.log")).unwrap();
        let child = Command::new("redis-server")
            .args(["--port", &self.port.to_string(), "--bind", "127.0.0.1"])
            .args(extra)
            .args([
                "--save",
                "",
                "--appendonly",
                "yes",
                "--appendfsync",
                "always",
            ])
            .arg("--dir")
            .arg(&self.dir)
            .stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .expect("start redis-server");
        self.child = Some(Killed(child));
        let began = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", self.port)).is_err() {
            assert!(
                began.elapsed() < START_PATIENCE,
                "redis-server did not start"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Kills it (and waits, so that the port is free again).
    fn stop(&mut self) {
        self.child = None;
    }
}

/// A `gridplan serve` child against the store, with one planning worker.
type Replica = ChildServer;

/// Replica `n` of the workspace's test, with `GRIDPLAN_STORE_PASSWORD` set to `password`.
async fn replica(ws: &Workspace, store: &str, n: usize, password: Option<&str>) -> Replica {
    let name =
        ws.0.file_name()
            .map_or_else(Default::default, |n| n.to_string_lossy());
    let env: Vec<(&str, &str)> = password
        .map(|p| ("GRIDPLAN_STORE_PASSWORD", p))
        .into_iter()
        .collect();
    let args = ["--store", store, "--max-concurrent-plans", "1"];
    ChildServer::start_with_env(&format!("{name}-replica{n}"), &args, &env).await
}

async fn three_replicas(ws: &Workspace, redis: &Redis) -> Vec<Replica> {
    let mut replicas = Vec::new();
    for n in 1..=3 {
        replicas.push(replica(ws, &redis.url(), n, None).await);
    }
    replicas
}

/// A map whose first row and last column are free, so that its corners are always connected;
/// `seed` makes it (and its content id) differ from every other seed's.
fn connected_map(seed: u64) -> Vec<String> {
    let mut rows = random_rows(24, 16, 25, seed);
    let width = rows[0].len();
    rows[0] = ".".repeat(width);
    for row in &mut rows {
        row.replace_range(width - 1.., ".");
    }
    rows
}

fn corners(rows: &[String]) -> ((i64, i64), (i64, i64)) {
    ((0, 0), (rows[0].len() as i64 - 1, rows.len() as i64 - 1))
}

/// Uploads `rows`; the status and the id.
async fn upload(socket: &Socket, rows: &[String]) -> (u16, Value) {
    let reply = socket.post_text("/maps", &map_text(rows, "\n")).await;
    (reply.status.as_u16(), reply.json())
}

async fn plan(socket: &Socket, id: &str, rows: &[String]) -> (u16, Value) {
    let (start, goal) = corners(rows);
    let body = json!({"map_id": id, "start": point(start), "goal": point(goal)});
    let reply = socket.plan(&body).await;
    (reply.status.as_u16(), reply.json())
}

/// Asserts that `answer` is a legal, optimal path between `rows`' corners.
fn assert_optimal(rows: &[String], answer: &Value) {
    let (start, goal) = corners(rows);
    let path = path_cells(&answer["path"]);
    let length = check_path(rows, &path, start, goal, 8).expect("a legal path");
    let best = reference_cost(rows, start, goal, 8).expect("the corners are connected");
    assert!(
        (length - best).abs() < 1e-6,
        "{length} long, {best} optimal"
    );
}

/// Plans on `id` through `socket` until it answers `map_not_found`, at most for `within`.
async fn gone_within(socket: &Socket, id: &str, rows: &[String], within: Duration) -> bool {
    let began = Instant::now();
    loop {
        let (status, body) = plan(socket, id, rows).await;
        if status == 404 {
            assert_error_shape(&body, "map_not_found");
            return true;
        }
        assert_eq!(status, 200, "{body}");
        if began.elapsed() > within {
            return false;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn metric(text: &str, name: &str) -> f64 {
    parse_metrics(text).get(name).copied().unwrap_or(0.0)
}

#[tokio::test]
async fn three_replicas_share_uploads_deletes_and_survive_a_redis_outage() {
    if !have("redis-server") {
        return;
    }
    let ws = Workspace::new("three");
    let mut redis = Redis::start(&ws);
    let replicas = three_replicas(&ws, &redis).await;
    let [r1, r2, r3] = [
        &replicas[0].socket,
        &replicas[1].socket,
        &replicas[2].socket,
    ];
    for r in [r1, r2, r3] {
        assert_eq!(r.get("/readyz").await.json()["store"], "up");
    }

    // Upload on 1, plan on 2 and 3 (which read it through); the same upload on 2 is a 200.
    let first = connected_map(1);
    let (status, info) = upload(r1, &first).await;
    assert_eq!(status, 201, "{info}");
    let id = info["id"].as_str().unwrap().to_string();
    for r in [r2, r3] {
        let (status, answer) = plan(r, &id, &first).await;
        assert_eq!(status, 200, "{answer}");
        assert_optimal(&first, &answer);
    }
    let (status, again) = upload(r2, &first).await;
    assert_eq!((status, again["id"].as_str()), (200, Some(id.as_str())));
    let metrics = r2.get("/metrics").await.text();
    assert_eq!(
        metric(&metrics, "gridplan_store_hits_total"),
        1.0,
        "{metrics}"
    );

    // Delete on 3: 1 and 2, which both cache it, answer map_not_found within a second.
    assert_eq!(
        r3.send("DELETE", &format!("/maps/{id}"), None).await.status,
        204
    );
    for r in [r1, r2] {
        assert!(
            gone_within(r, &id, &first, DELETE_REACH).await,
            "still served"
        );
    }
    let (status, _) = plan(r3, &id, &first).await;
    assert_eq!(status, 404);
    let metrics = r1.get("/metrics").await.text();
    assert!(
        metric(&metrics, "gridplan_store_misses_total") >= 1.0,
        "{metrics}"
    );
    assert_eq!(metric(&metrics, "gridplan_store_deletes_heard_total"), 1.0);

    // A map cached on 1 and 2 (not 3), then Redis stops.
    let second = connected_map(2);
    let (status, info) = upload(r1, &second).await;
    assert_eq!(status, 201, "{info}");
    let cached = info["id"].as_str().unwrap().to_string();
    assert_eq!(plan(r2, &cached, &second).await.0, 200);
    redis.stop();

    // Uploads and deletes answer 503 store_unavailable, never a false 201 or 204.
    let third = connected_map(3);
    let (status, body) = upload(r1, &third).await;
    assert_eq!(status, 503, "{body}");
    assert_error_shape(&body, "store_unavailable");
    let refused = r2.send("DELETE", &format!("/maps/{cached}"), None).await;
    assert_eq!(refused.status, 503);
    assert_error_shape(&refused.json(), "store_unavailable");
    // The refused upload was not kept locally either.
    let third_id = content_id(&third);
    let (status, body) = plan(r1, &third_id, &third).await;
    assert_eq!(status, 503, "{body}");
    // Cached plans still work; a miss is 503, not 404.
    for r in [r1, r2] {
        let (status, answer) = plan(r, &cached, &second).await;
        assert_eq!(status, 200, "{answer}");
        assert_optimal(&second, &answer);
    }
    let (status, body) = plan(r3, &cached, &second).await;
    assert_eq!(status, 503, "{body}");
    assert_error_shape(&body, "store_unavailable");
    let ready = r1.get("/readyz").await;
    assert_eq!(
        (ready.status.as_u16(), ready.json()["store"].clone()),
        (200, json!("unavailable"))
    );
    let metrics = r1.get("/metrics").await.text();
    assert!(
        metric(&metrics, "gridplan_store_errors_total") >= 1.0,
        "{metrics}"
    );

    // Redis back: uploads work again without a restart, and deletes reach every replica again.
    redis.restart();
    let began = Instant::now();
    let third_id = loop {
        let (status, info) = upload(r1, &third).await;
        if status == 201 {
            break info["id"].as_str().unwrap().to_string();
        }
        assert_eq!(status, 503, "{info}");
        assert!(
            began.elapsed() < RECONNECT_PATIENCE,
            "uploads still refused"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    for r in [r2, r3] {
        let (status, answer) = plan(r, &third_id, &third).await;
        assert_eq!(status, 200, "{answer}");
        assert_optimal(&third, &answer);
    }
    let (status, answer) = plan(r3, &cached, &second).await;
    assert_eq!(status, 200, "kept across the restart: {answer}");
    for r in [r1, r2, r3] {
        let began = Instant::now();
        while r.get("/readyz").await.json()["store"] != "up" {
            assert!(began.elapsed() < RECONNECT_PATIENCE, "not resubscribed");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }
    assert_eq!(
        r2.send("DELETE", &format!("/maps/{third_id}"), None)
            .await
            .status,
        204
    );
    for r in [r1, r3] {
        assert!(
            gone_within(r, &third_id, &third, DELETE_REACH).await,
            "still served"
        );
    }
}

#[tokio::test]
async fn the_store_password_comes_from_the_url_or_gridplan_store_password() {
    if !have("redis-server") {
        return;
    }
    let ws = Workspace::new("password");
    let mut redis = Redis::start(&ws);
    redis.restart_with(&["--requirepass", "s3cret"]);
    let port = redis.port;
    let from_env = replica(&ws, &redis.url(), 1, Some("s3cret")).await;
    let in_url = format!("redis://:s3cret@127.0.0.1:{port}/0");
    let from_url = replica(&ws, &in_url, 2, None).await;
    let without = replica(&ws, &redis.url(), 3, None).await;
    let rows = connected_map(7);
    let (status, info) = upload(&from_env.socket, &rows).await;
    assert_eq!(status, 201, "{info}");
    let id = info["id"].as_str().unwrap();
    let (status, answer) = plan(&from_url.socket, id, &rows).await;
    assert_eq!(status, 200, "{answer}");
    // Without the password Redis refuses every command: 503, and /readyz says so.
    let (status, body) = plan(&without.socket, id, &rows).await;
    assert_eq!(status, 503, "{body}");
    assert_eq!(
        without.socket.get("/readyz").await.json()["store"],
        "unavailable"
    );
    assert!(!without.log_text().contains("s3cret") && !from_url.log_text().contains("s3cret"));
}

/// The content id the service gives `rows` (computed by the crate, as any replica does).
fn content_id(rows: &[String]) -> String {
    let text = map_text(rows, "\n");
    let grid = gridplan::grid::parse_movingai(&text, &gridplan::grid::MapLimits::default())
        .expect("a valid map");
    gridplan::grid::MapData::from_grid(grid).content_id()
}

/// An `nginx` round-robin load balancer over `upstreams`, on a loopback port.
struct Nginx {
    socket: Socket,
    _child: Killed,
}

impl Nginx {
    fn start(ws: &Workspace, upstreams: &[SocketAddr]) -> Self {
        let dir = ws.0.join("nginx");
        std::fs::create_dir_all(&dir).unwrap();
        let port = free_port();
        let servers: String = upstreams
            .iter()
            .map(|a| format!("        server {a};\n"))
            .collect();
        let conf = nginx_conf(&dir, port, &servers);
        std::fs::write(dir.join("nginx.conf"), conf).unwrap();
        let child = Command::new("nginx")
            .arg("-p")
            .arg(&dir)
            .arg("-c")
            .arg(dir.join("nginx.conf"))
            .arg("-e")
            .arg(dir.join("error.log"))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start nginx");
        let child = Killed(child);
        let began = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            let log = std::fs::read_to_string(dir.join("error.log")).unwrap_or_default();
            assert!(
                began.elapsed() < START_PATIENCE,
                "nginx did not start:\n{log}"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        Self {
            socket: Socket(format!("127.0.0.1:{port}").parse().unwrap()),
            _child: child,
        }
    }
}

/// A minimal nginx configuration: one process in the foreground, with no master (so that killing
/// it leaves no orphaned worker behind), bodies kept in memory, plain
/// round robin with keep-alive to the replicas, and no retry on another replica (so that every
/// replica's answer is the one the client sees). Client connections stay open for any number
/// of requests (nginx closes them after 1000 by default, which a load test reads as errors).
fn nginx_conf(dir: &Path, port: u16, servers: &str) -> String {
    let dir = dir.display();
    format!(
        "daemon off;\nmaster_process off;\npid {dir}/nginx.pid;\nerror_log {dir}/error.log;\n\
events {{ worker_connections 512; }}\n\
http {{\n    access_log off;\n    keepalive_requests 1000000;\n    client_max_body_size 16m;\n    client_body_buffer_size 16m;\n\
    client_body_temp_path {dir}/body;\n    proxy_temp_path {dir}/proxy;\n\
    fastcgi_temp_path {dir}/fastcgi;\n    uwsgi_temp_path {dir}/uwsgi;\n    scgi_temp_path {dir}/scgi;\n\
    upstream gridplan {{\n{servers}        keepalive 32;\n    }}\n\
    server {{\n        listen 127.0.0.1:{port};\n        location / {{\n\
            proxy_pass http://gridplan;\n            proxy_http_version 1.1;\n\
            proxy_set_header Connection \"\";\n            proxy_next_upstream off;\n\
        }}\n    }}\n}}\n"
    )
}

#[tokio::test]
async fn behind_nginx_a_mixed_load_of_uploads_and_plans_answers_only_2xx() {
    if !have("redis-server") || !have("nginx") {
        return;
    }
    let ws = Workspace::new("nginx");
    let redis = Redis::start(&ws);
    let replicas = three_replicas(&ws, &redis).await;
    let upstreams: Vec<SocketAddr> = replicas.iter().map(|r| r.socket.0).collect();
    let nginx = Nginx::start(&ws, &upstreams);
    let front = nginx.socket;

    // Four clients, each uploading its own maps and planning on all it has uploaded so far:
    // with round robin, most plans land on a replica that never saw the upload.
    const CLIENTS: u64 = 4;
    const ROUNDS: u64 = 12;
    let clients = (0..CLIENTS).map(|client| {
        tokio::spawn(async move {
            let mut mine: Vec<(String, Vec<String>)> = Vec::new();
            let mut plans = 0;
            for round in 0..ROUNDS {
                let rows = connected_map(100 + client * ROUNDS + round);
                let (status, info) = upload(&front, &rows).await;
                assert_eq!(status, 201, "upload through nginx: {info}");
                mine.push((info["id"].as_str().unwrap().to_string(), rows));
                for (id, rows) in &mine {
                    let (status, answer) = plan(&front, id, rows).await;
                    assert_eq!(status, 200, "plan through nginx: {answer}");
                    assert_optimal(rows, &answer);
                    plans += 1;
                }
            }
            plans
        })
    });
    let mut plans = 0;
    for client in clients {
        plans += client.await.expect("a client failed");
    }
    assert_eq!(plans, CLIENTS * ROUNDS * (ROUNDS + 1) / 2);
    // Every replica answered plans, and some needed maps uploaded through another one.
    let mut read_through = 0.0;
    for replica in &replicas {
        let metrics = replica.socket.get("/metrics").await.text();
        let served = r#"gridplan_http_requests_total{route="/plan",method="POST",status="200"}"#;
        assert!(metric(&metrics, served) >= 1.0, "{metrics}");
        read_through += metric(&metrics, "gridplan_store_hits_total");
    }
    assert!(read_through >= 1.0, "no plan needed the store");
}

/// The README's "Deployment" figures (not a test: run it on purpose, on a release binary):
/// `cargo build --release && GRIDPLAN_BIN=target/release/gridplan cargo test --test replicas --
/// --ignored --nocapture deployment_figures`.
/// Plans/s through nginx with one, two and three replicas (`gridplan loadtest --url` on
/// nginx), then the miss path (a plan on a map only Redis has) against a cached plan.
#[tokio::test]
#[ignore = "measures; run on purpose for the README's figures"]
async fn deployment_figures() {
    if !have("redis-server") || !have("nginx") {
        return;
    }
    let ws = Workspace::new("figures");
    let redis = Redis::start(&ws);
    let replicas = three_replicas(&ws, &redis).await;
    for n in 1..=3 {
        let upstreams: Vec<SocketAddr> = replicas[..n].iter().map(|r| r.socket.0).collect();
        let nginx = Nginx::start(&ws, &upstreams);
        let out = Command::new(gridplan_bin())
            .args(["loadtest", "--url", &format!("http://{}", nginx.socket.0)])
            .args(["--connections", "16,64", "--duration", "5", "--warmup", "1"])
            .output()
            .expect("run the load test");
        println!(
            "== {n} replica(s) behind nginx ==\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for side in [100usize, 1024] {
        let mut miss = Vec::new();
        let mut hit = Vec::new();
        for seed in 0..9u64 {
            let mut rows = random_rows(side, side, 20, 1000 + seed);
            rows[0] = ".".repeat(side);
            for row in &mut rows {
                row.replace_range(side - 1.., ".");
            }
            let (status, info) = upload(&replicas[0].socket, &rows).await;
            assert_eq!(status, 201, "{info}");
            let id = info["id"].as_str().unwrap().to_string();
            // Near start and goal, so that the search itself is small beside the map's arrival.
            let body = json!({"map_id": id, "start": point((0, 0)), "goal": point((10, 0))});
            for times in [&mut miss, &mut hit] {
                let began = Instant::now();
                let reply = replicas[1].socket.plan(&body).await;
                times.push(began.elapsed().as_secs_f64() * 1e3);
                assert_eq!(reply.status, 200, "{}", reply.text());
            }
        }
        miss.sort_by(f64::total_cmp);
        hit.sort_by(f64::total_cmp);
        println!(
            "== {side} x {side}: median of 9, ms (min..max) ==\nmiss (read through from Redis): {:.2} ({:.2}..{:.2})\ncached: {:.2} ({:.2}..{:.2})",
            miss[4], miss[0], miss[8], hit[4], hit[0], hit[8]
        );
    }
}
