//! The picture of `POST /plan/compare?format=svg`: one map with every variant's path over it,
//! each in its own colour, and a legend of the variants' names above the map.
//!
//! Everything but the paths is drawn as in [`super::svg`] — the same scale, background, grid
//! lines, blocked cells, frame, start and goal discs, title row and legend font — so a
//! comparison looks like the paper's figures with several paths. The paths are drawn first to
//! last, each narrower than the one before and slightly translucent, so a path another one
//! covers still shows as a coloured edge on either side of it. Colours are a qualitative
//! palette of 16, the first variant red as a single plan's path is.

use super::band::draw_title;
use super::format::{escape, num};
use super::layers::{draw_blocked, draw_grid_lines};
use super::layout::{
    disc_centre_inside, text_px, Scale, LEGEND_FONT_PX, LEGEND_ROW_PX, MARGIN_PX, SWATCH_PX,
    TITLE_ROW_PX,
};
use super::style::{endpoint_paint, FRAME, GOAL, PATH, START, TEXT};
use crate::grid::{Cell, Grid};
use std::fmt::Write as _;

/// Path colours, in variant order (ColorBrewer's Set1 and Dark2, red first as in [`PATH`]).
const PALETTE: [&str; 16] = [
    PATH, "#377eb8", "#4daf4a", "#984ea3", "#ff7f00", "#a65628", "#f781bf", "#999999", "#1b9e77",
    "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#17becf",
];
/// Narrowest (last) path, the most a path is wider than the next, and the widest any path
/// gets, in pixels: with few variants each shows as a 1.25 px edge on both sides of the next.
const NARROWEST_PX: f64 = 2.0;
const MAX_STEP_PX: f64 = 2.5;
const WIDEST_PX: f64 = 12.0;
/// Opacity of each path, so that crossings show both colours.
const PATH_OPACITY: f64 = 0.85;
/// Pixels between legend entries.
const LEGEND_GAP_PX: f64 = 14.0;

/// One variant's path for [`compare_svg`].
#[derive(Debug, Clone, Copy)]
pub struct ComparedPath<'a> {
    /// The legend's name for it.
    pub name: &'a str,
    /// Its cells, start to goal; empty for a variant without a path (named in the legend only).
    pub path: &'a [Cell],
}

/// The colour of the `index`th variant's path (the palette repeats past 16).
pub fn compare_colour(index: usize) -> &'static str {
    PALETTE[index % PALETTE.len()]
}

/// The comparison picture: `grid`, start and goal (`ends`, when known), and each of `paths`
/// in [`compare_colour`] order, with a title and a legend of the names. Time O(W·H) plus the
/// path lengths.
pub fn compare_svg(grid: &Grid, ends: Option<(Cell, Cell)>, paths: &[ComparedPath]) -> String {
    let (w, h) = (grid.width(), grid.height());
    let scale = Scale::new(w, h);
    let px = scale.px;
    // The band is laid out in band pixels (`scale.band_scale` pixels each), as the plan
    // picture's is, so that the title and legend keep their share of a wide picture.
    let k = scale.band_scale;
    let band_width = scale.width_px / k;
    let (placed, rows) = legend_layout(paths, band_width);
    let band_px = (MARGIN_PX + TITLE_ROW_PX + rows as f64 * LEGEND_ROW_PX + MARGIN_PX) * k;
    let (band, margin) = (band_px * px, MARGIN_PX * px);
    let origin = (-margin, -band);
    let (canvas_w, canvas_h) = (scale.width_px * px, h as f64 + band + margin);
    let title = format!("{} variants compared", paths.len());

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
    let _ = writeln!(out, "<title>{}</title>", escape(&title));
    let _ = writeln!(
        out,
        r##"<rect id="background" x="{}" y="{}" width="{}" height="{}" fill="#fff"/>"##,
        num(origin.0),
        num(origin.1),
        num(canvas_w),
        num(canvas_h),
    );
    if scale.cell_px >= 6.0 {
        draw_grid_lines(&mut out, w, h, px);
    }
    draw_blocked(&mut out, grid, scale.block);
    let _ = writeln!(
        out,
        r#"<rect id="frame" width="{w}" height="{h}" fill="none" stroke="{FRAME}" stroke-width="{}"/>"#,
        num(px),
    );
    for (i, compared) in paths.iter().enumerate() {
        draw_path(&mut out, i, paths.len(), compared.path, px);
    }
    if let Some((start, goal)) = ends {
        let r = (12.0 * px).max(1.0) / 2.0;
        let inside = |centre: f64, side: u32| disc_centre_inside(centre, r, side);
        for (id, cell, colour) in [("start", start, START), ("goal", goal, GOAL)] {
            let _ = writeln!(
                out,
                r#"<circle id="{id}" cx="{}" cy="{}" r="{}" {}/>"#,
                num(inside(cell.x as f64 + 0.5, w)),
                num(inside(cell.y as f64 + 0.5, h)),
                num(r),
                endpoint_paint(colour, px),
            );
        }
    }
    draw_title(&mut out, &title, band_width, MARGIN_PX, origin, px * k);
    draw_legend(
        &mut out,
        paths,
        &placed,
        MARGIN_PX + TITLE_ROW_PX,
        origin,
        px * k,
    );
    out.push_str("</svg>\n");
    out
}

/// Width of the `i`th of `n` paths, in pixels: down in equal steps to [`NARROWEST_PX`] for
/// the last, the first at most [`WIDEST_PX`].
fn width_px(i: usize, n: usize) -> f64 {
    let steps = n.saturating_sub(1).max(1) as f64;
    let step = MAX_STEP_PX.min((WIDEST_PX - NARROWEST_PX) / steps);
    NARROWEST_PX + step * n.saturating_sub(1 + i) as f64
}

fn draw_path(out: &mut String, i: usize, n: usize, path: &[Cell], px: f64) {
    if path.is_empty() {
        return;
    }
    let _ = write!(
        out,
        r#"<path id="variant-{i}" fill="none" stroke="{}" stroke-opacity="{PATH_OPACITY}" stroke-width="{}" stroke-linecap="round" stroke-linejoin="round" d=""#,
        compare_colour(i),
        num(width_px(i, n) * px),
    );
    for (k, c) in path.iter().enumerate() {
        let command = if k == 0 { 'M' } else { 'L' };
        let _ = write!(out, "{command}{} {}", c.x as f64 + 0.5, c.y as f64 + 0.5);
    }
    // A one-cell path is a dot: a zero-length segment that the round cap draws.
    if path.len() == 1 {
        out.push_str("h0");
    }
    out.push_str("\"/>\n");
}

/// Each entry's left edge in pixels and its row, wrapping as [`super::svg`]'s legend does;
/// and the number of rows.
fn legend_layout(paths: &[ComparedPath], width_px: f64) -> (Vec<(f64, usize)>, usize) {
    let (mut x, mut row) = (MARGIN_PX, 0);
    let mut placed = Vec::with_capacity(paths.len());
    for compared in paths {
        let item_w = SWATCH_PX + 5.0 + text_px(compared.name, LEGEND_FONT_PX);
        if x > MARGIN_PX && x + item_w > width_px - MARGIN_PX {
            (x, row) = (MARGIN_PX, row + 1);
        }
        placed.push((x, row));
        x += item_w + LEGEND_GAP_PX;
    }
    let rows = if placed.is_empty() { 0 } else { row + 1 };
    (placed, rows)
}

/// The legend: a swatch of each path's colour and width, then its name.
fn draw_legend(
    out: &mut String,
    paths: &[ComparedPath],
    placed: &[(f64, usize)],
    y0_px: f64,
    origin: (f64, f64),
    px: f64,
) {
    let x = |x_px: f64| num(origin.0 + x_px * px);
    let y = |y_px: f64| num(origin.1 + y_px * px);
    let _ = writeln!(
        out,
        r#"<g id="legend" font-family="sans-serif" font-size="{}">"#,
        num(LEGEND_FONT_PX * px)
    );
    for (i, (compared, &(left, row))) in paths.iter().zip(placed).enumerate() {
        let cy = y0_px + (row as f64 + 0.5) * LEGEND_ROW_PX;
        let _ = writeln!(
            out,
            r#"<path d="M{} {}h{}" fill="none" stroke="{}" stroke-width="{}"/><text x="{}" y="{}" fill="{TEXT}">{}</text>"#,
            x(left),
            y(cy),
            num(SWATCH_PX * px),
            compare_colour(i),
            num(width_px(i, paths.len()) * px),
            x(left + SWATCH_PX + 5.0),
            y(cy + 4.0),
            escape(compared.name),
        );
    }
    out.push_str("</g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_path_is_drawn_in_its_colour_and_named_in_the_legend() {
        // Row 1 blocked at x = 1 and 2.
        let grid = Grid::from_fn(4, 3, |x, y| !(y == 1 && (x == 1 || x == 2)));
        let first = [
            Cell::new(0, 0),
            Cell::new(1, 0),
            Cell::new(2, 0),
            Cell::new(3, 0),
        ];
        let second = [Cell::new(0, 0), Cell::new(0, 1), Cell::new(1, 2)];
        let paths = [
            ComparedPath {
                name: "astar",
                path: &first,
            },
            ComparedPath {
                name: "a <b>",
                path: &second,
            },
            ComparedPath {
                name: "none",
                path: &[],
            },
        ];
        let image = compare_svg(&grid, Some((Cell::new(0, 0), Cell::new(3, 0))), &paths);
        assert!(
            image.contains(r##"id="variant-0" fill="none" stroke="#d7191c""##),
            "{image}"
        );
        assert!(image.contains(r##"id="variant-1" fill="none" stroke="#377eb8""##));
        assert!(image.contains("M0.5 0.5L1.5 0.5L2.5 0.5L3.5 0.5\""));
        assert!(!image.contains("variant-2"), "an empty path is not drawn");
        assert!(image.contains(">a &lt;b&gt;</text>"), "names are escaped");
        assert!(image.contains(">none</text>"));
        assert!(image.contains(r#"<circle id="start""#) && image.contains(r#"<circle id="goal""#));
        assert!(!compare_svg(&grid, None, &paths).contains(r#"id="start""#));
    }
}
