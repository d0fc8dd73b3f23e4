//! What happens after the search: measuring and checking paths.

mod smooth;

pub use smooth::{bezier_smooth, points_free, polyline_length, remove_collinear, SAMPLE_SPACING};

use crate::grid::{Cell, Grid};
use crate::search::Neighborhood;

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

/// Checks a path move by move: it starts and ends where asked, every cell is free, and every
/// step is a legal move of `neighborhood` that cuts no corner. Returns the first violation.
pub fn check_path(
    grid: &Grid,
    path: &[Cell],
    start: Cell,
    goal: Cell,
    neighborhood: Neighborhood,
) -> Result<(), String> {
    if path.first() != Some(&start) || path.last() != Some(&goal) {
        return Err(format!("path does not run from {start:?} to {goal:?}"));
    }
    for (i, &cell) in path.iter().enumerate() {
        if !grid.is_free(cell) {
            return Err(format!("step {i}: {cell:?} is blocked or off the map"));
        }
    }
    for (i, w) in path.windows(2).enumerate() {
        let (dx, dy) = step(w[0], w[1]);
        let diagonal = dx.abs() == 1 && dy.abs() == 1;
        let straight = dx.abs() + dy.abs() == 1;
        if !(straight || diagonal && neighborhood == Neighborhood::Eight) {
            return Err(format!(
                "step {i}: {:?} -> {:?} is not a legal move",
                w[0], w[1]
            ));
        }
        if diagonal {
            let side_a = Cell::new(w[1].x, w[0].y);
            let side_b = Cell::new(w[0].x, w[1].y);
            if !grid.is_free(side_a) || !grid.is_free(side_b) {
                return Err(format!("step {i}: {:?} -> {:?} cuts a corner", w[0], w[1]));
            }
        }
    }
    Ok(())
}
