//! Where a map lies in the world: the ROS map frame of a Nav2 map (metres, y up).
//!
//! Cells stay `{x: column, y: row}` counted from the top-left as the map is drawn, for every
//! format. ROS counts rows from the bottom (an `OccupancyGrid` is stored lower-left first, and a
//! map YAML's `origin` is the pose of the lower-left cell's outer corner), so converting flips
//! the row: cell row `y` of a map `height` rows tall is ROS row `height − 1 − y`.
//!
//! In *continuous* cell coordinates cell centres sit at whole numbers (as in the API's smoothed
//! curves), so cell `(x, y)` covers `[x − ½, x + ½] × [y − ½, y + ½]`. Its centre lies at
//! `(x + ½, height − y − ½) · resolution` in the map's own axes, which the origin's yaw rotates
//! (counter-clockwise) and its position shifts into the world.

use super::Cell;

/// The pose of the map's lower-left corner in the world frame, as a Nav2 YAML `origin` gives
/// it: metres and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Origin {
    /// World x of the lower-left corner of the lower-left cell, in metres.
    pub x: f64,
    /// World y of that corner, in metres.
    pub y: f64,
    /// Counter-clockwise rotation of the map about that corner, in radians.
    pub yaw: f64,
}

/// Why a frame is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// The resolution is zero, negative or not a number.
    #[error("resolution must be a finite number of metres per cell above 0, got {0}")]
    Resolution(f64),
    /// An origin component is infinite or not a number.
    #[error("origin must be three finite numbers [x, y, yaw], got [{0}, {1}, {2}]")]
    Origin(f64, f64, f64),
}

/// A map's frame: its resolution and where its lower-left corner lies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    resolution: f64,
    origin: Origin,
    /// `cos(yaw)` and `sin(yaw)`, computed once.
    cos: f64,
    sin: f64,
}

impl Frame {
    /// A frame of `resolution` metres per cell at `origin`.
    pub fn new(resolution: f64, origin: Origin) -> Result<Self, FrameError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(FrameError::Resolution(resolution));
        }
        if !(origin.x.is_finite() && origin.y.is_finite() && origin.yaw.is_finite()) {
            return Err(FrameError::Origin(origin.x, origin.y, origin.yaw));
        }
        // -0.0 and 0.0 are the same frame; keep one of them so ids and exports agree.
        let origin = Origin {
            x: origin.x + 0.0,
            y: origin.y + 0.0,
            yaw: origin.yaw + 0.0,
        };
        Ok(Self {
            resolution,
            origin,
            cos: origin.yaw.cos(),
            sin: origin.yaw.sin(),
        })
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The pose of the lower-left corner.
    pub fn origin(&self) -> Origin {
        self.origin
    }

    /// The world point of continuous cell coordinates `(x, y)` on a map `height` rows tall.
    pub fn to_world(&self, x: f64, y: f64, height: u32) -> (f64, f64) {
        let local_x = (x + 0.5) * self.resolution;
        let local_y = (f64::from(height) - y - 0.5) * self.resolution;
        (
            self.origin.x + self.cos * local_x - self.sin * local_y,
            self.origin.y + self.sin * local_x + self.cos * local_y,
        )
    }

    /// The world point of a cell's centre.
    pub fn cell_centre(&self, cell: Cell, height: u32) -> (f64, f64) {
        self.to_world(f64::from(cell.x), f64::from(cell.y), height)
    }

    /// The continuous cell coordinates of a world point: the inverse of [`to_world`](Self::to_world).
    pub fn to_cell_coords(&self, world_x: f64, world_y: f64, height: u32) -> (f64, f64) {
        let dx = world_x - self.origin.x;
        let dy = world_y - self.origin.y;
        let local_x = self.cos * dx + self.sin * dy;
        let local_y = -self.sin * dx + self.cos * dy;
        (
            local_x / self.resolution - 0.5,
            f64::from(height) - local_y / self.resolution - 0.5,
        )
    }

    /// The cell a world point falls in, or `None` off a `width` × `height` map. A point on the
    /// line between two cells belongs to the one right of or above it (the one whose lower-left
    /// corner it is nearer), as Nav2's `worldToMap` floors.
    pub fn cell_of(&self, world_x: f64, world_y: f64, width: u32, height: u32) -> Option<Cell> {
        let dx = world_x - self.origin.x;
        let dy = world_y - self.origin.y;
        let column = ((self.cos * dx + self.sin * dy) / self.resolution).floor();
        let ros_row = ((-self.sin * dx + self.cos * dy) / self.resolution).floor();
        let inside = |v: f64, n: u32| v >= 0.0 && v < f64::from(n);
        (inside(column, width) && inside(ros_row, height))
            .then(|| Cell::new(column as u32, height - 1 - ros_row as u32))
    }

    /// The world heading (yaw, radians in (−π, π]) of a direction `(dx, dy)` in cell
    /// coordinates, where `dy` grows downwards: what a `nav_msgs/Path` pose's orientation says.
    pub fn heading(&self, dx: f64, dy: f64) -> f64 {
        let yaw = (-dy).atan2(dx) + self.origin.yaw;
        let wrapped =
            (yaw + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        if wrapped <= -std::f64::consts::PI {
            wrapped + std::f64::consts::TAU
        } else {
            wrapped
        }
    }

    /// A length in cells as metres.
    pub fn metres(&self, cells: f64) -> f64 {
        cells * self.resolution
    }

    /// The frame's bytes for a content id: the same frame always hashes the same.
    pub fn id_bytes(&self) -> [u8; 32] {
        let mut out = [0; 32];
        for (i, v) in [
            self.resolution,
            self.origin.x,
            self.origin.y,
            self.origin.yaw,
        ]
        .into_iter()
        .enumerate()
        {
            out[i * 8..i * 8 + 8].copy_from_slice(&v.to_le_bytes());
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(yaw: f64) -> Frame {
        Frame::new(
            0.1,
            Origin {
                x: 2.0,
                y: 3.0,
                yaw,
            },
        )
        .unwrap()
    }

    #[test]
    fn lower_left_cell_centre_is_half_a_cell_from_the_origin() {
        // Nav2's rule: ROS cell (0, 0) — the bottom row, drawn last — has its centre at
        // origin + (0.5, 0.5) · resolution when yaw = 0.
        let f = frame(0.0);
        let (x, y) = f.cell_centre(Cell::new(0, 9), 10);
        assert!(
            (x - 2.05).abs() < 1e-12 && (y - 3.05).abs() < 1e-12,
            "{x} {y}"
        );
        let (x, y) = f.cell_centre(Cell::new(3, 0), 10);
        assert!(
            (x - 2.35).abs() < 1e-12 && (y - 3.95).abs() < 1e-12,
            "{x} {y}"
        );
    }

    #[test]
    fn world_and_cell_round_trip_with_and_without_yaw() {
        for yaw in [0.0, 1.0, -2.5, std::f64::consts::PI] {
            let f = frame(yaw);
            for cell in [Cell::new(0, 0), Cell::new(9, 9), Cell::new(4, 7)] {
                let (wx, wy) = f.cell_centre(cell, 10);
                assert_eq!(f.cell_of(wx, wy, 10, 10), Some(cell), "yaw {yaw}");
                let (cx, cy) = f.to_cell_coords(wx, wy, 10);
                assert!((cx - f64::from(cell.x)).abs() < 1e-9);
                assert!((cy - f64::from(cell.y)).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn yaw_rotates_about_the_origin() {
        let f = frame(std::f64::consts::FRAC_PI_2);
        // A quarter turn: the map's x axis points along world +y.
        let (x, y) = f.cell_centre(Cell::new(0, 9), 10);
        assert!(
            (x - 1.95).abs() < 1e-12 && (y - 3.05).abs() < 1e-12,
            "{x} {y}"
        );
    }

    #[test]
    fn points_off_the_map_have_no_cell() {
        let f = frame(0.0);
        assert_eq!(f.cell_of(1.99, 3.5, 10, 10), None);
        assert_eq!(f.cell_of(3.0, 3.5, 10, 10), None);
        assert_eq!(f.cell_of(2.5, 4.0, 10, 10), None);
        assert_eq!(f.cell_of(2.0, 3.0, 10, 10), Some(Cell::new(0, 9)));
    }

    #[test]
    fn heading_follows_the_world_axes() {
        let f = frame(0.0);
        assert!((f.heading(1.0, 0.0)).abs() < 1e-12);
        // Up the picture (y decreasing) is world +y.
        assert!((f.heading(0.0, -1.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((f.heading(-1.0, 0.0) - std::f64::consts::PI).abs() < 1e-12);
        assert!((frame(1.0).heading(1.0, 0.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_frames_are_refused() {
        let origin = Origin {
            x: 0.0,
            y: 0.0,
            yaw: 0.0,
        };
        assert!(Frame::new(0.0, origin).is_err());
        assert!(Frame::new(f64::NAN, origin).is_err());
        let bad = Origin {
            x: f64::INFINITY,
            ..origin
        };
        assert!(Frame::new(0.05, bad).is_err());
        let minus_zero = Origin { x: -0.0, ..origin };
        assert_eq!(
            Frame::new(0.05, minus_zero).unwrap().id_bytes(),
            Frame::new(0.05, origin).unwrap().id_bytes()
        );
    }
}
