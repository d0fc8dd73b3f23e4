//! What happens after the search: measuring and smoothing paths, the exact check that a
//! smoothed polyline stays out of blocked cells, and the times a robot reaches its waypoints.

mod clearance;
mod collinear;
mod motion;
mod orient;
mod smooth;

pub use clearance::{polyline_clear, segment_clear};
pub use collinear::remove_collinear;
pub use motion::{
    itinerary, FilterType, MotionError, MotionLimits, SpeedFilter, SpeedLimit, SpeedMask, Timed,
};
pub use smooth::{bezier_smooth, polyline_length, SAMPLE_SPACING};

use crate::grid::Cell;

/// Length of a path: the sum of its steps' Euclidean lengths (1 straight, √2 diagonal); `0.0`
/// for a path of one cell.
pub fn path_cost(path: &[Cell]) -> f64 {
    // A fold from +0.0 rather than `sum()`: an empty `f64` sum is -0.0 (IEEE's additive
    // identity, rust-lang/rust#129321), which clients would see as `"path_cost": -0.0`.
    path.windows(2)
        .map(|w| {
            let (dx, dy) = step(w[0], w[1]);
            ((dx * dx + dy * dy) as f64).sqrt()
        })
        .fold(0.0, |total, length| total + length)
}

/// Number of interior path cells where the direction of travel changes — the paper's
/// "inflection nodes".
pub fn inflection_nodes(path: &[Cell]) -> usize {
    path.windows(3)
        .filter(|w| step(w[0], w[1]) != step(w[1], w[2]))
        .count()
}

fn step(a: Cell, b: Cell) -> (i64, i64) {
    (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64)
}
