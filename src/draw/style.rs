//! What is drawn how: the colours, the cell-size thresholds for detail, and [`Style`], the
//! decisions taken once per picture (markers or shaded runs, grid lines, halo, line widths),
//! with the paints and marker shapes shared by the map and its legend.

use super::format::num;
use super::layout::{Scale, ENDPOINT_PX};
use super::Picture;
use crate::grid::Cell;

/// Cells at least this many pixels wide get grid lines and dots on the raw path's vertices.
const DETAIL_FROM_PX: f64 = 6.0;
/// Cells at least this many pixels wide get one marker per expanded cell; smaller ones are
/// shaded as merged runs per row, like the obstacles, and the lines get a white halo.
const MARKERS_FROM_PX: f64 = 5.0;
/// More distinct expanded cells than this are shaded as runs whatever the cell size, so the
/// file stays small.
const MAX_MARKERS: usize = 20_000;

/// The palette the module documentation describes.
pub(super) const BLOCKED: &str = "#333";
pub(super) const GRID_LINE: &str = "#d4d4d4";
pub(super) const FRAME: &str = "#888";
const OUTLINE: &str = "#111";
pub(super) const TEXT: &str = "#222";
pub(super) const START: &str = "#1a9641";
pub(super) const GOAL: &str = "#2166ac";
pub(super) const FORWARD: &str = "#a6d96a";
pub(super) const BACKWARD: &str = "#92c5de";
pub(super) const PATH: &str = "#d7191c";
const SMOOTHED: &str = "#006d2c";
/// Opacity of expanded-cell markers, and of the shaded runs that replace them on big maps.
const MARKER_OPACITY: f64 = 0.9;
const RUN_OPACITY: f64 = 0.7;
/// Opacity of the smoothed curve's band.
const SMOOTHED_OPACITY: f64 = 0.75;
/// Dash and gap of the raw path over a smoothed curve, in pixels.
const DASH_PX: f64 = 6.0;
const GAP_PX: f64 = 4.0;

/// What is drawn how, decided once from the scale and the picture.
pub(super) struct Style {
    pub(super) px: f64,
    /// Forward- and backward-expanded cells on the map, in input order; without repeats
    /// unless the map is big.
    pub(super) forward: Vec<Cell>,
    pub(super) backward: Vec<Cell>,
    /// One marker per expanded cell (else shaded runs).
    pub(super) markers: bool,
    pub(super) grid_lines: bool,
    pub(super) vertex_dots: bool,
    /// A white halo under the path and curve, on maps too dense for them to stand out.
    pub(super) halo: bool,
    /// Line widths, in cell units.
    pub(super) path_w: f64,
    pub(super) curve_w: f64,
    /// Start and goal disc radius, in cell units.
    pub(super) endpoint_r: f64,
    /// The raw path is dashed: a smoothed curve is drawn under it.
    pub(super) dashed: bool,
}

impl Style {
    pub(super) fn new(picture: &Picture, scale: &Scale) -> Self {
        let grid = picture.grid;
        let px = scale.px;
        let big = scale.cell_px < MARKERS_FROM_PX;
        // Repeats matter only to markers, which big maps (and their big bitmaps) never get:
        // shaded runs mark each block once anyway.
        let mut seen = vec![
            false;
            if big {
                0
            } else {
                grid.width() as usize * grid.height() as usize
            }
        ];
        let mut distinct = |cells: &[Cell]| -> Vec<Cell> {
            seen.fill(false);
            cells
                .iter()
                .copied()
                .filter(|&c| {
                    grid.contains(c)
                        && (big || {
                            let i = c.y as usize * grid.width() as usize + c.x as usize;
                            !std::mem::replace(&mut seen[i], true)
                        })
                })
                .collect()
        };
        let forward = distinct(picture.expanded_forward);
        let backward = distinct(picture.expanded_backward);
        let markers =
            scale.cell_px >= MARKERS_FROM_PX && forward.len() + backward.len() <= MAX_MARKERS;
        let path_px = if big { 3.0 } else { 2.0 };
        Style {
            px,
            forward,
            backward,
            markers,
            grid_lines: scale.cell_px >= DETAIL_FROM_PX,
            vertex_dots: scale.cell_px >= DETAIL_FROM_PX,
            halo: big,
            path_w: path_px * px,
            curve_w: (2.0 * path_px + 1.0) * px,
            endpoint_r: (ENDPOINT_PX * px).max(1.0) / 2.0,
            dashed: picture.smoothed.is_some_and(|c| !c.is_empty()),
        }
    }

    /// Paint of one side's per-cell markers.
    fn marker_paint(colour: &str) -> String {
        format!(r#"fill="{colour}" fill-opacity="{MARKER_OPACITY}""#)
    }

    /// Paint of one side's shaded runs.
    pub(super) fn run_paint(colour: &str) -> String {
        format!(r#"fill="{colour}" fill-opacity="{RUN_OPACITY}""#)
    }

    pub(super) fn path_paint(&self) -> String {
        let mut paint = format!(r#"stroke="{PATH}" stroke-width="{}""#, num(self.path_w));
        paint.push_str(&self.path_dashes());
        if self.vertex_dots {
            paint.push_str(
                r#" marker-start="url(#vertex)" marker-mid="url(#vertex)" marker-end="url(#vertex)""#,
            );
        }
        paint
    }

    /// The raw path's ` stroke-dasharray` when a smoothed curve is drawn under it (else
    /// nothing): a solid red line over the green band blends with it into one brown line;
    /// dashes leave the curve visible between them.
    pub(super) fn path_dashes(&self) -> String {
        if !self.dashed {
            return String::new();
        }
        format!(
            r#" stroke-dasharray="{} {}""#,
            num(DASH_PX * self.px),
            num(GAP_PX * self.px)
        )
    }

    pub(super) fn curve_paint(&self) -> String {
        format!(
            r#"stroke="{SMOOTHED}" stroke-opacity="{SMOOTHED_OPACITY}" stroke-width="{}""#,
            num(self.curve_w)
        )
    }

    /// This style with its sizes (one pixel, line widths, the endpoint disc) measured in units
    /// of `px` cell units a pixel instead: for the legend, drawn in band pixels.
    pub(super) fn scaled_to(&self, px: f64) -> Style {
        let k = px / self.px;
        Style {
            px,
            forward: Vec::new(),
            backward: Vec::new(),
            path_w: self.path_w * k,
            curve_w: self.curve_w * k,
            endpoint_r: self.endpoint_r * k,
            ..*self
        }
    }

    /// Halo width for a line `width` wide.
    pub(super) fn halo_w(&self, width: f64) -> f64 {
        width + 3.0 * self.px
    }
}

/// Start and goal paint: `colour` with a dark outline.
pub(super) fn endpoint_paint(colour: &str, px: f64) -> String {
    format!(
        r#"fill="{colour}" stroke="{OUTLINE}" stroke-width="{}""#,
        num(1.5 * px)
    )
}

/// A dot 0.6 units across around the origin, in `colour`: the forward marker, in a
/// 2-unit box.
pub(super) fn forward_shape(colour: &str) -> String {
    format!(r#"<circle r="0.6" {}/>"#, Style::marker_paint(colour))
}

/// An upward triangle, 0.8 units from centre to corner, in `colour`: the backward marker, in
/// a 2-unit box.
pub(super) fn backward_shape(colour: &str) -> String {
    format!(
        r#"<path d="M0 -0.8L0.693 0.4H-0.693z" {}/>"#,
        Style::marker_paint(colour)
    )
}
