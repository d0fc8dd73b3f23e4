#![deny(missing_docs)]
//! core only
pub mod grid;
pub mod path;
pub mod scen;
pub mod search;
