//! Invariants of the paper's elements (issue 3): every path legal for its neighbourhood and
//! corner rule, bidirectional `optimal` equal to A*, the general planner equal to the fast one
//! where both are optimal, and the 16-8 fallback finding paths the pruned neighbourhood misses.

mod common;

use common::{check_cells, plan_on, plan_with, Rules};
use gridplan::grid::random_map;
use gridplan::grid::{Cell, Grid};
use gridplan::search::{
    CornerRule, Heuristic, Meeting, Neighborhood, OpenListKind, Preset, Query, Scratch, Stop,
    TurnPenalty, Weight,
};

/// Checks every step of `path` is one legal move of the query's neighbourhood under its corner
/// rule, with the harness's checker (which shares no move code with the planners).
fn assert_legal(grid: &Grid, path: &[Cell], q: &Query) {
    if let Err(why) = check_cells(grid, path, q.start, q.goal, Rules::of(q)) {
        panic!("{q:?}: {why}");
    }
}

fn grids() -> impl Iterator<Item = (Grid, Cell, Cell)> {
    (0..60u64).map(|seed| {
        let size = 8 + (seed % 5) as u32 * 6;
        let density = 0.1 + (seed % 4) as f64 * 0.08;
        let grid = random_map(size, size, density, seed);
        (grid, Cell::new(0, 0), Cell::new(size - 1, size - 1))
    })
}

fn cost(grid: &Grid, q: &Query, scratch: &mut Scratch) -> Option<f64> {
    plan_with(grid, q, scratch, &Stop::never()).ok().map(|p| {
        assert_legal(grid, &p.path, q);
        p.cost
    })
}

#[test]
fn bidirectional_optimal_equals_astar() {
    let mut scratch = Scratch::default();
    for (grid, start, goal) in grids() {
        for neighborhood in [
            Neighborhood::Four,
            Neighborhood::Eight,
            Neighborhood::Sixteen,
        ] {
            let astar = Query {
                neighborhood,
                ..Query::new(start, goal)
            };
            let bidi = Query {
                bidirectional: Some(Meeting::Optimal),
                ..astar.clone()
            };
            let a = cost(&grid, &astar, &mut scratch).unwrap();
            let b = cost(&grid, &bidi, &mut scratch).unwrap();
            assert!(
                (a - b).abs() < 1e-9,
                "{neighborhood:?}: astar {a}, bidirectional {b}"
            );
            assert!(bidi.is_optimal());
        }
    }
}

#[test]
fn general_planner_matches_the_fast_one_and_list_matches_heap() {
    let mut scratch = Scratch::default();
    for (grid, start, goal) in grids() {
        let fast = Query::new(start, goal);
        let list = Query {
            open_list: OpenListKind::List,
            ..fast.clone()
        };
        let a = cost(&grid, &fast, &mut scratch).unwrap();
        let b = cost(&grid, &list, &mut scratch).unwrap();
        assert!((a - b).abs() < 1e-9);
    }
}

#[test]
fn every_element_gives_legal_paths() {
    let mut scratch = Scratch::default();
    for (grid, start, goal) in grids() {
        for rule in [CornerRule::NoCut, CornerRule::Paper] {
            for neighborhood in [
                Neighborhood::Eight,
                Neighborhood::Sixteen,
                Neighborhood::SixteenEight,
            ] {
                for (weight, turn, bidi) in [
                    (Weight::One, None, None),
                    (Weight::Fixed(2.0), Some(TurnPenalty::Bearing), None),
                    (
                        Weight::Adaptive(Default::default()),
                        Some(TurnPenalty::Heading),
                        Some(Meeting::FirstMeeting),
                    ),
                    (Weight::One, None, Some(Meeting::FirstMeeting)),
                ] {
                    let q = Query {
                        neighborhood,
                        corner_rule: rule,
                        weight,
                        turn_penalty: turn,
                        bidirectional: bidi,
                        heuristic: Some(Heuristic::Manhattan),
                        ..Query::new(start, goal)
                    };
                    assert!(cost(&grid, &q, &mut scratch).is_some(), "{q:?}");
                }
            }
        }
        let paper = Preset::Paper.query(start, goal);
        assert!(cost(&grid, &paper, &mut scratch).is_some());
    }
}

#[test]
fn fallback_finds_paths_the_pruned_neighbourhood_misses() {
    // A U-shaped trap: the goal is straight right of the start, but the only way out of the cup
    // leads left, away from the goal, which the 8-direction half-plane never tries.
    let rows = [
        "..........",
        ".@@@@@@@..",
        ".......@..",
        "......S@.G",
        ".......@..",
        ".@@@@@@@..",
        "..........",
    ];
    let grid = gridplan::grid::parse_rows(&rows, &Default::default()).unwrap();
    let q = Query {
        neighborhood: Neighborhood::SixteenEight,
        ..Query::new(Cell::new(6, 3), Cell::new(9, 3))
    };
    let plan = plan_on(&grid, &q).unwrap();
    assert!(plan.fallback_used);
    assert_legal(&grid, &plan.path, &q);
}
