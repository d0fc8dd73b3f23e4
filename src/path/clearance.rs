//! The exact collision check of a polyline in cell coordinates against a grid: every segment
//! against every cell it could cross (a supercover walk), deciding "enters the open interior of
//! a blocked cell" without rounding.
//!
//! Cell `(x, y)` is the closed square `[x − ½, x + ½] × [y − ½, y + ½]`. A segment is clear when
//! it stays inside the map's closed rectangle `[−½, w − ½] × [−½, h − ½]` and no point of it lies
//! in the open interior of a blocked cell: running along a blocked cell's edge or through its
//! corner is allowed (a diagonal step under the paper's corner rule does exactly that), going
//! in by any amount — 10⁻¹² or one unit in the last place — is not.

use super::orient::orientation;
use crate::grid::{Cell, Grid};
use std::cmp::Ordering;

/// A point in cell coordinates (cell centres at whole numbers).
type Point = (f64, f64);

/// Whether the closed segment `p → q` stays on the map and out of the open interior of every
/// blocked cell, decided exactly for any `f64` inputs (a non-finite coordinate is never clear).
///
/// The walk visits, column by column over the segment's extent, the rows the segment spans in
/// that column, so every cell the segment touches — including the corner-touch cases where it
/// passes exactly through a lattice corner. The columns (and the rows of the bounding box) are
/// exact: cell `i`'s open interval `(i − ½, i + ½)` meets `[lo, hi]` only if
/// `round(lo) ≤ i ≤ round(hi)`, and `f64::round` does not round in the inexact sense (its ties
/// go away from zero, which can only add a cell the exact test then clears). The rows within a
/// column come from the segment's y at the column's sides, computed in `f64`: with `u = 2⁻⁵³`
/// that y is off by at most `13u·(|p.y| + |q.y|)`, and the span is widened by
/// [`ROW_SLACK`]` · (1 + |p.y| + |q.y|)`, thousands of times more, before rounding the same way.
/// Free cells are skipped after one bit lookup; each blocked one is decided exactly by
/// [`enters_cell`].
///
/// Complexity: O(columns + rows) cells visited, where columns and rows are those of the
/// segment's bounding box; a segment of the sampled curves (≤ 0.1 cells long) visits at most 4.
pub fn segment_clear(grid: &Grid, p: Point, q: Point) -> bool {
    if !(p.0.is_finite() && p.1.is_finite() && q.0.is_finite() && q.1.is_finite()) {
        return false;
    }
    if !(on_map(grid, p) && on_map(grid, q)) {
        return false; // the map is convex: both ends on it keep the whole segment on it
    }
    let (x_lo, x_hi) = (p.0.min(q.0), p.0.max(q.0));
    let (y_lo, y_hi) = (p.1.min(q.1), p.1.max(q.1));
    // Both ends are on the map, so the rounded values are within −1 ..= width (or height).
    let row = |y: f64| (y.round() as i64).clamp(0, grid.height() as i64 - 1);
    let column = |x: f64| (x.round() as i64).clamp(0, grid.width() as i64 - 1);
    let (row_lo, row_hi) = (row(y_lo), row(y_hi));
    let slack = ROW_SLACK * (1.0 + p.1.abs() + q.1.abs());
    for i in column(x_lo)..=column(x_hi) {
        let (y_a, y_b) = y_span_in_column(p, q, i as f64, (x_lo, x_hi), (y_lo, y_hi));
        let rows = row(y_a.min(y_b) - slack).max(row_lo)..=row(y_a.max(y_b) + slack).min(row_hi);
        for j in rows {
            let blocked = !grid.is_free(Cell::new(i as u32, j as u32));
            if blocked && enters_cell(p, q, i, j) {
                return false;
            }
        }
    }
    true
}

/// 2⁻⁴⁰: the relative widening of a column's row span, against an `f64` error below 2⁻⁴⁹.
const ROW_SLACK: f64 = 1.0 / (1u64 << 40) as f64;

/// Whether every segment of `points` passes [`segment_clear`]; a single point is checked as a
/// segment of length zero, and no points are clear.
pub fn polyline_clear(grid: &Grid, points: &[Point]) -> bool {
    match points {
        [only] => segment_clear(grid, *only, *only),
        _ => points.windows(2).all(|w| segment_clear(grid, w[0], w[1])),
    }
}

fn on_map(grid: &Grid, (x, y): Point) -> bool {
    // Exact: n − 0.5 is representable for every u32 n, and comparisons do not round.
    (-0.5..=grid.width() as f64 - 0.5).contains(&x)
        && (-0.5..=grid.height() as f64 - 0.5).contains(&y)
}

/// The segment's y at the two sides of column `i`'s slab `[i − ½, i + ½]`, clipped to the
/// segment: approximate, for choosing rows only.
fn y_span_in_column(
    p: Point,
    q: Point,
    i: f64,
    (x_lo, x_hi): (f64, f64),
    (y_lo, y_hi): (f64, f64),
) -> (f64, f64) {
    let dx = q.0 - p.0;
    if dx == 0.0 {
        return (y_lo, y_hi);
    }
    let y_at = |x: f64| p.1 + ((x - p.0) / dx).clamp(0.0, 1.0) * (q.1 - p.1);
    (y_at((i - 0.5).max(x_lo)), y_at((i + 0.5).min(x_hi)))
}

/// Whether some point of the closed segment `p → q` lies in the open interior of cell `(i, j)`.
///
/// The separating-axis theorem, for a closed segment and an open square: they are disjoint iff
/// a line separates them weakly (the square may touch it), and for two convex polygons the
/// candidate directions are the edge normals of both — here the two axes and the segment's own
/// normal. So the segment stays out iff its x-range ends at or before the cell's left edge (or
/// starts at or after its right edge), likewise in y, or all four corners of the cell lie on one
/// closed side of the segment's line. The axis tests compare `f64`s with `i ± 0.5`, which is
/// exact. For the line it is enough to look at the two corners farthest along the line's normal
/// either way, decided by the exact [`orientation`]. A segment of length zero has no normal: the
/// axis tests alone decide whether the point is inside.
fn enters_cell(p: Point, q: Point, i: i64, j: i64) -> bool {
    let (left, right) = (i as f64 - 0.5, i as f64 + 0.5);
    let (bottom, top) = (j as f64 - 0.5, j as f64 + 0.5);
    let separated_on_axes = p.0.max(q.0) <= left
        || p.0.min(q.0) >= right
        || p.1.max(q.1) <= bottom
        || p.1.min(q.1) >= top;
    if separated_on_axes {
        return false;
    }
    if p == q {
        return true;
    }
    // orientation(p, q, c) grows along (−dy, dx) in c; the signs of dx and dy are exact.
    let (rightward, upward) = (q.0 > p.0, q.1 > p.1);
    let most_left = (
        if upward { left } else { right },
        if rightward { top } else { bottom },
    );
    let most_right = (
        if upward { right } else { left },
        if rightward { bottom } else { top },
    );
    orientation(p, q, most_left) == Ordering::Greater
        && orientation(p, q, most_right) == Ordering::Less
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map from rows, `@` blocked, row 0 first.
    fn grid(rows: &[&str]) -> Grid {
        let h = rows.len() as u32;
        let w = rows[0].len() as u32;
        Grid::from_fn(w, h, |x, y| rows[y as usize].as_bytes()[x as usize] != b'@')
    }

    /// The next `f64` above `v` (`f64::next_up` is newer than the crate's MSRV).
    fn up(v: f64) -> f64 {
        match v {
            0.0 => f64::from_bits(1),
            _ if v > 0.0 => f64::from_bits(v.to_bits() + 1),
            _ => f64::from_bits(v.to_bits() - 1),
        }
    }

    fn down(v: f64) -> f64 {
        -up(-v)
    }

    #[test]
    fn grazing_an_edge_is_allowed_entering_is_not() {
        let g = grid(&["...", ".@.", "..."]); // (1, 1) blocked: [0.5, 1.5]²
        assert!(
            segment_clear(&g, (0.0, 0.5), (2.0, 0.5)),
            "along its edge y = 0.5"
        );
        assert!(
            segment_clear(&g, (0.5, 0.0), (0.5, 2.0)),
            "along its left edge"
        );
        assert!(
            segment_clear(&g, (0.5, 0.5), (1.5, 0.5)),
            "edge to edge exactly"
        );
        assert!(
            !segment_clear(&g, (0.0, up(0.5)), (2.0, up(0.5))),
            "one ulp in"
        );
        assert!(
            segment_clear(&g, (0.0, down(0.5)), (2.0, down(0.5))),
            "one ulp out"
        );
        assert!(!segment_clear(&g, (0.0, 0.5 + 1e-12), (2.0, 0.5 + 1e-12)));
        assert!(!segment_clear(&g, (0.5 + 1e-12, 0.0), (0.5 + 1e-12, 2.0)));
        // Slanted, dipping 1e-12 below the top edge at its middle only.
        assert!(!segment_clear(&g, (0.0, 0.5), (1.0, 0.5 + 2e-12)));
        assert!(segment_clear(&g, (0.0, 0.5), (1.0, 0.5 - 2e-12)));
        // Ending exactly on the edge, or one ulp inside.
        assert!(segment_clear(&g, (1.0, 0.0), (1.0, 0.5)));
        assert!(!segment_clear(&g, (1.0, 0.0), (1.0, up(0.5))));
        assert!(!segment_clear(&g, (1.0, 1.0), (1.0, 1.0)), "a point inside");
        assert!(
            segment_clear(&g, (0.5, 0.5), (0.5, 0.5)),
            "a point on the corner"
        );
    }

    #[test]
    fn through_a_corner_exactly() {
        let g = grid(&["...", "...", ".@."]); // (1, 2) blocked: [0.5, 1.5] × [1.5, 2.5]
                                              // (0, 2) -> (2, 0) passes exactly through (0.5, 1.5), the blocked cell's corner.
        assert!(segment_clear(&g, (0.0, 2.0), (2.0, 0.0)));
        assert!(segment_clear(&g, (2.0, 0.0), (0.0, 2.0)));
        // The same line moved one ulp toward the cell enters it; away does not.
        assert!(!segment_clear(&g, (0.0, up(2.0)), (2.0, up(0.0))));
        assert!(segment_clear(&g, (0.0, down(2.0)), (2.0, 0.0)));
        // Starting or ending exactly on the corner.
        assert!(segment_clear(&g, (0.5, 1.5), (2.0, 0.0)));
        assert!(segment_clear(&g, (0.0, 2.0), (0.5, 1.5)));
        assert!(!segment_clear(&g, (0.5, 1.5), (1.0, 2.0)), "into the cell");
    }

    #[test]
    fn diagonal_between_two_blocked_diagonal_cells() {
        // (1, 0) and (0, 1) blocked: the diagonal (0, 0) -> (1, 1) squeezes through the point
        // they share and touches both only there (legal under neither corner rule, but clear).
        let g = grid(&[".@", "@."]);
        assert!(segment_clear(&g, (0.0, 0.0), (1.0, 1.0)));
        assert!(!segment_clear(&g, (0.0, 0.0), (1.0, up(1.0))));
        assert!(!segment_clear(&g, (0.0, 0.0), (up(1.0), 1.0)));
        assert!(!segment_clear(&g, (0.0, 1e-12), (1.0, 1.0)));
        // The other diagonal runs through both blocked cells.
        assert!(!segment_clear(&g, (1.0, 0.0), (0.0, 1.0)));
    }

    #[test]
    fn long_segments() {
        // A 2000-cell corridor with one blocked cell high in the middle of the wall beside it.
        let mut rows = vec![".".repeat(2000); 3];
        rows[0].replace_range(1000..1001, "@");
        let g = grid(&rows.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(segment_clear(&g, (0.0, 1.0), (1999.0, 1.0)));
        assert!(
            segment_clear(&g, (0.0, 0.5), (1999.0, 0.5)),
            "grazing its edge"
        );
        // Sloping away from the edge by 1e-9 over 2000 cells: inside (1000, 0) by 5e-10 there.
        assert!(!segment_clear(&g, (0.0, 0.5), (1999.0, 0.5 - 1e-9)));
        assert!(segment_clear(&g, (0.0, 0.5), (1999.0, 0.5 + 1e-9)));
        // Steep and long: a vertical-ish segment down a 1 × 2000 map.
        let column = Grid::from_fn(1, 2000, |_, _| true);
        assert!(segment_clear(&column, (-0.5, 0.0), (0.5, 1999.0)));
        assert!(
            !segment_clear(&column, (down(-0.5), 0.0), (0.5, 1999.0)),
            "off the map"
        );
    }

    /// Segments between a point a few units in the last place off the diagonal y = x near
    /// (0.5, 0.5) and a point of it far away, passing the corner (12.5, 12.5) of the blocked
    /// cell (13, 12): they enter the cell exactly when the near point lies below the diagonal
    /// (`y < x`). This is the classroom example of `orient.rs`, where plain `f64` arithmetic
    /// gets the side wrong.
    #[test]
    fn hair_off_a_long_diagonal() {
        let g = Grid::from_fn(26, 26, |x, y| (x, y) != (13, 12));
        let ulp = up(0.5) - 0.5;
        for i in 0..32 {
            for j in 0..32 {
                let p = (0.5 + i as f64 * ulp, 0.5 + j as f64 * ulp);
                for far in [(24.0, 24.0), (14.0, 14.0)] {
                    assert_eq!(segment_clear(&g, p, far), j >= i, "{i} {j} {far:?}");
                    assert_eq!(
                        segment_clear(&g, far, p),
                        j >= i,
                        "{i} {j} {far:?} reversed"
                    );
                }
            }
        }
    }

    #[test]
    fn the_map_edge_may_be_touched_not_crossed() {
        let g = grid(&["..", ".."]);
        assert!(segment_clear(&g, (-0.5, -0.5), (1.5, 1.5)));
        assert!(segment_clear(&g, (-0.5, 0.0), (-0.5, 1.0)));
        assert!(!segment_clear(&g, (down(-0.5), 0.0), (0.0, 0.0)));
        assert!(!segment_clear(&g, (0.0, 0.0), (0.0, up(1.5))));
        assert!(!segment_clear(&g, (f64::NAN, 0.0), (0.0, 0.0)));
        assert!(!segment_clear(&g, (0.0, 0.0), (f64::INFINITY, 0.0)));
    }

    #[test]
    fn polylines() {
        let g = grid(&["...", ".@.", "..."]);
        assert!(polyline_clear(&g, &[]));
        assert!(polyline_clear(&g, &[(0.0, 0.0)]));
        assert!(!polyline_clear(&g, &[(1.0, 1.0)]));
        let around = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 0.0)];
        assert!(polyline_clear(&g, &around));
        let cut = [(0.0, 0.0), (2.0, 0.0), (0.0, 2.0)];
        assert!(!polyline_clear(&g, &cut));
    }
}
