//! One load level: `connections` closed loops, each sending its next request as soon as the
//! previous answer is in, on the generator's single-threaded runtime.
//!
//! A level runs a warm-up, then a measured window; a request counts when it *starts* inside the
//! window, so slow answers (overload) are waited for rather than cut off. The CPU time of both
//! processes is sampled exactly at the window's edges by a timer task.

use super::child::{context_switches, process_cpu_time};
use super::client::{error_code, json_number, Connection};
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::runtime::Runtime;

/// What one level measured.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Connections (closed loops).
    pub connections: usize,
    /// Length of the measured window.
    pub window: Duration,
    /// Latency of every measured request, nanoseconds, sorted.
    pub latencies: Vec<u64>,
    /// 2xx answers.
    pub ok: u64,
    /// Non-2xx answers by `"<status> <code>"`.
    pub non_2xx: BTreeMap<String, u64>,
    /// Requests that got no answer (connection errors) by error kind.
    pub io_errors: BTreeMap<String, u64>,
    /// Sum of `stats.search_time_us` over 2xx answers.
    pub search_us: f64,
    /// Sum of `stats.total_time_us` (the handler's own time) over 2xx answers.
    pub handler_us: f64,
    /// Sum of the latencies of 2xx answers, microseconds.
    pub ok_latency_us: f64,
    /// The generator's CPU time in the window.
    pub client_cpu: Duration,
    /// The server's CPU time in the window, when it is our child.
    pub server_cpu: Option<Duration>,
    /// The server's context switches in the window, when it is our child.
    pub server_switches: Option<u64>,
}

impl Outcome {
    /// Measured requests, answered or not.
    pub fn requests(&self) -> u64 {
        self.latencies.len() as u64
    }

    /// The `q` quantile of latency in milliseconds (nearest rank).
    pub fn latency_ms(&self, q: f64) -> f64 {
        if self.latencies.is_empty() {
            return 0.0;
        }
        let rank =
            ((q * self.latencies.len() as f64).ceil() as usize).clamp(1, self.latencies.len());
        self.latencies[rank - 1] as f64 / 1e6
    }

    fn merge(&mut self, tally: Outcome) {
        self.latencies.extend(tally.latencies);
        self.ok += tally.ok;
        for (k, v) in tally.non_2xx {
            *self.non_2xx.entry(k).or_default() += v;
        }
        for (k, v) in tally.io_errors {
            *self.io_errors.entry(k).or_default() += v;
        }
        self.search_us += tally.search_us;
        self.handler_us += tally.handler_us;
        self.ok_latency_us += tally.ok_latency_us;
    }
}

/// Runs one level against `addr`, cycling through `requests` (each a complete HTTP request).
pub fn run_level(
    runtime: &Runtime,
    addr: SocketAddr,
    requests: &Arc<Vec<Vec<u8>>>,
    connections: usize,
    warmup: Duration,
    duration: Duration,
    server_pid: Option<u32>,
) -> Outcome {
    runtime.block_on(async {
        let begin = Instant::now() + warmup;
        let end = begin + duration;
        let sample = move || {
            let server = server_pid.map(|pid| {
                (
                    process_cpu_time(&format!("/proc/{pid}/stat")),
                    context_switches(pid),
                )
            });
            (process_cpu_time("/proc/self/stat"), server)
        };
        let sampler = tokio::spawn(async move {
            tokio::time::sleep_until(begin.into()).await;
            let (client_first, server_first) = sample();
            tokio::time::sleep_until(end.into()).await;
            let (client_last, server_last) = sample();
            let server = server_first
                .zip(server_last)
                .map(|((c0, s0), (c1, s1))| (c1.saturating_sub(c0), s1.saturating_sub(s0)));
            (client_last.saturating_sub(client_first), server)
        });
        let loops: Vec<_> = (0..connections)
            .map(|i| {
                let requests = requests.clone();
                // Spread the loops over the pool so that they do not ask the same thing in step.
                let first = i * requests.len() / connections.max(1);
                tokio::spawn(closed_loop(addr, requests, first, begin, end))
            })
            .collect();
        let mut outcome = Outcome {
            connections,
            window: duration,
            ..Outcome::default()
        };
        for task in loops {
            outcome.merge(task.await.expect("a load loop panicked"));
        }
        let (client, server) = sampler.await.expect("the CPU sampler panicked");
        outcome.client_cpu = client;
        outcome.server_cpu = server.map(|s| s.0);
        outcome.server_switches = server.map(|s| s.1);
        outcome.latencies.sort_unstable();
        outcome
    })
}

/// One connection's loop until `end`; requests started before `begin` are warm-up.
async fn closed_loop(
    addr: SocketAddr,
    requests: Arc<Vec<Vec<u8>>>,
    mut next: usize,
    begin: Instant,
    end: Instant,
) -> Outcome {
    let mut tally = Outcome::default();
    let mut connection = None;
    loop {
        let sent = Instant::now();
        if sent >= end {
            return tally;
        }
        let measured = sent >= begin;
        let conn = match connection.as_mut() {
            Some(c) => c,
            None => match Connection::open(addr).await {
                Ok(c) => connection.insert(c),
                Err(e) => {
                    if measured {
                        *tally.io_errors.entry(format!("connect: {e}")).or_default() += 1;
                        tally.latencies.push(sent.elapsed().as_nanos() as u64);
                    }
                    // A refused connection fails at once; do not spin on it.
                    tokio::time::sleep(Duration::from_millis(10)).await;
                    continue;
                }
            },
        };
        let request = &requests[next % requests.len()];
        next += 1;
        let reply = match conn.exchange(request).await {
            Ok(reply) => reply,
            Err(e) => {
                if measured {
                    *tally
                        .io_errors
                        .entry(format!("{:?}", e.kind()))
                        .or_default() += 1;
                    tally.latencies.push(sent.elapsed().as_nanos() as u64);
                }
                connection = None;
                continue;
            }
        };
        let latency = sent.elapsed();
        if !measured {
            continue;
        }
        tally.latencies.push(latency.as_nanos() as u64);
        if (200..300).contains(&reply.status) {
            tally.ok += 1;
            tally.search_us += json_number(reply.body, "search_time_us").unwrap_or(0.0);
            tally.handler_us += json_number(reply.body, "total_time_us").unwrap_or(0.0);
            tally.ok_latency_us += latency.as_secs_f64() * 1e6;
        } else {
            let key = format!("{} {}", reply.status, error_code(reply.body));
            *tally.non_2xx.entry(key).or_default() += 1;
        }
    }
}
