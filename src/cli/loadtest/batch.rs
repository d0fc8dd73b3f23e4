//! `--batch-clients`: connections that keep `POST /plan/batch` busy while a level runs, each
//! sending the whole pair pool as one batch as soon as its previous batch is answered — the
//! load under which single `/plan` latency must stay low (fair scheduling), and, with
//! `--connections 0`, the batch throughput alone.

use super::client::{error_code, json_number, request_bytes, Connection};
use crate::grid::Cell;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::runtime::Runtime;
use tokio::task::JoinHandle;

/// The `POST /plan/batch` request of every pair, with `options` as the batch's defaults.
pub fn batch_request(
    addr: SocketAddr,
    options: &Value,
    map_id: &str,
    pairs: &[(Cell, Cell)],
) -> Vec<u8> {
    let items: Vec<Value> = pairs
        .iter()
        .map(|(s, g)| json!({"start": {"x": s.x, "y": s.y}, "goal": {"x": g.x, "y": g.y}}))
        .collect();
    let body = json!({"map_id": map_id, "defaults": options, "items": items});
    request_bytes(
        "POST",
        "/plan/batch",
        addr,
        "application/json",
        body.to_string().as_bytes(),
    )
}

/// What the batch clients measured in one level.
#[derive(Debug, Default)]
pub struct BatchOutcome {
    /// Batch clients (connections).
    pub clients: usize,
    /// Batches started in the measured window and answered 200, and their latencies (ns).
    pub latencies: Vec<u64>,
    /// Items those batches planned (`stats.succeeded`).
    pub planned: u64,
    /// Non-200 answers and connection errors, by `"<status> <code>"` or error kind.
    pub failures: BTreeMap<String, u64>,
}

impl BatchOutcome {
    /// Plans per second one client got: planned items over the time its batches took, times
    /// the clients.
    pub fn plans_per_second(&self) -> f64 {
        let busy: u64 = self.latencies.iter().sum();
        if busy == 0 {
            return 0.0;
        }
        self.planned as f64 / (busy as f64 / 1e9) * self.clients as f64
    }

    /// One report line.
    pub fn row(&self) -> String {
        let ms = |ns: u64| ns as f64 / 1e6;
        let mut sorted = self.latencies.clone();
        sorted.sort_unstable();
        format!(
            "  batch clients {}: {} batches answered, {} plans, {:.0} plans/s; batch latency median {:.1} ms, max {:.1} ms; failures {:?}",
            self.clients,
            sorted.len(),
            self.planned,
            self.plans_per_second(),
            sorted.get(sorted.len() / 2).copied().map_or(0.0, ms),
            sorted.last().copied().map_or(0.0, ms),
            self.failures,
        )
    }

    /// The same as JSON.
    pub fn json(&self) -> Value {
        json!({"clients": self.clients, "batches": self.latencies.len(), "plans": self.planned,
               "plans_per_second": self.plans_per_second(), "failures": self.failures})
    }
}

/// The batch clients of one level, running on the generator's runtime.
pub struct BatchClients {
    clients: usize,
    tasks: Vec<JoinHandle<BatchOutcome>>,
}

impl BatchClients {
    /// Starts `clients` batch loops on `runtime`: they run while the runtime is driven (the
    /// level's own loops), count what starts in the window `warmup` from now, lasting
    /// `duration`, and stop after it.
    pub fn start(
        runtime: &Runtime,
        addr: SocketAddr,
        request: &Arc<Vec<u8>>,
        clients: usize,
        warmup: Duration,
        duration: Duration,
    ) -> Self {
        let begin = Instant::now() + warmup;
        let end = begin + duration;
        let tasks = (0..clients)
            .map(|_| runtime.spawn(batch_loop(addr, request.clone(), begin, end)))
            .collect();
        Self { clients, tasks }
    }

    /// Waits for the loops to end and merges what they measured.
    pub fn finish(self, runtime: &Runtime) -> BatchOutcome {
        let mut outcome = BatchOutcome {
            clients: self.clients,
            ..BatchOutcome::default()
        };
        for task in self.tasks {
            let tally = runtime
                .block_on(task)
                .unwrap_or_else(|_| BatchOutcome::default());
            outcome.latencies.extend(tally.latencies);
            outcome.planned += tally.planned;
            for (k, v) in tally.failures {
                *outcome.failures.entry(k).or_default() += v;
            }
        }
        outcome
    }
}

async fn batch_loop(
    addr: SocketAddr,
    request: Arc<Vec<u8>>,
    begin: Instant,
    end: Instant,
) -> BatchOutcome {
    let mut tally = BatchOutcome::default();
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
                    *tally.failures.entry(format!("connect: {e}")).or_default() += 1;
                    tokio::time::sleep(Duration::from_millis(10)).await;
                    continue;
                }
            },
        };
        match conn.exchange(&request).await {
            Ok(reply) if reply.status == 200 => {
                if measured {
                    tally.latencies.push(sent.elapsed().as_nanos() as u64);
                    // The stats close the body: look only there, not through every plan.
                    let tail = &reply.body[reply.body.len().saturating_sub(400)..];
                    tally.planned += json_number(tail, "succeeded").unwrap_or(0.0) as u64;
                }
            }
            Ok(reply) => {
                let key = format!("{} {}", reply.status, error_code(reply.body));
                *tally.failures.entry(key).or_default() += 1;
            }
            Err(e) => {
                *tally.failures.entry(format!("{:?}", e.kind())).or_default() += 1;
                connection = None;
            }
        }
    }
}
