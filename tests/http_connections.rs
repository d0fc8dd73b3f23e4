//! Connections under abuse, on a `gridplan serve` child process (its own file limit, SIGTERM):
//! slowloris clients and idle sockets up to the file limit do not keep `/healthz` from answering,
//! the connection limit makes room by evicting the connections that wait longest for a head
//! (never one with a request in flight), the header, idle, send and body timeouts close what
//! they should, and shutdown answers kept-alive connections 503 and ends at its grace, even with a
//! half-sent request.
//!
//! The tests print the `/healthz` latencies they see (the README's figures come from a release
//! run: `cargo test --release --test http_connections -- --nocapture --test-threads 1`) and
//! assert only answers, never times.
//!
//! Run: `cargo test --release --test http_connections`.

mod common;

use common::*;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::net::TcpStream;

/// The tests that open thousands of sockets take turns: together they would pass the test
/// process's own file limit.
static FD_HEAVY: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

/// Slowloris clients, as the issue counts them.
const SLOWLORIS: usize = 1000;

/// At most this many idle sockets (the figure), however high the file limit.
const MAX_IDLE: usize = 20_000;

/// Descriptors the idle-socket test leaves to the rest of the test process.
const FD_MARGIN: usize = 300;

/// A header timeout no test waits for, so that only eviction closes a waiting connection.
const NEVER: &str = "600000";

/// Raises this process's soft open-file limit to the hard one (the server child inherits it
/// and raises its own); gives the soft limit.
fn raise_fd_limit() -> usize {
    let limit = rlimit::increase_nofile_limit(u64::MAX).expect("the open-file limit");
    usize::try_from(limit).unwrap_or(usize::MAX)
}

/// Descriptors this process has open.
fn open_fds() -> usize {
    std::fs::read_dir("/proc/self/fd").map_or(64, |dir| dir.count())
}

async fn metrics(socket: &Socket) -> BTreeMap<String, f64> {
    let reply = socket.get("/metrics").await;
    assert_eq!(reply.status, 200, "{}", reply.text());
    parse_metrics(&reply.text())
}

fn metric(samples: &BTreeMap<String, f64>, name: &str) -> f64 {
    *samples
        .get(name)
        .unwrap_or_else(|| panic!("no {name} in /metrics"))
}

fn evicted(samples: &BTreeMap<String, f64>) -> f64 {
    metric(
        samples,
        "gridplan_connections_closed_total{reason=\"evicted\"}",
    )
}

/// `/healthz` on a fresh connection `times` times, `every` apart: each answers 200; gives
/// the latencies (connect to close).
async fn probe_healthz(socket: &Socket, times: usize, every: Duration) -> Vec<Duration> {
    let mut latencies = Vec::with_capacity(times);
    for _ in 0..times {
        let began = Instant::now();
        let reply = socket.get("/healthz").await;
        latencies.push(began.elapsed());
        assert_eq!(reply.ok(200)["status"], "ok");
        tokio::time::sleep(every).await;
    }
    latencies
}

/// `min / median / max` in milliseconds.
fn summary(latencies: &[Duration]) -> String {
    let mut ms: Vec<f64> = latencies.iter().map(|d| d.as_secs_f64() * 1e3).collect();
    ms.sort_by(f64::total_cmp);
    format!(
        "min {:.2} ms, median {:.2} ms, max {:.2} ms over {} requests",
        ms[0],
        ms[ms.len() / 2],
        ms[ms.len() - 1],
        ms.len()
    )
}

/// Polls `/metrics` until `check` holds.
async fn wait_metrics(socket: &Socket, what: &str, check: impl Fn(&BTreeMap<String, f64>) -> bool) {
    let began = Instant::now();
    loop {
        let samples = metrics(socket).await;
        if check(&samples) {
            return;
        }
        assert!(
            began.elapsed() < PATIENCE,
            "{what}: never so in {samples:?}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn healthz_answers_beside_1000_slowloris_connections() {
    let _turn = FD_HEAVY.lock().await;
    raise_fd_limit();
    let server = ChildServer::start("slowloris", &["--header-timeout-ms", NEVER]).await;
    let mut clients = Vec::with_capacity(SLOWLORIS);
    for _ in 0..SLOWLORIS {
        let client = Conn::connect(server.socket.0).await.expect("connect");
        // A head that never ends: one more byte of a header value every second.
        client
            .write(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")
            .await
            .expect("the start of a head");
        clients.push(client);
    }
    let clients = Arc::new(clients);
    let drip = tokio::spawn({
        let clients = Arc::clone(&clients);
        async move {
            loop {
                tokio::time::sleep(Duration::from_secs(1)).await;
                for client in clients.iter() {
                    let _ = client.stream.try_write(b"a");
                }
            }
        }
    });
    wait_metrics(&server.socket, "all slowloris connections open", |m| {
        metric(m, "gridplan_connections_waiting") >= SLOWLORIS as f64
    })
    .await;

    let latencies = probe_healthz(&server.socket, 12, Duration::from_millis(400)).await;
    println!(
        "/healthz beside {SLOWLORIS} slowloris connections: {}",
        summary(&latencies)
    );
    drip.abort();
    // Below the connection limit nothing was evicted: the slowloris clients are all still
    // there, dribbling, while others are served.
    let samples = metrics(&server.socket).await;
    assert_eq!(evicted(&samples), 0.0);
    assert!(metric(&samples, "gridplan_connections_waiting") >= SLOWLORIS as f64);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn healthz_answers_beside_idle_connections_up_to_the_file_limit() {
    let _turn = FD_HEAVY.lock().await;
    let limit = raise_fd_limit();
    let server = ChildServer::start("idle", &["--header-timeout-ms", NEVER]).await;
    let max = server.logged_number("max_connections") as usize;
    let count = limit.saturating_sub(open_fds() + FD_MARGIN).min(MAX_IDLE);
    let began = Instant::now();
    let mut idle = Vec::with_capacity(count);
    for i in 0..count {
        match Conn::connect(server.socket.0).await {
            Ok(conn) => idle.push(conn),
            // The machine's ephemeral ports, shared with whatever else runs on it, ran out:
            // the client's limit, not the server's doing.
            Err(e) if e.kind() == std::io::ErrorKind::AddrNotAvailable => {
                println!("no ephemeral port left after {i} connections");
                break;
            }
            Err(e) => panic!("idle connection {i} of {count}: {e}"),
        }
    }
    let count = idle.len();
    println!(
        "{count} idle connections opened in {:.1} s (file limit {limit}, server max_connections \
         {max})",
        began.elapsed().as_secs_f64()
    );

    let latencies = probe_healthz(&server.socket, 10, Duration::from_millis(50)).await;
    println!(
        "/healthz beside {count} idle connections: {}",
        summary(&latencies)
    );
    let samples = metrics(&server.socket).await;
    let open = metric(&samples, "gridplan_connections_open");
    println!(
        "server: {open} connections open, {} evicted, {} MiB resident",
        evicted(&samples),
        server.resident_kib().unwrap_or(0) / 1024
    );
    assert!(open <= max as f64, "{open} open over the limit of {max}");
    if count > max {
        // Every connection past the limit, and each probe, made room by closing the idle one
        // that had waited longest: the first ones opened.
        assert!(evicted(&samples) >= (count - max) as f64, "{samples:?}");
        for first in &idle[..10] {
            assert_eq!(first.listen(PATIENCE).await, Heard::Closed(Vec::new()));
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn at_the_connection_limit_the_longest_waiting_connections_make_room() {
    let _turn = FD_HEAVY.lock().await;
    let server = ChildServer::start(
        "evict",
        &[
            "--max-connections",
            "16",
            "--header-timeout-ms",
            NEVER,
            "--body-timeout-ms",
            NEVER,
        ],
    )
    .await;
    // The oldest connection of all has its head in and its body on the way: it is busy, and
    // is never evicted however long it takes (up to the body timeout).
    let busy = Conn::connect(server.socket.0).await.unwrap();
    busy.write(
        b"POST /plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n\
          Content-Length: 2\r\n\r\n{",
    )
    .await
    .unwrap();
    // Busy, not waiting: only `/metrics`' own connection and the busy one are open.
    wait_metrics(&server.socket, "the busy connection", |m| {
        metric(m, "gridplan_connections_open") == 2.0
            && metric(m, "gridplan_connections_waiting") == 0.0
    })
    .await;

    let mut idle = Vec::new();
    for _ in 0..40 {
        idle.push(Conn::connect(server.socket.0).await.unwrap());
    }
    let latencies = probe_healthz(&server.socket, 5, Duration::ZERO).await;
    println!(
        "/healthz at a limit of 16 with 40 idle connections: {}",
        summary(&latencies)
    );
    let samples = metrics(&server.socket).await;
    assert!(
        metric(&samples, "gridplan_connections_open") <= 16.0,
        "{samples:?}"
    );
    // 41 connections through 16 places: at least 25 made room for later ones.
    assert!(evicted(&samples) >= 25.0, "{samples:?}");
    for first in &idle[..10] {
        assert_eq!(first.listen(PATIENCE).await, Heard::Closed(Vec::new()));
    }
    for last in &idle[35..] {
        assert_eq!(
            last.listen(Duration::from_millis(200)).await,
            Heard::Open(Vec::new())
        );
    }
    // The busy request is still served when its body ends.
    busy.write(b"}").await.unwrap();
    busy.read_reply().await.error(400, "invalid_request");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn timeouts_close_silent_idle_stalled_and_half_sent_connections() {
    let server = ChildServer::start(
        "timeouts",
        // Short, but long enough that a loaded machine does not stall the test past them
        // between two requests of one connection.
        &[
            "--header-timeout-ms",
            "1000",
            "--idle-timeout-ms",
            "1000",
            "--body-timeout-ms",
            "1000",
        ],
    )
    .await;
    let addr = server.socket.0;
    let silent = async {
        // Nothing sent: closed without a word when the header time is up.
        let conn = Conn::connect(addr).await.unwrap();
        assert_eq!(conn.listen(PATIENCE).await, Heard::Closed(Vec::new()));
    };
    let half_head = async {
        let conn = Conn::connect(addr).await.unwrap();
        conn.write(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n")
            .await
            .unwrap();
        let Heard::Closed(raw) = conn.listen(PATIENCE).await else {
            panic!("a half-sent head is never closed");
        };
        let reply = parse_response(&raw);
        let body = reply.error(408, "request_timeout");
        assert!(body["message"].as_str().unwrap().contains("head"), "{body}");
        assert_eq!(reply.header("connection"), Some("close"));
    };
    let kept_alive = async {
        // Two requests on one connection, then silence: closed at the idle timeout.
        let conn = Conn::connect(addr).await.unwrap();
        conn.get("/healthz").await.ok(200);
        conn.get("/readyz").await.ok(200);
        assert_eq!(conn.listen(PATIENCE).await, Heard::Closed(Vec::new()));
    };
    let half_body = async {
        let conn = Conn::connect(addr).await.unwrap();
        conn.write(
            b"POST /plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n\
              Content-Length: 1000\r\n\r\n{\"map_id\": ",
        )
        .await
        .unwrap();
        let Heard::Closed(raw) = conn.listen(PATIENCE).await else {
            panic!("a half-sent body is never answered");
        };
        let reply = parse_response(&raw);
        let body = reply.error(408, "request_timeout");
        assert!(body["message"].as_str().unwrap().contains("body"), "{body}");
        assert_eq!(reply.header("connection"), Some("close"));
    };
    let half_multipart = async {
        // A Nav2 bundle upload whose image part never ends: the same 408, not a 400.
        let conn = Conn::connect(addr).await.unwrap();
        conn.write(
            b"POST /maps HTTP/1.1\r\nHost: 127.0.0.1\r\n\
              Content-Type: multipart/form-data; boundary=XyZ\r\nContent-Length: 5000\r\n\r\n\
              --XyZ\r\nContent-Disposition: form-data; name=\"image\"; filename=\"m.pgm\"\r\n\r\nP5\n",
        )
        .await
        .unwrap();
        let Heard::Closed(raw) = conn.listen(PATIENCE).await else {
            panic!("a half-sent multipart body is never answered");
        };
        let reply = parse_response(&raw);
        let body = reply.error(408, "request_timeout");
        assert!(body["message"].as_str().unwrap().contains("body"), "{body}");
    };
    let stalled = async {
        // Answers asked for and never read, with a small receive buffer: hyper's writes are
        // refused, and the connection is closed after the idle timeout.
        let socket = tokio::net::TcpSocket::new_v4().unwrap();
        socket.set_recv_buffer_size(4096).unwrap();
        let conn = Conn {
            stream: socket.connect(addr).await.unwrap(),
        };
        let request = "GET /openapi.json HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".repeat(200);
        conn.write(request.as_bytes()).await.unwrap();
        wait_metrics(&server.socket, "a send timeout", |m| {
            metric(
                m,
                "gridplan_connections_closed_total{reason=\"send_timeout\"}",
            ) >= 1.0
        })
        .await;
        assert!(matches!(conn.listen(PATIENCE).await, Heard::Closed(_)));
    };
    tokio::join!(
        silent,
        half_head,
        kept_alive,
        half_body,
        half_multipart,
        stalled
    );
    let samples = metrics(&server.socket).await;
    let closed = |reason: &str| {
        metric(
            &samples,
            &format!("gridplan_connections_closed_total{{reason=\"{reason}\"}}"),
        )
    };
    assert!(closed("header_timeout") >= 2.0, "{samples:?}");
    assert!(closed("idle_timeout") >= 1.0, "{samples:?}");
    // The two late bodies (JSON and multipart); the half head's 408 is the server's own.
    assert_eq!(
        metric(&samples, "gridplan_errors_total{code=\"request_timeout\"}"),
        2.0
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_answers_kept_alive_connections_503_and_ends_at_the_grace() {
    let grace = Duration::from_millis(1500);
    let mut server = ChildServer::start(
        "shutdown",
        &[
            "--shutdown-grace-ms",
            "1500",
            "--header-timeout-ms",
            NEVER,
            "--idle-timeout-ms",
            NEVER,
        ],
    )
    .await;
    let addr = server.socket.0;
    let kept = Conn::connect(addr).await.unwrap();
    kept.get("/healthz").await.ok(200);
    // Half a request: without the grace it would hold the server up for the header timeout.
    let half = Conn::connect(addr).await.unwrap();
    half.write(b"POST /plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Le")
        .await
        .unwrap();

    server.terminate();
    let signalled = Instant::now();
    // The listener closes first.
    while TcpStream::connect(addr).await.is_ok() {
        assert!(
            signalled.elapsed() < PATIENCE,
            "still accepting after SIGTERM"
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    // The next request on a kept-alive connection is told, and the connection closed.
    let reply = kept.get("/healthz").await;
    reply.error(503, "shutting_down");
    assert_eq!(reply.header("connection"), Some("close"));
    assert!(reply.header("retry-after").is_some());
    assert_eq!(kept.listen(PATIENCE).await, Heard::Closed(Vec::new()));

    let status = server
        .wait_exit(grace + PATIENCE)
        .await
        .unwrap_or_else(|| panic!("still running long after the grace:\n{}", server.log_text()));
    println!(
        "exited {:.2} s after SIGTERM (grace {:.1} s)",
        signalled.elapsed().as_secs_f64(),
        grace.as_secs_f64()
    );
    assert!(status.success(), "{status}:\n{}", server.log_text());
    assert!(matches!(half.listen(PATIENCE).await, Heard::Closed(_)));
    assert!(
        server.log_text().contains("shutdown grace over"),
        "{}",
        server.log_text()
    );
}
