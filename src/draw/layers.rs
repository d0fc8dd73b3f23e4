//! The map's layers, in the order they are painted: grid lines, shaded expanded runs,
//! obstacles, expanded-cell markers, and the raw path and smoothed curve (their geometry in
//! `<defs>`, drawn by `<use>` with halo and paint).

use super::format::num;
use super::style::{
    backward_shape, forward_shape, Style, BACKWARD, BLOCKED, FORWARD, GRID_LINE, PATH,
};
use crate::grid::{Cell, Grid};
use std::fmt::Write as _;

/// The polylines' geometry, drawn by the `<use>` elements of [`draw_lines`] (once as a halo,
/// once in colour), and the dot marked on the raw path's vertices.
pub(super) fn draw_defs(
    out: &mut String,
    path: &[Cell],
    curve: Option<&[(f64, f64)]>,
    style: &Style,
) {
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
pub(super) fn draw_lines(out: &mut String, path: bool, curve: bool, style: &Style) {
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
pub(super) fn draw_grid_lines(out: &mut String, w: u32, h: u32, px: f64) {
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

/// Rectangles covering the `block × block` blocks for which `set(bx, by)` holds: runs merged
/// along each block row, then runs of the same extent on consecutive rows merged into one
/// rectangle, one subpath each (`m dx dy h width v height h −width z`, in cell units).
///
/// The second merge is what keeps shading that follows walls small: the bands along a wall
/// are the same on every row the wall spans. Rectangles are written as they close, so the
/// order is by bottom edge, then left edge. Time O(blocks).
pub(super) fn write_rects(
    out: &mut String,
    w: u32,
    h: u32,
    block: u32,
    mut set: impl FnMut(u32, u32) -> bool,
) {
    let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
    // Rectangles still growing downwards: (first block column, end column, first block row),
    // left to right; and the runs of the current row.
    let mut open: Vec<(u32, u32, u32)> = Vec::new();
    let mut row: Vec<(u32, u32)> = Vec::new();
    // Each subpath but the first moves relative to the previous one's corner, where its `z`
    // left the pen: shorter numbers, as neighbouring rectangles close one after the other.
    let mut pen: Option<(i64, i64)> = None;
    let mut close = |out: &mut String, (x0, x1, y0): (u32, u32, u32), y1: u32| {
        let (x0, x1) = (x0 * block, (x1 * block).min(w));
        let (y0, y1) = (y0 * block, (y1 * block).min(h));
        let _ = match pen.replace((x0 as i64, y0 as i64)) {
            None => write!(out, "M{x0} {y0}"),
            Some((px, py)) => write!(out, "m{} {}", x0 as i64 - px, y0 as i64 - py),
        };
        let _ = write!(out, "h{}v{}h-{}z", x1 - x0, y1 - y0, x1 - x0);
    };
    for by in 0..=bh {
        row.clear();
        let mut bx = 0;
        while by < bh && bx < bw {
            if !set(bx, by) {
                bx += 1;
                continue;
            }
            let run_start = bx;
            while bx < bw && set(bx, by) {
                bx += 1;
            }
            row.push((run_start, bx));
        }
        // Both lists are sorted and free of overlaps: walk them together, extending the open
        // rectangles a run of this row matches exactly and closing the others.
        let mut next = Vec::with_capacity(row.len());
        let mut runs = row.iter().peekable();
        for &rect in &open {
            while let Some(&(x0, x1)) = runs.next_if(|&&(x0, _)| x0 < rect.0) {
                next.push((x0, x1, by));
            }
            if runs.next_if(|&&run| run == (rect.0, rect.1)).is_some() {
                next.push(rect);
            } else {
                close(out, rect, by);
            }
        }
        next.extend(runs.map(|&(x0, x1)| (x0, x1, by)));
        open = next;
    }
}

/// Blocked cells (or mostly blocked `block × block` blocks) as merged runs in one path.
pub(super) fn draw_blocked(out: &mut String, grid: &Grid, block: u32) {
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
pub(super) fn draw_expanded_runs(out: &mut String, grid: &Grid, style: &Style, block: u32) {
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
pub(super) fn draw_markers(out: &mut String, style: &Style) {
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

#[cfg(test)]
mod tests {
    use super::write_rects;

    #[test]
    fn rects_merge_along_rows_then_down_columns() {
        // A 5 × 5 map in 2 × 2 blocks (3 × 3 of them, the last row and column one cell wide):
        // block rows 0 and 1 hold the same run over block columns 0..2, block row 2 another.
        let set = |bx: u32, by: u32| if by < 2 { bx < 2 } else { bx >= 1 };
        let mut out = String::new();
        write_rects(&mut out, 5, 5, 2, set);
        assert_eq!(out, "M0 0h4v4h-4zm2 4h3v1h-3z");
        // Nothing set, nothing written; a full map is one rectangle.
        let mut out = String::new();
        write_rects(&mut out, 5, 5, 2, |_, _| false);
        assert_eq!(out, "");
        write_rects(&mut out, 7, 3, 1, |_, _| true);
        assert_eq!(out, "M0 0h7v3h-7z");
        // A rectangle closes when its run stops; the one beside it grows on.
        let mut out = String::new();
        write_rects(&mut out, 3, 3, 1, |x, y| {
            (x, y) == (0, 0) || (x == 2 && y < 2)
        });
        assert_eq!(out, "M0 0h1v1h-1zm2 0h1v2h-1z");
    }
}
