//! The jumping line of sight against the cell walk it replaces: the closed form of the
//! Bresenham walk step by step, then `Option<units>` on random segments over random grids and
//! cost layers, then whole searches and plans through a [`PreparedMap`].

use super::line_of_sight::{
    segment_units, segment_units_skipping, walk, Bresenham, Nav2Costs, Point, Traversal,
};
use super::tests::{search, Rng};
use super::*;
use crate::grid::random_map;
use crate::search::{plan, Algorithm, MapView, Plan, PlanError, PreparedMap, Query, Scratch};
use std::sync::Arc;

/// Where the cell walk is after every step, from its own error term.
fn walked_positions(grid: &Grid, from: Point, to: Point) -> Vec<usize> {
    let mut seen = Vec::new();
    walk(grid, from, to, |u| seen.push(u));
    seen
}

#[test]
fn the_closed_form_is_where_the_walk_is_after_every_step() {
    // Every direction and slope, ties included, on an open grid that blocks nothing.
    let grid = Grid::from_fn(81, 81, |_, _| true);
    let (stride, width) = (grid.stride(), grid.width() as usize);
    let centre = Point::at(grid.padded_index(Cell::new(40, 40)), stride);
    for y in 0..81 {
        for x in 0..81 {
            let to = Point::at(grid.padded_index(Cell::new(x, y)), stride);
            let line = Bresenham::new(&grid, centre, to);
            let walked = walked_positions(&grid, centre, to);
            assert_eq!(walked.len() as isize, line.len);
            for (n, &u) in walked.iter().enumerate() {
                let (p, closed_u, _) = line.after(n as isize);
                assert_eq!(closed_u as usize, u, "to ({x}, {y}), step {n}");
                assert_eq!(Point::at(p as usize, stride).unpadded(width), u);
            }
            let (end, _, _) = line.after(line.len);
            assert_eq!(end as usize, to.padded, "to ({x}, {y}): the last step");
        }
    }
}

/// A random grid with obstacles of the given density in percent, and a cost layer that is 0
/// except for graded blobs (and, at random, unknown cells) around some free cells.
fn random_case(rng: &mut Rng, w: u32, h: u32, density: u32) -> (Grid, CostLayer) {
    let grid = Grid::from_fn(w, h, |_, _| rng.below(100) >= density);
    let mut costs = vec![0u8; (w * h) as usize];
    for _ in 0..(w * h / 40) {
        let (cx, cy, r) = (rng.below(w), rng.below(h), rng.below(4));
        let cost = [1, 60, 252, CostLayer::UNKNOWN][rng.below(4) as usize];
        for y in cy.saturating_sub(r)..(cy + r + 1).min(h) {
            for x in cx.saturating_sub(r)..(cx + r + 1).min(w) {
                costs[(y * w + x) as usize] = cost;
            }
        }
    }
    (grid, CostLayer::from_costs(w, h, costs).unwrap())
}

/// A cell next to a blocked or graded one when there is such a cell nearby, else any cell: the
/// places where a jump must stop short.
fn near_trouble(rng: &mut Rng, grid: &Grid, layer: &CostLayer) -> Cell {
    let any = |rng: &mut Rng| Cell::new(rng.below(grid.width()), rng.below(grid.height()));
    for _ in 0..50 {
        let cell = any(rng);
        let bad = !grid.is_free(cell) || layer.cost(cell) != 0;
        let (dx, dy) = (rng.below(3) as i64 - 1, rng.below(3) as i64 - 1);
        let (x, y) = (i64::from(cell.x) + dx, i64::from(cell.y) + dy);
        if bad && x >= 0 && y >= 0 && x < i64::from(grid.width()) && y < i64::from(grid.height()) {
            return Cell::new(x as u32, y as u32);
        }
    }
    any(rng)
}

#[test]
fn jumps_answer_as_the_cell_walk_on_random_segments() {
    let mut rng = Rng(0x5eed);
    let (mut clear, mut total, mut jumping) = (0, 0, 0);
    for round in 0..120 {
        // Dense small maps, then open ones long enough for jumps capped at 255.
        let (w, h, density) = if round % 4 == 3 {
            (300 + rng.below(400), 200 + rng.below(400), rng.below(2))
        } else {
            (1 + rng.below(70), 1 + rng.below(70), rng.below(35))
        };
        let (grid, layer) = random_case(&mut rng, w, h, density);
        let stride = grid.stride();
        let nav2 = Nav2Costs::new(&layer, 2.0);
        let geometric_field = ConeClearance::build(&grid, None);
        let costed_field = ConeClearance::build(&grid, Some(&layer));
        for _ in 0..400 {
            let pick = |rng: &mut Rng| {
                if rng.below(2) == 0 {
                    near_trouble(rng, &grid, &layer)
                } else {
                    Cell::new(rng.below(w), rng.below(h))
                }
            };
            let (a, b) = (pick(&mut rng), pick(&mut rng));
            let from = Point::at(grid.padded_index(a), stride);
            let to = Point::at(grid.padded_index(b), stride);
            let context = |layer: &str| format!("round {round}: {a:?} -> {b:?}, {layer}");
            walks_agree(&grid, &geometric_field, &Geometric, from, to, || {
                context("no layer")
            });
            jumping += usize::from(first_jump(&costed_field, from, to) > 1);
            let costed = walks_agree(&grid, &costed_field, &nav2, from, to, || {
                context("on the layer")
            });
            clear += usize::from(costed.is_some());
            total += 1;
        }
    }
    // Both answers occur often enough for the comparison to mean something.
    assert!(
        clear > total / 10 && clear < total * 9 / 10,
        "{clear} of {total} clear"
    );
    assert!(
        jumping > total / 10,
        "{jumping} of {total} segments start with a jump on the layer"
    );
}

/// Asserts that the jumping walk gives the cell walk's units (and `None` alike); returns them.
fn walks_agree<T: Traversal>(
    grid: &Grid,
    field: &ConeClearance,
    traversal: &T,
    from: Point,
    to: Point,
    context: impl Fn() -> String,
) -> Option<u64> {
    let walked = segment_units(grid, traversal, from, to);
    let jumped = segment_units_skipping(grid, field, traversal, from, to);
    assert_eq!(walked, jumped, "{}", context());
    jumped
}

/// The cone clearance the walk from `from` to `to` reads first: its first jump is one less.
fn first_jump(field: &ConeClearance, from: Point, to: Point) -> u8 {
    let (dx, dy) = (to.x - from.x, to.y - from.y);
    let octant = ConeClearance::octant(dx.abs() >= dy.abs(), dx.signum(), dy.signum());
    field.at(octant, from.padded)
}

#[test]
fn searches_that_jump_find_the_paths_of_searches_that_walk() {
    // `search` runs both and asserts they agree; this gives it maps with graded cells.
    let mut rng = Rng(77);
    let params = ThetaParams::default();
    for round in 0..40 {
        let (w, h) = (20 + rng.below(60), 20 + rng.below(60));
        let density = rng.below(25);
        let (grid, layer) = random_case(&mut rng, w, h, density);
        for costs in [None, Some(&layer)] {
            for _ in 0..5 {
                let (start, goal) = (rng.free_cell(&grid), rng.free_cell(&grid));
                let outcome = search(&grid, costs, &params, start, goal, &Stop::never());
                assert!(
                    !matches!(outcome, ThetaOutcome::Stopped(_)),
                    "round {round}: {outcome:?}"
                );
            }
        }
    }
}

#[test]
fn a_prepared_map_plans_theta_star_as_its_bare_grid_does() {
    let grid = random_map(120, 90, 0.2, 8);
    let (w, h) = (grid.width(), grid.height());
    let layer = CostLayer::from_costs(w, h, (0..w * h).map(|i| (i % 7 * 20) as u8).collect());
    let layer = Arc::new(layer.unwrap());
    let plain = PreparedMap::plain(grid.clone());
    let costed = PreparedMap::plain(grid.clone()).with_costs(Some(layer.clone()));
    let mut rng = Rng(4);
    let mut scratch = Scratch::default();
    for _ in 0..20 {
        let (start, goal) = (rng.free_cell(&grid), rng.free_cell(&grid));
        let query = Query {
            algorithm: Algorithm::ThetaStar,
            ..Query::new(start, goal)
        };
        let outcome = |plan: Result<Plan, PlanError>| {
            plan.ok()
                .map(|p| (p.path, p.waypoints, p.weighted_cost, p.cost))
        };
        let bare = outcome(plan(&grid, &query, &mut scratch, &Stop::never()));
        let prepared = outcome(plan(&plain, &query, &mut scratch, &Stop::never()));
        assert_eq!(prepared, bare);
        let view = MapView::with_costs(&grid, &layer);
        let bare = outcome(plan(view, &query, &mut scratch, &Stop::never()));
        let prepared = outcome(plan(&costed, &query, &mut scratch, &Stop::never()));
        assert_eq!(prepared, bare);
    }
}
