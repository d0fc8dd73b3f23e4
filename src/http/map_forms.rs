//! The robot-map forms of a `POST /maps` body on the wire: a Nav2 bundle (JSON with base64, or
//! multipart) and a `nav_msgs/OccupancyGrid` as ROS tools print it.

use crate::grid::{
    from_ros_grid, load_nav2, parse_map_yaml, quaternion_yaw, shorten, Frame, FrameError, MapData,
    MapError, MapLimits, Origin, DEFAULT_LETHAL_THRESHOLD,
};
use base64::engine::{general_purpose::GeneralPurpose, DecodePaddingMode, GeneralPurposeConfig};
use base64::Engine;
use serde::Deserialize;
use utoipa::ToSchema;

/// The JSON forms of a `POST /maps` body, told apart by their keys: `rows`/`cells` (a grid),
/// `yaml`/`image_base64` (a Nav2 bundle) or `info`/`data` (an `OccupancyGrid`). Keys of two
/// forms in one body are refused (400 `invalid_request`).
#[derive(Debug, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum MapUploadJson {
    /// A grid of rows or 0/1 cells, with an optional frame.
    Grid(super::types::MapJson),
    /// A Nav2 bundle.
    Bundle(BundleJson),
    /// A `nav_msgs/OccupancyGrid`.
    OccupancyGrid(OccupancyGridJson),
}

/// A Nav2 map bundle as JSON, for scripts: the YAML text and the image file in base64.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"yaml": "image: testmap.pgm\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    "image_base64": "UDUKMyAxCjI1NQr+AM0=", "name": "lab"}))]
pub struct BundleJson {
    /// The map YAML, as Nav2's map_server reads it (`resolution`, `origin`, `negate`,
    /// `occupied_thresh`, `free_thresh`, optional `mode`); its `image` key is only informative.
    pub yaml: String,
    /// The image file (PGM, PNG or BMP) in standard base64; padding optional, line breaks
    /// ignored.
    pub image_base64: String,
    /// Optional human-readable name, reported back in the metadata.
    pub name: Option<String>,
}

/// The parts of a multipart Nav2 bundle upload (`multipart/form-data`).
#[derive(Debug, ToSchema)]
pub struct BundleParts {
    /// The map YAML text.
    pub yaml: String,
    /// The image file: PGM, PNG or BMP.
    #[schema(value_type = String, format = Binary)]
    pub image: Vec<u8>,
    /// Optional name.
    pub name: Option<String>,
}

/// base64 as scripts write it: the standard alphabet, with or without padding.
const BASE64: GeneralPurpose = GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
);

impl BundleJson {
    /// Decodes and loads the bundle; returns it with its name.
    pub fn into_map(self, limits: &MapLimits) -> Result<(MapData, Option<String>), MapError> {
        let yaml = parse_map_yaml(&self.yaml)?;
        let mut text = self.image_base64;
        // `base64` wraps its output at 76 columns unless told `-w0`.
        text.retain(|c| !c.is_ascii_whitespace());
        let image = BASE64.decode(&text).map_err(|e| {
            MapError::invalid(format!(
                "`image_base64` is not base64 (line breaks and spaces ignored): {}",
                shorten(&e.to_string())
            ))
        })?;
        Ok((load_nav2(&yaml, &image, limits)?, self.name))
    }
}

/// A `nav_msgs/OccupancyGrid` as JSON (rosbridge, `ros2 topic echo --json`, a script): `info`
/// and `data` row-major from the **lower-left** cell. Read as Nav2's static costmap layer reads
/// a map: −1 unknown, at or above `lethal_threshold` occupied, the rest free (1..99 kept as
/// graded values).
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"header": {"frame_id": "map"}, "info": {"width": 3, "height": 2,
    "resolution": 0.05, "origin": {"position": {"x": -1.0, "y": 2.0, "z": 0.0},
    "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}},
    "data": [0, 0, 100, -1, 0, 42], "name": "from ROS"}))]
pub struct OccupancyGridJson {
    /// The message header; ignored (the map frame is the one every plan speaks).
    #[schema(value_type = Option<Object>)]
    pub header: Option<serde_json::Value>,
    /// Size, resolution and origin.
    pub info: MapMetaData,
    /// `width × height` occupancy values, row-major, the lower-left cell first: −1 unknown,
    /// 0..100 occupancy.
    pub data: Vec<i64>,
    /// Values at or above it are occupied (1..100; default 100, Nav2's static layer default).
    #[schema(example = 100)]
    pub lethal_threshold: Option<i64>,
    /// Optional human-readable name, reported back in the metadata.
    pub name: Option<String>,
}

/// `nav_msgs/MapMetaData`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MapMetaData {
    /// When the map was loaded; ignored.
    #[schema(value_type = Option<Object>)]
    pub map_load_time: Option<serde_json::Value>,
    /// Metres per cell (a `float32` in ROS).
    pub resolution: f64,
    /// Number of columns.
    pub width: u64,
    /// Number of rows.
    pub height: u64,
    /// The pose of the lower-left corner of cell (0, 0) in the map frame.
    pub origin: Pose,
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = RosPose)]
pub struct Pose {
    /// Position in metres (z ignored).
    pub position: Position,
    /// Orientation; only the rotation about z (the yaw) is used.
    pub orientation: Quaternion,
}

/// `geometry_msgs/Point`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Position {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres; ignored.
    #[serde(default)]
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Quaternion {
    /// x.
    #[serde(default)]
    pub x: f64,
    /// y.
    #[serde(default)]
    pub y: f64,
    /// z.
    #[serde(default)]
    pub z: f64,
    /// w.
    #[serde(default)]
    pub w: f64,
}

impl OccupancyGridJson {
    /// The map and its name.
    pub fn into_map(self, limits: &MapLimits) -> Result<(MapData, Option<String>), MapError> {
        let info = &self.info;
        let q = &info.origin.orientation;
        let yaw = quaternion_yaw(q.x, q.y, q.z, q.w);
        let origin = Origin {
            x: info.origin.position.x,
            y: info.origin.position.y,
            yaw,
        };
        let frame = Frame::new(info.resolution, origin).map_err(|e| match e {
            FrameError::Resolution(r) => MapError::invalid(format!(
                "`info.resolution` must be a finite number of metres per cell above 0, got {r}"
            )),
            FrameError::Origin(..) => MapError::invalid(format!("`info.origin`: {e}")),
        })?;
        let threshold = self.lethal_threshold.unwrap_or(DEFAULT_LETHAL_THRESHOLD);
        let map = from_ros_grid(info.width, info.height, &self.data, threshold, limits)?;
        Ok((map.with_frame(Some(frame)), self.name))
    }
}
