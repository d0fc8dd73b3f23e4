//! A `nav_msgs/OccupancyGrid`'s data read as Nav2's static costmap layer reads a map: −1
//! unknown, at or above the lethal threshold occupied, the rest free, the values 1..99 kept as
//! graded values.

use super::{MapData, MapError, MapLimits, FREE, OCCUPIED, UNKNOWN};

/// Nav2's default `lethal_cost_threshold` of the static layer: only 100 is an obstacle.
pub const DEFAULT_LETHAL_THRESHOLD: i64 = 100;

/// The map of an `OccupancyGrid`'s `data`: `width × height` values row-major from the
/// **lower-left** cell (ROS's order), flipped here so that cell row 0 is the top row.
///
/// - `lethal_threshold`: 1..=100; values at or above it are occupied.
///
/// Errors (`invalid_map` unless too large): a size over `limits` (decided before `data` is
/// read), `data` of another length, a value outside −1..100 (naming its index and the cell),
/// a threshold outside 1..100.
pub fn from_ros_grid(
    width: u64,
    height: u64,
    data: &[i64],
    lethal_threshold: i64,
    limits: &MapLimits,
) -> Result<MapData, MapError> {
    if !(1..=100).contains(&lethal_threshold) {
        return Err(MapError::invalid(format!(
            "`lethal_threshold` must be from 1 to 100, got {lethal_threshold}"
        )));
    }
    if width == 0 || height == 0 {
        return Err(MapError::invalid(format!(
            "`info.width` and `info.height` must be above 0, got {width} x {height}"
        )));
    }
    let (w, h) = limits.check(width, height)?;
    let cells = w as usize * h as usize;
    if data.len() != cells {
        return Err(MapError::invalid(format!(
            "`data` has {} values; `info.width` × `info.height` is {width} × {height} = {cells}",
            data.len()
        )));
    }
    let mut values = vec![FREE; cells];
    for (i, &v) in data.iter().enumerate() {
        let (column, ros_row) = ((i % w as usize) as u32, (i / w as usize) as u32);
        let row = h - 1 - ros_row;
        let value = match v {
            -1 => UNKNOWN,
            v if (0..=100).contains(&v) && v >= lethal_threshold => OCCUPIED,
            v if (0..=100).contains(&v) => v as i8,
            other => {
                return Err(MapError::Invalid {
                    row: Some(row),
                    column: Some(column),
                    reason: format!(
                        "`data[{i}]` is {other}; occupancy values are -1 (unknown) or 0..100"
                    ),
                })
            }
        };
        values[row as usize * w as usize + column as usize] = value;
    }
    Ok(MapData::from_occupancy(w, h, &values))
}

/// The yaw of a quaternion `(x, y, z, w)`: the rotation about z, as `tf2::getYaw` reads it,
/// scale-invariant so that an unnormalised quaternion gives the same angle.
pub fn quaternion_yaw(x: f64, y: f64, z: f64, w: f64) -> f64 {
    (2.0 * (w * z + x * y)).atan2(w * w + x * x - y * y - z * z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;

    #[test]
    fn data_is_flipped_and_read_as_nav2s_static_layer_reads_it() {
        // ROS order: the bottom row first.
        let data = [0, 100, -1, 42, 99, 65];
        let map = from_ros_grid(3, 2, &data, 100, &MapLimits::default()).unwrap();
        let value = |x, y| map.parts().occupancy(Cell::new(x, y));
        assert_eq!([value(0, 1), value(1, 1), value(2, 1)], [0, 100, -1]);
        assert_eq!([value(0, 0), value(1, 0), value(2, 0)], [42, 99, 65]);
        let strict = from_ros_grid(3, 2, &data, 65, &MapLimits::default()).unwrap();
        assert_eq!(strict.counts().occupied, 3);
        assert_eq!(strict.counts().graded, 1);
    }

    #[test]
    fn bad_data_names_what_is_wrong() {
        let limits = MapLimits { max_cells: 100 };
        let error = from_ros_grid(2, 2, &[0, 0, 0], 100, &limits).unwrap_err();
        assert!(
            error.to_string().starts_with("`data` has 3 values"),
            "{error}"
        );
        let error = from_ros_grid(2, 2, &[0, 0, 0, 101], 100, &limits).unwrap_err();
        assert_eq!(
            error,
            MapError::Invalid {
                row: Some(0),
                column: Some(1),
                reason: "`data[3]` is 101; occupancy values are -1 (unknown) or 0..100".into()
            }
        );
        assert!(from_ros_grid(2, 2, &[-2, 0, 0, 0], 100, &limits).is_err());
        assert!(matches!(
            from_ros_grid(20, 20, &[], 100, &limits),
            Err(MapError::TooLarge { .. })
        ));
        assert!(from_ros_grid(2, 2, &[0; 4], 0, &limits).is_err());
        assert!(from_ros_grid(0, 2, &[], 100, &limits).is_err());
    }

    #[test]
    fn yaw_comes_back_from_the_quaternion_ros_writes() {
        for yaw in [0.0f64, 1.0, -2.5, 0.5, std::f64::consts::FRAC_PI_2] {
            let (z, w) = ((yaw / 2.0).sin(), (yaw / 2.0).cos());
            let back = quaternion_yaw(0.0, 0.0, z, w);
            assert!((back - yaw).abs() < 1e-15, "{yaw} -> {back}");
            assert_eq!(quaternion_yaw(0.0, 0.0, 2.0 * z, 2.0 * w), back);
        }
        assert_eq!(quaternion_yaw(0.0, 0.0, 0.0, 1.0), 0.0);
    }
}
