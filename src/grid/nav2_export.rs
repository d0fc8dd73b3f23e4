//! Writing a map as a Nav2 bundle, the way `nav2_map_saver` writes one, so that re-reading the
//! export gives the same map (and the same id).
//!
//! - `trinary` (map_saver's default): occupied 0, free 254, unknown 205; the YAML says
//!   `negate: 0`, `occupied_thresh: 0.65`, `free_thresh: 0.196` (the values map_saver writes for
//!   trinary maps whatever thresholds it classified with), which read those three levels back
//!   as occupied, free and unknown. Graded values 1..99 are written as free (254), the state the
//!   planner gives them; map_saver, classifying with its default thresholds 0.25 / 0.65, would
//!   write 26..64 as unknown and 65..99 as occupied. A map with graded values therefore comes
//!   back from a trinary export without them, under another id.
//! - `raw`: each pixel is the occupancy value itself (0..100), unknown 255 — as map_saver's raw
//!   mode writes — so graded values survive and the export re-reads exactly.
//!
//! One deliberate difference from map_saver: it rounds `resolution` and the origin's x and y to
//! three decimals and the yaw to seven digits; here every number is written in full (Rust's
//! shortest round-trip form), so the re-read frame — and hence the id — is the same.

use super::{Cell, Frame, MapParts, OCCUPIED};
use image::codecs::png::PngEncoder;
use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
use image::{ExtendedColorType, ImageEncoder};

/// How occupancy values become grey levels in an export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportMode {
    /// Occupied 0, free 254, unknown 205 (graded values as free).
    Trinary,
    /// The value itself, unknown 255: exact for graded values.
    Raw,
}

impl ExportMode {
    /// The YAML's `mode`.
    pub fn name(self) -> &'static str {
        match self {
            ExportMode::Trinary => "trinary",
            ExportMode::Raw => "raw",
        }
    }
}

/// The image file format of an export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageKind {
    /// Binary PGM (`P5`), 8 bits: map_saver's default.
    Pgm,
    /// 8-bit greyscale PNG.
    Png,
}

impl ImageKind {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            ImageKind::Pgm => "pgm",
            ImageKind::Png => "png",
        }
    }

    /// The media type.
    pub fn media_type(self) -> &'static str {
        match self {
            ImageKind::Pgm => "image/x-portable-graymap",
            ImageKind::Png => "image/png",
        }
    }
}

/// Grey level of free, occupied and unknown cells in a trinary export.
const TRINARY_FREE: u8 = 254;
const TRINARY_OCCUPIED: u8 = 0;
const TRINARY_UNKNOWN: u8 = 205;
/// Grey level of unknown cells in a raw export (any value outside 0..100 reads as unknown).
const RAW_UNKNOWN: u8 = 255;

/// The grey levels of the map, row-major from the top-left (the image's top row is the map's).
pub fn export_pixels(map: &MapParts<'_>, mode: ExportMode) -> Vec<u8> {
    let (width, height) = (map.grid.width(), map.grid.height());
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let value = map.occupancy(Cell::new(x, y));
            out.push(match mode {
                ExportMode::Trinary => match value {
                    v if v < 0 => TRINARY_UNKNOWN,
                    OCCUPIED => TRINARY_OCCUPIED,
                    _ => TRINARY_FREE,
                },
                ExportMode::Raw => u8::try_from(value).unwrap_or(RAW_UNKNOWN),
            });
        }
    }
    out
}

/// The map's image file.
pub fn export_image(map: &MapParts<'_>, mode: ExportMode, kind: ImageKind) -> Vec<u8> {
    let (width, height) = (map.grid.width(), map.grid.height());
    let pixels = export_pixels(map, mode);
    let mut out = Vec::with_capacity(pixels.len() + 64);
    let written = match kind {
        ImageKind::Pgm => PnmEncoder::new(&mut out)
            .with_subtype(PnmSubtype::Graymap(SampleEncoding::Binary))
            .write_image(&pixels, width, height, ExtendedColorType::L8),
        ImageKind::Png => {
            PngEncoder::new(&mut out).write_image(&pixels, width, height, ExtendedColorType::L8)
        }
    };
    // Both encoders only fail on a buffer that does not match the size, or on I/O errors,
    // which a Vec never gives.
    if let Err(e) = written {
        unreachable!("encoding a {width} x {height} grey image into memory failed: {e}");
    }
    out
}

/// The map YAML of an export whose image file is `image_name`.
pub fn export_yaml(frame: &Frame, image_name: &str, mode: ExportMode) -> String {
    let origin = frame.origin();
    // map_saver writes these thresholds for trinary maps; raw mode ignores them, but Nav2
    // requires both keys.
    let (occupied, free) = match mode {
        ExportMode::Trinary => (0.65, 0.196),
        ExportMode::Raw => (0.65, 0.25),
    };
    format!(
        "image: {image}\nmode: {mode}\nresolution: {resolution:?}\n\
         origin: [{x:?}, {y:?}, {yaw:?}]\nnegate: 0\noccupied_thresh: {occupied}\n\
         free_thresh: {free}\n",
        image = yaml_string(image_name),
        mode = mode.name(),
        resolution = frame.resolution(),
        x = origin.x,
        y = origin.y,
        yaw = origin.yaw,
    )
}

/// `name` as a YAML scalar: bare when it is a plain file name, else double-quoted (a
/// preloaded map's id is a file stem and may hold anything).
fn yaml_string(name: &str) -> String {
    let plain = !name.is_empty()
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"._-".contains(&b))
        && !name.starts_with(['-', '.']);
    if plain {
        return name.to_string();
    }
    let mut out = String::from("\"");
    for ch in name.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => {
                out.push_str(&format!("\\x{:02x}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{load_nav2, parse_map_yaml, MapData, MapLimits, Origin};

    fn map() -> MapData {
        let frame = Frame::new(
            0.05,
            Origin {
                x: -10.0,
                y: 0.1 + 0.2,
                yaw: 1.0,
            },
        )
        .unwrap();
        MapData::from_occupancy(4, 2, &[0, 100, -1, 42, 1, 99, 0, 100]).with_frame(Some(frame))
    }

    fn reread(map: &MapData, mode: ExportMode, kind: ImageKind) -> MapData {
        let frame = map.frame().unwrap();
        let yaml = parse_map_yaml(&export_yaml(frame, "x", mode)).unwrap();
        let image = export_image(&map.parts(), mode, kind);
        load_nav2(&yaml, &image, &MapLimits::default()).unwrap()
    }

    #[test]
    fn a_raw_export_reads_back_exactly() {
        let map = map();
        for kind in [ImageKind::Pgm, ImageKind::Png] {
            let back = reread(&map, ExportMode::Raw, kind);
            assert_eq!(back, map, "{kind:?}");
            assert_eq!(back.content_id(), map.content_id());
        }
    }

    #[test]
    fn a_trinary_export_keeps_three_states_and_drops_graded_values() {
        let map = map();
        assert_eq!(
            export_pixels(&map.parts(), ExportMode::Trinary),
            [254, 0, 205, 254, 254, 254, 254, 0]
        );
        for kind in [ImageKind::Pgm, ImageKind::Png] {
            let back = reread(&map, ExportMode::Trinary, kind);
            assert_eq!(back.grid(), map.grid());
            assert_eq!(back.unknown(), map.unknown());
            assert_eq!(back.frame(), map.frame(), "every digit of the frame kept");
            assert!(back.graded().is_none());
        }
        let plain = MapData::from_occupancy(2, 1, &[-1, 100]).with_frame(map.frame().copied());
        let back = reread(&plain, ExportMode::Trinary, ImageKind::Pgm);
        assert_eq!(back.content_id(), plain.content_id());
    }

    #[test]
    fn the_yaml_is_what_map_saver_writes_but_exact() {
        let yaml = export_yaml(map().frame().unwrap(), "m.pgm", ExportMode::Trinary);
        assert_eq!(
            yaml,
            "image: m.pgm\nmode: trinary\nresolution: 0.05\n\
             origin: [-10.0, 0.30000000000000004, 1.0]\nnegate: 0\noccupied_thresh: 0.65\n\
             free_thresh: 0.196\n"
        );
        for name in ["a b: c.pgm", "x\"y\\z\n.png", "-dash.pgm"] {
            let yaml = export_yaml(map().frame().unwrap(), name, ExportMode::Raw);
            assert_eq!(parse_map_yaml(&yaml).unwrap().image.as_deref(), Some(name));
        }
    }
}
