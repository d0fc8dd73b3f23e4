//! A whole map as it came in: the free/blocked grid the planners read, the unknown and graded
//! layers, and the frame. What loaders produce, what the store identifies, persists and exports.

use super::{CellSet, Frame, GradedCells, Grid};
use crate::grid::Cell;
use sha2::{Digest, Sha256};

/// Nav2's occupancy value of a free cell.
pub const FREE: i8 = 0;
/// Nav2's occupancy value of an occupied (lethal) cell.
pub const OCCUPIED: i8 = 100;
/// Nav2's occupancy value of an unknown cell.
pub const UNKNOWN: i8 = -1;

/// A map with three cell states — free, occupied, unknown — plus graded values and a frame.
///
/// Invariants: the grid has every unknown cell blocked and every graded cell free; the layers
/// are `None` rather than empty, so that equal maps have equal parts.
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    grid: Grid,
    unknown: Option<CellSet>,
    graded: Option<GradedCells>,
    frame: Option<Frame>,
}

/// How many cells of a map are in each state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellCounts {
    /// Free cells, graded ones included.
    pub free: u64,
    /// Occupied cells (unknown ones not included).
    pub occupied: u64,
    /// Unknown cells.
    pub unknown: u64,
    /// Free cells with a graded value 1..99.
    pub graded: u64,
}

impl From<Grid> for MapData {
    fn from(grid: Grid) -> Self {
        Self::from_grid(grid)
    }
}

impl MapData {
    /// A map of free and occupied cells only, without a frame.
    pub fn from_grid(grid: Grid) -> Self {
        Self {
            grid,
            unknown: None,
            graded: None,
            frame: None,
        }
    }

    /// A map from Nav2 occupancy values, row-major from the **top-left** cell: −1 unknown,
    /// 0 free, 100 occupied, 1..99 graded (free for planning). Any other value reads as unknown,
    /// as Nav2's `raw` mode reads it.
    ///
    /// # Panics
    /// If `values` does not hold `width × height` values.
    pub fn from_occupancy(width: u32, height: u32, values: &[i8]) -> Self {
        assert_eq!(values.len(), width as usize * height as usize);
        let at = |x: u32, y: u32| values[y as usize * width as usize + x as usize];
        let grid = Grid::from_fn(width, height, |x, y| (0..OCCUPIED).contains(&at(x, y)));
        let mut unknown = CellSet::new(width, height);
        let mut graded = GradedCells::new(width, height);
        for (i, &v) in values.iter().enumerate() {
            if v == FREE || v == OCCUPIED {
                continue;
            }
            let cell = Cell::new((i % width as usize) as u32, (i / width as usize) as u32);
            if (1..OCCUPIED).contains(&v) {
                graded.set(cell, v as u8);
            } else {
                unknown.insert(cell);
            }
        }
        Self {
            grid,
            unknown: (!unknown.is_empty()).then_some(unknown),
            graded: (!graded.is_empty()).then_some(graded),
            frame: None,
        }
    }

    /// The same map placed in the world by `frame` (or in none).
    pub fn with_frame(mut self, frame: Option<Frame>) -> Self {
        self.frame = frame;
        self
    }

    /// The free/blocked grid the planners read (unknown cells blocked).
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The unknown cells, when there are any.
    pub fn unknown(&self) -> Option<&CellSet> {
        self.unknown.as_ref()
    }

    /// The graded values, when there are any.
    pub fn graded(&self) -> Option<&GradedCells> {
        self.graded.as_ref()
    }

    /// The frame, when the map has one.
    pub fn frame(&self) -> Option<&Frame> {
        self.frame.as_ref()
    }

    /// The map's parts, borrowed.
    pub fn parts(&self) -> MapParts<'_> {
        MapParts {
            grid: &self.grid,
            unknown: self.unknown.as_ref(),
            graded: self.graded.as_ref(),
            frame: self.frame.as_ref(),
        }
    }

    /// The map's parts, for a planner's prepared map.
    pub fn into_parts(self) -> (Grid, Option<CellSet>, Option<GradedCells>, Option<Frame>) {
        (self.grid, self.unknown, self.graded, self.frame)
    }

    /// Cells per state.
    pub fn counts(&self) -> CellCounts {
        counts(&self.grid, self.unknown.as_ref(), self.graded.as_ref())
    }

    /// The content id: [`Grid::content_id`] for a map of free and occupied cells without a frame
    /// (so such maps keep the ids they always had), else a hash of the cells, the unknown cells,
    /// the graded values and the frame. The same map gives the same id in every format.
    pub fn content_id(&self) -> String {
        content_id(
            &self.grid,
            self.unknown.as_ref(),
            self.graded.as_ref(),
            self.frame.as_ref(),
        )
    }
}

/// A map's parts, borrowed from a [`MapData`] or from a prepared map that keeps them apart:
/// what identifying, exporting and storing a map read.
#[derive(Debug, Clone, Copy)]
pub struct MapParts<'a> {
    /// The free/blocked grid (unknown cells blocked).
    pub grid: &'a Grid,
    /// The unknown cells, if any.
    pub unknown: Option<&'a CellSet>,
    /// The graded values, if any.
    pub graded: Option<&'a GradedCells>,
    /// The frame, if any.
    pub frame: Option<&'a Frame>,
}

impl<'a> From<&'a Grid> for MapParts<'a> {
    fn from(grid: &'a Grid) -> Self {
        MapParts {
            grid,
            unknown: None,
            graded: None,
            frame: None,
        }
    }
}

impl MapParts<'_> {
    /// The Nav2 occupancy value of a cell: −1, 0, 1..99 or 100.
    pub fn occupancy(&self, cell: Cell) -> i8 {
        occupancy(self.grid, self.unknown, self.graded, cell)
    }

    /// Cells per state.
    pub fn counts(&self) -> CellCounts {
        counts(self.grid, self.unknown, self.graded)
    }

    /// The content id, as [`MapData::content_id`].
    pub fn content_id(&self) -> String {
        content_id(self.grid, self.unknown, self.graded, self.frame)
    }

    /// Whether the map is plain free/occupied cells without a frame: what a Moving AI `.map`
    /// file holds exactly.
    pub fn is_plain(&self) -> bool {
        self.unknown.is_none() && self.graded.is_none() && self.frame.is_none()
    }
}

/// [`MapData::counts`] of a map's parts.
pub fn counts(grid: &Grid, unknown: Option<&CellSet>, graded: Option<&GradedCells>) -> CellCounts {
    let unknown = unknown.map_or(0, CellSet::len);
    CellCounts {
        free: grid.free_cells(),
        occupied: grid.blocked_cells() - unknown,
        unknown,
        graded: graded.map_or(0, GradedCells::len),
    }
}

/// The Nav2 occupancy value of a cell of a map's parts: −1, 0, 1..99 or 100.
pub fn occupancy(
    grid: &Grid,
    unknown: Option<&CellSet>,
    graded: Option<&GradedCells>,
    cell: Cell,
) -> i8 {
    if unknown.is_some_and(|u| u.contains(cell)) {
        UNKNOWN
    } else if !grid.is_free(cell) {
        OCCUPIED
    } else {
        graded.and_then(|g| g.get(cell)).map_or(FREE, |v| v as i8)
    }
}

/// [`MapData::content_id`] of a map's parts.
pub fn content_id(
    grid: &Grid,
    unknown: Option<&CellSet>,
    graded: Option<&GradedCells>,
    frame: Option<&Frame>,
) -> String {
    if unknown.is_none() && graded.is_none() && frame.is_none() {
        return grid.content_id();
    }
    let mut hasher = Sha256::new();
    hasher.update(b"gridplan-map-v2");
    hasher.update(grid.width().to_le_bytes());
    hasher.update(grid.height().to_le_bytes());
    hasher.update(grid.cell_bytes());
    // Each part is tagged, so that no two different maps hash the same sequence of bytes.
    if let Some(unknown) = unknown {
        hasher.update(b"unknown");
        let bytes: Vec<u8> = unknown
            .words()
            .iter()
            .flat_map(|w| w.to_le_bytes())
            .collect();
        hasher.update(&bytes);
    }
    if let Some(graded) = graded {
        hasher.update(b"graded");
        hasher.update(graded.bytes());
    }
    if let Some(frame) = frame {
        hasher.update(b"frame");
        hasher.update(frame_id_bytes(frame));
    }
    let digest = hasher.finalize();
    digest[..8].iter().map(|b| format!("{b:02x}")).collect()
}

/// Steps of the yaw in a content id: 10⁻¹² rad, about a nanometre of arc at a kilometre.
const YAW_STEPS_PER_RADIAN: f64 = 1e12;

/// The frame as a content id sees it, so that one map gets one id whichever form it came in:
///
/// - the resolution at `f32` precision: an `OccupancyGrid`'s `info.resolution` is a `float32`,
///   so a 0.05 m map that passed through ROS says 0.05000000074505806;
/// - the yaw rounded to 10⁻¹² rad: an `OccupancyGrid` gives a quaternion, and the yaw computed
///   back from it may differ from the YAML's number in the last bit (0.1 comes back as
///   0.09999999999999999);
/// - x and y exact (every form gives them as decimal numbers, parsed exactly).
fn frame_id_bytes(frame: &Frame) -> [u8; 28] {
    let origin = frame.origin();
    // + 0.0 turns a −0 from rounding into 0.
    let yaw = (origin.yaw * YAW_STEPS_PER_RADIAN).round() + 0.0;
    let mut out = [0; 28];
    out[..4].copy_from_slice(&(frame.resolution() as f32).to_le_bytes());
    out[4..12].copy_from_slice(&origin.x.to_le_bytes());
    out[12..20].copy_from_slice(&origin.y.to_le_bytes());
    out[20..].copy_from_slice(&yaw.to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Origin;

    fn frame(resolution: f64) -> Frame {
        let origin = Origin {
            x: 2.0,
            y: 3.0,
            yaw: 1.0,
        };
        Frame::new(resolution, origin).unwrap()
    }

    #[test]
    fn occupancy_values_give_three_states_and_graded_cells() {
        let map = MapData::from_occupancy(3, 2, &[0, 100, -1, 42, 7, 0]);
        let counts = map.counts();
        assert_eq!(
            counts,
            CellCounts {
                free: 4,
                occupied: 1,
                unknown: 1,
                graded: 2
            }
        );
        let grid = map.grid();
        assert!(
            !grid.is_free(Cell::new(2, 0)),
            "unknown is blocked for planning"
        );
        assert!(grid.is_free(Cell::new(0, 1)), "graded is free for planning");
        let value = |x, y| occupancy(grid, map.unknown(), map.graded(), Cell::new(x, y));
        assert_eq!(
            [
                value(0, 0),
                value(1, 0),
                value(2, 0),
                value(0, 1),
                value(1, 1)
            ],
            [0, 100, -1, 42, 7]
        );
    }

    #[test]
    fn plain_maps_keep_the_grid_id_and_every_layer_changes_it() {
        let plain = MapData::from_occupancy(3, 2, &[0, 100, 0, 0, 0, 0]);
        assert!(plain.unknown().is_none() && plain.graded().is_none());
        assert_eq!(plain.content_id(), plain.grid().content_id());
        let framed = plain.clone().with_frame(Some(frame(0.1)));
        let other_resolution = plain.clone().with_frame(Some(frame(0.05)));
        let unknown = MapData::from_occupancy(3, 2, &[0, -1, 0, 0, 0, 0]);
        let graded = MapData::from_occupancy(3, 2, &[0, 100, 0, 0, 1, 0]);
        let ids = [
            plain.content_id(),
            framed.content_id(),
            other_resolution.content_id(),
            unknown.content_id(),
            graded.content_id(),
        ];
        for (i, a) in ids.iter().enumerate() {
            for b in &ids[i + 1..] {
                assert_ne!(a, b);
            }
        }
        assert_eq!(framed.content_id(), framed.clone().content_id());
        // The unknown cell is blocked in the grid, as the occupied one is: only the layer
        // tells the two maps apart.
        assert_eq!(unknown.grid(), plain.grid());
    }

    #[test]
    fn a_frame_that_passed_through_ros_keeps_its_id() {
        let map = MapData::from_occupancy(2, 1, &[0, -1]);
        let with = |resolution: f64, yaw: f64| {
            let origin = Origin {
                x: 2.0,
                y: 3.0,
                yaw,
            };
            map.clone()
                .with_frame(Some(Frame::new(resolution, origin).unwrap()))
                .content_id()
        };
        assert_eq!(with(0.05, 0.1), with(0.05_f32 as f64, 0.09999999999999999));
        assert_eq!(with(0.05, 0.0), with(0.05, -1e-17));
        assert_ne!(with(0.05, 0.1), with(0.05, 0.1 + 1e-9));
        assert_ne!(with(0.05, 0.1), with(0.0501, 0.1));
    }
}
