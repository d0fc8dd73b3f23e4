//! Tests of `jps.rs`: the jump table gives exactly the online jumps, on ordinary maps and on
//! runs longer than a table entry states. A file of its own so that `jps.rs` stays one reading.

use super::*;
use crate::grid::random_map;

/// Asserts that the table gives exactly the online jumps from every cell of `froms`, in
/// every direction, towards each goal of `goals` (padded indices of free cells).
fn assert_table_matches_online(grid: &Grid, goals: &[usize], froms: &[usize], what: &str) {
    let table = &JumpTable::build(grid).unwrap();
    let moves = MoveTable::new(grid, crate::search::Neighborhood::Eight);
    let stride = grid.stride();
    for &goal in goals {
        let online = Jumper::new(grid, &moves, goal);
        let far = TableJumper::<true>::new(table, &moves, stride, goal);
        // The lookups without the far branch must agree too wherever `jps` would use them.
        let near =
            (!table.has_far_runs()).then(|| TableJumper::<false>::new(table, &moves, stride, goal));
        for &from in froms {
            for d in Direction::ALL {
                let expected = jump(&online, from, d);
                let at = || format!("{what}: from {from} {d:?}, goal {goal}");
                assert_eq!(expected, jump(&far, from, d), "{}", at());
                if let Some(near) = &near {
                    assert_eq!(expected, jump(near, from, d), "{} (no far branch)", at());
                }
            }
        }
    }
}

/// The jump from `from` along `d`, straight or diagonal.
fn jump(jumps: &impl Jumps, from: usize, d: Direction) -> Option<usize> {
    if d.is_diagonal() {
        jumps.diagonal(from, d)
    } else {
        jumps.straight(from, d)
    }
}

fn free_cells(grid: &Grid) -> Vec<usize> {
    (0..grid.padded_len())
        .filter(|&i| grid.is_free_padded(i))
        .collect()
}

/// The table must give exactly the online jumps: every free cell, every direction, several
/// goals (on the cell's row, column and diagonals, and elsewhere), on random grids.
#[test]
fn table_jumps_equal_online_jumps() {
    for seed in 0..60u64 {
        let n = 5 + (seed % 30) as u32;
        let grid = random_map(n, n + 3, 0.1 + (seed % 4) as f64 * 0.1, seed);
        let free = free_cells(&grid);
        for (k, &goal) in free.iter().enumerate().step_by(7) {
            let froms: Vec<usize> = free.iter().copied().skip(k % 3).step_by(2).collect();
            assert_table_matches_online(&grid, &[goal], &froms, &format!("seed {seed}"));
        }
    }
}

/// The same where straight runs are longer than [`JumpTable::MAX_RUN`], in both orientations.
/// Column 0 (beside the border) is open from row 8 to row 69 989; the one blocked cell of
/// column 1, at row 36 000, makes jump points beside it in column 0. So column 0 has far runs
/// ending at a wall and far runs ending at a jump point, and diagonals from column 1 into
/// column 0 stop only for the latter. Columns 2 to 4 are randomly blocked.
#[test]
fn table_jumps_equal_online_jumps_on_runs_longer_than_an_i16() {
    let free = |x: u32, y: u32| match x {
        0 => (8..69_990).contains(&y),
        1 => y != 36_000,
        // A fixed pseudo-random 15 % blocked (a multiplicative hash of the cell).
        _ => (y.wrapping_mul(2_654_435_761) ^ x << 7) % 100 >= 15,
    };
    for wide in [false, true] {
        let grid = if wide {
            Grid::from_fn(70_000, 5, |x, y| free(y, x))
        } else {
            Grid::from_fn(5, 70_000, free)
        };
        let cell = |x, y| {
            grid.padded_index(if wide {
                Cell::new(y, x)
            } else {
                Cell::new(x, y)
            })
        };
        let goals = [cell(0, 150), cell(0, 69_000), cell(1, 40_001)];
        let froms: Vec<usize> = free_cells(&grid).into_iter().step_by(11).collect();
        assert_table_matches_online(&grid, &goals, &froms, &format!("wide {wide}"));
    }
}
