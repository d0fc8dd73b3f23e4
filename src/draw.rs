//! SVG pictures of a plan in the style of the paper's figures (Fig. 11 and 14): the map, the
//! cells each search side expanded, start and goal, the raw path and the smoothed curve, with
//! a title and a legend above the map.
//!
//! Colours: free cells white, blocked cells dark grey (`#333`). Start and goal are saturated
//! green (`#1a9641`) and blue (`#2166ac`) discs with a dark outline; cells the forward search
//! expanded are light green (`#a6d96a`) dots, cells the backward search expanded light blue
//! (`#92c5de`) triangles, both slightly translucent. As in the paper the raw path is red
//! (`#d7191c`) and the smoothed curve green — a dark green (`#006d2c`) distinct from the
//! markers, drawn as a wider translucent band *under* the raw path, so both stay readable
//! where they coincide and where the curve cuts a corner. The legend names exactly the items
//! the picture shows.
//!
//! The picture is drawn in cell units — the `viewBox` has one unit per cell, row 0 on top as
//! in the map text, and the title and legend band at negative `y` above the map — and scaled
//! to pixels only by the `width`/`height` attributes, so coordinates stay short. Sizes come in
//! two kinds, used consistently:
//!
//! * what stands for one cell — obstacles and the expanded-cell dots and triangles — is sized
//!   in cells and scales with the map;
//! * everything else — line widths, the raw path's vertex dots, the start and goal discs (at
//!   least 12 px across, or one cell if that is larger), text and legend — is given in pixels
//!   and converted, so it looks the same on a 20 × 20 and an 8192 × 8192 map.

use crate::grid::{Cell, Grid};
use std::fmt::Write as _;

/// Cell size for ordinary maps, in pixels.
const CELL_PX: f64 = 10.0;
/// Narrowest picture, in pixels: small maps get bigger cells (up to [`MAX_CELL_PX`]) so the
/// title and legend fit.
const MIN_WIDTH_PX: f64 = 400.0;
/// Largest cell when small maps are scaled up, in pixels.
const MAX_CELL_PX: f64 = 40.0;
/// Largest map side, in pixels; larger maps get smaller cells.
const MAX_SIDE_PX: f64 = 1600.0;
/// Cells at least this many pixels wide get grid lines and dots on the raw path's vertices.
const DETAIL_FROM_PX: f64 = 6.0;
/// Cells at least this many pixels wide get one marker per expanded cell; smaller ones are
/// shaded as merged runs per row, like the obstacles, and the lines get a white halo.
const MARKERS_FROM_PX: f64 = 5.0;
/// More distinct expanded cells than this are shaded as runs whatever the cell size, so the
/// file stays small.
const MAX_MARKERS: usize = 20_000;
/// Margin around the map, title and legend, in pixels.
const MARGIN_PX: f64 = 8.0;
/// Title font size and the height of its row, in pixels.
const TITLE_FONT_PX: f64 = 14.0;
const TITLE_ROW_PX: f64 = 22.0;
/// Smallest font a long title is shrunk to before it is squeezed with `textLength`.
const MIN_TITLE_FONT_PX: f64 = 8.0;
/// Legend font size, the height of one legend row and the width of a swatch, in pixels.
const LEGEND_FONT_PX: f64 = 12.0;
const LEGEND_ROW_PX: f64 = 18.0;
const SWATCH_PX: f64 = 20.0;
/// Average glyph width of the sans-serif font, in ems, to estimate text widths.
const GLYPH_EM: f64 = 0.6;
/// Smallest start and goal disc diameter, in pixels.
const ENDPOINT_PX: f64 = 12.0;
/// Samples of the smoothed curve within this many cells of the chord between their kept
/// neighbours are left out: half the precision coordinates are written with, so the drawn
/// curve is the sampled one to within rounding and clears the obstacles just as well.
const SIMPLIFY_TOLERANCE: f64 = 0.0005;
/// The longest stretch of samples [`simplify`] replaces by one chord.
const MAX_SPAN: usize = 256;

const BLOCKED: &str = "#333";
const GRID_LINE: &str = "#d4d4d4";
const FRAME: &str = "#888";
const OUTLINE: &str = "#111";
const TEXT: &str = "#222";
const START: &str = "#1a9641";
const GOAL: &str = "#2166ac";
const FORWARD: &str = "#a6d96a";
const BACKWARD: &str = "#92c5de";
const PATH: &str = "#d7191c";
const SMOOTHED: &str = "#006d2c";
/// Opacity of expanded-cell markers, and of the shaded runs that replace them on big maps.
const MARKER_OPACITY: f64 = 0.9;
const RUN_OPACITY: f64 = 0.7;
/// Opacity of the smoothed curve's band.
const SMOOTHED_OPACITY: f64 = 0.75;

/// Everything one picture shows. Empty slices and `None` draw nothing and are left out of the
/// legend.
#[derive(Debug, Clone, Copy)]
pub struct Picture<'a> {
    /// The map: free cells white, blocked cells dark.
    pub grid: &'a Grid,
    /// Start cell, a saturated green disc with a dark outline.
    pub start: Cell,
    /// Goal cell, a saturated blue disc with a dark outline.
    pub goal: Cell,
    /// The raw path, drawn as a red polyline through the cell centres.
    pub path: &'a [Cell],
    /// The smoothed curve in cell coordinates (centres at integers), drawn as a translucent
    /// dark green band under the raw path.
    pub smoothed: Option<&'a [(f64, f64)]>,
    /// Cells the forward search expanded, marked with light green dots.
    pub expanded_forward: &'a [Cell],
    /// Cells the backward search expanded, marked with light blue triangles.
    pub expanded_backward: &'a [Cell],
    /// A caption above the map.
    pub title: Option<&'a str>,
}

/// The picture of one plan, titled with its algorithm, cost and work — what `POST /plan?format=svg`
/// and `gridplan plan --svg` both draw.
pub fn plan_svg(grid: &Grid, query: &crate::search::Query, plan: &crate::search::Plan) -> String {
    let title = format!(
        "{}: cost {:.2}, {} expanded{}",
        query.algorithm.name(),
        plan.cost,
        plan.stats.counts.expanded,
        if plan.fallback_used {
            " (16-8 fell back to 16)"
        } else {
            ""
        }
    );
    svg(&Picture {
        grid,
        start: query.start,
        goal: query.goal,
        path: &plan.path,
        smoothed: plan.smoothed.as_deref(),
        expanded_forward: &plan.expanded_cells[0],
        expanded_backward: &plan.expanded_cells[1],
        title: Some(&title),
    })
}

/// The picture as a standalone SVG document (see the module documentation for the colours
/// and sizes).
///
/// Maps get 10-pixel cells; narrow ones are scaled up (whole pixels, at most 40) to make the
/// picture at least 400 pixels wide, and large ones scaled down to keep the map within 1600
/// pixels. A map narrower than 400 pixels even so sits at the left of a wider picture, framed.
/// Above the map are the title (shrunk, then squeezed, if it would not fit) and a legend of
/// the items shown, wrapped to as many rows as the width needs; the white background covers
/// the whole picture, band included. Grid lines are drawn under the obstacles when cells are
/// at least 6 pixels wide. Blocked cells are merged horizontal runs in one `<path>`; when a
/// map has more cells than the picture has pixels, each k × k block of cells becomes one
/// drawn cell (blocked if most of it is).
///
/// Expanded cells get one dot or triangle each (an SVG marker on the vertices of one
/// invisible polyline per side, a few bytes per cell) when cells are at least 5 pixels wide
/// and there are at most 20 000 of them; otherwise each side is shaded as translucent merged
/// runs per row (per block row on the largest maps), and the path and curve get a white halo.
/// That keeps the file small: on a 512 × 512 city map with 60 000 expanded cells it is about
/// 140 kB, mostly obstacles. The smoothed curve is drawn without the samples that lie on a
/// straight line between their neighbours (to within the 0.001-cell precision of the
/// coordinates). Time O(W·H) plus the number of path points, curve samples and markers.
pub fn svg(picture: &Picture) -> String {
    let grid = picture.grid;
    let (w, h) = (grid.width(), grid.height());
    let scale = Scale::new(w, h);
    let px = scale.px;
    let style = Style::new(picture, &scale);
    let curve = picture
        .smoothed
        .map(|c| simplify(c, SIMPLIFY_TOLERANCE))
        .filter(|c| !c.is_empty());

    let mut items = vec![Item::Start, Item::Goal];
    if !style.forward.is_empty() {
        items.push(Item::Forward);
    }
    if !style.backward.is_empty() {
        items.push(Item::Backward);
    }
    if !picture.path.is_empty() {
        items.push(Item::Path);
    }
    if curve.is_some() {
        items.push(Item::Smoothed);
    }
    let (placed, rows) = legend_layout(&items, scale.width_px);
    let title_px = if picture.title.is_some() {
        TITLE_ROW_PX
    } else {
        0.0
    };
    let band_px = MARGIN_PX + title_px + rows as f64 * LEGEND_ROW_PX + MARGIN_PX;
    let band = band_px * px;
    let margin = MARGIN_PX * px;
    // The picture's top-left corner and size, in cell units: a margin left, right and below
    // the map, the band above it.
    let origin = (-margin, -band);
    let (canvas_w, canvas_h) = (scale.width_px * px, h as f64 + band + margin);

    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="{} {} {} {}">"#,
        num(scale.width_px),
        num(h as f64 * scale.cell_px + band_px + MARGIN_PX),
        num(origin.0),
        num(origin.1),
        num(canvas_w),
        num(canvas_h),
    );
    if let Some(title) = picture.title {
        let _ = writeln!(out, "<title>{}</title>", escape(title));
    }
    let _ = writeln!(
        out,
        r##"<rect id="background" x="{}" y="{}" width="{}" height="{}" fill="#fff"/>"##,
        num(origin.0),
        num(origin.1),
        num(canvas_w),
        num(canvas_h),
    );
    draw_defs(&mut out, picture.path, curve.as_deref(), &style);
    if style.grid_lines {
        draw_grid_lines(&mut out, w, h, px);
    }
    if !style.markers {
        draw_expanded_runs(&mut out, grid, &style, scale.block);
    }
    draw_blocked(&mut out, grid, scale.block);
    if style.markers {
        draw_markers(&mut out, &style);
    }
    let _ = writeln!(
        out,
        r#"<rect id="frame" width="{w}" height="{h}" fill="none" stroke="{FRAME}" stroke-width="{}"/>"#,
        num(px),
    );
    draw_lines(&mut out, !picture.path.is_empty(), curve.is_some(), &style);
    for (id, cell, colour) in [
        ("start", picture.start, START),
        ("goal", picture.goal, GOAL),
    ] {
        let _ = writeln!(
            out,
            r#"<circle id="{id}" cx="{}" cy="{}" r="{}" {}/>"#,
            num(cell.x as f64 + 0.5),
            num(cell.y as f64 + 0.5),
            num(style.endpoint_r),
            endpoint_paint(colour, px),
        );
    }
    let mut y_px = MARGIN_PX;
    if let Some(title) = picture.title {
        draw_title(&mut out, title, scale.width_px, y_px, origin, px);
        y_px += TITLE_ROW_PX;
    }
    draw_legend(&mut out, &placed, &style, y_px, origin);
    out.push_str("</svg>\n");
    out
}

/// How map cells map to pixels.
struct Scale {
    /// Pixels per cell.
    cell_px: f64,
    /// One pixel in cell units: widths and sizes are given in pixels and multiplied by this.
    px: f64,
    /// Cells per drawn cell along each axis: 1 unless cells are smaller than a pixel.
    block: u32,
    /// Width of the whole picture in pixels: the map's and its margins, or [`MIN_WIDTH_PX`] if
    /// that is more.
    width_px: f64,
}

impl Scale {
    fn new(w: u32, h: u32) -> Self {
        let side = w.max(h).max(1) as f64;
        let up = (MIN_WIDTH_PX / w.max(1) as f64)
            .ceil()
            .clamp(CELL_PX, MAX_CELL_PX);
        let cell_px = up.min(MAX_SIDE_PX / side);
        Scale {
            cell_px,
            px: 1.0 / cell_px,
            block: (1.0 / cell_px).ceil() as u32,
            width_px: (w as f64 * cell_px + 2.0 * MARGIN_PX).max(MIN_WIDTH_PX),
        }
    }
}

/// What is drawn how, decided once from the scale and the picture.
struct Style {
    px: f64,
    /// Forward- and backward-expanded cells on the map, in input order; without repeats
    /// unless the map is big.
    forward: Vec<Cell>,
    backward: Vec<Cell>,
    /// One marker per expanded cell (else shaded runs).
    markers: bool,
    grid_lines: bool,
    vertex_dots: bool,
    /// A white halo under the path and curve, on maps too dense for them to stand out.
    halo: bool,
    /// Line widths, in cell units.
    path_w: f64,
    curve_w: f64,
    /// Start and goal disc radius, in cell units.
    endpoint_r: f64,
}

impl Style {
    fn new(picture: &Picture, scale: &Scale) -> Self {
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
        }
    }

    /// Paint of one side's per-cell markers.
    fn marker_paint(colour: &str) -> String {
        format!(r#"fill="{colour}" fill-opacity="{MARKER_OPACITY}""#)
    }

    /// Paint of one side's shaded runs.
    fn run_paint(colour: &str) -> String {
        format!(r#"fill="{colour}" fill-opacity="{RUN_OPACITY}""#)
    }

    fn path_paint(&self) -> String {
        let mut paint = format!(r#"stroke="{PATH}" stroke-width="{}""#, num(self.path_w));
        if self.vertex_dots {
            paint.push_str(
                r#" marker-start="url(#vertex)" marker-mid="url(#vertex)" marker-end="url(#vertex)""#,
            );
        }
        paint
    }

    fn curve_paint(&self) -> String {
        format!(
            r#"stroke="{SMOOTHED}" stroke-opacity="{SMOOTHED_OPACITY}" stroke-width="{}""#,
            num(self.curve_w)
        )
    }

    /// Halo width for a line `width` wide.
    fn halo_w(&self, width: f64) -> f64 {
        width + 3.0 * self.px
    }
}

/// Start and goal paint: `colour` with a dark outline.
fn endpoint_paint(colour: &str, px: f64) -> String {
    format!(
        r#"fill="{colour}" stroke="{OUTLINE}" stroke-width="{}""#,
        num(1.5 * px)
    )
}

/// The legend's entries, in drawing order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Item {
    Start,
    Goal,
    Forward,
    Backward,
    Path,
    Smoothed,
}

impl Item {
    /// The entry's name; the path is the "raw path" when a smoothed curve is shown too.
    fn label(self, with_curve: bool) -> &'static str {
        match self {
            Item::Path if with_curve => "raw path",
            Item::Start => "start",
            Item::Goal => "goal",
            Item::Forward => "forward expanded",
            Item::Backward => "backward expanded",
            Item::Path => "path",
            Item::Smoothed => "smoothed curve",
        }
    }
}

/// Estimated width of `text` in pixels at `font` pixels.
fn text_px(text: &str, font: f64) -> f64 {
    text.chars().count() as f64 * font * GLYPH_EM
}

/// Legend entries placed left to right, wrapping to a new row when the picture is too
/// narrow: each entry's left edge in pixels and its row, and the number of rows.
fn legend_layout(items: &[Item], width_px: f64) -> (Vec<(Item, f64, usize)>, usize) {
    let gap = 14.0;
    let (mut x, mut row) = (MARGIN_PX, 0);
    let mut placed = Vec::with_capacity(items.len());
    let with_curve = items.contains(&Item::Smoothed);
    for &item in items {
        let item_w = SWATCH_PX + 5.0 + text_px(item.label(with_curve), LEGEND_FONT_PX);
        if x > MARGIN_PX && x + item_w > width_px - MARGIN_PX {
            (x, row) = (MARGIN_PX, row + 1);
        }
        placed.push((item, x, row));
        x += item_w + gap;
    }
    let rows = if placed.is_empty() { 0 } else { row + 1 };
    (placed, rows)
}

/// The polylines' geometry, drawn by the `<use>` elements of [`draw_lines`] (once as a halo,
/// once in colour), and the dot marked on the raw path's vertices.
fn draw_defs(out: &mut String, path: &[Cell], curve: Option<&[(f64, f64)]>, style: &Style) {
    if path.is_empty() && curve.is_none() {
        return;
    }
    out.push_str("<defs>\n");
    if style.vertex_dots && !path.is_empty() {
        let d = num(4.5 * style.px);
        let _ = writeln!(
            out,
            r#"<marker id="vertex" viewBox="-1 -1 2 2" markerWidth="{d}" markerHeight="{d}" markerUnits="userSpaceOnUse"><circle r="1" fill="{PATH}"/></marker>"#
        );
    }
    if let Some(curve) = curve {
        polyline(out, "smoothed", curve.iter().copied());
    }
    if !path.is_empty() {
        polyline(out, "path", path.iter().map(|c| (c.x as f64, c.y as f64)));
    }
    out.push_str("</defs>\n");
}

/// A polyline through `points` (cell coordinates, centres at integers), without stroke paint.
fn polyline(out: &mut String, id: &str, points: impl Iterator<Item = (f64, f64)>) {
    let _ = write!(
        out,
        r#"<polyline id="{id}" fill="none" stroke-linejoin="round" stroke-linecap="round" points=""#
    );
    for (i, (x, y)) in points.enumerate() {
        let sep = if i == 0 { "" } else { " " };
        // The viewBox puts cell (x, y)'s corner at (x, y); its centre is half a cell in.
        let _ = write!(out, "{sep}{},{}", num(x + 0.5), num(y + 0.5));
    }
    out.push_str("\"/>\n");
}

/// The halos (on dense maps), then the smoothed curve's band, then the raw path on top.
fn draw_lines(out: &mut String, path: bool, curve: bool, style: &Style) {
    let mut used = |id: &str, paint: String| {
        let _ = writeln!(out, r##"<use href="#{id}" {paint}/>"##);
    };
    if style.halo {
        if curve {
            used(
                "smoothed",
                format!(
                    r##"stroke="#fff" stroke-width="{}""##,
                    num(style.halo_w(style.curve_w))
                ),
            );
        }
        if path {
            used(
                "path",
                format!(
                    r##"stroke="#fff" stroke-width="{}""##,
                    num(style.halo_w(style.path_w))
                ),
            );
        }
    }
    if curve {
        used("smoothed", style.curve_paint());
    }
    if path {
        used("path", style.path_paint());
    }
}

/// Light lines along every cell boundary, drawn under the obstacles.
fn draw_grid_lines(out: &mut String, w: u32, h: u32, px: f64) {
    let _ = write!(
        out,
        r#"<path id="grid" fill="none" stroke="{GRID_LINE}" stroke-width="{}" shape-rendering="crispEdges" d=""#,
        num(px)
    );
    for x in 0..=w {
        let _ = write!(out, "M{x} 0V{h}");
    }
    for y in 0..=h {
        let _ = write!(out, "M0 {y}H{w}");
    }
    out.push_str("\"/>\n");
}

/// Merged horizontal runs of `block × block` blocks for which `set(bx, by)` holds, one
/// subpath per run: `M x y h len v height h −len z`, in cell units.
fn write_runs(out: &mut String, w: u32, h: u32, block: u32, mut set: impl FnMut(u32, u32) -> bool) {
    let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
    for by in 0..bh {
        let height = block.min(h - by * block);
        let mut bx = 0;
        while bx < bw {
            if !set(bx, by) {
                bx += 1;
                continue;
            }
            let run_start = bx;
            while bx < bw && set(bx, by) {
                bx += 1;
            }
            let (x0, x1) = (run_start * block, (bx * block).min(w));
            let _ = write!(
                out,
                "M{x0} {}h{}v{height}h-{}z",
                by * block,
                x1 - x0,
                x1 - x0
            );
        }
    }
}

/// Blocked cells (or mostly blocked `block × block` blocks) as merged runs in one path.
fn draw_blocked(out: &mut String, grid: &Grid, block: u32) {
    let (w, h) = (grid.width(), grid.height());
    let blocked = |bx: u32, by: u32| {
        let (xs, ys) = (
            bx * block..((bx + 1) * block).min(w),
            by * block..((by + 1) * block).min(h),
        );
        let total = xs.len() * ys.len();
        let count = ys
            .flat_map(|y| xs.clone().map(move |x| Cell::new(x, y)))
            .filter(|&c| !grid.is_free(c))
            .count();
        2 * count > total
    };
    let _ = write!(
        out,
        r#"<path fill="{BLOCKED}" shape-rendering="crispEdges" d=""#
    );
    write_runs(out, w, h, block, blocked);
    out.push_str("\"/>\n");
}

/// Each side's expanded cells (blocks holding one, on the largest maps) shaded as merged,
/// translucent runs per row: what replaces the markers on dense maps.
fn draw_expanded_runs(out: &mut String, grid: &Grid, style: &Style, block: u32) {
    let (w, h) = (grid.width(), grid.height());
    let bw = w.div_ceil(block) as usize;
    for (id, cells, colour) in [
        ("forward", &style.forward, FORWARD),
        ("backward", &style.backward, BACKWARD),
    ] {
        if cells.is_empty() {
            continue;
        }
        let mut marked = vec![false; bw * h.div_ceil(block) as usize];
        for c in cells {
            marked[(c.y / block) as usize * bw + (c.x / block) as usize] = true;
        }
        let _ = write!(
            out,
            r#"<path id="{id}" {} shape-rendering="crispEdges" d=""#,
            Style::run_paint(colour)
        );
        write_runs(out, w, h, block, |bx, by| {
            marked[by as usize * bw + bx as usize]
        });
        out.push_str("\"/>\n");
    }
}

/// Light green dots on forward-expanded cells and light blue triangles on backward-expanded
/// ones, sized in cells. Each side is one invisible polyline through its cells' centres with
/// the shape as a marker on every vertex: a few bytes per cell.
fn draw_markers(out: &mut String, style: &Style) {
    for (id, cells, shape) in [
        ("forward", &style.forward, forward_shape(FORWARD)),
        ("backward", &style.backward, backward_shape(BACKWARD)),
    ] {
        if cells.is_empty() {
            continue;
        }
        // The marker's viewBox is the cell, centred on the vertex.
        let _ = writeln!(
            out,
            r#"<defs><marker id="{id}-marker" viewBox="-1 -1 2 2" markerWidth="1" markerHeight="1" markerUnits="userSpaceOnUse">{shape}</marker></defs>"#
        );
        let url = format!("url(#{id}-marker)");
        let end = if cells.len() > 1 {
            format!(r#" marker-mid="{url}" marker-end="{url}""#)
        } else {
            String::new()
        };
        // Shifted half a cell, so each cell's centre is at its integer corner.
        let _ = write!(
            out,
            r#"<polyline id="{id}" fill="none" stroke="none" marker-start="{url}"{end} transform="translate(.5 .5)" points=""#
        );
        for (i, c) in cells.iter().enumerate() {
            let sep = if i == 0 { "" } else { " " };
            let _ = write!(out, "{sep}{},{}", c.x, c.y);
        }
        out.push_str("\"/>\n");
    }
}

/// A dot 0.6 units across around the origin, in `colour`: the forward marker, in a
/// 2-unit box.
fn forward_shape(colour: &str) -> String {
    format!(r#"<circle r="0.6" {}/>"#, Style::marker_paint(colour))
}

/// An upward triangle, 0.8 units from centre to corner, in `colour`: the backward marker, in
/// a 2-unit box.
fn backward_shape(colour: &str) -> String {
    format!(
        r#"<path d="M0 -0.8L0.693 0.4H-0.693z" {}/>"#,
        Style::marker_paint(colour)
    )
}

/// The title in the top row of the band, shrunk (down to 8 px, then squeezed) to fit.
fn draw_title(
    out: &mut String,
    title: &str,
    width_px: f64,
    y_px: f64,
    origin: (f64, f64),
    px: f64,
) {
    let avail = width_px - 2.0 * MARGIN_PX;
    let natural = text_px(title, TITLE_FONT_PX);
    let font = if natural <= avail {
        TITLE_FONT_PX
    } else {
        (TITLE_FONT_PX * avail / natural).max(MIN_TITLE_FONT_PX)
    };
    let squeeze = if text_px(title, font) > avail {
        format!(
            r#" textLength="{}" lengthAdjust="spacingAndGlyphs""#,
            num(avail * px)
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        out,
        r#"<text id="caption" x="{}" y="{}" font-family="sans-serif" font-size="{}" fill="{TEXT}"{squeeze}>{}</text>"#,
        num(origin.0 + MARGIN_PX * px),
        num(origin.1 + (y_px + 16.0) * px),
        num(font * px),
        escape(title),
    );
}

/// The legend rows starting `y0_px` pixels below the picture's top-left corner `origin`: a swatch drawn like
/// the item on the map, then its name.
fn draw_legend(
    out: &mut String,
    placed: &[(Item, f64, usize)],
    style: &Style,
    y0_px: f64,
    origin: (f64, f64),
) {
    let px = style.px;
    let with_curve = placed.iter().any(|&(item, ..)| item == Item::Smoothed);
    let x = |x_px: f64| num(origin.0 + x_px * px);
    let y = |y_px: f64| num(origin.1 + y_px * px);
    let _ = writeln!(
        out,
        r#"<g id="legend" font-family="sans-serif" font-size="{}">"#,
        num(LEGEND_FONT_PX * px)
    );
    for &(item, left, row) in placed {
        let cy = y0_px + (row as f64 + 0.5) * LEGEND_ROW_PX;
        let cx = left + SWATCH_PX / 2.0;
        let square = |paint: String| {
            format!(
                r#"<rect x="{}" y="{}" width="{}" height="{}" {paint}/>"#,
                x(cx - 6.0),
                y(cy - 6.0),
                num(12.0 * px),
                num(12.0 * px)
            )
        };
        let line = format!("M{} {}h{}", x(left), y(cy), num(SWATCH_PX * px));
        let swatch = match item {
            Item::Start | Item::Goal => format!(
                r#"<circle cx="{}" cy="{}" r="{}" {}/>"#,
                x(cx),
                y(cy),
                num(ENDPOINT_PX / 2.0 * px),
                endpoint_paint(if item == Item::Start { START } else { GOAL }, px),
            ),
            Item::Forward | Item::Backward if style.markers => {
                let shape = if item == Item::Forward {
                    forward_shape(FORWARD)
                } else {
                    backward_shape(BACKWARD)
                };
                // The map's marker shape, 14 px per unit box.
                format!(
                    r#"<g transform="translate({} {}) scale({})">{shape}</g>"#,
                    x(cx),
                    y(cy),
                    num(7.0 * px)
                )
            }
            Item::Forward => square(Style::run_paint(FORWARD)),
            Item::Backward => square(Style::run_paint(BACKWARD)),
            Item::Path => {
                let mut s = format!(
                    r#"<path d="{line}" fill="none" stroke="{PATH}" stroke-width="{}"/>"#,
                    num(style.path_w)
                );
                if style.vertex_dots {
                    let _ = write!(
                        s,
                        r#"<circle cx="{}" cy="{}" r="{}" fill="{PATH}"/>"#,
                        x(cx),
                        y(cy),
                        num(2.25 * px)
                    );
                }
                s
            }
            Item::Smoothed => format!(r#"<path d="{line}" fill="none" {}/>"#, style.curve_paint()),
        };
        let _ = writeln!(
            out,
            r#"{swatch}<text x="{}" y="{}" fill="{TEXT}">{}</text>"#,
            x(left + SWATCH_PX + 5.0),
            y(cy + 4.0),
            item.label(with_curve)
        );
    }
    out.push_str("</g>\n");
}

/// `points` without the samples that lie within `tol` of the chord between their kept
/// neighbours: straight stretches shrink to their ends, curves keep enough samples to stay
/// within `tol` of the original polyline. Greedy, looking back at most [`MAX_SPAN`] samples,
/// so O(n · MAX_SPAN) time; the first and last points are always kept.
fn simplify(points: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    let Some(&last) = points.last() else {
        return Vec::new();
    };
    let mut kept = vec![points[0]];
    let mut anchor = 0;
    for i in 2..points.len() {
        let (a, b) = (points[anchor], points[i]);
        let fits = i - anchor <= MAX_SPAN
            && points[anchor + 1..i]
                .iter()
                .all(|&p| segment_distance(p, a, b) <= tol);
        if !fits {
            anchor = i - 1;
            kept.push(points[anchor]);
        }
    }
    if points.len() > 1 {
        kept.push(last);
    }
    kept
}

/// Distance from `p` to the segment `a`–`b`.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

/// A coordinate with at most three decimals and no trailing zeros: short files, and
/// sub-pixel precision even on the largest maps.
fn num(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// `text` with the XML special characters escaped.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(ch),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks that every tag is closed in order and returns the element names seen.
    fn balanced_tags(svg: &str) -> Vec<String> {
        let mut stack: Vec<String> = Vec::new();
        let mut seen = Vec::new();
        let mut rest = svg;
        while let Some(open) = rest.find('<') {
            let close = rest[open..].find('>').expect("unterminated tag") + open;
            let tag = &rest[open + 1..close];
            assert!(!tag.contains('<'), "'<' inside a tag: {tag}");
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop().as_deref(), Some(name), "mismatched </{name}>");
            } else {
                let name: String = tag.chars().take_while(|c| c.is_alphanumeric()).collect();
                seen.push(name.clone());
                if !tag.ends_with('/') {
                    stack.push(name);
                }
            }
            rest = &rest[close + 1..];
        }
        assert!(stack.is_empty(), "unclosed {stack:?}");
        seen
    }

    /// The opening tag of the element with `id`, if there is one.
    fn element<'s>(svg: &'s str, id: &str) -> Option<&'s str> {
        let at = svg.find(&format!(r#" id="{id}""#))?;
        let start = svg[..at].rfind('<').unwrap();
        Some(&svg[start..at + svg[at..].find('>').unwrap() + 1])
    }

    /// The value of attribute `name` in the tag `tag`.
    fn attr<'s>(tag: &'s str, name: &str) -> &'s str {
        let key = format!(" {name}=\"");
        let at = tag
            .find(&key)
            .unwrap_or_else(|| panic!("no {name} in {tag}"))
            + key.len();
        &tag[at..at + tag[at..].find('"').unwrap()]
    }

    fn numbers(text: &str) -> Vec<f64> {
        text.split(' ').map(|v| v.parse().unwrap()).collect()
    }

    /// The `points` of the polyline with `id`, as pairs.
    fn polyline_points(svg: &str, id: &str) -> Vec<(f64, f64)> {
        let tag = element(svg, id).expect("no polyline");
        assert!(tag.starts_with("<polyline"), "{tag}");
        attr(tag, "points")
            .split(' ')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect()
    }

    /// The `d` of the blocked-cell path.
    fn blocked_runs(svg: &str) -> &str {
        let at = svg.find(r##"<path fill="#333""##).expect("no obstacles");
        attr(&svg[at..at + svg[at..].find('>').unwrap()], "d")
    }

    /// The legend's labels, in order.
    fn legend_labels(svg: &str) -> Vec<&str> {
        let at = svg.find(r#"<g id="legend""#).expect("no legend");
        // The legend is drawn last, and holds groups of its own.
        let legend = &svg[at..svg.rfind("</g>").unwrap()];
        legend
            .split("<text ")
            .skip(1)
            .map(|t| &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()])
            .collect()
    }

    fn sample() -> (Grid, Vec<Cell>) {
        let grid = Grid::from_fn(12, 8, |x, y| !(x == 5 && y < 6));
        let path = [
            (0, 0),
            (1, 1),
            (2, 2),
            (3, 3),
            (4, 4),
            (4, 5),
            (4, 6),
            (5, 6),
        ]
        .into_iter()
        .chain((6..12).map(|x| (x, 6)))
        .map(|(x, y)| Cell::new(x, y))
        .collect();
        (grid, path)
    }

    fn bare(grid: &Grid) -> Picture<'_> {
        Picture {
            grid,
            start: Cell::new(0, 0),
            goal: Cell::new(grid.width() - 1, grid.height() - 1),
            path: &[],
            smoothed: None,
            expanded_forward: &[],
            expanded_backward: &[],
            title: None,
        }
    }

    #[test]
    fn a_full_picture_is_well_formed() {
        let (grid, path) = sample();
        let smoothed = [(0.0, 0.0), (2.5, 2.75), (11.0, 6.0)];
        let forward = [Cell::new(0, 0), Cell::new(1, 1), Cell::new(1, 1)];
        let backward = [Cell::new(11, 6), Cell::new(10, 6)];
        let svg = svg(&Picture {
            grid: &grid,
            start: path[0],
            goal: *path.last().unwrap(),
            path: &path,
            smoothed: Some(&smoothed),
            expanded_forward: &forward,
            expanded_backward: &backward,
            title: Some("A* & <friends>"),
        });
        assert!(svg.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" "#));
        assert!(svg.trim_end().ends_with("</svg>"));
        let tags = balanced_tags(&svg);
        assert_eq!(tags.iter().filter(|t| *t == "svg").count(), 1);

        // A small map is scaled up to whole-pixel cells, at least 400 pixels in all.
        let root = &svg[..svg.find('>').unwrap()];
        let (width, height) = (
            attr(root, "width").parse::<f64>().unwrap(),
            attr(root, "height").parse::<f64>().unwrap(),
        );
        let view = numbers(attr(root, "viewBox"));
        assert!(width >= 400.0, "{width}");
        assert!((width / view[2] - 34.0).abs() < 0.01, "34 pixels per cell");
        assert!((height / view[3] - 34.0).abs() < 0.01);
        // The map's 12 × 8 cells sit inside, the title and legend band above them.
        assert!(view[0] < 0.0 && view[1] < 0.0);
        assert!(view[0] + view[2] >= 12.0 && view[1] + view[3] >= 8.0);
        // The white background covers all of it, band included.
        let background = element(&svg, "background").unwrap();
        let covered = ["x", "y", "width", "height"].map(|a| attr(background, a));
        assert_eq!(covered.join(" "), attr(root, "viewBox"));
        assert_eq!(attr(background, "fill"), "#fff");

        assert!(svg.contains("<title>A* &amp; &lt;friends&gt;</title>"));
        assert!(svg.contains(">A* &amp; &lt;friends&gt;</text>"));
        assert_eq!(svg.matches(r#"id="start""#).count(), 1);
        assert_eq!(svg.matches(r#"id="goal""#).count(), 1);
        // Row 0 on top: the goal (11, 6) sits in the seventh row from the top, a disc one
        // cell across with a dark outline.
        let goal = element(&svg, "goal").unwrap();
        assert!(goal.starts_with(r#"<circle id="goal" cx="11.5" cy="6.5" r="0.5""#));
        assert_eq!(attr(goal, "fill"), GOAL);
        assert_eq!(attr(element(&svg, "start").unwrap(), "fill"), START);
        assert_eq!(attr(goal, "stroke"), OUTLINE);

        // Markers: one per distinct cell, in their own light colours.
        let forward = element(&svg, "forward").unwrap();
        assert_eq!(attr(forward, "points"), "0,0 1,1", "repeats drawn once");
        assert_eq!(attr(forward, "marker-mid"), "url(#forward-marker)");
        assert_eq!(
            attr(element(&svg, "backward").unwrap(), "points"),
            "11,6 10,6"
        );
        let marker = |id: &str| {
            let at = svg.find(&format!(r#"<marker id="{id}""#)).unwrap();
            &svg[at..at + svg[at..].find("</marker>").unwrap()]
        };
        assert!(marker("forward-marker").contains(&format!(r#"<circle r="0.6" fill="{FORWARD}""#)));
        assert!(marker("backward-marker").contains(&format!(r#"fill="{BACKWARD}""#)));

        // The raw path through every cell centre, drawn with vertex dots on top of the
        // smoothed curve; both distinct from the start, goal and marker colours.
        let points = polyline_points(&svg, "path");
        let centres: Vec<_> = path
            .iter()
            .map(|c| (c.x as f64 + 0.5, c.y as f64 + 0.5))
            .collect();
        assert_eq!(points, centres);
        assert_eq!(polyline_points(&svg, "smoothed")[1], (3.0, 3.25));
        let curve_use = svg
            .find(r##"<use href="#smoothed" stroke="#006d2c""##)
            .unwrap();
        let path_use = svg.find(r##"<use href="#path" stroke="#d7191c""##).unwrap();
        assert!(curve_use < path_use, "raw path on top");
        assert!(svg[path_use..].starts_with(
            r##"<use href="#path" stroke="#d7191c" stroke-width="0.059" marker-start="url(#vertex)""##
        ));
        let colours = [START, GOAL, FORWARD, BACKWARD, PATH, SMOOTHED];
        let distinct: std::collections::HashSet<_> = colours.iter().collect();
        assert_eq!(distinct.len(), colours.len());

        // Column 5 is blocked in rows 0..6: one run per row, six in all.
        assert_eq!(
            blocked_runs(&svg),
            "M5 0h1v1h-1zM5 1h1v1h-1zM5 2h1v1h-1zM5 3h1v1h-1zM5 4h1v1h-1zM5 5h1v1h-1z"
        );
        // Light grid lines, under the obstacles.
        let grid_lines = svg.find(r#"<path id="grid""#).expect("grid lines");
        assert!(grid_lines < svg.find(r##"<path fill="#333""##).unwrap());
        assert_eq!(
            legend_labels(&svg),
            [
                "start",
                "goal",
                "forward expanded",
                "backward expanded",
                "raw path",
                "smoothed curve"
            ]
        );
    }

    #[test]
    fn optional_parts_are_left_out() {
        let (grid, _) = sample();
        let svg = svg(&bare(&grid));
        balanced_tags(&svg);
        for absent in [
            "<polyline",
            "<title",
            "<use",
            "<defs",
            r#"id="caption""#,
            r#"id="forward""#,
            r#"id="backward""#,
        ] {
            assert!(!svg.contains(absent), "{absent}");
        }
        assert_eq!(svg.matches(r#"id="start""#).count(), 1);
        assert_eq!(svg.matches(r#"id="goal""#).count(), 1);
        assert_eq!(legend_labels(&svg), ["start", "goal"]);
    }

    #[test]
    fn the_legend_names_only_what_is_drawn() {
        let (grid, path) = sample();
        let forward = [Cell::new(1, 1)];
        let picture = Picture {
            path: &path,
            expanded_forward: &forward,
            ..bare(&grid)
        };
        assert_eq!(
            legend_labels(&svg(&picture)),
            ["start", "goal", "forward expanded", "path"]
        );
        let backward = [Cell::new(2, 2)];
        let svg = svg(&Picture {
            path: &[],
            expanded_backward: &backward,
            smoothed: Some(&[(0.0, 0.0), (3.0, 1.0)]),
            ..picture
        });
        assert_eq!(
            legend_labels(&svg),
            [
                "start",
                "goal",
                "forward expanded",
                "backward expanded",
                "smoothed curve"
            ]
        );
        // An empty curve is no curve.
        let svg = super::svg(&Picture {
            smoothed: Some(&[]),
            ..bare(&grid)
        });
        assert_eq!(legend_labels(&svg), ["start", "goal"]);
        assert!(!svg.contains("<polyline"));
    }

    #[test]
    fn the_legend_wraps_inside_the_picture() {
        let items = [
            Item::Start,
            Item::Goal,
            Item::Forward,
            Item::Backward,
            Item::Path,
            Item::Smoothed,
        ];
        let (placed, rows) = legend_layout(&items, MIN_WIDTH_PX);
        assert!(rows > 1);
        assert_eq!(placed.len(), items.len());
        for &(item, left, row) in &placed {
            assert!(row < rows);
            let right = left + SWATCH_PX + 5.0 + text_px(item.label(true), LEGEND_FONT_PX);
            assert!(
                left >= MARGIN_PX && right <= MIN_WIDTH_PX - MARGIN_PX,
                "{item:?}"
            );
        }
        assert_eq!(legend_layout(&items, 2000.0).1, 1);
    }

    #[test]
    fn titles_fit_the_picture() {
        let grid = Grid::from_fn(20, 20, |_, _| true);
        let short = svg(&Picture {
            title: Some("Neighbourhood (16-8) on random-20x20"),
            ..bare(&grid)
        });
        let root = &short[..short.find('>').unwrap()];
        assert_eq!(attr(root, "width"), "416", "20-pixel cells and margins");
        let caption = element(&short, "caption").unwrap();
        assert_eq!(attr(caption, "font-size"), "0.7", "14 px at 20 px per cell");
        assert!(!caption.contains("textLength"));
        let long = "x".repeat(200);
        let squeezed = svg(&Picture {
            title: Some(&long),
            ..bare(&grid)
        });
        let caption = element(&squeezed, "caption").unwrap();
        assert_eq!(attr(caption, "font-size"), "0.4", "shrunk to 8 px");
        assert_eq!(
            attr(caption, "textLength"),
            "20",
            "the picture less its margins"
        );
    }

    #[test]
    fn grid_lines_follow_the_cell_size() {
        // 150 cells at 10 px get lines; 300 cells at 5.3 px do not.
        for (side, lines) in [(150, true), (300, false)] {
            let grid = Grid::from_fn(side, side, |x, y| (x + y) % 7 != 0);
            assert_eq!(svg(&bare(&grid)).contains(r#"id="grid""#), lines, "{side}");
        }
    }

    #[test]
    fn big_maps_are_scaled_and_merged() {
        // 4000 × 300, blocked in vertical stripes of 100: 20 blocked stripes.
        let grid = Grid::from_fn(4000, 300, |x, _| x / 100 % 2 == 0);
        let path: Vec<Cell> = (0..4000).map(|x| Cell::new(x, 150)).collect();
        let expanded = path.clone();
        let svg = svg(&Picture {
            grid: &grid,
            start: path[0],
            goal: path[3999],
            path: &path,
            smoothed: None,
            expanded_forward: &expanded,
            expanded_backward: &expanded,
            title: Some("big"),
        });
        balanced_tags(&svg);
        // 0.4-pixel cells: the map is 1600 pixels wide, plus margins.
        assert!(svg.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" width="1616""#));
        assert!(!svg.contains(r#"id="grid""#), "no grid lines on a big map");
        // Blocks of 3 × 3 cells: 100 block rows, each with 20 merged runs (one per stripe).
        assert_eq!(blocked_runs(&svg).matches("h-").count(), 100 * 20);
        // Expanded cells shaded as one run per side, on block row 50.
        for id in ["forward", "backward"] {
            assert_eq!(
                attr(element(&svg, id).unwrap(), "d"),
                "M0 150h4000v3h-4000z"
            );
        }
        assert_eq!(polyline_points(&svg, "path").len(), 4000);
        assert!(svg.len() < 200_000, "{} bytes", svg.len());
    }

    #[test]
    fn a_512_map_with_60k_expanded_cells_stays_small() {
        // Scattered blobs of obstacles, two search fronts of about 30 000 cells each along
        // the diagonal, a staircase path and a densely sampled straight curve.
        let grid = Grid::from_fn(512, 512, |x, y| (x / 8 * 7 + y / 8 * 13) % 11 != 0);
        let band = |x: u32, y: u32| grid.is_free(Cell::new(x, y)) && x.abs_diff(y) < 70;
        let cells = |rows: std::ops::Range<u32>| -> Vec<Cell> {
            rows.flat_map(|y| (0..512).map(move |x| Cell::new(x, y)))
                .filter(|c| band(c.x, c.y))
                .collect()
        };
        let (forward, backward) = (cells(0..256), cells(256..512));
        assert!(forward.len() + backward.len() > 55_000);
        let path: Vec<Cell> = (0..511)
            .flat_map(|i| [Cell::new(i, i), Cell::new(i + 1, i)])
            .collect();
        let smoothed: Vec<(f64, f64)> = (0..=7000)
            .map(|i| {
                let t = i as f64 / 7000.0 * 511.0;
                (t, t)
            })
            .collect();
        let svg = svg(&Picture {
            grid: &grid,
            start: Cell::new(0, 0),
            goal: Cell::new(511, 511),
            path: &path,
            smoothed: Some(&smoothed),
            expanded_forward: &forward,
            expanded_backward: &backward,
            title: Some("Improved A* on a 512 × 512 map"),
        });
        balanced_tags(&svg);
        assert!(svg.len() < 250_000, "{} bytes", svg.len());
        // Shaded runs, not one marker per cell.
        assert!(!svg.contains("<marker id=\"forward-marker\""));
        let forward = element(&svg, "forward").unwrap();
        assert_eq!(attr(forward, "fill"), FORWARD);
        assert!(attr(forward, "d").matches('M').count() < 2_000);
        // The straight curve is drawn as a few segments, at most MAX_SPAN samples each.
        let curve = polyline_points(&svg, "smoothed");
        assert!(curve.len() <= 7000 / MAX_SPAN + 2, "{}", curve.len());
        assert!(curve.iter().all(|&(x, y)| x == y));
        assert_eq!(curve[curve.len() - 1], (511.5, 511.5));
        // 3.125-pixel cells: a 3-pixel path on a white halo, 12-pixel endpoints.
        let px = 1.0 / 3.125;
        assert!(svg.contains(&format!(
            r##"<use href="#path" stroke="#fff" stroke-width="{}"/>"##,
            num(6.0 * px)
        )));
        assert!(svg.contains(&format!(
            r##"<use href="#path" stroke="#d7191c" stroke-width="{}"/>"##,
            num(3.0 * px)
        )));
        let start = element(&svg, "start").unwrap();
        assert_eq!(attr(start, "r"), num(6.0 * px));
    }

    #[test]
    fn simplify_drops_only_collinear_samples() {
        assert!(simplify(&[], 0.01).is_empty());
        assert_eq!(simplify(&[(1.0, 2.0)], 0.01), [(1.0, 2.0)]);
        // A straight line sampled densely, with a repeat: its two ends.
        let mut line: Vec<(f64, f64)> = (0..=100)
            .map(|i| (i as f64 * 0.1, i as f64 * 0.05))
            .collect();
        line.insert(50, line[50]);
        assert_eq!(simplify(&line, 1e-6), [(0.0, 0.0), (10.0, 5.0)]);
        // An L: the corner stays.
        let l: Vec<(f64, f64)> = (0..=10)
            .map(|i| (i as f64, 0.0))
            .chain((1..=10).map(|i| (10.0, i as f64)))
            .collect();
        assert_eq!(simplify(&l, 1e-6), [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)]);
        // A quarter circle keeps its shape: every sample within the tolerance of the result,
        // with fewer points.
        let arc: Vec<(f64, f64)> = (0..=1000)
            .map(|i| {
                let a = i as f64 / 1000.0 * std::f64::consts::FRAC_PI_2;
                (10.0 * a.cos(), 10.0 * a.sin())
            })
            .collect();
        let kept = simplify(&arc, 0.01);
        assert!(kept.len() < arc.len() / 4, "{}", kept.len());
        assert_eq!((kept[0], kept[kept.len() - 1]), (arc[0], arc[1000]));
        for &p in &arc {
            let d = kept
                .windows(2)
                .map(|w| segment_distance(p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 0.01 + 1e-12, "{p:?} {d}");
        }
        // A long straight stretch is cut every MAX_SPAN samples at most.
        let long: Vec<(f64, f64)> = (0..=1000).map(|i| (i as f64, 0.0)).collect();
        assert!(simplify(&long, 1e-6).len() <= 1000 / MAX_SPAN + 2);
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(3.0), "3");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(-0.0001), "0");
        assert_eq!(num(2.0 / 3.0), "0.667");
        assert_eq!(num(100.0), "100");
    }
}
