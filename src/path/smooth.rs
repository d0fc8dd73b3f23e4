//! Path post-processing from the paper (RECONSTRUCTION.md §5): per-corner cubic Bezier
//! smoothing (Eq. 15) after co-linear node removal (Eq. 14, in `collinear.rs`).
//!
//! The paper gives only the Bezier formula. The choice of control points and the collision
//! check of the curve are ours (the reconstruction's "defensible implementation"): each turning
//! vertex gets its own cubic, the straight pieces between corners stay on the waypoint segments,
//! and a corner whose sampled curve would enter a blocked cell — checked exactly, segment by
//! segment ([`polyline_clear`]) — is tightened until it passes or becomes sharp again.

use super::clearance::{polyline_clear, segment_clear};
use super::collinear::cross;
use crate::grid::{Cell, Grid};

/// A point in cell coordinates: cell `(x, y)` has its centre at `(x as f64, y as f64)` and
/// covers `[x − 0.5, x + 0.5] × [y − 0.5, y + 0.5]`.
type Point = (f64, f64);

/// Largest distance between consecutive points of a smoothed curve, in cells.
pub const SAMPLE_SPACING: f64 = 0.1;

/// Share of the shorter adjacent segment a corner's curve may take. At 0.5 two neighbouring
/// corners can each take at most half of the segment between them, so their curves never
/// overlap.
const ALPHA: f64 = 0.5;

/// Bisection steps when a corner's full curve fails the check: the curve kept is within
/// 1/256 of the largest size tried that passes (or sharp, when even 1/256 fails).
const SHRINK_STEPS: u32 = 8;

/// Positions along a waypoint segment are whole multiples of 2⁻²⁰ of its unit move, so that
/// every point placed on a segment lies on it exactly (see [`Leg::at`]).
const QUANTUM: f64 = 1.0 / (1u64 << 20) as f64;

/// The spacing aimed at on straight pieces: below [`SAMPLE_SPACING`] by more than rounding the
/// positions to [`QUANTUM`] can add to a gap.
const STRAIGHT_STEP: f64 = SAMPLE_SPACING - 1.0 / (1u64 << 14) as f64;

/// Smooths a waypoint polyline with one cubic Bezier (Eq. 15) per turning vertex.
///
/// At a turning vertex V with neighbours A (before) and B (after) the curve runs from
/// P0 = V − d·û_A to P3 = V + d·û_B, where û_A and û_B are the unit directions of AV and VB,
/// with P1 and P2 two thirds of the way from P0 and P3 toward V, and d = 0.5·min(|AV|, |VB|).
/// The curve is tangent to both segments at its ends (G1 continuity) and stays inside the
/// triangle P0 V P3. The pieces of the segments between curves are kept straight.
///
/// Collision safety (the paper has none): the returned points are what is checked. Each
/// corner's curve is sampled at most [`SAMPLE_SPACING`] apart, and the polyline through its
/// samples must pass [`polyline_clear`] — every segment against every cell it crosses, exact,
/// touching a blocked cell's edge or corner allowed, entering it by any amount not. Sampling
/// alone is not enough: a chord between two samples 0.1 apart clipped blocked cells by up to
/// 0.02 cells. A corner that fails is shrunk toward its vertex (d bisected, [`SHRINK_STEPS`]
/// times) to the largest tried size that passes, and falls back to the sharp corner (d = 0).
/// Corners are independent because their curves cannot overlap. The straight pieces lie on the
/// waypoint segments *exactly*: their points are placed at dyadic positions along each segment,
/// computed without rounding (see [`Leg::at`]), so a straight piece is clear whenever its
/// segment is — and every legal move is (a diagonal under the paper's corner rule touches the
/// blocked side cell only at its corner). Each straight piece is still checked, as the one
/// segment from its first to its last point (the same set of points as its polyline), so every
/// segment of the result has passed the exact check. A straight piece that fails all the same
/// (the waypoint polyline was not clear) is reported at debug level and kept as given.
///
/// - `grid`: the map the curve must stay on.
/// - `waypoints`: the polyline, usually [`remove_collinear`](super::remove_collinear) applied to
///   a legal path. Vertices without a turn (collinear, repeated or reversing) are kept sharp.
///
/// Returns points that start exactly at the first waypoint's centre, end exactly at the last
/// one's, and lie at most [`SAMPLE_SPACING`] apart (straight pieces are sampled too, so the
/// output can be checked or drawn point by point). Empty input gives an empty result.
///
/// Complexity: O(L / spacing) points and time for a polyline of length L; a corner that fails
/// costs at most nine tries.
pub fn bezier_smooth(grid: &Grid, waypoints: &[Cell]) -> Vec<Point> {
    let n = waypoints.len();
    if n < 2 {
        return waypoints.iter().map(|&c| Leg::centre(c)).collect();
    }
    let legs: Vec<Leg> = waypoints.windows(2).map(|w| Leg::new(w[0], w[1])).collect();
    // corners[i] is the curve at vertex i + 1, between legs i and i + 1.
    let corners: Vec<Option<Corner>> = legs
        .windows(2)
        .zip(waypoints.windows(3))
        .map(|(pair, cells)| {
            let turns = cross(cells[0], cells[1], cells[2]) != 0;
            turns
                .then(|| fit_corner(grid, &pair[0], &pair[1]))
                .flatten()
        })
        .collect();
    let mut out = vec![Leg::centre(waypoints[0])];
    let mut input_clear = true;
    for (i, leg) in legs.iter().enumerate() {
        let before = i.checked_sub(1).and_then(|k| corners[k].as_ref());
        let after = corners.get(i).and_then(Option::as_ref);
        let from = before.map_or(0.0, |c| c.t_out);
        let to = after.map_or(leg.moves, |c| leg.moves - c.t_in);
        let start = out[out.len() - 1];
        leg.push_straight(&mut out, from, to);
        // The piece's points lie exactly on the segment between its ends, so that segment is
        // the same set of points as the piece's polyline: one check covers them all.
        input_clear &= segment_clear(grid, start, out[out.len() - 1]);
        if let Some(corner) = after {
            corner.curve.push_samples(&mut out);
        }
    }
    if !input_clear {
        tracing::debug!(
            waypoints = n,
            "bezier_smooth: the waypoint polyline enters a blocked cell; kept as given"
        );
    }
    debug_assert_eq!(out.last(), Some(&Leg::centre(waypoints[n - 1])));
    out
}

/// One segment of the waypoint polyline, as `moves` repeats of a unit move from `from`.
#[derive(Debug, Clone, Copy)]
struct Leg {
    from: Point,
    /// The segment's direction divided by the gcd of its components: one of the 16 moves for a
    /// legal path. `(0, 0)` for a repeated cell.
    unit: Point,
    /// How many units long the segment is (a whole number).
    moves: f64,
    /// |unit|.
    unit_len: f64,
}

impl Leg {
    fn centre(c: Cell) -> Point {
        (c.x as f64, c.y as f64)
    }

    fn new(a: Cell, b: Cell) -> Self {
        let (dx, dy) = (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64);
        let moves = gcd(dx.unsigned_abs(), dy.unsigned_abs()).max(1) as i64;
        let unit = ((dx / moves) as f64, (dy / moves) as f64);
        Self {
            from: Self::centre(a),
            unit,
            moves: if (dx, dy) == (0, 0) {
                0.0
            } else {
                moves as f64
            },
            unit_len: unit.0.hypot(unit.1),
        }
    }

    fn len(&self) -> f64 {
        self.moves * self.unit_len
    }

    /// The point `t` units along the segment.
    ///
    /// Exact when `t` is a multiple of [`QUANTUM`] in `0..=moves`: each component of `t·unit`
    /// is then a multiple of 2⁻²⁰ no larger than the segment's extent (below 2³² on any map a
    /// `u32` indexes), so at most 52 significant bits, and so is the sum, a coordinate of a
    /// point of the segment. Both fit an `f64` without rounding, so the point lies on the
    /// segment's line exactly.
    fn at(&self, t: f64) -> Point {
        (self.from.0 + t * self.unit.0, self.from.1 + t * self.unit.1)
    }

    /// Appends the points after position `from` up to position `to` (both multiples of
    /// [`QUANTUM`]), at most [`SAMPLE_SPACING`] apart, ending exactly at `to`. Nothing when
    /// `to <= from`.
    fn push_straight(&self, out: &mut Vec<Point>, from: f64, to: f64) {
        if to <= from {
            return;
        }
        let steps = ((to - from) * self.unit_len / STRAIGHT_STEP)
            .ceil()
            .max(1.0) as usize;
        out.extend(
            (1..steps).map(|k| self.at(quantise(from + (to - from) * k as f64 / steps as f64))),
        );
        out.push(self.at(to));
    }
}

/// `t` rounded to a multiple of [`QUANTUM`] (exact: scaling by a power of two does not round).
fn quantise(t: f64) -> f64 {
    (t / QUANTUM).round() * QUANTUM
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// A corner's curve and where it leaves the two legs, in units along each.
#[derive(Debug, Clone, Copy)]
struct Corner {
    /// Units before the vertex on the incoming leg where the curve starts.
    t_in: f64,
    /// Units after the vertex on the outgoing leg where the curve ends.
    t_out: f64,
    curve: Cubic,
}

/// The curve where `incoming` meets `outgoing`, the largest tried whose sampled polyline
/// passes the exact check, or `None` when none does (the corner stays sharp).
///
/// Passing need not be monotone in the size, so the bisection finds *a* large passing curve
/// rather than the largest; every curve it returns was checked.
fn fit_corner(grid: &Grid, incoming: &Leg, outgoing: &Leg) -> Option<Corner> {
    let try_size = |d: f64| {
        // Rounded down, and at most half a leg, so neighbouring curves cannot overlap.
        let along =
            |leg: &Leg| ((d / leg.unit_len / QUANTUM).floor() * QUANTUM).min(0.5 * leg.moves);
        let (t_in, t_out) = (along(incoming), along(outgoing));
        if t_in <= 0.0 || t_out <= 0.0 {
            return None;
        }
        let p0 = incoming.at(incoming.moves - t_in);
        let curve = Cubic::corner(p0, outgoing.from, outgoing.at(t_out));
        let mut samples = vec![p0];
        curve.push_samples(&mut samples);
        polyline_clear(grid, &samples).then_some(Corner { t_in, t_out, curve })
    };
    let full = ALPHA * incoming.len().min(outgoing.len());
    if let Some(corner) = try_size(full) {
        return Some(corner);
    }
    let (mut passing, mut failing, mut best) = (0.0, full, None);
    for _ in 0..SHRINK_STEPS {
        let d = 0.5 * (passing + failing);
        match try_size(d) {
            Some(corner) => (passing, best) = (d, Some(corner)),
            None => failing = d,
        }
    }
    best
}

/// A cubic Bezier by its four control points.
#[derive(Debug, Clone, Copy)]
struct Cubic {
    p0: Point,
    p1: Point,
    p2: Point,
    p3: Point,
}

impl Cubic {
    /// The corner curve from `p0` to `p3` round the vertex `v`: P1 and P2 two thirds of the way
    /// from P0 and P3 toward V.
    fn corner(p0: Point, v: Point, p3: Point) -> Self {
        let toward_v = |p: Point| (p.0 + 2.0 / 3.0 * (v.0 - p.0), p.1 + 2.0 / 3.0 * (v.1 - p.1));
        Self {
            p0,
            p1: toward_v(p0),
            p2: toward_v(p3),
            p3,
        }
    }

    /// Eq. 15: B(t) = P0(1−t)³ + 3P1·t(1−t)² + 3P2·t²(1−t) + P3·t³.
    fn at(&self, t: f64) -> Point {
        let s = 1.0 - t;
        let (b0, b1, b2, b3) = (s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t);
        let c = |f: fn(Point) -> f64| {
            b0 * f(self.p0) + b1 * f(self.p1) + b2 * f(self.p2) + b3 * f(self.p3)
        };
        (c(|p| p.0), c(|p| p.1))
    }

    /// Appends B(t) for t in (0, 1), evenly spaced in t and at most [`SAMPLE_SPACING`] apart,
    /// then P3 exactly.
    ///
    /// |B′(t)| ≤ 3·max |P_{i+1} − P_i| (the hodograph is a convex combination of the scaled
    /// legs), so that many steps bound every chord by the spacing.
    fn push_samples(&self, out: &mut Vec<Point>) {
        let leg = dist(self.p0, self.p1)
            .max(dist(self.p1, self.p2))
            .max(dist(self.p2, self.p3));
        let steps = (3.0 * leg / SAMPLE_SPACING).ceil().max(1.0) as usize;
        out.extend((1..steps).map(|k| self.at(k as f64 / steps as f64)));
        out.push(self.p3);
    }
}

fn dist(a: Point, b: Point) -> f64 {
    (b.0 - a.0).hypot(b.1 - a.1)
}

/// Length of a polyline: the sum of its segments' Euclidean lengths, in cells.
pub fn polyline_length(points: &[Point]) -> f64 {
    // From +0.0, as in `path_cost`: an empty `f64` sum is -0.0.
    points
        .windows(2)
        .map(|w| dist(w[0], w[1]))
        .fold(0.0, |total, length| total + length)
}

#[cfg(test)]
mod tests;
