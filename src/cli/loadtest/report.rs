//! What a level's numbers mean, as a table row and as JSON.
//!
//! The two "outside the search" figures answer different questions:
//! - `server_cpu_outside_search`: of the CPU time the server process used in the window (all
//!   threads, user + system, so the kernel's TCP work too), the share that was not the search
//!   itself (`stats.search_time_us` of the answers). This is the cost of the request path — HTTP,
//!   JSON, the hop to the planning pool, logging, metrics — and what profiling tries to shrink.
//!   Only known when the server is our child.
//! - `latency_outside_search`: of the latency the client saw, summed over 2xx answers, the share
//!   that was not the search. It includes waiting: for a CPU, in the pool's queue, in the
//!   socket, in the generator. It grows with the connection count even when nothing gets
//!   slower, because closed loops then queue behind each other.

use super::drive::Outcome;
use serde_json::{json, Value};

fn per_request_us(cpu: std::time::Duration, requests: u64) -> f64 {
    cpu.as_secs_f64() * 1e6 / requests.max(1) as f64
}

/// Derived figures of one level.
struct Figures {
    throughput: f64,
    search_us_mean: f64,
    latency_outside: f64,
    server_cpu_us: Option<f64>,
    server_outside: Option<f64>,
    client_cpu_us: f64,
}

fn figures(o: &Outcome) -> Figures {
    let requests = o.requests();
    let server_cpu_us = o.server_cpu.map(|c| per_request_us(c, requests));
    let search_per_request = o.search_us / requests.max(1) as f64;
    Figures {
        throughput: requests as f64 / o.window.as_secs_f64(),
        search_us_mean: o.search_us / o.ok.max(1) as f64,
        latency_outside: 1.0 - o.search_us / o.ok_latency_us.max(f64::MIN_POSITIVE),
        server_cpu_us,
        server_outside: server_cpu_us
            .filter(|&c| c > 0.0)
            .map(|c| 1.0 - search_per_request / c),
        client_cpu_us: per_request_us(o.client_cpu, requests),
    }
}

/// The header of the text table.
pub const HEADER: &str = "conns   requests    plans/s  p50 ms  p90 ms  p99 ms  max ms  search µs  server cpu µs/req (outside search)  client cpu µs/req  latency outside search  non-2xx";

/// One row of the text table.
pub fn row(o: &Outcome) -> String {
    let f = figures(o);
    let server = match (f.server_cpu_us, f.server_outside) {
        (Some(c), Some(s)) => format!("{c:>8.1} ({:>5.1}%)", s * 100.0),
        _ => format!("{:>17}", "-"),
    };
    let mut bad: Vec<String> = o
        .non_2xx
        .iter()
        .map(|(k, v)| format!("{v} × {k}"))
        .collect();
    bad.extend(o.io_errors.iter().map(|(k, v)| format!("{v} × io {k}")));
    let bad = if bad.is_empty() {
        "0".to_string()
    } else {
        bad.join(", ")
    };
    format!(
        "{:>5} {:>10} {:>10.0} {:>7.3} {:>7.3} {:>7.3} {:>7.2} {:>10.2}  {server:>34}  {:>17.1}  {:>21.1}%  {bad}",
        o.connections,
        o.requests(),
        f.throughput,
        o.latency_ms(0.5),
        o.latency_ms(0.9),
        o.latency_ms(0.99),
        o.latency_ms(1.0),
        f.search_us_mean,
        f.client_cpu_us,
        f.latency_outside * 100.0,
    )
}

/// One level as JSON.
pub fn json(o: &Outcome) -> Value {
    let f = figures(o);
    json!({
        "connections": o.connections,
        "duration_s": o.window.as_secs_f64(),
        "requests": o.requests(),
        "throughput_per_s": f.throughput,
        "latency_ms": {
            "p50": o.latency_ms(0.5),
            "p90": o.latency_ms(0.9),
            "p99": o.latency_ms(0.99),
            "max": o.latency_ms(1.0),
            "mean": o.latencies.iter().sum::<u64>() as f64 / o.latencies.len().max(1) as f64 / 1e6,
        },
        "ok": o.ok,
        "non_2xx": o.non_2xx,
        "io_errors": o.io_errors,
        "search_us_mean": f.search_us_mean,
        "handler_us_mean": o.handler_us / o.ok.max(1) as f64,
        "server_cpu_us_per_request": f.server_cpu_us,
        "server_cpu_outside_search": f.server_outside,
        "client_cpu_us_per_request": f.client_cpu_us,
        "server_context_switches_per_request": o
            .server_switches
            .map(|n| n as f64 / o.requests().max(1) as f64),
        "latency_outside_search": f.latency_outside,
    })
}
