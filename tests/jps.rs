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
                        check_path(map.grid(), &p.path, start, goal, Neighborhood::Eight)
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
                check_path(map.grid(), &p.path, s.start, s.goal, Neighborhood::Eight).unwrap();
            }
        }
    }
}

/// A seeded value in `[0, 1)` for cell `(x, y)`: the SplitMix64 finaliser of the cell and seed.
fn noise(seed: u64, x: u32, y: u32) -> f64 {
    let mut z = seed ^ (u64::from(x) << 32 | u64::from(y)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as f64 / 2f64.powi(64)
}

/// A long, thin map: about 20 % of its cells blocked at random, except for a few lines along
/// its long axis that are open over its middle three quarters — runs of tens of thousands of
/// cells, longer than the jump table's 16-bit distances (`JumpTable::MAX_RUN`) count. Returns
/// the map and, for each open line, its cross-axis coordinate.
fn long_thin_map(width: u32, height: u32, seed: u64) -> (Grid, Vec<u32>) {
    let wide = width >= height;
    let (long, cross) = if wide {
        (width, height)
    } else {
        (height, width)
    };
    let mut open_lines: Vec<u32> = [0, 1, cross / 2, cross / 2 + 1, cross / 2 + 2]
        .into_iter()
        .filter(|&b| b < cross)
        .collect();
    open_lines.dedup();
    let grid = Grid::from_fn(width, height, |x, y| {
        let (a, b) = if wide { (x, y) } else { (y, x) };
        let in_band = a >= long / 8 && a < long / 8 * 7 && open_lines.contains(&b);
        in_band || noise(seed, x, y) >= 0.2
    });
    (grid, open_lines)
}

/// On maps with runs longer than an `i16` counts, in both orientations, JPS with the jump table
/// finds exactly what JPS scanning online finds, at A*'s cost: random pairs anywhere, and
/// pairs on the open lines (the long runs, the goal within and beyond one saturated entry).
#[test]
fn jump_table_is_exact_on_runs_longer_than_sixteen_bits() {
    let (mut a, mut b) = (Scratch::default(), Scratch::default());
    for (width, height) in [(1, 70_000), (70_000, 1), (40_000, 40), (40, 40_000)] {
        let seed = u64::from(width) * 31 + u64::from(height);
        let (online, open_lines) = long_thin_map(width, height, seed);
        let tabled = PreparedMap::new(online.clone());
        assert!(
            tabled.jump_table().is_some(),
            "{width} x {height} gets a table"
        );
        let wide = width >= height;
        let long = width.max(height);
        let cell = |a: u32, b: u32| {
            if wide {
                Cell::new(a, b)
            } else {
                Cell::new(b, a)
            }
        };
        let mut pairs = Vec::new();
        for i in 0..24u32 {
            let r = |k: u32, n: u32| (noise(seed + 1, i, k) * f64::from(n)) as u32;
            // Anywhere.
            pairs.push((
                cell(r(0, long), r(1, width.min(height))),
                cell(r(2, long), r(3, width.min(height))),
            ));
            // Along the open band: same line every other time, up to its whole length apart.
            let band = |k: u32| long / 8 + r(k, long / 8 * 6);
            let line = |k: u32| open_lines[r(k, open_lines.len() as u32) as usize];
            let from_line = line(4);
            let to_line = if i % 2 == 0 { from_line } else { line(5) };
            pairs.push((cell(band(6), from_line), cell(band(7), to_line)));
        }
        // The goal just within, exactly at and just beyond one saturated entry's reach.
        let (first, line) = (long / 8, open_lines[0]);
        for k in [32_765, 32_766, 32_767, 40_000] {
            pairs.push((cell(first, line), cell(first + k, line)));
            pairs.push((cell(first + k, line), cell(first, line)));
        }
        let mut found = 0;
        for (start, goal) in pairs {
            if !online.is_free(start) || !online.is_free(goal) {
                continue;
            }
            let expected =
                plan(&online, &Query::new(start, goal), &mut a, &Stop::never()).map(|p| p.cost);
            let scanned = plan(&online, &jps(start, goal), &mut b, &Stop::never());
            let looked_up = plan(&tabled, &jps(start, goal), &mut b, &Stop::never());
            let what = format!("{width} x {height}, {start:?} -> {goal:?}");
            match (&expected, &scanned, &looked_up) {
                (Ok(cost), Ok(scanned), Ok(looked_up)) => {
                    assert!((cost - looked_up.cost).abs() < 1e-6, "{what}: A* {cost}");
                    assert_eq!(scanned.path, looked_up.path, "{what}");
                    assert_eq!(scanned.stats.counts, looked_up.stats.counts, "{what}");
                    check_path(
                        tabled.grid(),
                        &looked_up.path,
                        start,
                        goal,
                        Neighborhood::Eight,
                    )
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                    found += 1;
                }
                (Err(_), Err(_), Err(_)) => {}
                _ => panic!(
                    "{what}: A* {expected:?}, online {:?}, table {:?}",
                    scanned.as_ref().map(|p| p.cost),
                    looked_up.as_ref().map(|p| p.cost)
                ),
            }
        }
        assert!(found >= 30, "{width} x {height}: only {found} paths found");
    }
}
