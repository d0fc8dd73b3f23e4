//! Which format a map was uploaded in: reported back, and kept with a durable map.

/// The format of the upload that created a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapFormat {
    /// Moving AI `.map` text.
    MovingAi,
    /// The JSON `rows` or `cells` form.
    Json,
    /// A Nav2 map bundle: YAML and image (multipart, JSON with base64, or a `--maps-dir` file).
    Nav2,
    /// A `nav_msgs/OccupancyGrid` as JSON.
    OccupancyGrid,
}

impl MapFormat {
    /// Every format, in the order the API documents them.
    pub const ALL: [MapFormat; 4] = [
        MapFormat::MovingAi,
        MapFormat::Json,
        MapFormat::Nav2,
        MapFormat::OccupancyGrid,
    ];

    /// The name on the wire: `movingai`, `json`, `nav2`, `occupancy_grid`.
    pub fn name(self) -> &'static str {
        match self {
            MapFormat::MovingAi => "movingai",
            MapFormat::Json => "json",
            MapFormat::Nav2 => "nav2",
            MapFormat::OccupancyGrid => "occupancy_grid",
        }
    }

    /// The format of a wire name.
    pub fn from_name(name: &str) -> Option<MapFormat> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for format in MapFormat::ALL {
            assert_eq!(MapFormat::from_name(format.name()), Some(format));
        }
        assert_eq!(MapFormat::from_name("png"), None);
    }
}
