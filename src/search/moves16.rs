//! The general move set: 4, 8 or 16 neighbours, the corner rule, the knight-move blocking of
//! Eq. 7, and the paper's 16-neighbour 8-direction pruning (§2).

use super::{CornerRule, Neighborhood};
use crate::grid::{Cell, Grid};

/// One move: offset, length, and the cells it passes through that must be free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// Column change.
    pub dx: i32,
    /// Row change.
    pub dy: i32,
    /// Euclidean length: 1, √2 or √5.
    pub cost: f64,
}

const SQRT_5: f64 = 2.236_067_977_499_79;

/// The 16 moves: the 8 unit moves in [`Direction`](super::Direction) order, then the 8 knight
/// moves counter-clockwise from (2, −1).
pub const MOVES: [Move; 16] = {
    const S: f64 = std::f64::consts::SQRT_2;
    [
        Move {
            dx: 0,
            dy: -1,
            cost: 1.0,
        },
        Move {
            dx: 1,
            dy: 0,
            cost: 1.0,
        },
        Move {
            dx: 0,
            dy: 1,
            cost: 1.0,
        },
        Move {
            dx: -1,
            dy: 0,
            cost: 1.0,
        },
        Move {
            dx: 1,
            dy: -1,
            cost: S,
        },
        Move {
            dx: 1,
            dy: 1,
            cost: S,
        },
        Move {
            dx: -1,
            dy: 1,
            cost: S,
        },
        Move {
            dx: -1,
            dy: -1,
            cost: S,
        },
        Move {
            dx: 2,
            dy: -1,
            cost: SQRT_5,
        },
        Move {
            dx: 2,
            dy: 1,
            cost: SQRT_5,
        },
        Move {
            dx: 1,
            dy: 2,
            cost: SQRT_5,
        },
        Move {
            dx: -1,
            dy: 2,
            cost: SQRT_5,
        },
        Move {
            dx: -2,
            dy: 1,
            cost: SQRT_5,
        },
        Move {
            dx: -2,
            dy: -1,
            cost: SQRT_5,
        },
        Move {
            dx: -1,
            dy: -2,
            cost: SQRT_5,
        },
        Move {
            dx: 1,
            dy: -2,
            cost: SQRT_5,
        },
    ]
};

/// How many of [`MOVES`] a neighbourhood uses (they are a prefix).
pub fn move_count(neighborhood: Neighborhood) -> usize {
    match neighborhood {
        Neighborhood::Four => 4,
        Neighborhood::Eight => 8,
        Neighborhood::Sixteen | Neighborhood::SixteenEight => 16,
    }
}

fn free(grid: &Grid, x: i64, y: i64) -> bool {
    x >= 0 && y >= 0 && grid.is_free(Cell::new(x as u32, y as u32))
}

/// Whether move `m` from `(x, y)` is legal: the target is free, a diagonal obeys the corner
/// rule, and a knight move has both cells its centre line crosses free (Eq. 7: for (±2, ±1)
/// the cells (sgn dx, 0) and (sgn dx, dy); for (±1, ±2) the cells (0, sgn dy) and (dx, sgn dy)).
///
/// Every rule is symmetric, so the reverse of a legal move is legal: the backward search of a
/// bidirectional planner can use the same test.
pub fn is_legal(grid: &Grid, x: i64, y: i64, m: Move, corner_rule: CornerRule) -> bool {
    if !free(grid, x + m.dx as i64, y + m.dy as i64) {
        return false;
    }
    let (dx, dy) = (m.dx as i64, m.dy as i64);
    match (dx.abs(), dy.abs()) {
        (1, 1) => {
            let a = free(grid, x + dx, y);
            let b = free(grid, x, y + dy);
            match corner_rule {
                CornerRule::NoCut => a && b,
                CornerRule::Paper => a || b,
            }
        }
        (2, 1) => free(grid, x + dx.signum(), y) && free(grid, x + dx.signum(), y + dy),
        (1, 2) => free(grid, x, y + dy.signum()) && free(grid, x + dx, y + dy.signum()),
        _ => true,
    }
}

/// The paper's 8-of-16 rule (§2.3): keep move `m` when it points into the half-plane toward the
/// target `d = target − current`; moves on the boundary are kept only on the counter-clockwise
/// side, so exactly 8 of the 16 survive for every `d ≠ 0`.
pub fn toward_target(m: Move, d: (i64, i64)) -> bool {
    let dot = m.dx as i64 * d.0 + m.dy as i64 * d.1;
    let cross = d.0 * m.dy as i64 - d.1 * m.dx as i64;
    dot > 0 || (dot == 0 && cross > 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_plane_keeps_exactly_eight_moves() {
        for dx in -7i64..=7 {
            for dy in -7i64..=7 {
                if (dx, dy) == (0, 0) {
                    continue;
                }
                let kept = MOVES
                    .iter()
                    .filter(|m| toward_target(**m, (dx, dy)))
                    .count();
                assert_eq!(kept, 8, "d = ({dx}, {dy})");
            }
        }
    }

    #[test]
    fn paper_example_keeps_the_listed_moves() {
        // §2.3: goal bearing between 0° and 26.57° (x right, y up in the paper). With our rows
        // growing downwards, "up" is −y, so mirror the paper's offsets in y.
        let d = (5, -1);
        let expected = [
            (0, 1),
            (1, 2),
            (1, 1),
            (2, 1),
            (1, 0),
            (2, -1),
            (1, -1),
            (1, -2),
        ]
        .map(|(x, y)| (x, -y));
        let mut kept: Vec<(i32, i32)> = MOVES
            .iter()
            .filter(|m| toward_target(**m, d))
            .map(|m| (m.dx, m.dy))
            .collect();
        let mut expected = expected.to_vec();
        kept.sort();
        expected.sort();
        assert_eq!(kept, expected);
    }

    #[test]
    fn knight_move_needs_both_crossed_cells() {
        // Move (2, 1) from (0, 0) crosses (1, 0) and (1, 1).
        let open = Grid::from_fn(4, 4, |_, _| true);
        let m = MOVES[9];
        assert_eq!((m.dx, m.dy), (2, 1));
        assert!(is_legal(&open, 0, 0, m, CornerRule::NoCut));
        for blocked in [(1, 0), (1, 1)] {
            let grid = Grid::from_fn(4, 4, |x, y| (x, y) != blocked);
            assert!(!is_legal(&grid, 0, 0, m, CornerRule::NoCut), "{blocked:?}");
        }
        // Cells it does not cross do not matter.
        let grid = Grid::from_fn(4, 4, |x, y| (x, y) != (0, 1) && (x, y) != (2, 0));
        assert!(is_legal(&grid, 0, 0, m, CornerRule::NoCut));
    }

    #[test]
    fn corner_rules_differ_on_one_obstacle() {
        // Diagonal (1, 1) from (0, 0) with (1, 0) blocked.
        let grid = Grid::from_fn(2, 2, |x, y| (x, y) != (1, 0));
        let diag = MOVES[5];
        assert!(!is_legal(&grid, 0, 0, diag, CornerRule::NoCut));
        assert!(is_legal(&grid, 0, 0, diag, CornerRule::Paper));
        let both = Grid::from_fn(2, 2, |x, y| (x, y) == (0, 0) || (x, y) == (1, 1));
        assert!(!is_legal(&both, 0, 0, diag, CornerRule::Paper));
    }

    #[test]
    fn reverse_of_a_legal_move_is_legal() {
        let grid = Grid::from_fn(7, 7, |x, y| (x * 7 + y * 3) % 5 != 0);
        for rule in [CornerRule::NoCut, CornerRule::Paper] {
            for x in 0..7i64 {
                for y in 0..7i64 {
                    if !free(&grid, x, y) {
                        continue;
                    }
                    for m in MOVES {
                        let back = Move {
                            dx: -m.dx,
                            dy: -m.dy,
                            cost: m.cost,
                        };
                        if is_legal(&grid, x, y, m, rule) {
                            assert!(is_legal(
                                &grid,
                                x + m.dx as i64,
                                y + m.dy as i64,
                                back,
                                rule
                            ));
                        }
                    }
                }
            }
        }
    }
}
