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
//! where they coincide and where the curve cuts a corner. A cost layer, when given, is shaded
//! under all of these: graded costs in five nested bands of translucent orange (`#e6550d`,
//! darker = costlier), inscribed cells light purple (`#9e9ac8`), unknown cells the grid
//! leaves free light grey (`#bdbdbd`). The legend names exactly the items the picture shows.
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
//!
//! The drawing is split by what each part owns: `layout` (the cell-to-pixel scale and pixel
//! sizes), `style` (colours and what is drawn how), `layers` (the map's layers, bottom to
//! top), `costs` (the cost layer's shading), `band` (the title and legend above the map),
//! `simplify` (thinning the smoothed curve) and `format` (numbers and text in the SVG);
//! `compare` draws several variants' paths over one map, for `POST /plan/compare`.

mod band;
mod compare;
mod costs;
mod format;
mod layers;
mod layout;
mod simplify;
mod style;

pub use compare::{compare_colour, compare_svg, ComparedPath};

use crate::grid::{Cell, CostLayer, Grid};
use band::{draw_legend, draw_title, legend_layout, Item};
use costs::CostShading;
use format::{escape, num};
use layers::{
    draw_blocked, draw_defs, draw_expanded_runs, draw_grid_lines, draw_lines, draw_markers,
};
use layout::{disc_centre_inside, Scale, LEGEND_ROW_PX, MARGIN_PX, TITLE_ROW_PX};
use simplify::{simplify, SIMPLIFY_TOLERANCE};
use std::fmt::Write as _;
use style::{endpoint_paint, Style, FRAME, GOAL, START};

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
    /// The cost layer, shaded under everything but the grid lines (see [`svg`]); a layer of
    /// another size than the grid's is not drawn.
    pub costs: Option<&'a CostLayer>,
}

/// The picture of one plan, titled with its algorithm, cost and work — what
/// `POST /plan?format=svg` and `gridplan plan --svg` both draw. The same as
/// [`plan_svg_with_costs`] without a cost layer.
pub fn plan_svg(grid: &Grid, query: &crate::search::Query, plan: &crate::search::Plan) -> String {
    plan_svg_with_costs(grid, None, query, plan)
}

/// The picture of one plan over the cost layer it was planned on, if any: `costs` is shaded
/// under the path (see [`svg`]), and `None` draws exactly what [`plan_svg`] draws.
pub fn plan_svg_with_costs(
    grid: &Grid,
    costs: Option<&CostLayer>,
    query: &crate::search::Query,
    plan: &crate::search::Plan,
) -> String {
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
        costs,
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
/// A cost layer is shaded above the grid lines and under everything else, in the same blocks
/// (each taking its costliest cell, so thin inflation rings stay visible): nested bands of
/// the graded costs 1..=252, inscribed cells (253) on top, unknown cells (255) the grid leaves
/// free, and lethal cells (254) the grid leaves free painted as obstacles. All of it is
/// rectangles merged along rows and down columns, about 340 kB on Nav2's 2000 × 2000
/// benchmark map inflated to 0.55 m; a picture without a layer (or with one that shows
/// nothing) is exactly the picture drawn before cost layers existed.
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

    let shading = picture
        .costs
        .and_then(|costs| CostShading::new(grid, costs, scale.block));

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
    if let Some(shading) = &shading {
        for (shown, item) in [
            (shading.shows_graded(), Item::Cost),
            (shading.shows_inscribed(), Item::Inscribed),
            (shading.shows_unknown(), Item::Unknown),
        ] {
            if shown {
                items.push(item);
            }
        }
    }
    // The band is laid out in band pixels (`scale.band_scale` pixels each) on a picture as
    // wide as this one in band pixels.
    let k = scale.band_scale;
    let band_width = scale.width_px / k;
    let (placed, rows) = legend_layout(&items, band_width);
    let title_px = if picture.title.is_some() {
        TITLE_ROW_PX
    } else {
        0.0
    };
    let band_px = (MARGIN_PX + title_px + rows as f64 * LEGEND_ROW_PX + MARGIN_PX) * k;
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
    if let Some(shading) = &shading {
        shading.draw(&mut out, w, h);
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
        let inside = |centre: f64, side: u32| disc_centre_inside(centre, style.endpoint_r, side);
        let _ = writeln!(
            out,
            r#"<circle id="{id}" cx="{}" cy="{}" r="{}" {}/>"#,
            num(inside(cell.x as f64 + 0.5, w)),
            num(inside(cell.y as f64 + 0.5, h)),
            num(style.endpoint_r),
            endpoint_paint(colour, px),
        );
    }
    let mut y_px = MARGIN_PX;
    if let Some(title) = picture.title {
        draw_title(&mut out, title, band_width, y_px, origin, px * k);
        y_px += TITLE_ROW_PX;
    }
    draw_legend(&mut out, &placed, &style, y_px, origin, px * k);
    out.push_str("</svg>\n");
    out
}
