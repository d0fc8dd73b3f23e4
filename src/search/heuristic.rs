//! Distance estimates from a cell to the goal.

use super::cost::Cost;
use super::Neighborhood;

/// The heuristic that guides A* toward the goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Heuristic {
    /// `max(dx, dy) + (√2 − 1)·min(dx, dy)`: exact on an open 8-neighbour grid.
    Octile,
    /// `dx + dy`: exact on an open 4-neighbour grid; overestimates with diagonals.
    Manhattan,
    /// Straight-line distance.
    Euclidean,
    /// `max(dx, dy)`.
    Chebyshev,
    /// Always 0: A* becomes Dijkstra.
    Zero,
}

impl Heuristic {
    /// The default for a neighbourhood: octile on 8, Manhattan on 4.
    /// Euclidean with knight moves, the strongest of these that stays admissible there.
    pub fn default_for(neighborhood: Neighborhood) -> Self {
        match neighborhood {
            Neighborhood::Four => Heuristic::Manhattan,
            Neighborhood::Eight => Heuristic::Octile,
            Neighborhood::Sixteen | Neighborhood::SixteenEight => Heuristic::Euclidean,
        }
    }

    /// Whether the heuristic never overestimates the remaining cost under `neighborhood`, so that
    /// A* with it returns a shortest path.
    ///
    /// Each of these is also consistent where it is admissible, which is what lets the search
    /// close a node on its first expansion.
    ///
    /// With knight moves only Euclidean, Chebyshev and zero qualify: a (2, 1) move costs √5 ≈
    /// 2.236, less than its octile (2.414) or Manhattan (3) distance.
    pub fn is_admissible(self, neighborhood: Neighborhood) -> bool {
        match neighborhood {
            Neighborhood::Four => true,
            Neighborhood::Eight => self != Heuristic::Manhattan,
            Neighborhood::Sixteen | Neighborhood::SixteenEight => matches!(
                self,
                Heuristic::Euclidean | Heuristic::Chebyshev | Heuristic::Zero
            ),
        }
    }

    /// The estimate for a remaining offset of `dx` columns and `dy` rows (both ≥ 0).
    #[inline(always)]
    pub fn estimate(self, dx: f64, dy: f64) -> f64 {
        match self {
            Heuristic::Octile => {
                let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
                hi + (std::f64::consts::SQRT_2 - 1.0) * lo
            }
            Heuristic::Manhattan => dx + dy,
            Heuristic::Euclidean => (dx * dx + dy * dy).sqrt(),
            Heuristic::Chebyshev => dx.max(dy),
            Heuristic::Zero => 0.0,
        }
    }

    /// `f = g + h` for a remaining offset of `dx` columns and `dy` rows.
    ///
    /// Octile, Manhattan, Chebyshev and zero estimates are themselves `a + b·√2` costs, so they
    /// are added to `g` exactly (see [`Cost`]) and equal `f` values compare equal.
    #[inline(always)]
    pub fn f(self, g: Cost, dx: u32, dy: u32) -> f64 {
        match self {
            Heuristic::Octile => {
                let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
                (g + Cost::new(hi - lo, lo)).value()
            }
            Heuristic::Manhattan => (g + Cost::new(dx + dy, 0)).value(),
            Heuristic::Chebyshev => (g + Cost::new(dx.max(dy), 0)).value(),
            Heuristic::Zero => g.value(),
            Heuristic::Euclidean => g.value() + self.estimate(dx as f64, dy as f64),
        }
    }
}
