//! The cell nearest to a point among those a test accepts, found ring by ring.

use super::RoutePoint;
use crate::grid::{Cell, Grid};

/// Slack on distance comparisons, in cells: a tolerance of 0.5 m at 0.05 m a cell is 10
/// cells give or take a rounding error, and a cell exactly 10 cells away must count.
pub(crate) const SLACK: f64 = 1e-9;

/// The accepted cell whose centre is nearest to `around.point`, no farther than `radius`
/// cells, with its distance; ties — distances within [`SLACK`], so that a point converted
/// from metres and back decides as its exact value would — go to the smaller row, then the
/// smaller column.
///
/// It scans square rings of cells outward from `around.cell` and stops as soon as no cell of
/// the next ring can be nearer than the best found (a cell in ring `r` lies at least `r − ½`
/// from a point inside the centre cell) or farther out than `radius`. So it costs O(d²) cell
/// tests for a nearest cell `d` cells away — a few hundred for a goal a few cells inside an
/// obstacle — and at most one pass over the map.
pub(crate) fn nearest(
    grid: &Grid,
    around: RoutePoint,
    radius: f64,
    accept: impl Fn(Cell) -> bool,
) -> Option<(Cell, f64)> {
    let (cx, cy) = (i64::from(around.cell.x), i64::from(around.cell.y));
    let (width, height) = (i64::from(grid.width()), i64::from(grid.height()));
    // The farthest ring that still holds a cell of the map.
    let last_ring = cx.max(width - 1 - cx).max(cy).max(height - 1 - cy);
    let mut best: Option<(f64, Cell)> = None;
    let consider = |best: &mut Option<(f64, Cell)>, x: i64, y: i64| {
        if x < 0 || y < 0 || x >= width || y >= height {
            return;
        }
        let cell = Cell::new(x as u32, y as u32);
        let d = distance(around.point, cell);
        if d > radius + SLACK {
            return;
        }
        let better = match *best {
            None => true,
            // Rows then columns on equal distances: the order a scan of the map would meet them.
            Some((best_d, best_cell)) => closer((d, cell), (best_d, best_cell)),
        };
        if better && accept(cell) {
            *best = Some((d, cell));
        }
    };
    for r in 0..=last_ring {
        let lower_bound = r as f64 - 0.5 - SLACK;
        if lower_bound > radius + SLACK || best.is_some_and(|(d, _)| lower_bound > d + SLACK) {
            break;
        }
        if r == 0 {
            consider(&mut best, cx, cy);
            continue;
        }
        for x in cx - r..=cx + r {
            consider(&mut best, x, cy - r);
            consider(&mut best, x, cy + r);
        }
        for y in cy - r + 1..cy + r {
            consider(&mut best, cx - r, y);
            consider(&mut best, cx + r, y);
        }
    }
    best.map(|(d, cell)| (cell, d))
}

/// Whether `a` (distance, cell) comes before `b`: nearer by more than [`SLACK`], or as near
/// and in an earlier row, or the same row and an earlier column.
pub(crate) fn closer(a: (f64, Cell), b: (f64, Cell)) -> bool {
    if (a.0 - b.0).abs() > SLACK {
        return a.0 < b.0;
    }
    (a.1.y, a.1.x) < (b.1.y, b.1.x)
}

/// Euclidean distance in cells from a point in continuous cell coordinates to a cell's centre.
pub(crate) fn distance(point: (f64, f64), cell: Cell) -> f64 {
    (f64::from(cell.x) - point.0).hypot(f64::from(cell.y) - point.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(
        grid: &Grid,
        around: RoutePoint,
        radius: f64,
        accept: impl Fn(Cell) -> bool,
    ) -> Option<(Cell, f64)> {
        let mut best: Option<(f64, Cell)> = None;
        for y in 0..grid.height() {
            for x in 0..grid.width() {
                let cell = Cell::new(x, y);
                let d = distance(around.point, cell);
                if d <= radius + SLACK && accept(cell) && best.is_none_or(|b| closer((d, cell), b))
                {
                    best = Some((d, cell));
                }
            }
        }
        best.map(|(d, cell)| (cell, d))
    }

    #[test]
    fn agrees_with_a_scan_of_the_whole_map() {
        let grid = Grid::from_fn(23, 17, |x, y| (x * 7 + y * 13 + x * y) % 5 == 0);
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for _ in 0..400 {
            let cell = Cell::new((next() % 23) as u32, (next() % 17) as u32);
            // Anywhere inside the cell, edges included.
            let offset = |v: u64| (v % 1001) as f64 / 1000.0 - 0.5;
            let point = (
                f64::from(cell.x) + offset(next()),
                f64::from(cell.y) + offset(next()),
            );
            let radius = [0.0, 0.7, 1.0, 2.5, 6.0, f64::INFINITY][(next() % 6) as usize];
            let around = RoutePoint { cell, point };
            let free = |c: Cell| grid.is_free(c);
            assert_eq!(
                nearest(&grid, around, radius, free),
                brute(&grid, around, radius, free),
                "{around:?} within {radius}"
            );
        }
    }

    #[test]
    fn nothing_accepted_within_the_radius_is_none() {
        let grid = Grid::from_fn(5, 5, |x, _| x == 4);
        let around = RoutePoint::cell(Cell::new(0, 2));
        assert_eq!(nearest(&grid, around, 3.9, |c| grid.is_free(c)), None);
        assert_eq!(
            nearest(&grid, around, 4.0, |c| grid.is_free(c)),
            Some((Cell::new(4, 2), 4.0))
        );
        // Equal distances: the upper cell first.
        let grid = Grid::from_fn(3, 3, |_, y| y != 1);
        let around = RoutePoint::cell(Cell::new(1, 1));
        assert_eq!(
            nearest(&grid, around, 1.0, |c| grid.is_free(c)),
            Some((Cell::new(1, 0), 1.0))
        );
    }
}
