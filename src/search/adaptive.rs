//! The paper's adaptive heuristic weight w(n) (Eq. 9–12, §3).
//!
//! - L(n) = |n − g| / |s − g|: 1 at the start, 0 at the goal (Eq. 10).
//! - P(n) = obstacles in the rectangle spanned by n and g, over its cell count (Eq. 11).
//! - V(n) = |(n − g) × (s − g)| over the same cell count: 0 on the start–goal line (Eq. 12).
//!
//! P needs the obstacle count of an arbitrary rectangle, so the weight keeps a summed-area table
//! of obstacles: O(1) per node, built in O(cells) once per query. In the backward half of a
//! bidirectional search, s and g swap.

use super::AdaptiveFormula;
use crate::grid::{Cell, Grid};

/// Obstacle counts of every top-left rectangle: `sums[(y) * (w + 1) + x]` counts the blocked
/// cells with column < x and row < y.
#[derive(Debug, Clone, Default)]
pub struct ObstacleSums {
    width: usize,
    sums: Vec<u32>,
}

impl ObstacleSums {
    /// The table for `grid`.
    pub fn new(grid: &Grid) -> Self {
        let (w, h) = (grid.width() as usize, grid.height() as usize);
        let mut sums = vec![0u32; (w + 1) * (h + 1)];
        for y in 0..h {
            let mut row = 0u32;
            for x in 0..w {
                row += u32::from(!grid.is_free(Cell::new(x as u32, y as u32)));
                sums[(y + 1) * (w + 1) + x + 1] = sums[y * (w + 1) + x + 1] + row;
            }
        }
        Self { width: w + 1, sums }
    }

    /// Blocked cells in the inclusive rectangle with corners `a` and `b`.
    pub fn count(&self, a: Cell, b: Cell) -> u32 {
        let (x0, x1) = (a.x.min(b.x) as usize, a.x.max(b.x) as usize + 1);
        let (y0, y1) = (a.y.min(b.y) as usize, a.y.max(b.y) as usize + 1);
        let at = |x: usize, y: usize| self.sums[y * self.width + x];
        at(x1, y1) + at(x0, y0) - at(x0, y1) - at(x1, y0)
    }
}

/// w(n) for one search direction: from `source` toward `target`.
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveWeight {
    source: Cell,
    target: Cell,
    source_distance: f64,
    formula: AdaptiveFormula,
}

impl AdaptiveWeight {
    /// The weight of a search from `source` to `target`.
    pub fn new(source: Cell, target: Cell, formula: AdaptiveFormula) -> Self {
        let source_distance = distance(source, target);
        Self {
            source,
            target,
            source_distance,
            formula,
        }
    }

    /// w(n).
    pub fn weight(&self, sums: &ObstacleSums, n: Cell) -> f64 {
        let (g, s) = (self.target, self.source);
        let l = if self.source_distance > 0.0 {
            distance(n, g) / self.source_distance
        } else {
            0.0
        };
        let area = ((n.x.abs_diff(g.x) + 1) as f64) * ((n.y.abs_diff(g.y) + 1) as f64);
        let p = sums.count(n, g) as f64 / area;
        let (nx, ny) = (n.x as f64 - g.x as f64, n.y as f64 - g.y as f64);
        let (sx, sy) = (s.x as f64 - g.x as f64, s.y as f64 - g.y as f64);
        let v = (nx * sy - sx * ny).abs() / area;
        // The divided readings need a floor on P + V, which is 0 on the line in open space.
        let pv = (p + v).max(1e-3);
        match self.formula {
            AdaptiveFormula::ExpLMinusPPlusV => (l - (p + v)).exp(),
            AdaptiveFormula::ExpLMinusPThenPlusV => (l - p + v).exp(),
            AdaptiveFormula::ExpLMinusPOutsidePlusV => (l - p).exp() + v,
            AdaptiveFormula::ExpLOverPPlusV => l.exp() / pv,
            AdaptiveFormula::ExpOfLOverPPlusV => (l / pv).exp(),
        }
    }
}

fn distance(a: Cell, b: Cell) -> f64 {
    let dx = a.x as f64 - b.x as f64;
    let dy = a.y as f64 - b.y as f64;
    (dx * dx + dy * dy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_counts_match_brute_force() {
        let grid = Grid::from_fn(9, 7, |x, y| (x * 5 + y * 3) % 4 != 0);
        let sums = ObstacleSums::new(&grid);
        for (a, b) in [
            ((0, 0), (8, 6)),
            ((3, 2), (1, 5)),
            ((4, 4), (4, 4)),
            ((8, 0), (0, 6)),
        ] {
            let (a, b) = (Cell::new(a.0, a.1), Cell::new(b.0, b.1));
            let mut brute = 0;
            for y in a.y.min(b.y)..=a.y.max(b.y) {
                for x in a.x.min(b.x)..=a.x.max(b.x) {
                    brute += u32::from(!grid.is_free(Cell::new(x, y)));
                }
            }
            assert_eq!(sums.count(a, b), brute);
        }
    }

    #[test]
    fn weight_is_e_at_an_open_start_and_one_at_the_goal() {
        let grid = Grid::from_fn(10, 10, |_, _| true);
        let sums = ObstacleSums::new(&grid);
        let w = AdaptiveWeight::new(Cell::new(0, 0), Cell::new(9, 9), AdaptiveFormula::default());
        assert!((w.weight(&sums, Cell::new(0, 0)) - std::f64::consts::E).abs() < 1e-12);
        assert!((w.weight(&sums, Cell::new(9, 9)) - 1.0).abs() < 1e-12);
        // Off the start-goal line the weight falls.
        assert!(w.weight(&sums, Cell::new(0, 9)) < w.weight(&sums, Cell::new(4, 4)));
    }
}
