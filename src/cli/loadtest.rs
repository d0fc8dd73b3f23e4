//! `gridplan loadtest`: a load generator for `POST /plan` that anyone can rerun.
//!
//! By default it starts `gridplan serve` from this binary as a child process on a free loopback
//! port (`--url` loads a server that is already running instead), uploads a generated map,
//! precomputes a pool of start/goal pairs that have a path, and then runs closed-loop load at
//! each `--connections` level in turn, reporting throughput, latency quantiles, non-2xx answers
//! by status and code, and how much of the server's time is not the search.
//!
//! `--overload` swaps the workload for long corner-to-corner plans on a large map from many
//! connections, far more than the planning queue admits: the server must shed them with 503
//! `overloaded` and nothing else, and its peak memory (`VmHWM`) shows it stays bounded.
//!
//! `--batch-clients N` adds N connections that keep `POST /plan/batch` busy with the whole
//! pair pool as one batch during every level ([`batch`]): the single plans' latency then shows
//! whether batches starve them, and `--connections 0` measures the batches alone.

mod batch;
mod child;
mod client;
mod drive;
mod report;
mod workload;

use crate::config::LoadtestArgs;
use child::ServerChild;
use client::{get_bytes, request_bytes, Connection};
use serde_json::{json, Value};
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::runtime::Runtime;
use workload::Spread;

/// Connection levels without `--connections`: light load, the target level, heavy load.
const LEVELS: [usize; 3] = [2, 16, 64];
/// Map side and pool size without `--map-size` / `--pairs`: the cached 100 × 100 map.
const MAP_SIZE: u32 = 100;
const PAIRS: usize = 1000;
/// Overload: four times the default plan queue (64) in concurrent plans of about 1 M cells
/// each; few pairs, as each is checked with a full search before the run.
const OVERLOAD_CONNECTIONS: usize = 256;
const OVERLOAD_MAP_SIZE: u32 = 1024;
const OVERLOAD_PAIRS: usize = 32;

/// What a run asks for, with the presets filled in.
struct Workload {
    connections: Vec<usize>,
    map_size: u32,
    pairs: usize,
    spread: Spread,
    options: Value,
}

impl Workload {
    fn from_args(args: &LoadtestArgs) -> Result<Self, String> {
        let connections = match (args.connections.is_empty(), args.overload) {
            (false, _) => args.connections.clone(),
            (true, false) => LEVELS.to_vec(),
            (true, true) => vec![OVERLOAD_CONNECTIONS],
        };
        if connections.contains(&0) && args.batch_clients == 0 {
            return Err("--connections must be at least 1 (0 only with --batch-clients)".into());
        }
        let (map_size, pairs, spread) = if args.overload {
            (OVERLOAD_MAP_SIZE, OVERLOAD_PAIRS, Spread::Corners)
        } else {
            (MAP_SIZE, PAIRS, Spread::Apart(args.distance))
        };
        Ok(Self {
            connections,
            map_size: args.map_size.unwrap_or(map_size),
            pairs: args.pairs.unwrap_or(pairs).max(1),
            spread,
            options: workload::options_json(&args.plan.options()),
        })
    }
}

/// Runs the load test and prints the report; `Ok(false)` when an answer was not what the mode
/// allows (any non-2xx normally; anything but 503 `overloaded` under `--overload`).
pub fn run_loadtest(args: &LoadtestArgs) -> Result<bool, String> {
    let work = Workload::from_args(args)?;
    // The options the server will be sent, as a core query: checked before anything starts, and
    // used to find pairs that have a path under exactly these options.
    let template = args.plan.template()?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the async runtime: {e}"))?;
    let mut child = match &args.url {
        Some(_) => None,
        None => Some(ServerChild::start(
            &args.server_args,
            args.server_log.clone(),
        )?),
    };
    let addr = match (&args.url, &child) {
        (Some(url), _) => parse_url(url)?,
        (None, Some(c)) => c.addr,
        (None, None) => unreachable!("a child is started without --url"),
    };
    wait_ready(&runtime, addr, child.as_mut())?;

    let grid = workload::map(work.map_size, args.seed);
    let map_id = upload(&runtime, addr, &grid.to_movingai())?;
    let workload::Pairs { pairs, mean_search } =
        workload::pairs(&grid, &template, work.spread, work.pairs, args.seed)?;
    let local_search_us = mean_search.as_secs_f64() * 1e6;
    let requests: Arc<Vec<Vec<u8>>> = Arc::new(
        pairs
            .iter()
            .map(|&pair| {
                let body = workload::plan_body(&work.options, &map_id, pair);
                request_bytes("POST", "/plan", addr, "application/json", &body)
            })
            .collect(),
    );
    let batch_request = Arc::new(batch::batch_request(addr, &work.options, &map_id, &pairs));
    let memory_before = child.as_ref().map(ServerChild::memory);
    let log_before = child.as_ref().map_or(0, ServerChild::log_bytes);

    let spread = match work.spread {
        Spread::Apart(d) => format!("about {d} cells apart"),
        Spread::Corners => "corner block to corner block".to_string(),
    };
    if !args.json {
        println!(
            "gridplan loadtest: {} (map {map_id}: {size} x {size}, {:.0}% blocked, seed {}); {} pairs {spread}, search alone {local_search_us:.1} µs each on one thread here; options {}",
            match &child {
                Some(c) => format!("server child pid {} on {addr}", c.pid()),
                None => format!("server at {addr}"),
            },
            workload::DENSITY * 100.0,
            args.seed,
            pairs.len(),
            work.options,
            size = work.map_size,
        );
        println!("{}", report::HEADER);
    }
    let warmup = Duration::from_secs_f64(args.warmup.max(0.0));
    let duration = Duration::from_secs_f64(args.duration.max(0.001));
    let mut levels = Vec::new();
    let mut passed = true;
    for &connections in &work.connections {
        let pid = child.as_ref().map(ServerChild::pid);
        let batches = (args.batch_clients > 0).then(|| {
            batch::BatchClients::start(
                &runtime,
                addr,
                &batch_request,
                args.batch_clients,
                warmup,
                duration,
            )
        });
        let outcome = drive::run_level(
            &runtime,
            addr,
            &requests,
            connections,
            warmup,
            duration,
            pid,
        );
        if let Some(c) = child.as_mut() {
            c.check_alive()?;
        }
        let batches = batches.map(|b| b.finish(&runtime));
        let allowed = |key: &str| args.overload && key == "503 overloaded";
        passed &= outcome.io_errors.is_empty()
            && (outcome.ok > 0 || connections == 0)
            && outcome.non_2xx.keys().all(|k| allowed(k))
            && batches
                .as_ref()
                .is_none_or(|b| b.failures.is_empty() && !b.latencies.is_empty());
        if !args.json {
            if connections > 0 {
                println!("{}", report::row(&outcome));
            }
            if let Some(b) = &batches {
                println!("{}", b.row());
            }
        }
        let mut level = report::json(&outcome);
        if let Some(b) = &batches {
            level["batch"] = b.json();
        }
        levels.push(level);
    }

    let memory_after = child.as_ref().map(ServerChild::memory);
    let logged = child
        .as_ref()
        .map(|c| c.log_bytes().saturating_sub(log_before));
    if !args.json {
        if let (Some(before), Some(after)) = (memory_before, memory_after) {
            println!(
                "server memory: {} KiB resident after setup, {} KiB at the end, peak {} KiB (VmHWM)",
                before.rss_kib, after.rss_kib, after.peak_rss_kib
            );
        }
        if let Some(bytes) = logged {
            println!("server log: {bytes} bytes written during the load");
        }
        println!("{}", if passed { "passed" } else { "FAILED" });
    } else {
        println!(
            "{}",
            json!({
                "target": if child.is_some() { "child" } else { "url" },
                "addr": addr.to_string(),
                "server_pid": child.as_ref().map(ServerChild::pid),
                "map": {"id": map_id, "width": work.map_size, "height": work.map_size,
                        "density": workload::DENSITY, "seed": args.seed},
                "pairs": pairs.len(),
                "local_search_us_mean": local_search_us,
                "spread": spread,
                "options": work.options,
                "overload": args.overload,
                "levels": levels,
                "server_memory_before_kib": memory_before,
                "server_memory_after_kib": memory_after,
                "server_log_bytes": logged,
                "passed": passed,
            })
        );
    }
    if let Some(c) = child {
        c.stop();
    }
    Ok(passed)
}

/// `http://host:port[/]` to a socket address.
fn parse_url(url: &str) -> Result<SocketAddr, String> {
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| format!("--url must start with http://, got {url:?}"))?;
    let authority = rest.trim_end_matches('/');
    if authority.contains('/') {
        return Err(format!("--url takes no path, got {url:?}"));
    }
    let with_port = if authority
        .rsplit_once(':')
        .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
    {
        authority.to_string()
    } else {
        format!("{authority}:80")
    };
    with_port
        .to_socket_addrs()
        .map_err(|e| format!("--url {url}: {e}"))?
        .next()
        .ok_or_else(|| format!("--url {url}: no address"))
}

/// Polls `/readyz` until it answers 200.
fn wait_ready(
    runtime: &Runtime,
    addr: SocketAddr,
    mut child: Option<&mut ServerChild>,
) -> Result<(), String> {
    let began = Instant::now();
    let request = get_bytes("/readyz", addr);
    loop {
        let status = runtime.block_on(async {
            let mut conn = Connection::open(addr).await.ok()?;
            conn.exchange(&request).await.ok().map(|r| r.status)
        });
        if status == Some(200) {
            return Ok(());
        }
        if let Some(c) = child.as_deref_mut() {
            c.check_alive()?;
        }
        if began.elapsed() > Duration::from_secs(30) {
            return Err(format!("{addr} did not become ready within 30 s"));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Uploads the map as `.map` text and returns its id.
fn upload(runtime: &Runtime, addr: SocketAddr, text: &str) -> Result<String, String> {
    let request = request_bytes("POST", "/maps", addr, "text/plain", text.as_bytes());
    runtime.block_on(async {
        let mut conn = Connection::open(addr)
            .await
            .map_err(|e| format!("{addr}: {e}"))?;
        let reply = conn
            .exchange(&request)
            .await
            .map_err(|e| format!("uploading the map: {e}"))?;
        let body: Value = serde_json::from_slice(reply.body).unwrap_or(Value::Null);
        match (reply.status, body["id"].as_str()) {
            (200 | 201, Some(id)) => Ok(id.to_string()),
            (status, _) => Err(format!("uploading the map: {status} {body}")),
        }
    })
}
