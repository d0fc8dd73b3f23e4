//! SVG pictures of a plan in the style of the paper's figures (Fig. 11 and 14): the map, the
//! cells each search side expanded, start and goal, the raw path and the smoothed curve.
//!
//! The picture is drawn in cell units — the `viewBox` is the map, one unit per cell, row 0 on
//! top as in the map text — and scaled to pixels only by the `width`/`height` attributes, so
//! coordinates stay short. Line widths and marker sizes are set in pixels and converted, so
//! they look the same on a 20 × 20 and an 8192 × 8192 map.

use crate::grid::{Cell, Grid};
use std::collections::HashSet;
use std::fmt::Write as _;

/// Cell size for small maps, in pixels.
const CELL_PX: f64 = 10.0;
/// Largest picture side, in pixels; larger maps get smaller cells.
const MAX_SIDE_PX: f64 = 1600.0;
/// Maps with a side longer than this get no grid lines: they would be denser than the pixels.
const GRID_LINES_UP_TO: u32 = 100;
/// Height of the title band, in pixels.
const TITLE_PX: f64 = 24.0;

/// Everything one picture shows. Empty slices and `None` draw nothing.
#[derive(Debug, Clone, Copy)]
pub struct Picture<'a> {
    /// The map: free cells white, blocked cells dark.
    pub grid: &'a Grid,
    /// Start cell, filled green.
    pub start: Cell,
    /// Goal cell, filled blue.
    pub goal: Cell,
    /// The raw path, drawn as a red polyline through the cell centres.
    pub path: &'a [Cell],
    /// The smoothed curve in cell coordinates (centres at integers), drawn green.
    pub smoothed: Option<&'a [(f64, f64)]>,
    /// Cells the forward search expanded, marked with small green circles.
    pub expanded_forward: &'a [Cell],
    /// Cells the backward search expanded, marked with small blue triangles.
    pub expanded_backward: &'a [Cell],
    /// A caption above the map.
    pub title: Option<&'a str>,
}

/// The picture as a standalone SVG document.
///
/// Maps up to 160 cells on a side get 10-pixel cells; larger ones are scaled down to keep the
/// picture within about 1600 pixels. Blocked cells are drawn as merged horizontal runs in one
/// `<path>`. When a map has more cells than the picture has pixels, each k × k block of cells
/// becomes one drawn cell (blocked if most of it is) and expanded-cell markers are drawn once
/// per block, so the file stays a few megabytes at most whatever the map size. Time O(W·H)
/// plus the number of path points and markers.
pub fn svg(picture: &Picture) -> String {
    let grid = picture.grid;
    let (w, h) = (grid.width(), grid.height());
    let side = w.max(h).max(1) as f64;
    let cell_px = CELL_PX.min(MAX_SIDE_PX / side);
    let block = (1.0 / cell_px).ceil() as u32;
    // One pixel expressed in cell units: widths and sizes below are given in pixels.
    let px = 1.0 / cell_px;
    let band = if picture.title.is_some() {
        TITLE_PX * px
    } else {
        0.0
    };

    let mut out = String::new();
    let _ = write!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 {} {} {}">"#,
        num(w as f64 * cell_px),
        num((h as f64 + band) * cell_px),
        num(-band),
        w,
        num(h as f64 + band),
    );
    out.push('\n');
    if let Some(title) = picture.title {
        let title = escape(title);
        let _ = writeln!(out, "<title>{title}</title>");
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-family="sans-serif" font-size="{}">{title}</text>"#,
            num(4.0 * px),
            num(-band + 17.0 * px),
            num(14.0 * px),
        );
    }
    let _ = writeln!(out, r##"<rect width="{w}" height="{h}" fill="#fff"/>"##);
    draw_blocked(&mut out, grid, block);
    if w.max(h) <= GRID_LINES_UP_TO {
        draw_grid_lines(&mut out, w, h, 0.5 * px);
    }
    draw_markers(&mut out, picture, block, px);
    for (id, cell, colour) in [
        ("start", picture.start, "#1a9641"),
        ("goal", picture.goal, "#2166ac"),
    ] {
        // At least 4 pixels wide, so the endpoints stay visible on a huge map.
        let size = (4.0 * px).max(1.0);
        let offset = (size - 1.0) / 2.0;
        let _ = writeln!(
            out,
            r#"<rect id="{id}" x="{}" y="{}" width="{}" height="{}" fill="{colour}"/>"#,
            num(cell.x as f64 - offset),
            num(cell.y as f64 - offset),
            num(size),
            num(size),
        );
    }
    let centres: Vec<(f64, f64)> = picture
        .path
        .iter()
        .map(|c| (c.x as f64, c.y as f64))
        .collect();
    draw_polyline(&mut out, "path", &centres, "#d7191c", 2.0 * px);
    if let Some(curve) = picture.smoothed {
        draw_polyline(&mut out, "smoothed", curve, "#1a9641", 1.5 * px);
    }
    out.push_str("</svg>\n");
    out
}

/// Blocked cells (or mostly blocked `block × block` blocks) as horizontal runs, one subpath
/// per run: `M x y h len v height h −len z`.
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
    out.push_str(r##"<path fill="#333" shape-rendering="crispEdges" d=""##);
    let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
    for by in 0..bh {
        let height = block.min(h - by * block);
        let mut bx = 0;
        while bx < bw {
            if !blocked(bx, by) {
                bx += 1;
                continue;
            }
            let run_start = bx;
            while bx < bw && blocked(bx, by) {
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
    out.push_str("\"/>\n");
}

/// Thin lines along every cell boundary.
fn draw_grid_lines(out: &mut String, w: u32, h: u32, width: f64) {
    let _ = write!(
        out,
        r##"<path fill="none" stroke="#bbb" stroke-width="{}" d=""##,
        num(width)
    );
    for x in 0..=w {
        let _ = write!(out, "M{x} 0V{h}");
    }
    for y in 0..=h {
        let _ = write!(out, "M0 {y}H{w}");
    }
    out.push_str("\"/>\n");
}

/// Green circles on forward-expanded cells, blue triangles on backward-expanded ones, each
/// drawn once per displayed block.
fn draw_markers(out: &mut String, picture: &Picture, block: u32, px: f64) {
    let size = 0.3 * block as f64;
    let stroke = num(px);
    // The centre of the displayed block holding each cell, once per block. A block is
    // `block` cells of the viewBox, where cell (x, y) spans [x, x + 1] × [y, y + 1].
    let centres = |cells: &[Cell]| -> Vec<(f64, f64)> {
        let mut seen = HashSet::new();
        cells
            .iter()
            .filter(|c| seen.insert((c.x / block, c.y / block)))
            .map(|c| {
                let centre = |v: u32| (v / block * block) as f64 + block as f64 / 2.0;
                (centre(c.x), centre(c.y))
            })
            .collect()
    };
    let forward = centres(picture.expanded_forward);
    if !forward.is_empty() {
        let _ = writeln!(
            out,
            r##"<g id="forward" fill="none" stroke="#1a9641" stroke-width="{stroke}">"##
        );
        for (x, y) in forward {
            let _ = writeln!(
                out,
                r#"<circle cx="{}" cy="{}" r="{}"/>"#,
                num(x),
                num(y),
                num(size)
            );
        }
        out.push_str("</g>\n");
    }
    let backward = centres(picture.expanded_backward);
    if !backward.is_empty() {
        let _ = write!(
            out,
            r##"<path id="backward" fill="none" stroke="#2166ac" stroke-width="{stroke}" d=""##
        );
        let (dx, dy) = (size * 0.866, size * 0.5);
        for (x, y) in backward {
            let _ = write!(
                out,
                "M{} {}L{} {}L{} {}Z",
                num(x),
                num(y - size),
                num(x + dx),
                num(y + dy),
                num(x - dx),
                num(y + dy),
            );
        }
        out.push_str("\"/>\n");
    }
}

/// A polyline through `points` (cell coordinates, centres at integers); nothing when empty.
fn draw_polyline(out: &mut String, id: &str, points: &[(f64, f64)], colour: &str, width: f64) {
    if points.is_empty() {
        return;
    }
    let _ = write!(
        out,
        r#"<polyline id="{id}" fill="none" stroke="{colour}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round" points=""#,
        num(width)
    );
    for (i, &(x, y)) in points.iter().enumerate() {
        let sep = if i == 0 { "" } else { " " };
        // The viewBox puts cell (x, y)'s corner at (x, y); its centre is half a cell in.
        let _ = write!(out, "{sep}{},{}", num(x + 0.5), num(y + 0.5));
    }
    out.push_str("\"/>\n");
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

    /// The `points` of the polyline with `id`, as pairs.
    fn polyline_points(svg: &str, id: &str) -> Vec<(f64, f64)> {
        let at = svg
            .find(&format!(r#"<polyline id="{id}""#))
            .expect("no polyline");
        let attr = &svg[at..][svg[at..].find("points=\"").unwrap() + 8..];
        let points = &attr[..attr.find('"').unwrap()];
        points
            .split(' ')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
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
        assert!(svg.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" width="120" height="#));
        assert!(svg.contains(r#"viewBox="0 -2.4 12 10.4""#));
        assert!(svg.trim_end().ends_with("</svg>"));
        let tags = balanced_tags(&svg);
        assert_eq!(tags.iter().filter(|t| *t == "svg").count(), 1);
        assert_eq!(
            tags.iter().filter(|t| *t == "circle").count(),
            2,
            "repeats drawn once"
        );
        assert!(svg.contains("<title>A* &amp; &lt;friends&gt;</title>"));
        assert_eq!(svg.matches(r#"id="start""#).count(), 1);
        assert_eq!(svg.matches(r#"id="goal""#).count(), 1);
        // Row 0 on top: the goal (11, 6) sits in the seventh row from the top.
        assert!(svg.contains(r##"<rect id="goal" x="11" y="6" width="1" height="1""##));
        let points = polyline_points(&svg, "path");
        assert_eq!(points.len(), path.len());
        assert_eq!(points[0], (0.5, 0.5));
        assert_eq!(polyline_points(&svg, "smoothed")[1], (3.0, 3.25));
        // Column 5 is blocked in rows 0..6: one run per row, six in all, plus grid lines.
        assert_eq!(svg.matches("h1v1h-1z").count(), 6);
        assert!(svg.contains(r##"stroke="#bbb""##));
    }

    #[test]
    fn optional_parts_are_left_out() {
        let (grid, _) = sample();
        let svg = svg(&Picture {
            grid: &grid,
            start: Cell::new(0, 0),
            goal: Cell::new(11, 7),
            path: &[],
            smoothed: None,
            expanded_forward: &[],
            expanded_backward: &[],
            title: None,
        });
        balanced_tags(&svg);
        assert!(svg.contains(r#"viewBox="0 0 12 8""#));
        for absent in ["<polyline", "<title", "<circle", r#"id="backward""#] {
            assert!(!svg.contains(absent), "{absent}");
        }
        assert_eq!(svg.matches(r#"id="start""#).count(), 1);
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
        assert!(svg.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" width="1600""#));
        assert!(
            !svg.contains(r##"stroke="#bbb""##),
            "no grid lines on a big map"
        );
        // Blocks of 3 × 3 cells: 100 block rows, each with 20 merged runs (one per stripe).
        assert_eq!(svg.matches("h-").count(), 100 * 20);
        // Markers once per block: 4000 cells in one row of 3-cell blocks.
        assert_eq!(svg.matches("<circle").count(), 1334);
        assert_eq!(polyline_points(&svg, "path").len(), 4000);
        assert!(svg.len() < 400_000, "{} bytes", svg.len());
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
