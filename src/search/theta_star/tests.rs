//! Theta* against its contract: legal move chains, visible waypoints, lengths between the
//! straight line and the 8-neighbour optimum, Nav2's objective, and the search's exits.

use super::line_of_sight::{walk, Point};
use super::*;
use crate::grid::{parse_rows, random_map, MapLimits};
use crate::search::{plan, PlanError, Query, Scratch};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

const EPS: f64 = 1e-9;

/// A small deterministic generator (SplitMix64), so the tests need no crate.
pub(super) struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: u32) -> u32 {
        (self.next() % u64::from(n)) as u32
    }
    pub fn free_cell(&mut self, grid: &Grid) -> Cell {
        loop {
            let cell = Cell::new(self.below(grid.width()), self.below(grid.height()));
            if grid.is_free(cell) {
                return cell;
            }
        }
    }
}

/// The search with every cell walked, checked to answer exactly as the search that jumps by
/// the map's [`ConeClearance`] (same outcome, same counts).
pub(super) fn search(
    grid: &Grid,
    costs: Option<&CostLayer>,
    params: &ThetaParams,
    start: Cell,
    goal: Cell,
    stop: &Stop,
) -> ThetaOutcome {
    let field = ConeClearance::build(grid, costs);
    let [(walked, walked_counts), (jumped, jumped_counts)] = [None, Some(&field)].map(|field| {
        let mut counts = Counts::default();
        let outcome = theta_star(
            grid,
            costs,
            field,
            params,
            start,
            goal,
            &mut ThetaScratch::default(),
            stop,
            &mut counts,
        );
        (outcome, counts)
    });
    assert_eq!(
        walked, jumped,
        "{start:?} -> {goal:?}: the jumps change the path"
    );
    assert_eq!(walked_counts, jumped_counts);
    walked
}

fn found(grid: &Grid, costs: Option<&CostLayer>, start: Cell, goal: Cell) -> ThetaFound {
    match search(
        grid,
        costs,
        &ThetaParams::default(),
        start,
        goal,
        &Stop::never(),
    ) {
        ThetaOutcome::Found(found) => found,
        other => panic!("{start:?} -> {goal:?}: {other:?}"),
    }
}

fn distance(a: Cell, b: Cell) -> f64 {
    (f64::from(a.x) - f64::from(b.x)).hypot(f64::from(a.y) - f64::from(b.y))
}

/// Whether the continuous segment between the two centres stays out of blocked cells, sampled
/// every 1/64 cell — a check independent of any rasterisation.
fn segment_is_clear(grid: &Grid, a: Cell, b: Cell) -> bool {
    let samples = (distance(a, b) * 64.0).ceil() as u32 + 1;
    (0..=samples).all(|i| {
        let t = f64::from(i) / f64::from(samples);
        let x = f64::from(a.x) + 0.5 + t * (f64::from(b.x) - f64::from(a.x));
        let y = f64::from(a.y) + 0.5 + t * (f64::from(b.y) - f64::from(a.y));
        let on_edge = |v: f64| (v - v.round()).abs() < 1e-9;
        on_edge(x) || on_edge(y) || grid.is_free(Cell::new(x as u32, y as u32))
    })
}

/// Every promise of a [`ThetaFound`] that does not depend on costs.
fn assert_valid(grid: &Grid, path: &ThetaFound, start: Cell, goal: Cell) {
    let cells = &path.cells;
    assert_eq!((cells[0], *cells.last().unwrap()), (start, goal));
    for pair in cells.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (dx, dy) = (a.x.abs_diff(b.x), a.y.abs_diff(b.y));
        assert!(
            dx <= 1 && dy <= 1 && dx + dy > 0,
            "{a:?} -> {b:?} is no move"
        );
        assert!(grid.is_free(b), "{b:?} is blocked");
        if dx == 1 && dy == 1 {
            assert!(
                grid.is_free(Cell::new(a.x, b.y)) && grid.is_free(Cell::new(b.x, a.y)),
                "{a:?} -> {b:?} cuts a corner"
            );
        }
    }
    let points = &path.waypoints;
    assert_eq!((points[0], *points.last().unwrap()), (start, goal));
    // The waypoints are corners of the cell chain, in order.
    let mut rest = cells.iter();
    for w in points {
        assert!(rest.any(|c| c == w), "waypoint {w:?} is not on the cells");
    }
    let mut length = 0.0;
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (pa, pb) = (grid.padded_index(a), grid.padded_index(b));
        let stride = grid.stride();
        assert!(
            walk(grid, Point::at(pb, stride), Point::at(pa, stride), |_| {}),
            "no line of sight {a:?} -> {b:?}"
        );
        assert!(
            segment_is_clear(grid, a, b),
            "{a:?} -> {b:?} crosses a blocked cell"
        );
        length += distance(a, b);
    }
    assert!((path.length - length).abs() < EPS);
    assert!(path.length + EPS >= distance(start, goal));
}

/// Nav2's per-cell traversal term with the default weight 2.0; an unknown cell is charged as
/// Nav2's line-of-sight check charges it (`theta_star.hpp`, line 194).
fn nav2_traversal(cost: u8) -> f64 {
    let scaled = if cost == CostLayer::UNKNOWN {
        253.0
    } else {
        26.0 + 0.9 * f64::from(cost)
    };
    2.0 * scaled * scaled / (252.0 * 252.0)
}

#[test]
fn open_grids_give_straight_paths() {
    let grid = Grid::from_fn(37, 23, |_, _| true);
    let zero = CostLayer::from_costs(37, 23, vec![0; 37 * 23]).unwrap();
    let mut rng = Rng(1);
    for _ in 0..200 {
        let (start, goal) = (rng.free_cell(&grid), rng.free_cell(&grid));
        if start == goal {
            continue;
        }
        for costs in [None, Some(&zero)] {
            let path = found(&grid, costs, start, goal);
            assert_valid(&grid, &path, start, goal);
            assert_eq!(path.waypoints, [start, goal]);
            assert!((path.length - distance(start, goal)).abs() < EPS);
        }
    }
}

#[test]
fn a_visible_goal_is_reached_in_one_segment_past_obstacles() {
    let grid = parse_rows(&["..@....", ".......", "....@.."], &MapLimits::default()).unwrap();
    let (start, goal) = (Cell::new(0, 1), Cell::new(6, 1));
    let path = found(&grid, None, start, goal);
    assert_eq!(path.waypoints, [start, goal]);
    assert_eq!(path.cells.len(), 7);
}

#[test]
fn paths_on_random_grids_are_legal_and_no_longer_than_eight_neighbour_a_star() {
    let mut rng = Rng(7);
    let mut shorter = 0;
    for seed in 0..40u64 {
        let (w, h) = (8 + (seed % 25) as u32, 6 + (seed % 17) as u32);
        let grid = random_map(w, h, 0.1 + (seed % 4) as f64 * 0.08, seed);
        let layer = CostLayer::from_costs(w, h, (0..w * h).map(|_| rng.below(256) as u8).collect())
            .unwrap();
        for _ in 0..12 {
            let (start, goal) = (rng.free_cell(&grid), rng.free_cell(&grid));
            let reference = plan(
                &grid,
                &Query::new(start, goal),
                &mut Scratch::default(),
                &Stop::never(),
            );
            let outcome = search(
                &grid,
                None,
                &ThetaParams::default(),
                start,
                goal,
                &Stop::never(),
            );
            match (reference, outcome) {
                (Ok(best), ThetaOutcome::Found(path)) => {
                    assert_valid(&grid, &path, start, goal);
                    assert!(
                        path.length <= best.cost + EPS,
                        "{} > A* {}",
                        path.length,
                        best.cost
                    );
                    assert!(
                        (path.cost - path.length).abs() < EPS,
                        "no layer: cost is length"
                    );
                    shorter += usize::from(path.length < best.cost - EPS);
                    // With costs: still legal, and the cost is Nav2's objective over the cells.
                    let costly = found(&grid, Some(&layer), start, goal);
                    assert_valid(&grid, &costly, start, goal);
                    let traversal: f64 = costly.cells[1..]
                        .iter()
                        .map(|&c| nav2_traversal(layer.cost(c)))
                        .sum();
                    let objective = costly.length + traversal;
                    assert!((costly.cost - objective).abs() < 1e-9 * objective.max(1.0));
                }
                (Err(PlanError::NoPath(_)), outcome) => {
                    assert_eq!(outcome, ThetaOutcome::Exhausted)
                }
                (reference, outcome) => panic!("A* {reference:?}, Theta* {outcome:?}"),
            }
        }
    }
    assert!(
        shorter > 100,
        "any-angle paths beat the 8-neighbour optimum ({shorter})"
    );
}

#[test]
fn the_cost_is_nav2s_objective() {
    // A straight segment over three cells at cost 0 and one at cost 100 (the start's own cost
    // is not charged): 4 + 3·T(0) + T(100), cheaper than swerving around the costly cell.
    let grid = Grid::from_fn(5, 3, |_, _| true);
    let mut costs = vec![0u8; 15];
    costs[2] = 100;
    let layer = CostLayer::from_costs(5, 3, costs).unwrap();
    let path = found(&grid, Some(&layer), Cell::new(0, 0), Cell::new(4, 0));
    assert_eq!(path.waypoints, [Cell::new(0, 0), Cell::new(4, 0)]);
    let expected = 4.0 + 3.0 * nav2_traversal(0) + nav2_traversal(100);
    assert!(
        (path.cost - expected).abs() < EPS,
        "{} != {expected}",
        path.cost
    );
}

#[test]
fn a_cheap_detour_avoids_a_high_cost_band() {
    // A band of cost 250 across columns 18..22, open only in the bottom rows.
    let (w, h) = (40u32, 30u32);
    let grid = Grid::from_fn(w, h, |_, _| true);
    let in_band = |c: Cell| (18..22).contains(&c.x) && c.y < 25;
    let costs = (0..w * h)
        .map(|i| {
            if in_band(Cell::new(i % w, i / w)) {
                250
            } else {
                0
            }
        })
        .collect();
    let layer = CostLayer::from_costs(w, h, costs).unwrap();
    let (start, goal) = (Cell::new(2, 20), Cell::new(37, 20));
    let detour = found(&grid, Some(&layer), start, goal);
    assert_valid(&grid, &detour, start, goal);
    assert!(
        !detour.cells.iter().any(|&c| in_band(c)),
        "{:?}",
        detour.waypoints
    );
    assert!(detour.waypoints.len() >= 3);
    // Without the layer the same query goes straight through the band.
    let straight = found(&grid, None, start, goal);
    assert!(straight.cells.iter().any(|&c| in_band(c)));
    // A heavier weight on length makes crossing worth it again.
    let params = ThetaParams::with_weights(20.0, 2.0);
    let ThetaOutcome::Found(taut) =
        search(&grid, Some(&layer), &params, start, goal, &Stop::never())
    else {
        panic!("no path");
    };
    assert_eq!(taut.waypoints, [start, goal]);
}

#[test]
fn a_walled_off_goal_exhausts_the_search() {
    let grid = parse_rows(&["..@...", "..@.@@", "..@.@."], &MapLimits::default()).unwrap();
    let outcome = search(
        &grid,
        None,
        &ThetaParams::default(),
        Cell::new(0, 0),
        Cell::new(5, 2),
        &Stop::never(),
    );
    assert_eq!(outcome, ThetaOutcome::Exhausted);
}

#[test]
fn start_equal_to_goal_is_a_one_cell_path() {
    let grid = Grid::from_fn(3, 3, |_, _| true);
    let path = found(&grid, None, Cell::new(1, 1), Cell::new(1, 1));
    assert_eq!((path.waypoints.len(), path.cells.len()), (1, 1));
    assert_eq!((path.cost, path.length), (0.0, 0.0));
}

#[test]
fn a_stop_is_honoured() {
    let grid = Grid::from_fn(50, 50, |_, _| true);
    let (start, goal) = (Cell::new(0, 0), Cell::new(49, 30));
    let cancel = Stop::new(None, Some(Arc::new(AtomicBool::new(true))));
    let outcome = search(&grid, None, &ThetaParams::default(), start, goal, &cancel);
    assert_eq!(outcome, ThetaOutcome::Stopped(StopReason::Cancelled));
    let expired = Stop::new(Some(Instant::now()), None);
    let outcome = search(&grid, None, &ThetaParams::default(), start, goal, &expired);
    assert_eq!(outcome, ThetaOutcome::Stopped(StopReason::Deadline));
}

#[test]
fn a_reused_scratch_answers_like_a_fresh_one() {
    let grid = random_map(40, 30, 0.25, 3);
    let mut scratch = ThetaScratch::default();
    let mut rng = Rng(11);
    for _ in 0..30 {
        let (start, goal) = (rng.free_cell(&grid), rng.free_cell(&grid));
        let mut counts = Counts::default();
        let params = ThetaParams::default();
        let reused = theta_star(
            &grid,
            None,
            None,
            &params,
            start,
            goal,
            &mut scratch,
            &Stop::never(),
            &mut counts,
        );
        assert_eq!(
            reused,
            search(&grid, None, &params, start, goal, &Stop::never())
        );
    }
    assert!(scratch.memory_bytes() >= grid.padded_len() * ThetaScratch::BYTES_PER_CELL);
}

#[test]
fn nav2s_bresenham_walks_one_legal_move_per_step() {
    let grid = Grid::from_fn(60, 60, |_, _| true);
    let stride = grid.stride();
    let mut rng = Rng(5);
    for _ in 0..2000 {
        let (a, b) = (rng.free_cell(&grid), rng.free_cell(&grid));
        let mut seen = Vec::new();
        let from = Point::at(grid.padded_index(a), stride);
        assert!(walk(
            &grid,
            from,
            Point::at(grid.padded_index(b), stride),
            |u| seen.push(u)
        ));
        let cells: Vec<Cell> = seen
            .iter()
            .map(|&u| Cell::new(u as u32 % 60, u as u32 / 60))
            .collect();
        // Chebyshev many cells: the raster of an 8-connected line, from `a`, ending next to `b`.
        assert_eq!(cells.len() as u32, a.x.abs_diff(b.x).max(a.y.abs_diff(b.y)));
        let mut chain = cells.clone();
        chain.push(b);
        assert_eq!(chain[0], a);
        for pair in chain.windows(2) {
            assert!(pair[0].x.abs_diff(pair[1].x) <= 1 && pair[0].y.abs_diff(pair[1].y) <= 1);
        }
    }
}
