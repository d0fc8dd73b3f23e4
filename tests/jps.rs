//! Jump Point Search is optimal: the same cost as A* on seeded random grids, a legal full cell
//! path (no corner cut), and the published optimal length on a sample of every Moving AI map —
//! both with online jumps and with the map's precomputed jump table.

mod common;

// The harness's independent checker and shared Moving AI loader, under the names these tests
// have always used.
use common::check_cells as check_path;
use common::movingai::{load as movingai, MAPS};
use gridplan::grid::{random_map, Cell, Grid};
use gridplan::scen::run_scenarios;
use gridplan::search::{plan, Algorithm, MapView, Neighborhood, PreparedMap, Query, Scratch, Stop};

fn jps(start: Cell, goal: Cell) -> Query {
    Query {
        algorithm: Algorithm::Jps,
        ..Query::new(start, goal)
    }
}

#[test]
fn jps_matches_astar_on_random_grids() {
    let (mut a, mut b) = (Scratch::default(), Scratch::default());
    let mut compared = 0;
    for seed in 0..4000u64 {
        let n = 3 + (seed % 40) as u32;
        let grid = random_map(n, n, 0.1 + (seed % 5) as f64 * 0.08, seed);
        let tabled = PreparedMap::new(grid.clone());
        assert!(tabled.jump_table().is_some());
        let corners = [
            (0, 0),
            (n - 1, n - 1),
            (n - 1, 0),
            (0, n - 1),
            (n / 2, n / 3),
        ];
        for (i, &(sx, sy)) in corners.iter().enumerate() {
            let (gx, gy) = corners[(i + 1 + seed as usize) % corners.len()];
            let (start, goal) = (Cell::new(sx, sy), Cell::new(gx, gy));
            if !grid.is_free(start) || !grid.is_free(goal) {
                continue;
            }
            let expected =
                plan(&grid, &Query::new(start, goal), &mut a, &Stop::never()).map(|p| p.cost);
            for map in [MapView::from(&grid), MapView::from(&tabled)] {
                let got = plan(map, &jps(start, goal), &mut b, &Stop::never());
                match (&expected, &got) {
                    (Ok(cost), Ok(p)) => {
                        assert!(
                            (cost - p.cost).abs() < 1e-9,
                            "seed {seed}: A* {cost}, JPS {}",
                            p.cost
                        );
                        check_path(map.grid, &p.path, start, goal, Neighborhood::Eight)
                            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
                        assert!(p.optimal);
                        compared += 1;
                    }
                    (Err(_), Err(_)) => {}
                    _ => panic!(
                        "seed {seed}: A* {expected:?}, JPS {:?}",
                        got.as_ref().map(|p| p.cost)
                    ),
                }
            }
        }
    }
    assert!(compared > 10000, "only {compared} paths compared");
}

#[test]
fn jps_jumps_through_open_space() {
    // On an open map JPS expands a handful of jump points where A* expands a line of cells.
    let grid = Grid::from_fn(300, 300, |_, _| true);
    let p = plan(
        &grid,
        &jps(Cell::new(0, 0), Cell::new(299, 150)),
        &mut Scratch::default(),
        &Stop::never(),
    )
    .unwrap();
    assert!(
        p.stats.counts.expanded < 10,
        "{} expanded",
        p.stats.counts.expanded
    );
    assert_eq!(p.path.len(), 300);
}

#[test]
fn jps_matches_the_published_optimal_lengths() {
    for name in MAPS {
        let (grid, scenarios) = movingai(name);
        let tabled = PreparedMap::new(grid.clone());
        assert!(tabled.jump_table().is_some(), "{name} gets a table");
        let sample: Vec<_> = scenarios.iter().step_by(20).cloned().collect();
        for map in [MapView::from(&grid), MapView::from(&tabled)] {
            let summary = run_scenarios(map, &sample, &jps(Cell::new(0, 0), Cell::new(0, 0)));
            assert_eq!(
                summary.mismatches, 0,
                "{name}: {:?}",
                summary.mismatch_examples
            );
            // Every path of a smaller sample is legal move by move.
            for s in sample.iter().step_by(10) {
                let p = plan(
                    map,
                    &jps(s.start, s.goal),
                    &mut Scratch::default(),
                    &Stop::never(),
                )
                .unwrap();
                check_path(map.grid, &p.path, s.start, s.goal, Neighborhood::Eight).unwrap();
            }
        }
    }
}
