//! gridplan: a path-planning service for mobile-robot fleets.
//!
//! A fleet manager uploads an occupancy grid, gets a content-derived map id, and asks for
//! paths between cells. The crate is both the service and an embeddable planning core.
//!
//! # Layout
//! The core — `grid`, `search`, `path`, `route` — is pure Rust: no HTTP, no async runtime, no serde.
//! - [`grid`]: the ground floor: the map model (a padded bitset, and [`grid::MapData`] with
//!   the unknown and graded layers and the frame), its parsers (Moving AI, Nav2 bundles,
//!   `OccupancyGrid` data), the Nav2 export, obstacle inflation, the cost layer in Nav2's scale
//!   ([`grid::CostLayer`], built with Nav2's static-layer, inflation and keep-out rules on an
//!   exact distance transform) and the sample-map generators.
//!   It imports nothing else of the crate.
//! - [`search`]: the planners (A*, Dijkstra, JPS, the paper's improved A*, each cost-aware on a
//!   cost layer but JPS, and any-angle Lazy Theta*); every option and its
//!   wire name (`options`), [`search::Query`] and its validation, [`search::PreparedMap`] (a
//!   grid and what is derived from it once, such as the jump table), reusable scratch memory
//!   and cancellation.
//! - [`path`]: after the search: path metrics, co-linear removal, Bezier smoothing and timed
//!   itineraries (`path/motion/`: trapezoidal profiles, Nav2's speed filter).
//! - [`route`]: several searches for one request: via points in order, a blocked start or an
//!   unreachable goal snapped within a tolerance, the closest cell when the goal is out of
//!   reach; in cells, like the rest of the core.
//! - [`draw`]: SVG pictures of a plan, in the style of the paper's figures.
//! - [`scen`]: Moving AI scenario files and the conformance / benchmark runner.
//! - [`maps`]: the map store, a byte-bounded LRU cache of prepared maps and of their variants
//!   (inflated copies, unknown space opened, cost layers); [`maps::MapStore::resolve`] answers a plan's
//!   lookup under one lock; the preload and the `--data-dir` records.
//! - [`store`]: the shared map store of `--store` (Redis): write-through uploads, read-through
//!   misses, deletes announced to every replica, in the `--data-dir` records' encoding.
//! - [`exec`]: work off the async runtime: the planning pool (which also builds a plan's
//!   inflated map under its deadline), and `run_blocking` for the other CPU-heavy jobs
//!   (parsing, the preload).
//! - [`http`]: the axum router (one module per resource), wire types shared between handlers
//!   (`http::types`), error mapping and the OpenAPI document.
//! - [`server`]: serves the router on a listener with its own accept loop: connection limits
//!   and eviction, header, body, idle and send timeouts, graceful shutdown with a grace.
//! - [`config`]: the command line; [`cli`]: the other subcommands (`scen`, `plan`, `paper`,
//!   `maps`, `loadtest`, the load generator for `POST /plan`, and `deploy`, the Kubernetes and
//!   Compose files), built on the core types.
//!
//! Data flows one way: `http -> exec -> maps -> route -> search / path -> grid`.
//!
//! Where the next things go: a new planner is a file of [`search`] named after it, a variant
//! of [`search::Algorithm`] with its name in `search::options` and its rules in
//! [`search::Query::validate`]; a new map format is a parser in [`grid`] returning a
//! [`grid::MapData`], called by the upload forms and the preload; a new endpoint is a module of
//! [`http`] with its own `router()`, merged in [`http::router`] and listed in the OpenAPI
//! document; a new per-map artefact is a field of [`search::PreparedMap`], and one that
//! depends on request parameters a field of [`maps::Variant`].

#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod cli;
pub mod config;
pub mod draw;
pub mod exec;
pub mod grid;
pub mod http;
pub mod maps;
pub mod path;
pub mod route;
pub mod scen;
pub mod search;
pub mod server;
pub mod store;
