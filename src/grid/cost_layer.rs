//! The cost layer: one byte per cell in Nav2's costmap scale, which cost-aware planners read
//! beside the free/blocked [`Grid`](super::Grid).
//!
//! The scale is Nav2's (`nav2_costmap_2d/cost_values.hpp`), so that a robotics team reads the
//! numbers it knows: 0 free, 1..252 graded (the inflation potential, or a map's own grey
//! levels), 253 inscribed (the robot's centre here puts its body on an obstacle), 254 lethal
//! (an obstacle), 255 unknown.
//!
//! [`CostLayer::build`] (in `cost_build.rs`) turns a map into its layer with Nav2's rules:
//! the static layer's reading of the map, the inflation layer's potential around obstacles,
//! and the keep-out filter's mask, in the order Nav2 applies them.

use super::{Cell, DistanceField, MapParts, PageBuffer};

/// Nav2's inflation layer parameters (`nav2_costmap_2d/plugins/inflation_layer.cpp`).
///
/// Lengths are in metres on a map with a frame, in cells on a map without one (resolution 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inflation {
    /// How far from an obstacle the potential reaches; beyond it the cost is 0. Nav2 rounds it
    /// up to whole cells (`cellDistance`).
    pub inflation_radius: f64,
    /// How fast the potential decays outside the inscribed radius (`k` in
    /// ⌊252 · e^(−k · (d − inscribed_radius))⌋); Nav2's default 10.0 decays within a few cells,
    /// the Smac planner's README advises about 3.0 for a potential that keeps robots centred.
    pub cost_scaling_factor: f64,
    /// Within this distance of an obstacle a cell costs 253 (inscribed): the robot's centre
    /// there would put its body on the obstacle. Nav2 takes the robot's inscribed radius.
    pub inscribed_radius: f64,
}

impl Inflation {
    /// Nav2's defaults: 0.55 m, k = 10.0, and no inscribed radius (a point robot).
    pub const NAV2_DEFAULT: Inflation = Inflation {
        inflation_radius: 0.55,
        cost_scaling_factor: 10.0,
        inscribed_radius: 0.0,
    };
}

/// What goes into a cost layer besides the map's obstacles and unknown cells.
#[derive(Debug, Clone, Copy, Default)]
pub struct CostSpec<'a> {
    /// The inflation potential around lethal cells, if any.
    pub inflation: Option<Inflation>,
    /// Whether graded map values 1..99 become costs (Nav2's `trinary_costmap: false`) rather
    /// than free space.
    pub use_map_costs: bool,
    /// A keep-out mask (Nav2's keep-out filter): its occupied cells become lethal. It must have
    /// the map's size and frame.
    pub keepout: Option<MapParts<'a>>,
}

/// Why a cost layer cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CostLayerError {
    /// The keep-out mask does not lie on the map cell for cell: the message says whether the
    /// size or the frame differs, with both values.
    #[error("{0}")]
    MaskMismatch(String),
}

/// Per-cell costs of a `width` × `height` map, row-major from the top-left (row 0 is the first
/// row of the map, as everywhere in [`grid`](super)).
#[derive(Clone, PartialEq, Eq)]
pub struct CostLayer {
    width: u32,
    height: u32,
    /// On huge pages when large ([`PageBuffer`]): every cost-aware search reads it at random.
    costs: PageBuffer<u8>,
    /// The distance from each cell to the nearest lethal cell of the map, when built from one.
    distance: Option<DistanceField>,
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
            costs: PageBuffer::from_vec(costs),
            distance: None,
        })
    }

    /// The layer of [`build`](Self::build): costs and the distance field they came from.
    pub(super) fn with_distance(costs: Vec<u8>, distance: DistanceField) -> Self {
        Self {
            width: distance.width(),
            height: distance.height(),
            costs: PageBuffer::from_vec(costs),
            distance: Some(distance),
        }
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
        self.costs.as_slice()[cell.y as usize * self.width as usize + cell.x as usize]
    }

    /// All costs, row-major: cell `(x, y)` is at `y · width + x`.
    #[inline]
    pub fn costs(&self) -> &[u8] {
        self.costs.as_slice()
    }

    /// Distance in cells from the cell's centre to the nearest lethal cell's centre (the map's
    /// obstacles, not a keep-out mask's), `f64::INFINITY` when the map has none; `None` when the
    /// layer has no distance field (made by [`from_costs`](Self::from_costs)).
    ///
    /// # Panics
    /// If the cell is off the map.
    pub fn clearance(&self, cell: Cell) -> Option<f64> {
        self.distance.as_ref().map(|d| d.distance(cell))
    }

    /// The distance field behind [`clearance`](Self::clearance), if the layer has one.
    pub fn distance_field(&self) -> Option<&DistanceField> {
        self.distance.as_ref()
    }

    /// Bytes held: one per cell, four more per cell with a distance field.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.costs.memory_bytes()
            + self.distance.as_ref().map_or(0, |d| {
                d.memory_bytes() - std::mem::size_of::<DistanceField>()
            })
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
