//! The command line: `gridplan [serve]`, `gridplan scen`, `gridplan plan`, `gridplan paper`,
//! `gridplan maps`, `gridplan loadtest`, `gridplan openapi`.
//!
//! Every `serve` flag can also be set through a `GRIDPLAN_*` environment variable, which is how
//! a container is usually configured.

use crate::grid::Cell;
use crate::search::{
    AdaptiveFormula, Algorithm, CornerRule, Heuristic, Meeting, Named, Neighborhood, OpenListKind,
    Preset, Query, QueryOptions, Smoothing, TurnPenalty, Weight,
};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::net::SocketAddr;
use std::path::PathBuf;

/// Default `--max-batch`: items in one `POST /plan/batch`.
pub const DEFAULT_MAX_BATCH: usize = 1000;
/// Default listen address.
pub const DEFAULT_ADDR: &str = "0.0.0.0:8080";
/// Default map cell limit: 8192 × 8192, the largest map the service is specified to plan on.
pub const DEFAULT_MAX_MAP_CELLS: u64 = 8192 * 8192;
/// Default request body limit: 96 MiB, enough for an 8192 × 8192 `.map` text or rows JSON.
pub const DEFAULT_MAX_BODY_BYTES: usize = 96 * 1024 * 1024;
/// Default map cache budget: 1 GiB.
pub const DEFAULT_CACHE_BYTES: usize = 1024 * 1024 * 1024;
/// Default cap on one search: 10 s, enough for a corner-to-corner A* on an 8192 × 8192 map.
pub const DEFAULT_PLAN_TIMEOUT_MS: u64 = 10_000;
/// Default cap on the search memory a planning worker keeps between jobs: what a 4096 × 4096
/// map needs ([`BYTES_PER_CELL`](crate::search::BYTES_PER_CELL) per cell, plus a fifth for
/// the open list and the path), about 200 MB. A worker that held more after a job frees it.
pub const DEFAULT_MAX_SCRATCH_BYTES: usize = 4096 * 4096 * crate::search::BYTES_PER_CELL * 6 / 5;
/// Default cell limit of a map sent inline in `POST /plan`: 2048 × 2048. Inline maps are
/// parsed for one request and thrown away, so they get a smaller limit than stored ones.
pub const DEFAULT_MAX_INLINE_CELLS: u64 = 2048 * 2048;
/// Default most entries of a cost table (`POST /table`): 100 sources × 100 destinations, which
/// fills in well under a second on Paris_1_512 (see the README's table benchmark).
pub const DEFAULT_MAX_TABLE_CELLS: usize = 10_000;
/// Default longest wait of a plan for a free worker: 1 s, then 503 `overloaded`.
pub const DEFAULT_QUEUE_TIMEOUT_MS: u64 = 1000;
/// Default data folder: none, so uploads live in the cache only (see `ServeConfig::data_dir`).
pub const DEFAULT_DATA_DIR: Option<&str> = None;
/// Default number of plans that may wait for a worker before new ones are refused.
pub const DEFAULT_PLAN_QUEUE: usize = 64;
/// Default time a request head may take to arrive: 10 s, as the issue asks and about what
/// nginx (60 s) and Go's servers are usually tightened to; a real client sends its head in one
/// packet.
pub const DEFAULT_HEADER_TIMEOUT_MS: u64 = 10_000;
/// Default time a whole request body may take to arrive once its head is in: 30 s, which lets
/// the largest body (96 MiB) through at about 3.2 MB/s.
pub const DEFAULT_BODY_TIMEOUT_MS: u64 = 30_000;
/// Default time a kept-alive connection may stay silent between two requests: 60 s, the idle
/// timeout of common load balancers, so that they (not we) close first.
pub const DEFAULT_IDLE_TIMEOUT_MS: u64 = 60_000;
/// Default time the requests in flight get to finish after SIGTERM before every connection
/// left is closed: 10 s, a third of Kubernetes' default termination grace.
pub const DEFAULT_SHUTDOWN_GRACE_MS: u64 = 10_000;

/// gridplan: a path-planning service for occupancy grid maps.
#[derive(Debug, Parser)]
#[command(version, about)]
pub struct Cli {
    /// What to do; `serve` when omitted.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Server settings, accepted without the `serve` word too.
    #[command(flatten)]
    pub serve: ServeConfig,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the HTTP service (the default).
    Serve(ServeConfig),
    /// Run every scenario of a Moving AI `.map.scen` file and compare with its optimal column.
    Scen(ScenArgs),
    /// Plan once on a `.map` file and print the JSON answer (optionally an SVG picture).
    Plan(PlanArgs),
    /// Rerun the paper's experiments (Wang et al. 2024, Section 5) on the sample maps.
    Paper(PaperArgs),
    /// Write the sample maps (`maps/`) that the project generates.
    Maps(MapsArgs),
    /// Load-test `POST /plan` on loopback: throughput, latency, errors, time outside the search.
    Loadtest(LoadtestArgs),
    /// Print the OpenAPI document.
    Openapi,
    /// Ask a running server whether it is ready (`GET /readyz`): exit 0 when it answers 200,
    /// 1 otherwise. The container's `HEALTHCHECK`, which needs no `curl` in the image.
    Healthcheck(HealthcheckArgs),
    /// Print deployment files: Kubernetes manifests or a Compose file, for replicas that share
    /// their maps through Redis.
    Deploy(crate::cli::DeployArgs),
}

/// Arguments of `gridplan healthcheck`.
#[derive(Debug, Clone, Args)]
pub struct HealthcheckArgs {
    /// The server's address: the same variable as `serve --addr`, so that inside the container
    /// it finds the server the image starts; an unspecified address (`0.0.0.0`, `::`) means
    /// this host's loopback.
    #[arg(long, env = "GRIDPLAN_ADDR", default_value = DEFAULT_ADDR)]
    pub addr: SocketAddr,
    /// The path to ask.
    #[arg(long, default_value = "/readyz")]
    pub path: String,
    /// How long to wait for the whole answer, in milliseconds.
    #[arg(long, default_value_t = 2000)]
    pub timeout_ms: u64,
}

/// Log output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum LogFormat {
    /// Human-readable lines.
    #[default]
    Text,
    /// One JSON object per line.
    Json,
}

/// Settings of `gridplan serve`.
#[derive(Debug, Clone, Args)]
pub struct ServeConfig {
    /// Address to listen on.
    #[arg(long, env = "GRIDPLAN_ADDR", default_value = DEFAULT_ADDR)]
    pub addr: SocketAddr,
    /// Folder whose `*.map` files and `*.yaml` Nav2 map bundles (image beside the YAML, as
    /// Nav2 finds it) are loaded at start-up, each served under its file stem.
    #[arg(long, env = "GRIDPLAN_MAPS_DIR", default_value = "maps")]
    pub maps_dir: PathBuf,
    /// Searches that may run at once (default: the number of CPUs).
    #[arg(long, env = "GRIDPLAN_MAX_CONCURRENT_PLANS")]
    pub max_concurrent_plans: Option<usize>,
    /// Plans that may wait for a free worker; past this, requests get 503 overloaded.
    #[arg(long, env = "GRIDPLAN_PLAN_QUEUE", default_value_t = DEFAULT_PLAN_QUEUE)]
    pub plan_queue: usize,
    /// Largest map accepted, in cells (width × height).
    #[arg(long, env = "GRIDPLAN_MAX_MAP_CELLS", default_value_t = DEFAULT_MAX_MAP_CELLS)]
    pub max_map_cells: u64,
    /// Largest request body accepted, in bytes.
    #[arg(long, env = "GRIDPLAN_MAX_BODY_BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES)]
    pub max_body_bytes: usize,
    /// Memory budget of the map cache, in bytes; least recently used uploads and inflated copies
    /// are evicted first, preloaded maps never.
    #[arg(long, env = "GRIDPLAN_CACHE_BYTES", default_value_t = DEFAULT_CACHE_BYTES)]
    pub cache_bytes: usize,
    /// The server's cap on one search, in milliseconds; a request's `timeout_ms` is capped by it.
    #[arg(long, env = "GRIDPLAN_PLAN_TIMEOUT_MS", default_value_t = DEFAULT_PLAN_TIMEOUT_MS)]
    pub plan_timeout_ms: u64,
    /// Search memory a planning worker may keep between jobs, in bytes; a worker holding more
    /// after a job frees it (the next large map allocates it again).
    #[arg(long, env = "GRIDPLAN_MAX_SCRATCH_BYTES", default_value_t = DEFAULT_MAX_SCRATCH_BYTES)]
    pub max_scratch_bytes: usize,
    /// Largest inline map (`map` in `POST /plan`) accepted, in cells; also capped by
    /// `--max-map-cells`.
    #[arg(long, env = "GRIDPLAN_MAX_INLINE_CELLS", default_value_t = DEFAULT_MAX_INLINE_CELLS)]
    pub max_inline_cells: u64,
    /// Longest a plan waits in the queue for a free worker, in milliseconds; one not started
    /// by then gets 503 overloaded and never runs. The search's own deadline (`timeout_ms`,
    /// `--plan-timeout-ms`) starts when a worker takes the plan.
    #[arg(long, env = "GRIDPLAN_QUEUE_TIMEOUT_MS", default_value_t = DEFAULT_QUEUE_TIMEOUT_MS)]
    pub queue_timeout_ms: u64,
    /// Most items in one `POST /plan/batch`; more are refused with 413 `batch_too_large`.
    #[arg(long, env = "GRIDPLAN_MAX_BATCH", default_value_t = DEFAULT_MAX_BATCH)]
    pub max_batch: usize,
    /// Most entries (sources × destinations) one `POST /table` may ask for; past it, 413
    /// `table_too_large`.
    #[arg(long, env = "GRIDPLAN_MAX_TABLE_CELLS", default_value_t = DEFAULT_MAX_TABLE_CELLS)]
    pub max_table_cells: usize,

    // Connections.
    /// Longest a request head may take to arrive, in milliseconds: from the accept on a new
    /// connection, from its first byte on a kept-alive one. Past it the connection is closed,
    /// after a 408 `request_timeout` if part of a head had come.
    #[arg(long, env = "GRIDPLAN_HEADER_TIMEOUT_MS", default_value_t = DEFAULT_HEADER_TIMEOUT_MS,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub header_timeout_ms: u64,
    /// Longest a request body may take to arrive once its head is in, in milliseconds; past it
    /// the request answers 408 `request_timeout` and the connection is closed.
    #[arg(long, env = "GRIDPLAN_BODY_TIMEOUT_MS", default_value_t = DEFAULT_BODY_TIMEOUT_MS,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub body_timeout_ms: u64,
    /// Longest a kept-alive connection may stay silent between two requests, and a client may
    /// leave an answer unread (its socket's send buffer full), in milliseconds; then the
    /// connection is closed.
    #[arg(long, env = "GRIDPLAN_IDLE_TIMEOUT_MS", default_value_t = DEFAULT_IDLE_TIMEOUT_MS,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub idle_timeout_ms: u64,
    /// Client connections open at once (default: the open-file limit less a tenth, at most 1024,
    /// kept for files; capped at 16 384). At the limit the connection idle or stuck in its
    /// head the longest is closed to make room, so new clients are still served.
    #[arg(long, env = "GRIDPLAN_MAX_CONNECTIONS",
          value_parser = clap::value_parser!(u64).range(1..))]
    pub max_connections: Option<u64>,
    /// After SIGTERM, how long the requests in flight get to finish, in milliseconds; then every
    /// connection left is closed and the process exits.
    #[arg(long, env = "GRIDPLAN_SHUTDOWN_GRACE_MS", default_value_t = DEFAULT_SHUTDOWN_GRACE_MS)]
    pub shutdown_grace_ms: u64,
    /// Log format.
    #[arg(long, env = "GRIDPLAN_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
    /// One INFO line per request (method, route, status, error code, latency; map, algorithm
    /// and expanded nodes for plans); `--access-log=false` turns it off.
    #[arg(long, env = "GRIDPLAN_ACCESS_LOG", default_value_t = true, num_args = 0..=1,
          default_missing_value = "true", action = clap::ArgAction::Set)]
    pub access_log: bool,
    /// Folder that keeps uploaded maps across restarts: each upload is written there durably
    /// before it is answered 201, and every map in it is reloaded at start-up. Without it
    /// (the default, [`DEFAULT_DATA_DIR`]) the service is a pure cache and a restart forgets
    /// every upload.
    #[arg(long, env = "GRIDPLAN_DATA_DIR")]
    pub data_dir: Option<PathBuf>,

    // Replicas (issue 14).
    /// Shared map store, `redis://HOST:PORT/DB` or `rediss://…` (TLS), with the password in
    /// the URL (`redis://:PASSWORD@HOST…`) or in `GRIDPLAN_STORE_PASSWORD`: uploads are written
    /// through to it, cache misses read through from it and deletes reach every replica, so
    /// replicas behind a load balancer answer as one service. Without it (the default) each
    /// replica has only its own cache.
    #[arg(long, env = "GRIDPLAN_STORE")]
    pub store: Option<String>,
    /// The shared store's password when its URL carries none.
    #[arg(long, env = "GRIDPLAN_STORE_PASSWORD", hide_env_values = true)]
    pub store_password: Option<String>,

    // Access control.
    /// File of API keys, one `NAME ROLE KEY` a line (roles `read`, `write`, `admin`; `#`
    /// comments). With it every endpoint but `/healthz` and `/readyz` needs
    /// `Authorization: Bearer KEY`; without it (the default) everything is open. A malformed
    /// file stops the server at start-up.
    #[arg(long, env = "GRIDPLAN_API_KEYS")]
    pub api_keys: Option<PathBuf>,
    /// With `--api-keys`, let `/metrics` answer without a key (by default it needs an admin
    /// key), e.g. for a scraper inside the cluster.
    #[arg(long, env = "GRIDPLAN_PUBLIC_METRICS")]
    pub public_metrics: bool,
    /// Requests a second each client may make: per key name with `--api-keys`, else per client
    /// IP address; past it, 429 `rate_limited`. 0 (the default) turns rate limiting off.
    #[arg(long, env = "GRIDPLAN_RATE_LIMIT", default_value_t = 0)]
    pub rate_limit: u32,
    /// Requests a client may make at once before `--rate-limit` paces it (default: the rate).
    #[arg(long, env = "GRIDPLAN_RATE_BURST", default_value_t = 0)]
    pub rate_burst: u32,
    /// An origin browsers may call the API from, e.g. `https://fleet.example.com`; repeatable
    /// (comma-separated in the environment). Without it (the default) no CORS headers are sent.
    #[arg(long, env = "GRIDPLAN_CORS_ORIGIN", value_delimiter = ',')]
    pub cors_origin: Vec<String>,
}

impl ServeConfig {
    /// The number of planning workers.
    pub fn workers(&self) -> usize {
        self.max_concurrent_plans
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()))
            .max(1)
    }
}

impl Default for ServeConfig {
    /// The defaults of the command line, without reading the environment.
    fn default() -> Self {
        Self {
            addr: DEFAULT_ADDR.parse().unwrap(),
            maps_dir: PathBuf::from("maps"),
            max_concurrent_plans: None,
            plan_queue: DEFAULT_PLAN_QUEUE,
            max_map_cells: DEFAULT_MAX_MAP_CELLS,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
            cache_bytes: DEFAULT_CACHE_BYTES,
            plan_timeout_ms: DEFAULT_PLAN_TIMEOUT_MS,
            max_scratch_bytes: DEFAULT_MAX_SCRATCH_BYTES,
            max_inline_cells: DEFAULT_MAX_INLINE_CELLS,
            queue_timeout_ms: DEFAULT_QUEUE_TIMEOUT_MS,
            max_batch: DEFAULT_MAX_BATCH,
            max_table_cells: DEFAULT_MAX_TABLE_CELLS,

            // Connections.
            header_timeout_ms: DEFAULT_HEADER_TIMEOUT_MS,
            body_timeout_ms: DEFAULT_BODY_TIMEOUT_MS,
            idle_timeout_ms: DEFAULT_IDLE_TIMEOUT_MS,
            max_connections: None,
            shutdown_grace_ms: DEFAULT_SHUTDOWN_GRACE_MS,

            log_format: LogFormat::Text,
            access_log: true,
            data_dir: DEFAULT_DATA_DIR.map(PathBuf::from),
            store: None,
            store_password: None,

            // Access control.
            api_keys: None,
            public_metrics: false,
            rate_limit: 0,
            rate_burst: 0,
            cors_origin: Vec::new(),
        }
    }
}

/// Arguments of `gridplan scen`.
#[derive(Debug, Clone, Args)]
pub struct ScenArgs {
    /// The `.map.scen` file.
    pub file: PathBuf,
    /// Folder holding the map the scenarios name (default: the scen file's folder).
    #[arg(long)]
    pub map_dir: Option<PathBuf>,
    /// The planner and its settings.
    #[command(flatten)]
    pub plan: PlanOptions,
    /// Print one JSON summary object on the last line.
    #[arg(long)]
    pub json: bool,
    /// Skip the map's jump table (built as the server builds it when storing a map), so that
    /// `jps` scans its jumps online.
    #[arg(long)]
    pub no_jump_table: bool,
}

/// Arguments of `gridplan maps`.
#[derive(Debug, Clone, Args)]
pub struct MapsArgs {
    /// Folder to write the `.map` files to.
    #[arg(long, default_value = "maps")]
    pub out: PathBuf,
}

/// Arguments of `gridplan plan`.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// The `.map` file.
    pub map: PathBuf,
    /// Start cell as X,Y.
    #[arg(long)]
    pub start: String,
    /// Goal cell as X,Y.
    #[arg(long)]
    pub goal: String,
    /// The planner and its settings.
    #[command(flatten)]
    pub plan: PlanOptions,
    /// Robot radius in cells: obstacles are grown by it before planning.
    #[arg(long, default_value_t = 0)]
    pub inflate: u32,
    /// Also write the plan as an SVG picture to this file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

/// Arguments of `gridplan paper`.
#[derive(Debug, Clone, Args)]
pub struct PaperArgs {
    /// Folder for the SVG figures (none written without it).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs per configuration; the median search time is reported.
    #[arg(long, default_value_t = 101)]
    pub repetitions: usize,
}

/// Arguments of `gridplan loadtest`.
#[derive(Debug, Clone, Args)]
pub struct LoadtestArgs {
    /// A running server to load, e.g. `http://127.0.0.1:8080`. Without it, `gridplan serve` is
    /// started from this binary as a child process on a free loopback port and stopped at the end.
    #[arg(long)]
    pub url: Option<String>,
    /// Concurrent connections, comma-separated; each level runs in turn
    /// [default: 2,16,64; 256 with --overload].
    #[arg(long, value_delimiter = ',')]
    pub connections: Vec<usize>,
    /// Seconds measured per level.
    #[arg(long, default_value_t = 5.0)]
    pub duration: f64,
    /// Seconds of load before each level's measurement starts.
    #[arg(long, default_value_t = 1.0)]
    pub warmup: f64,
    /// Overload instead: long corner-to-corner plans on a large map from many connections, far
    /// more than the planning queue admits; only 503 `overloaded` may come back besides 2xx.
    #[arg(long)]
    pub overload: bool,
    /// Side of the generated square map [default: 100; 1024 with --overload].
    #[arg(long)]
    pub map_size: Option<u32>,
    /// Straight-line distance between start and goal, in cells (not with --overload).
    #[arg(long, default_value_t = 20.0)]
    pub distance: f64,
    /// Start/goal pairs in the request pool [default: 1000; 32 with --overload].
    #[arg(long)]
    pub pairs: Option<usize>,
    /// Seed of the map and the pairs.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The planner and its settings, sent with every request.
    #[command(flatten)]
    pub plan: PlanOptions,
    /// Connections that keep `POST /plan/batch` busy during every level, each sending the
    /// whole pair pool as one batch again as soon as its last is answered; with
    /// `--connections 0`, only they run.
    #[arg(long, default_value_t = 0)]
    pub batch_clients: usize,
    /// A flag for the server child, e.g. `--server-arg=--plan-queue=8`; repeatable.
    #[arg(long = "server-arg", allow_hyphen_values = true)]
    pub server_args: Vec<String>,
    /// Keep the server child's log in this file (by default it is discarded at the end).
    #[arg(long)]
    pub server_log: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// The options of a plan, as flags shared by `plan`, `scen` and `loadtest`: those of
/// `POST /plan`, with the same names and the same rules ([`QueryOptions`]).
#[derive(Debug, Clone, Default, Args)]
pub struct PlanOptions {
    /// The planner [default: astar].
    #[arg(long, value_name = "NAME", value_parser = named::<Algorithm>())]
    pub algorithm: Option<Algorithm>,
    /// Settings bundle of improved_astar [default: paper]; the flags below override it.
    #[arg(long, value_name = "NAME", value_parser = named::<Preset>())]
    pub preset: Option<Preset>,
    /// The moves: 16 adds knight moves, 16-8 is the paper's pruned 16 [default: 8].
    #[arg(long, value_name = "MOVES", value_parser = named::<Neighborhood>())]
    pub neighborhood: Option<Neighborhood>,
    /// The A* heuristic [default: the neighbourhood's: manhattan on 4, octile on 8, euclidean on
    /// 16].
    #[arg(long, value_name = "NAME", value_parser = named::<Heuristic>())]
    pub heuristic: Option<Heuristic>,
    /// When a diagonal may pass between two cells [default: no_cut].
    #[arg(long, value_name = "NAME", value_parser = named::<CornerRule>())]
    pub corner_rule: Option<CornerRule>,
    /// The weight w in f = g + t + w·h: a non-negative number, or `adaptive` [default: 1].
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    pub heuristic_weight: Option<Weight>,
    /// Reading of Eq. 9 with `--heuristic-weight adaptive`.
    #[arg(long, value_name = "NAME", value_parser = named::<AdaptiveFormula>())]
    pub adaptive_formula: Option<AdaptiveFormula>,
    /// The turn penalty t(θ) of Eq. 13; `none` switches a preset's off.
    #[arg(long, value_name = "NAME", value_parser = named::<TurnPenaltyChoice>())]
    pub turn_penalty: Option<TurnPenaltyChoice>,
    /// Search from both ends; `--bidirectional=false` switches a preset's off.
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true,
          default_missing_value = "true")]
    pub bidirectional: Option<bool>,
    /// When a bidirectional search stops [default: first_meeting].
    #[arg(long, value_name = "NAME", value_parser = named::<Meeting>())]
    pub meeting: Option<Meeting>,
    /// The open list [default: heap].
    #[arg(long, value_name = "NAME", value_parser = named::<OpenListKind>())]
    pub open_list: Option<OpenListKind>,
    /// Post-processing of the path [default: none].
    #[arg(long, value_name = "NAME", value_parser = named::<Smoothing>())]
    pub smoothing: Option<Smoothing>,
}

/// A turn penalty or none. An alias, so that clap does not read `Option<Option<_>>` as a flag
/// with an optional value.
pub type TurnPenaltyChoice = Option<TurnPenalty>;

/// The flag parser of a named option: the core's names are the possible values (listed in the
/// help and in errors), and the core's lookup turns the name into the value.
fn named<T: Named + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::NAMES.iter().map(|&(_, name)| name))
        .try_map(|name| T::from_name(&name))
}

impl PlanOptions {
    /// The core options these flags give.
    pub fn options(&self) -> QueryOptions {
        QueryOptions {
            algorithm: self.algorithm,
            preset: self.preset,
            neighborhood: self.neighborhood,
            heuristic: self.heuristic,
            corner_rule: self.corner_rule,
            heuristic_weight: self.heuristic_weight,
            adaptive_formula: self.adaptive_formula,
            turn_penalty: self.turn_penalty,
            bidirectional: self.bidirectional,
            meeting: self.meeting,
            open_list: self.open_list,
            smoothing: self.smoothing,
        }
    }

    /// The query these flags ask for, with placeholder endpoints for the caller to replace
    /// (`scen` takes them from each scenario, `loadtest` from its pairs), or why the options
    /// do not combine.
    pub fn template(&self) -> Result<Query, String> {
        let origin = Cell::new(0, 0);
        self.options()
            .query(origin, origin)
            .map_err(|e| e.to_string())
    }
}
