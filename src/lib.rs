//! gridplan: a path-planning service for mobile-robot fleets.
//!
//! A fleet manager uploads an occupancy grid, gets a content-derived map id, and asks for
//! paths between cells. The crate is both the service and an embeddable planning core.
//!
//! # Layout
//! - [`grid`]: the map model (a padded bitset), its parsers and the sample-map generators.
//! - [`search`]: the planners (A*, Dijkstra) with reusable scratch memory and cancellation.
//!   Pure Rust: no HTTP, no async runtime.
//! - [`path`]: path metrics and the move-by-move path checker.
//! - [`draw`]: SVG pictures of a plan, in the style of the paper's figures.
//! - [`scen`]: Moving AI scenario files and the conformance / benchmark runner.
//! - [`maps`]: the map store, a byte-bounded LRU cache of `Arc<Grid>`.
//! - [`exec`]: the planning pool that runs searches off the async runtime.
//! - [`http`]: the axum router, error mapping, wire types and the OpenAPI document.
//! - [`server`]: binds the router to a listener with graceful shutdown.
//! - [`config`]: the command line; [`cli`]: the other subcommands (`scen`, `plan`, `paper`,
//!   `maps`, and `loadtest`, the load generator for `POST /plan`).
//!
//! Data flows one way: `http -> exec -> maps / search / path -> grid`.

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
pub mod scen;
pub mod search;
pub mod server;
