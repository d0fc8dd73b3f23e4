//! Costmaps for the cost-aware planners' tests: a map kept as plain Nav2 cost bytes, Smac 2D's
//! move cost, and a textbook Dijkstra on those bytes.
//!
//! Why apart from the crate: the cost-aware A* rounds its weights onto a grid, reads the layer
//! through padded-index offsets and shares scratch stamps with the uniform planners. This
//! reference reads the case's own bytes (never the `Grid` or the `CostLayer`) and writes the
//! model out: a move of length `len` into a cell of cost `c` costs `len · (1 + m · c / 252)`.

use super::check::Occupancy;
use gridplan::grid::{Cell, CostLayer, Grid};
use ordered_float::OrderedFloat;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A random costmap with two passable endpoints, kept as plain bytes.
#[derive(Clone)]
pub struct Costmap {
    pub width: u32,
    pub height: u32,
    /// Row-major, Nav2's scale.
    pub costs: Vec<u8>,
    /// Whether unknown cells (255) are passable.
    pub allow_unknown: bool,
    pub start: Cell,
    pub goal: Cell,
}

/// Rows of `S`, `G`, `@` (253, 254), `?` (255) and `0`..`9` for cost / 26, then the bytes
/// themselves, so a shrunk failure is readable.
impl std::fmt::Debug for Costmap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "Costmap {}x{} start {:?} goal {:?} allow_unknown {}",
            self.width, self.height, self.start, self.goal, self.allow_unknown
        )?;
        for y in 0..self.height {
            let row: String = (0..self.width)
                .map(|x| match (Cell::new(x, y), self.cost(x as i64, y as i64)) {
                    (c, _) if c == self.start => 'S',
                    (c, _) if c == self.goal => 'G',
                    (_, 253 | 254) => '@',
                    (_, 255) => '?',
                    (_, cost) => char::from(b'0' + cost / 26),
                })
                .collect();
            writeln!(f, "  {row}")?;
        }
        writeln!(f, "  costs {:?}", self.costs)
    }
}

impl Costmap {
    pub fn cost(&self, x: i64, y: i64) -> u8 {
        self.costs[(y * self.width as i64 + x) as usize]
    }

    /// The map store's rule: at or above 253 is blocked, unknown only unless allowed.
    pub fn passable_cost(cost: u8, allow_unknown: bool) -> bool {
        cost < 253 || (allow_unknown && cost == 255)
    }

    pub fn passable(&self, x: i64, y: i64) -> bool {
        let on_map = (0..self.width as i64).contains(&x) && (0..self.height as i64).contains(&y);
        on_map && Self::passable_cost(self.cost(x, y), self.allow_unknown)
    }

    pub fn grid(&self) -> Grid {
        Grid::from_fn(self.width, self.height, |x, y| {
            self.passable(x as i64, y as i64)
        })
    }

    pub fn layer(&self) -> CostLayer {
        CostLayer::from_costs(self.width, self.height, self.costs.clone()).unwrap()
    }

    pub fn xy(c: Cell) -> (i64, i64) {
        (c.x as i64, c.y as i64)
    }
}

/// The checker and the geometric reference see the costmap's passable cells.
impl Occupancy for Costmap {
    fn size(&self) -> (i64, i64) {
        (self.width as i64, self.height as i64)
    }

    fn is_free(&self, x: i64, y: i64) -> bool {
        self.passable(x, y)
    }
}

/// Smac 2D's cost of a move of `length` into a cell of cost `cost`.
pub fn step_cost(length: f64, cost: u8, m: f64) -> f64 {
    length * (1.0 + m * f64::from(cost) / 252.0)
}

/// The objective of `path` recomputed move by move (straight 1, diagonal √2, knight √5).
pub fn weighted_cost(map: &Costmap, path: &[Cell], m: f64) -> f64 {
    path.windows(2)
        .map(|p| {
            let (dx, dy) = (p[1].x.abs_diff(p[0].x), p[1].y.abs_diff(p[0].y));
            let length = f64::from(dx * dx + dy * dy).sqrt();
            step_cost(length, map.cost(p[1].x as i64, p[1].y as i64), m)
        })
        .sum()
}

/// Textbook Dijkstra on the costmap's bytes: the least cost from start to goal on 4 or 8
/// neighbours without corner cutting, or `None`.
pub fn reference(map: &Costmap, m: f64, neighbours: u8) -> Option<f64> {
    let straight = [(0, -1), (1, 0), (0, 1), (-1, 0)];
    let diagonal = [(1, -1), (1, 1), (-1, 1), (-1, -1)];
    let moves: Vec<(i64, i64)> = match neighbours {
        4 => straight.to_vec(),
        _ => straight.iter().chain(&diagonal).copied().collect(),
    };
    let (w, h) = (map.width as usize, map.height as usize);
    let mut done = vec![false; w * h];
    let mut heap = BinaryHeap::new();
    let start = Costmap::xy(map.start);
    heap.push(Reverse((OrderedFloat(0.0), start.0, start.1)));
    while let Some(Reverse((OrderedFloat(d), x, y))) = heap.pop() {
        let i = y as usize * w + x as usize;
        if done[i] {
            continue; // a stale entry of a cell already settled
        }
        done[i] = true;
        if (x, y) == Costmap::xy(map.goal) {
            return Some(d);
        }
        for &(dx, dy) in &moves {
            let (nx, ny) = (x + dx, y + dy);
            let diagonal = dx != 0 && dy != 0;
            let legal = map.passable(nx, ny)
                && (!diagonal || (map.passable(x + dx, y) && map.passable(x, y + dy)));
            if legal && !done[ny as usize * w + nx as usize] {
                let length = if diagonal { 2f64.sqrt() } else { 1.0 };
                let next = d + step_cost(length, map.cost(nx, ny), m);
                heap.push(Reverse((OrderedFloat(next), nx, ny)));
            }
        }
    }
    None
}
