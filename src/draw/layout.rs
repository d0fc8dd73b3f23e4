//! How big everything is: the scale from map cells to pixels, and the pixel sizes of the
//! margins, text, legend swatches and endpoint discs that stay the same on every map.

/// Cell size for ordinary maps, in pixels.
const CELL_PX: f64 = 10.0;
/// Narrowest picture, in pixels: small maps get bigger cells (up to [`MAX_CELL_PX`]) so the
/// title and legend fit.
pub(super) const MIN_WIDTH_PX: f64 = 400.0;
/// Largest cell when small maps are scaled up, in pixels.
const MAX_CELL_PX: f64 = 40.0;
/// Largest map side, in pixels; larger maps get smaller cells.
const MAX_SIDE_PX: f64 = 1600.0;
/// Margin around the map, title and legend, in pixels.
pub(super) const MARGIN_PX: f64 = 8.0;
/// Title font size and the height of its row, in pixels.
pub(super) const TITLE_FONT_PX: f64 = 14.0;
pub(super) const TITLE_ROW_PX: f64 = 22.0;
/// Smallest font a long title is shrunk to before it is squeezed with `textLength`.
pub(super) const MIN_TITLE_FONT_PX: f64 = 8.0;
/// Legend font size, the height of one legend row and the width of a swatch, in pixels.
pub(super) const LEGEND_FONT_PX: f64 = 12.0;
pub(super) const LEGEND_ROW_PX: f64 = 18.0;
pub(super) const SWATCH_PX: f64 = 20.0;
/// Average glyph width of the sans-serif font, in ems, to estimate text widths.
const GLYPH_EM: f64 = 0.6;
/// Smallest start and goal disc diameter, in pixels.
pub(super) const ENDPOINT_PX: f64 = 12.0;
/// Most the title and legend are enlarged on wide pictures.
const MAX_BAND_SCALE: f64 = 4.0;

/// How map cells map to pixels.
pub(super) struct Scale {
    /// Pixels per cell.
    pub(super) cell_px: f64,
    /// One pixel in cell units: widths and sizes are given in pixels and multiplied by this.
    pub(super) px: f64,
    /// Cells per drawn cell along each axis: 1 unless cells are smaller than a pixel.
    pub(super) block: u32,
    /// Width of the whole picture in pixels: the map's and its margins, or [`MIN_WIDTH_PX`] if
    /// that is more.
    pub(super) width_px: f64,
    /// Pixels per band pixel: the title and legend are laid out as on the narrowest picture and
    /// drawn this many times larger, so that they keep their share of a wide picture (a
    /// 1600-pixel map shown in a 400-pixel window still has a readable caption). From 1 to
    /// [`MAX_BAND_SCALE`].
    pub(super) band_scale: f64,
}

impl Scale {
    pub(super) fn new(w: u32, h: u32) -> Self {
        let side = w.max(h).max(1) as f64;
        let up = (MIN_WIDTH_PX / w.max(1) as f64)
            .ceil()
            .clamp(CELL_PX, MAX_CELL_PX);
        let cell_px = up.min(MAX_SIDE_PX / side);
        let width_px = (w as f64 * cell_px + 2.0 * MARGIN_PX).max(MIN_WIDTH_PX);
        Scale {
            cell_px,
            px: 1.0 / cell_px,
            block: (1.0 / cell_px).ceil() as u32,
            width_px,
            band_scale: (width_px / MIN_WIDTH_PX).clamp(1.0, MAX_BAND_SCALE),
        }
    }
}

/// Estimated width of `text` in pixels at `font` pixels.
pub(super) fn text_px(text: &str, font: f64) -> f64 {
    text.chars().count() as f64 * font * GLYPH_EM
}

/// Where to centre a disc of radius `r` drawn on a cell whose centre is at `centre`, on an axis
/// `side` cells long: on the centre, but moved inward where the disc would cross the frame (a
/// corner cell of a big map), and in the middle when the disc is wider than the map.
pub(super) fn disc_centre_inside(centre: f64, r: f64, side: u32) -> f64 {
    if 2.0 * r >= side as f64 {
        side as f64 / 2.0
    } else {
        centre.clamp(r, side as f64 - r)
    }
}
