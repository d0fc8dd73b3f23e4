//! The harness every test binary shares, none of which trusts the crate's own grid or search
//! code to judge an answer.
//!
//! # Layout
//! - [`api`]: the in-process HTTP client (`router(state)` through `tower::ServiceExt::oneshot`)
//!   and the [`Reply`] every HTTP test reads;
//! - [`socket`]: the same [`Reply`] from a real socket, for the tests `oneshot` cannot cover;
//! - [`keepalive`]: one client connection held open across requests, idle or half-written;
//! - [`child`]: a `gridplan serve` child process, for tests that need its own file limit or
//!   SIGTERM;
//! - [`wire`]: assertions on answer bodies (the error shape, path points, metrics text);
//! - [`maps`]: map builders on text rows (literal, open, walled, seeded random);
//! - [`movingai`]: the Moving AI maps and scenarios in `../shared/movingai/` and the list of the
//!   13 maps; the benchmark compiles this one file too;
//! - [`check`]: the move-by-move path checker and the plain reference Dijkstra;
//! - [`costmap`]: costmaps as plain cost bytes, Smac 2D's move cost and a reference Dijkstra on
//!   them;
//! - [`curve_check`]: the exact (rational) judge of smoothed polylines against blocked cells;
//! - [`planner`]: the tests' one door to the core planner;
//! - [`robot`]: robot-map uploads (Nav2 bundles as multipart and JSON, the shared robot maps)
//!   and Nav2's expected grid for its test map.
//!
//! Each test binary uses a different subset, hence the `dead_code` and `unused_imports`
//! allowances.
#![allow(dead_code, unused_imports)]

pub mod api;
pub mod check;
pub mod child;
pub mod costmap;
pub mod curve_check;
pub mod keepalive;
pub mod maps;
pub mod movingai;
pub mod planner;
pub mod robot;
pub mod socket;
pub mod wire;

pub use api::*;
pub use check::*;
pub use child::*;
pub use keepalive::*;
pub use maps::*;
pub use planner::*;
pub use robot::*;
pub use socket::*;
pub use wire::*;
