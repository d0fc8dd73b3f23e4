//! Moves on the grid: directions, their costs, and the corner-cutting rule.

use crate::grid::Grid;

/// One of the eight unit moves, in the bit order of [`Grid::neighbour_mask`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Direction {
    /// Up: y − 1.
    N = 0,
    /// Right: x + 1.
    E = 1,
    /// Down: y + 1.
    S = 2,
    /// Left: x − 1.
    W = 3,
    /// Up and right.
    NE = 4,
    /// Down and right.
    SE = 5,
    /// Down and left.
    SW = 6,
    /// Up and left.
    NW = 7,
}

impl Direction {
    /// All eight, in bit order.
    pub const ALL: [Direction; 8] = [
        Direction::N,
        Direction::E,
        Direction::S,
        Direction::W,
        Direction::NE,
        Direction::SE,
        Direction::SW,
        Direction::NW,
    ];

    /// Column change of the move.
    pub const fn dx(self) -> i32 {
        [0, 1, 0, -1, 1, 1, -1, -1][self as usize]
    }

    /// Row change of the move.
    pub const fn dy(self) -> i32 {
        [-1, 0, 1, 0, -1, 1, 1, -1][self as usize]
    }

    /// Whether the move changes both coordinates.
    pub const fn is_diagonal(self) -> bool {
        self as u8 >= 4
    }

    /// Length of the move: 1 straight, √2 diagonal.
    pub const fn cost(self) -> f64 {
        if self.is_diagonal() {
            std::f64::consts::SQRT_2
        } else {
            1.0
        }
    }
}

/// Which moves the search may make from a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Neighborhood {
    /// The four straight moves.
    Four,
    /// Straight and diagonal moves; under the default corner rule a diagonal needs both
    /// orthogonally adjacent cells free, so a path never cuts a corner (the Moving AI rule, safe
    /// for a robot of real width).
    #[default]
    Eight,
    /// The 8 unit moves plus the 8 knight moves (±1, ±2), (±2, ±1) of cost √5; a knight move
    /// needs both cells its centre line crosses free (the paper's Eq. 7).
    Sixteen,
    /// The paper's 16-neighbour 8-direction rule (Section 4.1): of the 16 moves, only the 8 in
    /// the half-plane toward the target are tried. If that empties the open list, the search is
    /// repeated with all 16 moves and the response says a fallback was used.
    SixteenEight,
}

impl Neighborhood {
    /// Number of moves.
    pub const fn size(self) -> u8 {
        match self {
            Neighborhood::Four => 4,
            Neighborhood::Eight | Neighborhood::SixteenEight => 8,
            Neighborhood::Sixteen => 16,
        }
    }
}

/// Precomputed move data for one grid and neighbourhood: index offsets, costs, and a lookup
/// table from a cell's [`Grid::neighbour_mask`] to the set of legal moves.
///
/// The table folds the corner-cutting rule into one load per expansion.
#[derive(Debug, Clone)]
pub struct MoveTable {
    /// Padded-index offset of each direction.
    pub offsets: [isize; 8],
    /// Legal-move bitset for every possible neighbour mask.
    pub legal: &'static [u8; 256],
}

/// The lookup tables, built at compile time so that a query pays nothing for them.
static LEGAL_FOUR: [u8; 256] = legal_table(Neighborhood::Four);
static LEGAL_EIGHT: [u8; 256] = legal_table(Neighborhood::Eight);

impl MoveTable {
    /// Move data for `grid` under `neighborhood` (the fast planners serve only 4 and 8; the
    /// others get the 8-neighbour table).
    pub fn new(grid: &Grid, neighborhood: Neighborhood) -> Self {
        let stride = grid.stride() as isize;
        let offsets = Direction::ALL.map(|d| d.dy() as isize * stride + d.dx() as isize);
        let legal = match neighborhood {
            Neighborhood::Four => &LEGAL_FOUR,
            _ => &LEGAL_EIGHT,
        };
        Self { offsets, legal }
    }
}

const fn legal_table(neighborhood: Neighborhood) -> [u8; 256] {
    let mut table = [0u8; 256];
    let mut mask = 0;
    while mask < 256 {
        table[mask] = legal_moves(mask as u8, neighborhood);
        mask += 1;
    }
    table
}

/// The legal moves given which neighbours are free.
const fn legal_moves(free: u8, neighborhood: Neighborhood) -> u8 {
    let straight = free & 0x0F;
    if matches!(neighborhood, Neighborhood::Four) {
        return straight;
    }
    // (diagonal, the two orthogonal cells it passes between)
    let diagonals = [
        (Direction::NE, Direction::N, Direction::E),
        (Direction::SE, Direction::S, Direction::E),
        (Direction::SW, Direction::S, Direction::W),
        (Direction::NW, Direction::N, Direction::W),
    ];
    let mut moves = straight;
    let mut i = 0;
    while i < diagonals.len() {
        let (diag, a, b) = diagonals[i];
        let needed = 1 << diag as u8 | 1 << a as u8 | 1 << b as u8;
        if free & needed == needed {
            moves |= 1 << diag as u8;
        }
        i += 1;
    }
    moves
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_needs_both_orthogonal_cells() {
        let all_free = 0xFF;
        assert_eq!(legal_moves(all_free, Neighborhood::Eight), 0xFF);
        assert_eq!(legal_moves(all_free, Neighborhood::Four), 0x0F);
        // North blocked: N, NE and NW are gone.
        let no_north = all_free & !(1 << Direction::N as u8);
        let moves = legal_moves(no_north, Neighborhood::Eight);
        assert_eq!(moves & (1 << Direction::NE as u8), 0);
        assert_eq!(moves & (1 << Direction::NW as u8), 0);
        assert_ne!(moves & (1 << Direction::SE as u8), 0);
    }

    #[test]
    fn direction_tables_agree() {
        for d in Direction::ALL {
            assert_eq!(d.is_diagonal(), d.dx() != 0 && d.dy() != 0);
        }
    }
}
