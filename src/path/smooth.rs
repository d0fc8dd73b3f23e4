//! Path post-processing from the paper (RECONSTRUCTION.md §5): co-linear node removal (Eq. 14)
//! and per-corner cubic Bezier smoothing (Eq. 15).
//!
//! The paper gives only the Bezier formula. The choice of control points and the collision
//! check of the curve are ours (the reconstruction's "defensible implementation"): each turning
//! vertex gets its own cubic, the straight pieces between corners stay segments, and a corner
//! whose curve would enter a blocked cell is tightened until it fits or becomes sharp again.

use super::collinear::cross;
use crate::grid::{Cell, Grid};

/// A point in cell coordinates: cell `(x, y)` has its centre at `(x as f64, y as f64)` and
/// covers `[x − 0.5, x + 0.5] × [y − 0.5, y + 0.5]`.
type Point = (f64, f64);

/// Largest distance between consecutive points of a smoothed curve, in cells. Fine enough
/// that a sample lands in every cell the curve crosses by more than a sliver.
pub const SAMPLE_SPACING: f64 = 0.1;

/// Share of the shorter adjacent segment a corner's curve may take. At 0.5 two neighbouring
/// corners can each take at most half of the segment between them, so their curves never
/// overlap.
const ALPHA: f64 = 0.5;

/// How often a colliding corner's curve is halved before the sharp corner is kept.
const SHRINK_STEPS: u32 = 8;

/// Smooths a waypoint polyline with one cubic Bezier (Eq. 15) per turning vertex.
///
/// At a turning vertex V with neighbours A (before) and B (after) the curve runs from
/// P0 = V − d·û_A to P3 = V + d·û_B, where û_A and û_B are the unit directions of AV and VB,
/// with P1 and P2 two thirds of the way from P0 and P3 toward V, and d = 0.5·min(|AV|, |VB|).
/// The curve is tangent to both segments at its ends (G1 continuity) and stays inside the
/// triangle P0 V P3. The pieces of the segments between curves are kept straight.
///
/// Collision safety (the paper has none): every curve is sampled at most [`SAMPLE_SPACING`]
/// apart and the cell nearest each sample must be on the map and free. A corner that fails
/// has its d halved up to eight times and then falls back to the sharp corner (d = 0), so the
/// curves are collision-free in that sampled sense whenever the waypoint polyline is. Corners
/// are independent because their curves cannot overlap. The straight pieces are sampled and
/// tested the same way but never changed: they lie on the input polyline, which for a legal
/// no-corner-cutting path always passes. A piece that fails — the input was not clear, or a
/// diagonal under the paper's corner rule has a sample on the corner of a blocked side cell —
/// is reported at debug level and kept as given.
///
/// - `grid`: the map the curve must stay on.
/// - `waypoints`: the polyline, usually [`remove_collinear`](super::remove_collinear) applied to a legal path. Vertices
///   without a turn (collinear, repeated or reversing) are kept sharp.
///
/// Returns points that start exactly at the first waypoint's centre, end exactly at the last
/// one's, and lie at most [`SAMPLE_SPACING`] apart (straight pieces are sampled too, so the
/// output can be checked or drawn point by point). Empty input gives an empty result.
///
/// Complexity: O(L / spacing) points and time for a polyline of length L, times at most nine
/// tries per corner.
pub fn bezier_smooth(grid: &Grid, waypoints: &[Cell]) -> Vec<Point> {
    let centres: Vec<Point> = waypoints.iter().map(|c| (c.x as f64, c.y as f64)).collect();
    let n = centres.len();
    if n < 2 {
        return centres;
    }
    // corners[i] is the curve at vertex i, `None` at the ends and at sharp vertices.
    let mut corners: Vec<Option<Cubic>> = vec![None; n];
    for i in 1..n - 1 {
        corners[i] = fit_corner(grid, [waypoints[i - 1], waypoints[i], waypoints[i + 1]]);
    }
    let mut out = vec![centres[0]];
    let mut input_clear = true;
    for i in 0..n - 1 {
        let from = corners[i].map_or(centres[i], |c| c.p3);
        let to = corners[i + 1].map_or(centres[i + 1], |c| c.p0);
        let first_new = out.len();
        push_segment(&mut out, from, to);
        input_clear &= points_free(grid, &out[first_new..]);
        if let Some(curve) = corners[i + 1] {
            curve.push_samples(&mut out);
        }
    }
    if !input_clear {
        tracing::debug!(
            waypoints = n,
            "bezier_smooth: the waypoint polyline crosses a blocked cell; kept as given"
        );
    }
    // Both ends are exact by construction; say so rather than rely on float identities.
    out[0] = centres[0];
    *out.last_mut().unwrap() = centres[n - 1];
    out
}

/// The curve for the middle vertex of `cells`, tightened until its samples are clear, or
/// `None` when the vertex does not turn or no curve fits.
fn fit_corner(grid: &Grid, cells: [Cell; 3]) -> Option<Cubic> {
    if cross(cells[0], cells[1], cells[2]) == 0 {
        return None;
    }
    let [a, v, b] = cells.map(|c| (c.x as f64, c.y as f64));
    let (len_a, len_b) = (dist(a, v), dist(v, b));
    let u_a = ((v.0 - a.0) / len_a, (v.1 - a.1) / len_a);
    let u_b = ((b.0 - v.0) / len_b, (b.1 - v.1) / len_b);
    let mut d = ALPHA * len_a.min(len_b);
    for _ in 0..=SHRINK_STEPS {
        let curve = Cubic::corner(v, u_a, u_b, d);
        let mut samples = vec![curve.p0];
        curve.push_samples(&mut samples);
        if points_free(grid, &samples) {
            return Some(curve);
        }
        d /= 2.0;
    }
    None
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
    /// The corner curve at `v`, entering along `u_a` and leaving along `u_b` (unit vectors),
    /// taking `d` of each segment.
    fn corner(v: Point, u_a: Point, u_b: Point, d: f64) -> Self {
        let p0 = (v.0 - d * u_a.0, v.1 - d * u_a.1);
        let p3 = (v.0 + d * u_b.0, v.1 + d * u_b.1);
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

    /// Appends B(t) for t in (0, 1], evenly spaced in t and at most [`SAMPLE_SPACING`] apart.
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

/// Appends the points of the segment `from → to` after `from`, at most [`SAMPLE_SPACING`]
/// apart, ending exactly at `to`. A zero-length segment adds nothing.
fn push_segment(out: &mut Vec<Point>, from: Point, to: Point) {
    let len = dist(from, to);
    if len == 0.0 {
        return;
    }
    let steps = (len / SAMPLE_SPACING).ceil().max(1.0) as usize;
    out.extend((1..steps).map(|k| {
        let f = k as f64 / steps as f64;
        (from.0 + (to.0 - from.0) * f, from.1 + (to.1 - from.1) * f)
    }));
    out.push(to);
}

fn dist(a: Point, b: Point) -> f64 {
    (b.0 - a.0).hypot(b.1 - a.1)
}

/// Whether the cell nearest every point is on the map and free: the collision test that
/// [`bezier_smooth`] applies to its samples.
///
/// A point on a cell boundary counts for the cell that rounding half away from zero picks.
/// The test is only as fine as the sampling: a curve may clip a blocked cell's corner by less
/// than the sample spacing between two samples.
pub fn points_free(grid: &Grid, points: &[Point]) -> bool {
    points.iter().all(|&(x, y)| {
        let (cx, cy) = (x.round(), y.round());
        // `as u32` saturates, so huge coordinates land off the map rather than wrapping.
        cx >= 0.0 && cy >= 0.0 && grid.is_free(Cell::new(cx as u32, cy as u32))
    })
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
mod tests {
    use super::*;
    use crate::path::remove_collinear;

    /// SplitMix64, so the random cases are the same on every run.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// The move sets the planners offer, written out here so the test does not depend on them.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Moves {
        /// 8 neighbours, a diagonal needs both orthogonal cells free (no corner cutting).
        Eight,
        /// 8 neighbours, a diagonal is blocked only if both orthogonal cells are (the paper).
        EightPaperCorners,
        /// 16 neighbours: no corner cutting, knight moves need both crossed cells free (Eq. 7).
        Sixteen,
    }

    /// Offsets with `dx, dy ∈ [−2, 2]` of the given squared length: 1, 2 (unit) or 5 (knight).
    fn offsets(lengths: &[i64]) -> Vec<(i64, i64)> {
        (-2..=2)
            .flat_map(|dx| (-2..=2).map(move |dy| (dx, dy)))
            .filter(|(dx, dy)| lengths.contains(&(dx * dx + dy * dy)))
            .collect()
    }

    fn free(grid: &Grid, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && grid.is_free(Cell::new(x as u32, y as u32))
    }

    fn legal(grid: &Grid, (x, y): (i64, i64), (dx, dy): (i64, i64), moves: Moves) -> bool {
        if !free(grid, x + dx, y + dy) {
            return false;
        }
        match (dx.abs(), dy.abs()) {
            (1, 1) => {
                let (a, b) = (free(grid, x + dx, y), free(grid, x, y + dy));
                if moves == Moves::EightPaperCorners {
                    a || b
                } else {
                    a && b
                }
            }
            (2, 1) => free(grid, x + dx.signum(), y) && free(grid, x + dx.signum(), y + dy),
            (1, 2) => free(grid, x, y + dy.signum()) && free(grid, x + dx, y + dy.signum()),
            _ => true,
        }
    }

    /// A fewest-moves path by breadth-first search: full of zigzags, so plenty of corners.
    fn bfs(grid: &Grid, start: Cell, goal: Cell, moves: Moves) -> Option<Vec<Cell>> {
        let w = grid.width() as usize;
        let index = |c: Cell| c.y as usize * w + c.x as usize;
        let mut parent = vec![usize::MAX; w * grid.height() as usize];
        parent[index(start)] = index(start);
        let mut queue = std::collections::VecDeque::from([start]);
        let steps = match moves {
            Moves::Sixteen => offsets(&[1, 2, 5]),
            _ => offsets(&[1, 2]),
        };
        while let Some(cell) = queue.pop_front() {
            if cell == goal {
                let mut path = vec![goal];
                let mut i = index(goal);
                while i != index(start) {
                    i = parent[i];
                    path.push(Cell::new((i % w) as u32, (i / w) as u32));
                }
                path.reverse();
                return Some(path);
            }
            let at = (cell.x as i64, cell.y as i64);
            for &step in &steps {
                if legal(grid, at, step, moves) {
                    let next = Cell::new((at.0 + step.0) as u32, (at.1 + step.1) as u32);
                    if parent[index(next)] == usize::MAX {
                        parent[index(next)] = index(cell);
                        queue.push_back(next);
                    }
                }
            }
        }
        None
    }

    /// Either noise (up to 40 % blocked) or a few solid rectangles: paths round a rectangle's
    /// corner with long legs, which is where a full-size curve cuts into the obstacle.
    fn random_grid(rng: &mut Rng) -> Grid {
        let (w, h) = (5 + rng.below(40) as u32, 5 + rng.below(40) as u32);
        if rng.below(2) == 0 {
            let blocked_percent = rng.below(40);
            return Grid::from_fn(w, h, |_, _| rng.below(100) >= blocked_percent);
        }
        let mut grid = Grid::from_fn(w, h, |_, _| true);
        for _ in 0..1 + rng.below(8) {
            let (x0, y0) = (rng.below(w as u64) as u32, rng.below(h as u64) as u32);
            let (rw, rh) = (1 + rng.below(w as u64 / 2), 1 + rng.below(h as u64 / 2));
            for y in y0..(y0 + rh as u32).min(h) {
                for x in x0..(x0 + rw as u32).min(w) {
                    grid.set_free(x, y, false);
                }
            }
        }
        grid
    }

    fn random_free_cell(rng: &mut Rng, grid: &Grid) -> Cell {
        loop {
            let c = Cell::new(
                rng.below(grid.width() as u64) as u32,
                rng.below(grid.height() as u64) as u32,
            );
            if grid.is_free(c) {
                return c;
            }
        }
    }

    /// Collinear-removed legal paths on seeded random grids, with the grid they belong to.
    fn random_cases(seed: u64, count: usize, moves: Moves) -> Vec<(Grid, Vec<Cell>)> {
        let mut rng = Rng(seed);
        let mut cases = Vec::new();
        while cases.len() < count {
            let grid = random_grid(&mut rng);
            if grid.free_cells() < 2 {
                continue;
            }
            let (start, goal) = (
                random_free_cell(&mut rng, &grid),
                random_free_cell(&mut rng, &grid),
            );
            if let Some(path) = bfs(&grid, start, goal, moves) {
                cases.push((grid, remove_collinear(&path)));
            }
        }
        cases
    }

    fn centre(c: Cell) -> Point {
        (c.x as f64, c.y as f64)
    }

    fn max_gap(points: &[Point]) -> f64 {
        points
            .windows(2)
            .map(|w| dist(w[0], w[1]))
            .fold(0.0, f64::max)
    }

    fn has_collinear_triple(path: &[Cell]) -> bool {
        path.windows(3).any(|w| cross(w[0], w[1], w[2]) == 0)
    }

    fn is_subsequence(part: &[Cell], whole: &[Cell]) -> bool {
        let mut rest = whole.iter();
        part.iter().all(|p| rest.any(|c| c == p))
    }

    fn cells(points: &[(u32, u32)]) -> Vec<Cell> {
        points.iter().map(|&(x, y)| Cell::new(x, y)).collect()
    }

    #[test]
    fn remove_collinear_examples() {
        assert_eq!(remove_collinear(&[]), []);
        let one = cells(&[(3, 3)]);
        assert_eq!(remove_collinear(&one), one);
        let straight = cells(&[(0, 0), (1, 0), (2, 0), (3, 0)]);
        assert_eq!(remove_collinear(&straight), cells(&[(0, 0), (3, 0)]));
        let ell = cells(&[(0, 0), (1, 0), (2, 0), (2, 1), (2, 2)]);
        assert_eq!(remove_collinear(&ell), cells(&[(0, 0), (2, 0), (2, 2)]));
        // A run of knight moves is one segment; a knight move next to a diagonal is a turn.
        let knights = cells(&[(0, 0), (2, 1), (4, 2), (6, 3), (7, 4)]);
        assert_eq!(remove_collinear(&knights), cells(&[(0, 0), (6, 3), (7, 4)]));
        // Repeated cells and a reversal are collinear too.
        let repeated = cells(&[(0, 0), (0, 0), (1, 1), (1, 1), (2, 1)]);
        assert_eq!(
            remove_collinear(&repeated),
            cells(&[(0, 0), (1, 1), (2, 1)])
        );
        let back = cells(&[(0, 0), (3, 0), (1, 0)]);
        assert_eq!(remove_collinear(&back), cells(&[(0, 0), (1, 0)]));
    }

    #[test]
    fn remove_collinear_leaves_no_collinear_triple() {
        let mut rng = Rng(14);
        let steps = offsets(&[1, 2, 5]);
        for _ in 0..3000 {
            let mut at = (1000i64, 1000i64);
            let mut path = vec![Cell::new(1000, 1000)];
            let len = rng.below(60) as usize;
            while path.len() < len {
                // Runs of one step, sometimes a standstill, so every kind of triple occurs.
                let step = match rng.below(10) {
                    0 => (0, 0),
                    _ => steps[rng.below(16) as usize],
                };
                for _ in 0..1 + rng.below(4) {
                    at = (at.0 + step.0, at.1 + step.1);
                    path.push(Cell::new(at.0 as u32, at.1 as u32));
                }
            }
            let kept = remove_collinear(&path);
            assert!(!has_collinear_triple(&kept), "{path:?} -> {kept:?}");
            assert_eq!(kept.first(), path.first());
            assert_eq!(kept.last(), path.last());
            assert!(is_subsequence(&kept, &path));
            assert_eq!(remove_collinear(&kept), kept, "one sweep is enough");
        }
    }

    #[test]
    fn smoothed_curves_stay_on_free_cells() {
        for (seed, moves) in [
            (1, Moves::Eight),
            (2, Moves::EightPaperCorners),
            (3, Moves::Sixteen),
        ] {
            let mut tightened = 0;
            for (grid, waypoints) in random_cases(seed, 1500, moves) {
                let curve = bezier_smooth(&grid, &waypoints);
                let open = Grid::from_fn(grid.width(), grid.height(), |_, _| true);
                tightened += usize::from(bezier_smooth(&open, &waypoints) != curve);
                let (first, last) = (waypoints[0], *waypoints.last().unwrap());
                assert_eq!(curve[0], centre(first));
                assert_eq!(*curve.last().unwrap(), centre(last));
                assert!(
                    max_gap(&curve) <= SAMPLE_SPACING + 1e-9,
                    "{moves:?} {waypoints:?}"
                );
                assert!(clear_for(&grid, &curve, moves), "{moves:?} {waypoints:?}");
                let sharp: Vec<Point> = waypoints.iter().map(|&c| centre(c)).collect();
                assert!(polyline_length(&curve) <= polyline_length(&sharp) + 1e-9);
            }
            assert!(
                tightened >= 10,
                "{moves:?}: only {tightened} paths needed tightening"
            );
        }
    }

    /// Whether every sample is clear, allowing under the paper's corner rule a sample at the
    /// corner point a legal diagonal shares with a blocked side cell (see the test below).
    fn clear_for(grid: &Grid, points: &[Point], moves: Moves) -> bool {
        let at_corner = |v: f64| ((v - v.floor()) - 0.5).abs() < 1e-9;
        points.iter().all(|&p| {
            points_free(grid, &[p])
                || moves == Moves::EightPaperCorners && at_corner(p.0) && at_corner(p.1)
        })
    }

    /// What the straight pieces' check finds on legal paths. After collinear removal each
    /// segment is a run of one repeated move (the 16 moves are pairwise non-parallel except for
    /// opposites, and a simple path never reverses). A straight run stays inside its cells; a
    /// knight step (2, 1) crosses exactly the cells (1, 0) and (1, 1) that Eq. 7 requires free
    /// and passes through no cell corner; a diagonal passes through the corner point its two
    /// side cells share, and those are free under the no-corner-cutting rule. So with that
    /// rule the samples never hit a blocked cell. Under the paper's rule one side cell may be
    /// blocked: a sample exactly at (or, by float error, within a hair of) that corner point
    /// may round into it — rounding half away from zero sends (0.5, 1.5) to (1, 2), a side
    /// cell of the anti-diagonal step (0, 2) → (1, 1). That is the only failure ever seen,
    /// and it is why `bezier_smooth` keeps a failing straight piece rather than looping.
    #[test]
    fn straight_segments_of_legal_paths_sample_clear() {
        for (seed, moves) in [
            (4, Moves::Eight),
            (5, Moves::EightPaperCorners),
            (6, Moves::Sixteen),
        ] {
            for (grid, waypoints) in random_cases(seed, 1500, moves) {
                let mut points = vec![centre(waypoints[0])];
                for w in waypoints.windows(2) {
                    push_segment(&mut points, centre(w[0]), centre(w[1]));
                }
                assert!(clear_for(&grid, &points, moves), "{moves:?} {waypoints:?}");
            }
        }
        // . . .
        // . . .   (0, 2) -> (2, 0) is legal under the paper's rule and touches (1, 2)'s corner.
        // . @ .
        let grid = Grid::from_fn(3, 3, |x, y| (x, y) != (1, 2));
        assert!(!points_free(&grid, &[(0.5, 1.5)]));
        let mut points = vec![(0.0, 2.0)];
        push_segment(&mut points, (0.0, 2.0), (2.0, 0.0));
        assert!(clear_for(&grid, &points, Moves::EightPaperCorners));
        assert!(!clear_for(&grid, &[(0.5, 1.5)], Moves::Eight));
    }

    #[test]
    fn open_right_angle_is_cut_short() {
        let grid = Grid::from_fn(20, 20, |_, _| true);
        let waypoints = cells(&[(2, 2), (12, 2), (12, 12)]);
        let curve = bezier_smooth(&grid, &waypoints);
        let length = polyline_length(&curve);
        assert!(length < 20.0 - 1.0, "length {length}");
        // The curve takes 5 cells of each leg: straight 5 + arc + straight 5.
        assert!(length > 10.0 + 5.0 * std::f64::consts::SQRT_2);
        assert!(!curve.contains(&(12.0, 2.0)), "the corner is cut");
        assert!(max_gap(&curve) <= SAMPLE_SPACING + 1e-9);
    }

    #[test]
    fn corner_next_to_an_obstacle_is_tightened() {
        // Row 0 east to (6, 0), then south down column 6; (5, 1) sits inside the bend.
        let waypoints = cells(&[(0, 0), (6, 0), (6, 6)]);
        let open = Grid::from_fn(8, 8, |_, _| true);
        let hugged = Grid::from_fn(8, 8, |x, y| (x, y) != (5, 1));
        let wide = bezier_smooth(&open, &waypoints);
        assert!(
            !points_free(&hugged, &wide),
            "the full curve would enter (5, 1)"
        );
        let tight = bezier_smooth(&hugged, &waypoints);
        assert!(points_free(&hugged, &tight));
        let (wide, tight) = (polyline_length(&wide), polyline_length(&tight));
        assert!(
            wide < tight && tight < 12.0,
            "wide {wide}, tight {tight}, sharp 12"
        );
    }

    #[test]
    fn sharp_corner_when_no_curve_fits() {
        // Only the corner cell is free, and the legs are so long that even d / 256 leaves it.
        let v = Cell::new(500, 500);
        let grid = Grid::from_fn(1000, 1000, |x, y| Cell::new(x, y) == v);
        let waypoints = [Cell::new(0, 500), v, Cell::new(500, 999)];
        assert!(fit_corner(&grid, waypoints).is_none());
        let curve = bezier_smooth(&grid, &waypoints);
        assert!(curve.contains(&centre(v)));
        assert!(max_gap(&curve) <= SAMPLE_SPACING + 1e-9);
    }

    #[test]
    fn degenerate_inputs() {
        let grid = Grid::from_fn(4, 4, |_, _| true);
        assert!(bezier_smooth(&grid, &[]).is_empty());
        assert_eq!(bezier_smooth(&grid, &cells(&[(1, 2)])), [(1.0, 2.0)]);
        let same = bezier_smooth(&grid, &cells(&[(1, 2), (1, 2)]));
        assert_eq!(same, [(1.0, 2.0)]);
        // Unpruned input: collinear and repeated vertices stay sharp, the turn is smoothed.
        let raw = cells(&[(0, 0), (1, 0), (1, 0), (2, 0), (3, 1), (3, 3)]);
        let curve = bezier_smooth(&grid, &raw);
        assert_eq!(curve[0], (0.0, 0.0));
        assert_eq!(*curve.last().unwrap(), (3.0, 3.0));
        assert!(max_gap(&curve) <= SAMPLE_SPACING + 1e-9);
        assert!(points_free(&grid, &curve));
        assert_eq!(polyline_length(&[]), 0.0);
        assert_eq!(polyline_length(&[(0.0, 0.0), (3.0, 4.0)]), 5.0);
    }
}
