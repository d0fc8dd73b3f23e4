//! What happens after the search: measuring and smoothing paths.

mod collinear;
mod smooth;

pub use collinear::remove_collinear;
pub use smooth::{bezier_smooth, points_free, polyline_length, SAMPLE_SPACING};

use crate::grid::Cell;

/// Length of a path: the sum of its steps' Euclidean lengths (1 straight, √2 diagonal).
pub fn path_cost(path: &[Cell]) -> f64 {
    path.windows(2)
        .map(|w| {
            let (dx, dy) = step(w[0], w[1]);
            ((dx * dx + dy * dy) as f64).sqrt()
        })
        .sum()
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
