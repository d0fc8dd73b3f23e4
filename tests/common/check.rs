//! The judge of every path: a move-by-move checker and a textbook Dijkstra, written from the
//! movement rules alone.
//!
//! Why separate from the crate: the planners are fast because of tricks (bitset rows read three
//! bits at a time, move tables with the corner rule folded in, packed exact costs, a radix
//! heap). A checker that reused any of them could share a bug with the code it judges. This
//! one asks a map only whether a cell is free ([`Occupancy`]) and states the moves itself.

use gridplan::grid::{Cell, Grid};
use gridplan::search::{CornerRule, Neighborhood, Query};
use ordered_float::OrderedFloat;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Costs of two shortest paths on the test maps agree far closer than this.
pub const TOLERANCE: f64 = 1e-6;

/// What the checker needs of a map: its size and which cells are free. Off-map is not free.
pub trait Occupancy {
    /// Width and height in cells.
    fn size(&self) -> (i64, i64);
    /// Whether `(x, y)` is on the map and free.
    fn is_free(&self, x: i64, y: i64) -> bool;
}

impl Occupancy for [String] {
    fn size(&self) -> (i64, i64) {
        (
            self.first().map_or(0, String::len) as i64,
            self.len() as i64,
        )
    }

    fn is_free(&self, x: i64, y: i64) -> bool {
        super::maps::free(self, x, y)
    }
}

impl Occupancy for Vec<String> {
    fn size(&self) -> (i64, i64) {
        self.as_slice().size()
    }

    fn is_free(&self, x: i64, y: i64) -> bool {
        self.as_slice().is_free(x, y)
    }
}

/// The crate's grid, asked only for its size and its cells.
impl Occupancy for Grid {
    fn size(&self) -> (i64, i64) {
        (self.width() as i64, self.height() as i64)
    }

    fn is_free(&self, x: i64, y: i64) -> bool {
        let on_map =
            (0..self.width() as i64).contains(&x) && (0..self.height() as i64).contains(&y);
        on_map && Grid::is_free(self, Cell::new(x as u32, y as u32))
    }
}

/// When a diagonal step may pass the corner between its two orthogonal neighbours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corners {
    /// Both orthogonal neighbours free (Moving AI; the service's default).
    NoCut,
    /// At least one of them free (the paper's Figure 5).
    OneSideFree,
}

/// The moves a path may take: 4, 8 or 16 neighbours (16 adds the knight moves, each needing
/// both cells its centre line crosses free), and the corner rule for diagonals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rules {
    pub neighbours: u8,
    pub corners: Corners,
}

impl Rules {
    /// `neighbours` (4, 8 or 16) moves, no corner cutting.
    pub const fn new(neighbours: u8) -> Self {
        assert!(matches!(neighbours, 4 | 8 | 16), "4, 8 or 16 neighbours");
        Self {
            neighbours,
            corners: Corners::NoCut,
        }
    }

    /// The rules a query's path must follow. The pruned 16-8 neighbourhood may take any of the
    /// 16 moves (which 8 depends on where the goal lies).
    pub fn of(query: &Query) -> Self {
        Self {
            corners: match query.corner_rule {
                CornerRule::NoCut => Corners::NoCut,
                CornerRule::Paper => Corners::OneSideFree,
            },
            ..Self::from(query.neighborhood)
        }
    }

    /// Whether `(dx, dy)` is one of the moves: a straight step on any neighbourhood, a diagonal
    /// on 8 or 16, a knight's move (one cell one way, two the other) on 16.
    fn is_move(self, (dx, dy): (i64, i64)) -> bool {
        let (near, far) = (dx.abs().min(dy.abs()), dx.abs().max(dy.abs()));
        match (near, far) {
            (0, 1) => true,
            (1, 1) => self.neighbours >= 8,
            (1, 2) => self.neighbours == 16,
            _ => false,
        }
    }

    /// Every move, as `(dx, dy)`.
    fn moves(self) -> impl Iterator<Item = (i64, i64)> {
        (-2..=2)
            .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
            .filter(move |&d| self.is_move(d))
    }
}

impl From<u8> for Rules {
    fn from(neighbours: u8) -> Self {
        Self::new(neighbours)
    }
}

impl From<Neighborhood> for Rules {
    fn from(neighborhood: Neighborhood) -> Self {
        Self::new(match neighborhood {
            Neighborhood::Four => 4,
            Neighborhood::Eight => 8,
            _ => 16,
        })
    }
}

/// Whether the step `(dx, dy)` from free cell `(x, y)` is a legal move under `rules`.
fn legal_step(
    map: &(impl Occupancy + ?Sized),
    (x, y): (i64, i64),
    d: (i64, i64),
    rules: Rules,
) -> bool {
    let (dx, dy) = d;
    if !rules.is_move(d) || !map.is_free(x + dx, y + dy) {
        return false;
    }
    match (dx.abs(), dy.abs()) {
        (1, 1) => {
            let (a, b) = (map.is_free(x + dx, y), map.is_free(x, y + dy));
            match rules.corners {
                Corners::NoCut => a && b,
                Corners::OneSideFree => a || b,
            }
        }
        (2, 1) => map.is_free(x + dx.signum(), y) && map.is_free(x + dx.signum(), y + dy),
        (1, 2) => map.is_free(x, y + dy.signum()) && map.is_free(x + dx, y + dy.signum()),
        _ => true,
    }
}

/// The Euclidean length of a step: 1 straight, √2 diagonal, √5 knight.
fn step_length((dx, dy): (i64, i64)) -> f64 {
    ((dx * dx + dy * dy) as f64).sqrt()
}

/// Checks that `path` runs from `start` to `goal` over free cells, each step a legal move under
/// `rules`; returns its length (the sum of its steps), or the first violation.
pub fn check_path(
    map: &(impl Occupancy + ?Sized),
    path: &[(i64, i64)],
    start: (i64, i64),
    goal: (i64, i64),
    rules: impl Into<Rules>,
) -> Result<f64, String> {
    let rules = rules.into();
    if path.first() != Some(&start) || path.last() != Some(&goal) {
        return Err(format!(
            "path does not run from {start:?} to {goal:?}: {path:?}"
        ));
    }
    if let Some((x, y)) = path.iter().find(|&&(x, y)| !map.is_free(x, y)) {
        return Err(format!("path cell ({x}, {y}) is blocked or off the map"));
    }
    let mut cost = 0.0;
    for (i, pair) in path.windows(2).enumerate() {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        let d = (x1 - x0, y1 - y0);
        if !legal_step(map, pair[0], d, rules) {
            return Err(format!(
                "step {i}: ({x0}, {y0}) -> ({x1}, {y1}) is not a legal move under {rules:?}"
            ));
        }
        cost += step_length(d);
    }
    Ok(cost)
}

/// [`check_path`] for a path of the crate's cells.
pub fn check_cells(
    map: &(impl Occupancy + ?Sized),
    path: &[Cell],
    start: Cell,
    goal: Cell,
    rules: impl Into<Rules>,
) -> Result<f64, String> {
    let xy = |c: Cell| (c.x as i64, c.y as i64);
    let path: Vec<(i64, i64)> = path.iter().map(|&c| xy(c)).collect();
    check_path(map, &path, xy(start), xy(goal), rules)
}

/// Textbook Dijkstra from `start` under the same rules as [`check_path`]: the shortest distance
/// to every cell, indexed `[y][x]` (`None` if unreachable).
pub fn reference_distances(
    map: &(impl Occupancy + ?Sized),
    start: (i64, i64),
    rules: impl Into<Rules>,
) -> Vec<Vec<Option<f64>>> {
    let rules = rules.into();
    let (width, height) = map.size();
    let mut dist = vec![vec![None; width as usize]; height as usize];
    // A max-heap of reversed (cost, x, y): the cheapest pops first. A cell may be pushed more
    // than once; every entry after its first pop is stale and skipped.
    let mut heap = BinaryHeap::new();
    heap.push(Reverse((OrderedFloat(0.0), start.0, start.1)));
    while let Some(Reverse((OrderedFloat(d), x, y))) = heap.pop() {
        let slot = &mut dist[y as usize][x as usize];
        if slot.is_some() {
            continue;
        }
        *slot = Some(d);
        for (dx, dy) in rules.moves() {
            let (nx, ny) = (x + dx, y + dy);
            if legal_step(map, (x, y), (dx, dy), rules) && dist[ny as usize][nx as usize].is_none()
            {
                heap.push(Reverse((OrderedFloat(d + step_length((dx, dy))), nx, ny)));
            }
        }
    }
    dist
}

/// The reference shortest cost from `start` to `goal` (`None` if unreachable).
pub fn reference_cost(
    map: &(impl Occupancy + ?Sized),
    start: (i64, i64),
    goal: (i64, i64),
    rules: impl Into<Rules>,
) -> Option<f64> {
    reference_distances(map, start, rules)[goal.1 as usize][goal.0 as usize]
}

/// The reachable cell farthest from `start` on 8 neighbours, and its distance.
pub fn farthest_reachable(map: &(impl Occupancy + ?Sized), start: (i64, i64)) -> ((i64, i64), f64) {
    let dist = reference_distances(map, start, 8);
    let mut best = (start, 0.0);
    for (y, row) in dist.iter().enumerate() {
        for (x, d) in row.iter().enumerate() {
            if let Some(d) = *d {
                if d > best.1 {
                    best = ((x as i64, y as i64), d);
                }
            }
        }
    }
    best
}

/// Number of direction changes along a path.
pub fn direction_changes(path: &[(i64, i64)]) -> usize {
    let steps: Vec<(i64, i64)> = path
        .windows(2)
        .map(|p| (p[1].0 - p[0].0, p[1].1 - p[0].1))
        .collect();
    steps.windows(2).filter(|s| s[0] != s[1]).count()
}
