//! Nav2 map bundles: a map YAML and its image (PGM, PNG or BMP) read as `nav2_map_server`'s
//! `map_io.cpp` reads them, into a [`MapData`].
//!
//! Nav2 decodes the image with GraphicsMagick (the Q16 build Ubuntu ships) and turns it grey
//! with `type(GrayscaleType)`: Rec. 601 luma in 16-bit quantum, `(306 R + 601 G + 117 B) >> 10`
//! (an integer weighting, not an average of the channels), read back as 8-bit by dividing by 257.
//! A grey image keeps its levels exactly. The level v (0..255) then becomes an occupancy value:
//!
//! - `trinary` / `scale`: p = v / 255 in `f32`, as Nav2's Eigen code computes it, and
//!   p = 1 − p unless `negate`; p ≥ `occupied_thresh` → 100, p ≤ `free_thresh` → 0, else −1
//!   (trinary) or round((p − free) / (occupied − free) · 100) (scale). A pixel whose alpha is
//!   below 255 is −1.
//! - `raw`: v itself, −1 when outside 0..100; alpha is not looked at.
//!
//! The image's top row is the map's top row, which is also cell row 0 here (Nav2 flips it to put
//! ROS's lower-left cell first; cells here count from the top-left, so no flip is needed).
//!
//! Where this can differ from GraphicsMagick: PNM files with a `maxval` other than 255 or 65535
//! are rescaled by the `image` crate (rounded `f32`), GraphicsMagick rounds in `f64`; a level may
//! differ by one where the two roundings part.

use super::nav2_yaml::{MapYaml, Nav2Mode};
use super::{MapData, MapError, MapLimits};
use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader};
use std::io::Cursor;

/// Reads a bundle: `yaml` parsed by [`parse_map_yaml`](super::parse_map_yaml), `image` the
/// image file's bytes. The size is checked against `limits` from the image header, before any
/// pixel is decoded.
pub fn load_nav2(yaml: &MapYaml, image: &[u8], limits: &MapLimits) -> Result<MapData, MapError> {
    let pixels = decode(image, limits)?;
    let lut = occupancy_table(yaml);
    let honour_alpha = pixels.alpha.is_some() && yaml.mode != Nav2Mode::Raw;
    let values: Vec<i8> = match (&pixels.alpha, honour_alpha) {
        (Some(alpha), true) => pixels
            .grey
            .iter()
            .zip(alpha)
            .map(|(&v, &a)| if a < 255 { -1 } else { lut[v as usize] })
            .collect(),
        _ => pixels.grey.iter().map(|&v| lut[v as usize]).collect(),
    };
    Ok(MapData::from_occupancy(pixels.width, pixels.height, &values).with_frame(Some(yaml.frame)))
}

/// The occupancy value of each grey level under the YAML's mode, negation and thresholds,
/// computed with Nav2's arithmetic (`f32`, `std::round`).
fn occupancy_table(yaml: &MapYaml) -> [i8; 256] {
    let mut table = [0i8; 256];
    // Eigen compares the float array with the double thresholds converted to float.
    let occupied = yaml.occupied_thresh as f32;
    let free = yaml.free_thresh as f32;
    for (v, value) in table.iter_mut().enumerate() {
        *value = match yaml.mode {
            Nav2Mode::Raw => {
                if v <= 100 {
                    v as i8
                } else {
                    -1
                }
            }
            Nav2Mode::Trinary | Nav2Mode::Scale => {
                let mut p = v as f32 / 255.0;
                if !yaml.negate {
                    p = 1.0 - p;
                }
                if p >= occupied {
                    100
                } else if p <= free {
                    0
                } else if yaml.mode == Nav2Mode::Scale {
                    (((p - free) / (occupied - free)) * 100.0).round() as i8
                } else {
                    -1
                }
            }
        };
    }
    table
}

/// An image as Nav2 sees it: 8-bit grey levels and, when the image has an alpha channel,
/// 8-bit alpha, row-major from the top-left.
struct Pixels {
    width: u32,
    height: u32,
    grey: Vec<u8>,
    alpha: Option<Vec<u8>>,
}

/// The formats Nav2 maps come in; the decoder is built with these codecs only.
const FORMATS: [ImageFormat; 3] = [ImageFormat::Png, ImageFormat::Pnm, ImageFormat::Bmp];

fn decode(bytes: &[u8], limits: &MapLimits) -> Result<Pixels, MapError> {
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| MapError::invalid(format!("the image cannot be read: {e}")))?;
    if !reader.format().is_some_and(|f| FORMATS.contains(&f)) {
        let head: Vec<String> = bytes.iter().take(4).map(|b| format!("0x{b:02x}")).collect();
        return Err(MapError::invalid(format!(
            "the image is not a PGM, PNG or BMP file (it starts with bytes [{}])",
            head.join(", ")
        )));
    }
    let mut reader = reader;
    // Room for the largest pixel type (RGBA, 16 bits a channel) of an image within the limit;
    // the header check below refuses larger ones before anything is allocated.
    let mut decode_limits = image::Limits::default();
    decode_limits.max_alloc = Some(limits.max_cells.saturating_mul(8).saturating_add(1 << 20));
    reader.limits(decode_limits);
    let decoder = reader.into_decoder().map_err(undecodable)?;
    let (width, height) = decoder.dimensions();
    if width == 0 || height == 0 {
        return Err(MapError::invalid(format!(
            "the image is empty ({width} x {height} pixels)"
        )));
    }
    limits.check(u64::from(width), u64::from(height))?;
    let image = DynamicImage::from_decoder(decoder).map_err(undecodable)?;
    Ok(to_grey(image))
}

fn undecodable(e: image::ImageError) -> MapError {
    MapError::invalid(format!(
        "the image does not decode: {}",
        super::shorten_to(&e.to_string(), 300)
    ))
}

/// GraphicsMagick's Q16 grey level of a 16-bit RGB pixel, as 8 bits.
#[inline]
fn luma16(r: u16, g: u16, b: u16) -> u8 {
    let q = (306 * u32::from(r) + 601 * u32::from(g) + 117 * u32::from(b)) >> 10;
    (q / 257) as u8
}

/// An 8-bit channel in GraphicsMagick's 16-bit quantum.
#[inline]
fn q16(v: u8) -> u16 {
    u16::from(v) * 257
}

fn to_grey(image: DynamicImage) -> Pixels {
    let (width, height) = (image.width(), image.height());
    let (grey, alpha) = match image {
        DynamicImage::ImageLuma8(buf) => (buf.into_raw(), None),
        DynamicImage::ImageLumaA8(buf) => {
            let raw = buf.into_raw();
            (
                raw.chunks_exact(2).map(|p| p[0]).collect(),
                Some(raw.chunks_exact(2).map(|p| p[1]).collect()),
            )
        }
        DynamicImage::ImageRgb8(buf) => (
            buf.into_raw()
                .chunks_exact(3)
                .map(|p| luma16(q16(p[0]), q16(p[1]), q16(p[2])))
                .collect(),
            None,
        ),
        DynamicImage::ImageRgba8(buf) => {
            let raw = buf.into_raw();
            (
                raw.chunks_exact(4)
                    .map(|p| luma16(q16(p[0]), q16(p[1]), q16(p[2])))
                    .collect(),
                Some(raw.chunks_exact(4).map(|p| p[3]).collect()),
            )
        }
        DynamicImage::ImageLuma16(buf) => (
            buf.into_raw().iter().map(|&v| (v / 257) as u8).collect(),
            None,
        ),
        DynamicImage::ImageLumaA16(buf) => {
            let raw = buf.into_raw();
            (
                raw.chunks_exact(2).map(|p| (p[0] / 257) as u8).collect(),
                Some(raw.chunks_exact(2).map(|p| (p[1] / 257) as u8).collect()),
            )
        }
        // RGB(A) at 16 bits, and whatever else a decoder may produce, through 16-bit RGBA.
        other => {
            let has_alpha = other.color().has_alpha();
            let raw = other.into_rgba16().into_raw();
            let grey = raw
                .chunks_exact(4)
                .map(|p| luma16(p[0], p[1], p[2]))
                .collect();
            let alpha =
                has_alpha.then(|| raw.chunks_exact(4).map(|p| (p[3] / 257) as u8).collect());
            (grey, alpha)
        }
    };
    Pixels {
        width,
        height,
        grey,
        alpha,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{parse_map_yaml, Cell};

    fn yaml(mode: &str, negate: u8) -> MapYaml {
        parse_map_yaml(&format!(
            "resolution: 0.05\norigin: [0, 0, 0]\nnegate: {negate}\noccupied_thresh: 0.65\n\
             free_thresh: 0.25\nmode: {mode}\n"
        ))
        .unwrap()
    }

    #[test]
    fn the_table_follows_nav2s_rules() {
        let trinary = occupancy_table(&yaml("trinary", 0));
        // p = 1 − 205/255 = 0.196 ≤ 0.25: free here (unknown under Nav2's usual 0.196, as the
        // loader tests show); p = 1 − 150/255 = 0.41 lies between the thresholds.
        assert_eq!(
            (trinary[0], trinary[254], trinary[205], trinary[150]),
            (100, 0, 0, -1)
        );
        // p = 1 − 89/255 = 0.651 ≥ 0.65; p = 1 − 90/255 = 0.647.
        assert_eq!((trinary[89], trinary[90]), (100, -1));
        let negated = occupancy_table(&yaml("trinary", 1));
        assert_eq!((negated[0], negated[255]), (0, 100));
        let scale = occupancy_table(&yaml("scale", 0));
        // p = 1 − 128/255 = 0.498: (0.498 − 0.25) / 0.4 · 100 = 62.1 → 62.
        assert_eq!(scale[128], 62);
        let raw = occupancy_table(&yaml("raw", 0));
        assert_eq!(
            (raw[0], raw[42], raw[100], raw[101], raw[255]),
            (0, 42, 100, -1, -1)
        );
    }

    #[test]
    fn colour_turns_grey_by_graphicsmagicks_luma() {
        assert_eq!(luma16(q16(255), q16(255), q16(255)), 255);
        assert_eq!(luma16(q16(0), q16(0), q16(0)), 0);
        for v in 0..=255 {
            assert_eq!(luma16(q16(v), q16(v), q16(v)), v, "grey stays grey");
        }
        // Pure red: 306 / 1024 of full scale, not a third.
        assert_eq!(luma16(q16(255), 0, 0), 76);
        assert_eq!(luma16(0, q16(255), 0), 149);
    }

    #[test]
    fn alpha_below_255_is_unknown_except_in_raw_mode() {
        let mut png = Vec::new();
        let image = image::RgbaImage::from_raw(2, 1, vec![0, 0, 0, 255, 0, 0, 0, 254]).unwrap();
        image
            .write_to(&mut Cursor::new(&mut png), ImageFormat::Png)
            .unwrap();
        let limits = MapLimits::default();
        let map = load_nav2(&yaml("trinary", 0), &png, &limits).unwrap();
        assert_eq!(map.counts().occupied, 1);
        assert!(map.unknown().unwrap().contains(Cell::new(1, 0)));
        let raw = load_nav2(&yaml("raw", 0), &png, &limits).unwrap();
        assert_eq!(
            raw.counts().free,
            2,
            "grey 0 is free in raw mode, alpha aside"
        );
    }

    #[test]
    fn size_is_decided_from_the_header() {
        // A PGM header promising 100 x 100 pixels with none behind it.
        let pgm = b"P5\n100 100\n255\n";
        let small = MapLimits { max_cells: 1000 };
        assert!(matches!(
            load_nav2(&yaml("trinary", 0), pgm, &small),
            Err(MapError::TooLarge { cells: 10_000, .. })
        ));
        let error = load_nav2(&yaml("trinary", 0), pgm, &MapLimits::default()).unwrap_err();
        assert!(
            error.to_string().starts_with("the image does not decode"),
            "{error}"
        );
        let error = load_nav2(&yaml("trinary", 0), b"GIF89a....", &small).unwrap_err();
        assert_eq!(
            error.to_string(),
            "the image is not a PGM, PNG or BMP file (it starts with bytes [0x47, 0x49, 0x46, 0x38])"
        );
        let error = load_nav2(&yaml("trinary", 0), b"P5\n0 0\n255\n", &small).unwrap_err();
        assert!(error.to_string().contains("empty"), "{error}");
    }
}
