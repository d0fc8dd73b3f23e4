//! The cost layer: one byte per cell in Nav2's costmap scale, which cost-aware planners read
//! beside the free/blocked [`Grid`](super::Grid).
//!
//! The scale is Nav2's (`nav2_costmap_2d/cost_values.hpp`), so that a robotics team reads the
//! numbers it knows: 0 free, 1..252 graded (the inflation potential, or a map's own grey
//! levels), 253 inscribed (the robot's centre here puts its body on an obstacle), 254 lethal
//! (an obstacle), 255 unknown.

use super::Cell;

/// Per-cell costs of a `width` × `height` map, row-major from the top-left (row 0 is the first
/// row of the map, as everywhere in [`grid`](super)).
#[derive(Clone, PartialEq, Eq)]
pub struct CostLayer {
    width: u32,
    height: u32,
    costs: Vec<u8>,
}

impl std::fmt::Debug for CostLayer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CostLayer")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl CostLayer {
    /// Free space.
    pub const FREE: u8 = 0;
    /// The highest graded cost: what inflation gives just outside the inscribed radius.
    pub const MAX_GRADED: u8 = 252;
    /// Within the robot's inscribed radius of an obstacle.
    pub const INSCRIBED: u8 = 253;
    /// An obstacle.
    pub const LETHAL: u8 = 254;
    /// Never observed.
    pub const UNKNOWN: u8 = 255;

    /// The layer with the given costs, row-major; `None` when there are not exactly
    /// `width · height` of them.
    pub fn from_costs(width: u32, height: u32, costs: Vec<u8>) -> Option<Self> {
        (costs.len() as u64 == width as u64 * height as u64).then_some(Self {
            width,
            height,
            costs,
        })
    }

    /// Width in cells.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The cost of an on-map cell.
    ///
    /// # Panics
    /// If the cell is off the map.
    #[inline]
    pub fn cost(&self, cell: Cell) -> u8 {
        assert!(
            cell.x < self.width,
            "cell ({}, {}) is off the map",
            cell.x,
            cell.y
        );
        self.costs[cell.y as usize * self.width as usize + cell.x as usize]
    }

    /// All costs, row-major: cell `(x, y)` is at `y · width + x`.
    #[inline]
    pub fn costs(&self) -> &[u8] {
        &self.costs
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.costs.capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn costs_are_read_row_major() {
        let layer = CostLayer::from_costs(3, 2, vec![0, 1, 2, 253, 254, 255]).unwrap();
        assert_eq!(layer.cost(Cell::new(2, 0)), 2);
        assert_eq!(layer.cost(Cell::new(0, 1)), CostLayer::INSCRIBED);
        assert_eq!(layer.cost(Cell::new(2, 1)), CostLayer::UNKNOWN);
        assert!(CostLayer::from_costs(3, 2, vec![0; 5]).is_none());
    }
}
