//! Exact path costs on 4- and 8-neighbour grids.
//!
//! Every such path costs `a + b·√2` for whole numbers `a` (straight steps) and `b` (diagonal
//! steps). [`Cost`] keeps the two counts, packed in one `u64` so that adding a step is one
//! integer addition, and turns them into a float only to compare.
//!
//! Why this is exact: equal costs come from equal counts (√2 is irrational), so they convert to
//! the very same float; and two different costs with counts below N differ by at least about
//! 1 / (2.9·N), far more than the conversion's rounding error (≈ N·2⁻⁵²) for any N below 10⁷.
//! So comparisons never err, and equal `f` values — very common, since every move inside the
//! cone toward the goal keeps `f` unchanged under the octile heuristic — are recognised exactly.

/// A path cost `straight + diagonal·√2`, held exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct Cost(u64);

impl Cost {
    /// Zero.
    pub const ZERO: Cost = Cost(0);
    /// One straight step.
    pub const STRAIGHT: Cost = Cost(1);
    /// One diagonal step.
    pub const DIAGONAL: Cost = Cost(1 << 32);

    /// `straight + diagonal·√2`.
    #[inline(always)]
    pub const fn new(straight: u32, diagonal: u32) -> Self {
        Cost(straight as u64 | (diagonal as u64) << 32)
    }

    /// Number of straight steps.
    #[inline(always)]
    pub const fn straight(self) -> u32 {
        self.0 as u32
    }

    /// Number of diagonal steps.
    #[inline(always)]
    pub const fn diagonal(self) -> u32 {
        (self.0 >> 32) as u32
    }

    /// The cost as a number.
    #[inline(always)]
    pub fn value(self) -> f64 {
        self.straight() as f64 + self.diagonal() as f64 * std::f64::consts::SQRT_2
    }
}

impl std::ops::Add for Cost {
    type Output = Cost;

    /// Adds the counts; they stay far below 2³² on any map the service accepts.
    #[inline(always)]
    fn add(self, other: Cost) -> Cost {
        Cost(self.0 + other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_costs_reached_in_different_orders_are_equal() {
        let a = Cost::STRAIGHT + Cost::DIAGONAL + Cost::STRAIGHT;
        let b = Cost::DIAGONAL + Cost::new(2, 0);
        assert_eq!(a, b);
        assert_eq!(a.value().to_bits(), b.value().to_bits());
    }

    #[test]
    fn close_costs_compare_correctly() {
        // 99 diagonals (≈140.007) against 140 straight steps: differ by about 0.007.
        assert!(Cost::new(0, 99).value() > Cost::new(140, 0).value());
        // 3 diagonals versus 4 straight + 0.24: the pair 7·√2 ≈ 9.899 vs 10.
        assert!(Cost::new(0, 7).value() < Cost::new(10, 0).value());
    }
}
