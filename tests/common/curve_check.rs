//! The judge of smoothed curves: whether a polyline in cell coordinates stays out of every
//! blocked cell, decided in exact rational arithmetic.
//!
//! The rule (the crate's `smoothed` contract): cell `(x, y)` is the closed square
//! `[x − ½, x + ½] × [y − ½, y + ½]`; no point of any segment may lie in the open interior of a
//! blocked cell, and every point must lie on the map (its closed rectangle). Touching a blocked
//! cell's edge or corner is allowed.
//!
//! Why separate from the crate: the crate decides the same question with a separating-axis
//! test and an exact orientation sign built from integer mantissas. This checker shares none of
//! that. It clips each segment against each nearby blocked cell the Liang–Barsky way — the
//! parameter interval where the point is strictly inside the square on x, the one on y, and
//! `[0, 1]` — with every f64 turned into the exact `BigRational` it denotes (an f64 is a dyadic
//! rational, so the conversion loses nothing) and every operation exact. Slow, but nothing in it
//! can round. Only the choice of which cells to look at uses f64, and it is generous (one cell
//! of slack on every side, then a bounding-box test made of exact f64 comparisons).

use super::check::Occupancy;
use num_bigint::BigInt;
use num_rational::BigRational;

/// A point in cell coordinates.
pub type Point = (f64, f64);

/// The first way `points` breaks the rule, or `Ok` when no segment enters a blocked cell or
/// leaves the map. A single point is checked as a segment of length zero.
pub fn check_polyline(map: &(impl Occupancy + ?Sized), points: &[Point]) -> Result<(), String> {
    if let Some(p) = points
        .iter()
        .find(|p| !(p.0.is_finite() && p.1.is_finite()))
    {
        return Err(format!("point {p:?} is not finite"));
    }
    let (width, height) = map.size();
    if let Some(p) = points.iter().find(|p| !on_map(**p, width, height)) {
        return Err(format!("point {p:?} is off the {width} × {height} map"));
    }
    let pairs: Vec<(Point, Point)> = match points {
        [only] => vec![(*only, *only)],
        _ => points.windows(2).map(|w| (w[0], w[1])).collect(),
    };
    for (k, &(p, q)) in pairs.iter().enumerate() {
        if let Some((x, y)) = blocked_cells_near(map, p, q).find(|&c| enters(p, q, c)) {
            let depth = depth_inside(p, q, (x, y));
            return Err(format!(
                "segment {k}: {p:?} -> {q:?} enters blocked cell ({x}, {y}) by {depth:e} cells"
            ));
        }
    }
    Ok(())
}

/// How far `points` gets into blocked cells: the largest depth (distance to the nearest edge of
/// the cell, measured inside it) over every segment and blocked cell it enters, or `None` when it
/// enters none. In f64, for reports only; [`check_polyline`] is the exact judge.
pub fn deepest_intrusion(map: &(impl Occupancy + ?Sized), points: &[Point]) -> Option<f64> {
    let mut deepest: Option<f64> = None;
    for w in points.windows(2) {
        for cell in blocked_cells_near(map, w[0], w[1]).filter(|&c| enters(w[0], w[1], c)) {
            let depth = depth_inside(w[0], w[1], cell);
            deepest = Some(deepest.map_or(depth, |d| d.max(depth)));
        }
    }
    deepest
}

fn on_map((x, y): Point, width: i64, height: i64) -> bool {
    (-0.5..=width as f64 - 0.5).contains(&x) && (-0.5..=height as f64 - 0.5).contains(&y)
}

/// Blocked on-map cells whose closed square meets the segment's bounding box.
fn blocked_cells_near<'a>(
    map: &'a (impl Occupancy + ?Sized),
    p: Point,
    q: Point,
) -> impl Iterator<Item = (i64, i64)> + 'a {
    let (x_lo, x_hi) = (p.0.min(q.0), p.0.max(q.0));
    let (y_lo, y_hi) = (p.1.min(q.1), p.1.max(q.1));
    let (width, height) = map.size();
    let columns = (x_lo.floor() as i64 - 1).max(0)..=(x_hi.ceil() as i64 + 1).min(width - 1);
    let rows = (y_lo.floor() as i64 - 1).max(0)..=(y_hi.ceil() as i64 + 1).min(height - 1);
    rows.flat_map(move |y| columns.clone().map(move |x| (x, y)))
        .filter(move |&(x, y)| {
            // i ± 0.5 is exact for these sizes, and comparisons of f64 are exact.
            let (xf, yf) = (x as f64, y as f64);
            x_hi > xf - 0.5 && x_lo < xf + 0.5 && y_hi > yf - 0.5 && y_lo < yf + 0.5
        })
        .filter(move |&(x, y)| !map.is_free(x, y))
}

fn exact(v: f64) -> BigRational {
    BigRational::from_float(v).expect("finite coordinates were checked first")
}

fn half_integer(twice: i64) -> BigRational {
    BigRational::new(BigInt::from(twice), BigInt::from(2))
}

/// The open interval of `t` (bounds `None` = unbounded) where `lo < a + t·d < hi`, or `None`
/// when no `t` gives that.
type Interval = (Option<BigRational>, Option<BigRational>);

fn strictly_between(
    a: &BigRational,
    d: &BigRational,
    lo: &BigRational,
    hi: &BigRational,
) -> Option<Interval> {
    let zero = BigRational::from_integer(BigInt::from(0));
    if *d == zero {
        return (lo < a && a < hi).then_some((None, None));
    }
    let (t1, t2) = ((lo - a) / d, (hi - a) / d);
    Some(if t1 < t2 {
        (Some(t1), Some(t2))
    } else {
        (Some(t2), Some(t1))
    })
}

/// Whether some point of the closed segment `p → q` is strictly inside cell `(x, y)`.
fn enters(p: Point, q: Point, (x, y): (i64, i64)) -> bool {
    let (px, py, qx, qy) = (exact(p.0), exact(p.1), exact(q.0), exact(q.1));
    let (dx, dy) = (&qx - &px, &qy - &py);
    let Some(on_x) = strictly_between(&px, &dx, &half_integer(2 * x - 1), &half_integer(2 * x + 1))
    else {
        return false;
    };
    let Some(on_y) = strictly_between(&py, &dy, &half_integer(2 * y - 1), &half_integer(2 * y + 1))
    else {
        return false;
    };
    // (lo, hi) is open, the segment's own parameter range [0, 1] closed: they share a point
    // iff lo < hi, lo < 1 and hi > 0 (a missing bound is infinite).
    let lo = [on_x.0, on_y.0].into_iter().flatten().max();
    let hi = [on_x.1, on_y.1].into_iter().flatten().min();
    let (zero, one) = (
        BigRational::from_integer(BigInt::from(0)),
        BigRational::from_integer(BigInt::from(1)),
    );
    let ordered = match (&lo, &hi) {
        (Some(l), Some(h)) => l < h,
        _ => true,
    };
    ordered && lo.is_none_or(|l| l < one) && hi.is_none_or(|h| h > zero)
}

/// The largest, over the segment, of the distance from the point to the nearest edge of cell
/// `(x, y)` (positive inside). The minimum of four linear functions of `t` is concave, so its
/// maximum on `[0, 1]` is at an end or where two of them cross.
fn depth_inside(p: Point, q: Point, (x, y): (i64, i64)) -> f64 {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (cx, cy) = (x as f64, y as f64);
    // Each edge distance as a + b·t.
    let lines = [
        (p.0 - (cx - 0.5), dx),
        ((cx + 0.5) - p.0, -dx),
        (p.1 - (cy - 0.5), dy),
        ((cy + 0.5) - p.1, -dy),
    ];
    let depth_at = |t: f64| {
        lines
            .iter()
            .map(|(a, b)| a + b * t)
            .fold(f64::MAX, f64::min)
    };
    let mut candidates = vec![0.0, 1.0];
    for (i, (a1, b1)) in lines.iter().enumerate() {
        for (a2, b2) in &lines[i + 1..] {
            if b1 != b2 {
                candidates.push((a2 - a1) / (b1 - b2));
            }
        }
    }
    candidates
        .into_iter()
        .filter(|t| (0.0..=1.0).contains(t))
        .map(depth_at)
        .fold(f64::MIN, f64::max)
}
