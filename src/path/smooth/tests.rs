//! Tests of co-linear removal and Bezier smoothing on seeded random legal paths.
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
fn smoothed_curves_pass_the_exact_check() {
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
            assert!(max_gap(&curve) <= SAMPLE_SPACING, "{moves:?} {waypoints:?}");
            assert!(polyline_clear(&grid, &curve), "{moves:?} {waypoints:?}");
            let sharp: Vec<Point> = waypoints.iter().map(|&c| centre(c)).collect();
            assert!(polyline_length(&curve) <= polyline_length(&sharp) + 1e-9);
        }
        assert!(
            tightened >= 10,
            "{moves:?}: only {tightened} paths needed tightening"
        );
    }
}

/// Whether the cell nearest every point is free: the old, sampled collision test.
fn samples_in_free_cells(grid: &Grid, points: &[Point]) -> bool {
    points
        .iter()
        .all(|&(x, y)| free(grid, x.round() as i64, y.round() as i64))
}

/// Why the check is on segments: full-size corner curves whose every sample lies in a free
/// cell, while a chord between two samples enters a blocked one. They exist on these random
/// paths, and none survives into the result.
#[test]
fn samples_in_free_cells_are_not_enough() {
    let mut slipped_through = 0;
    let cases = [
        (7, Moves::Eight),
        (8, Moves::EightPaperCorners),
        (9, Moves::Sixteen),
    ]
    .into_iter()
    .flat_map(|(seed, moves)| random_cases(seed, 1500, moves));
    for (grid, waypoints) in cases {
        let open = Grid::from_fn(grid.width(), grid.height(), |_, _| true);
        for w in waypoints.windows(3) {
            let (a, b) = (Leg::new(w[0], w[1]), Leg::new(w[1], w[2]));
            let Some(full) = fit_corner(&open, &a, &b) else {
                continue;
            };
            let mut samples = vec![full.curve.p0];
            full.curve.push_samples(&mut samples);
            if samples_in_free_cells(&grid, &samples) && !polyline_clear(&grid, &samples) {
                slipped_through += 1;
                let kept = fit_corner(&grid, &a, &b);
                assert!(kept.is_none_or(|c| c.t_in < full.t_in), "{waypoints:?}");
            }
        }
        assert!(polyline_clear(&grid, &bezier_smooth(&grid, &waypoints)));
    }
    assert!(slipped_through >= 3, "only {slipped_through}");
}

/// The exact check accepts every legal move, under both corner rules. After collinear removal
/// each segment is a run of one repeated move (the 16 moves are pairwise non-parallel except
/// for opposites, and a simple path never reverses). A straight run stays inside its cells; a
/// knight step (2, 1) crosses exactly the cells (1, 0) and (1, 1) that Eq. 7 requires free and
/// passes through no cell corner; a diagonal passes through the corner point its two side
/// cells share and enters neither. Under the paper's rule one side cell may be blocked: the
/// diagonal touches it at that corner only, which the check allows. So no corner rule permits a
/// path the check refuses.
#[test]
fn waypoint_polylines_of_legal_paths_are_clear() {
    for (seed, moves) in [
        (4, Moves::Eight),
        (5, Moves::EightPaperCorners),
        (6, Moves::Sixteen),
    ] {
        for (grid, waypoints) in random_cases(seed, 1500, moves) {
            let sharp: Vec<Point> = waypoints.iter().map(|&c| centre(c)).collect();
            assert!(polyline_clear(&grid, &sharp), "{moves:?} {waypoints:?}");
        }
    }
    // . . .
    // . . .   (0, 2) -> (2, 0) is legal under the paper's rule and touches (1, 2)'s corner.
    // . @ .
    let grid = Grid::from_fn(3, 3, |x, y| (x, y) != (1, 2));
    assert!(polyline_clear(&grid, &[(0.0, 2.0), (2.0, 0.0)]));
    assert!(!polyline_clear(&grid, &[(0.0, 2.0), (1.0, 2.0)]));
}

/// Straight pieces lie on their segments exactly, even where the curves next to them end at
/// fractional points: on a diagonal past a blocked corner (the paper's rule), a point a hair off
/// the line would enter the blocked cell. (The smallest case proptest found against the
/// previous smoother, whose float-interpolated straight pieces went in by 8e-17 cells.)
#[test]
fn straight_pieces_lie_exactly_on_their_segments() {
    // (1, 7) blocked; (0, 7) -> (2, 5) runs along x + y = 7 through its corner (0.5, 6.5).
    let grid = Grid::from_fn(3, 12, |x, y| (x, y) != (1, 7));
    let waypoints = cells(&[(0, 9), (0, 7), (2, 5), (2, 1)]);
    let curve = bezier_smooth(&grid, &waypoints);
    assert!(polyline_clear(&grid, &curve));
    // Points within a micro-cell of the line are on it exactly (7 − x is exact for them).
    let near_line: Vec<&Point> = curve
        .iter()
        .filter(|p| (p.0 + p.1 - 7.0).abs() < 1e-6)
        .collect();
    assert!(near_line.len() >= 5, "{curve:?}");
    assert!(near_line.iter().all(|p| 7.0 - p.0 == p.1), "{near_line:?}");
    // Every point of a long knight leg, from a fractional start, lies on it exactly.
    let leg = Leg::new(Cell::new(3, 1000), Cell::new(203, 1100));
    let mut points = vec![leg.at(quantise(0.37))];
    leg.push_straight(&mut points, quantise(0.37), leg.moves - quantise(1.7));
    assert!(points.iter().all(|p| 2.0 * (p.1 - 1000.0) == p.0 - 3.0));
    assert!(max_gap(&points) <= SAMPLE_SPACING);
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
    assert!(max_gap(&curve) <= SAMPLE_SPACING);
}

#[test]
fn corner_next_to_an_obstacle_is_tightened() {
    // Row 0 east to (6, 0), then south down column 6; (5, 1) sits inside the bend.
    let waypoints = cells(&[(0, 0), (6, 0), (6, 6)]);
    let open = Grid::from_fn(8, 8, |_, _| true);
    let hugged = Grid::from_fn(8, 8, |x, y| (x, y) != (5, 1));
    let wide = bezier_smooth(&open, &waypoints);
    assert!(
        !polyline_clear(&hugged, &wide),
        "the full curve would enter (5, 1)"
    );
    let tight = bezier_smooth(&hugged, &waypoints);
    assert!(polyline_clear(&hugged, &tight));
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
    let legs = (Leg::new(waypoints[0], v), Leg::new(v, waypoints[2]));
    assert!(fit_corner(&grid, &legs.0, &legs.1).is_none());
    let curve = bezier_smooth(&grid, &waypoints);
    assert!(curve.contains(&centre(v)));
    assert!(max_gap(&curve) <= SAMPLE_SPACING);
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
    assert!(max_gap(&curve) <= SAMPLE_SPACING);
    assert!(polyline_clear(&grid, &curve));
    assert_eq!(polyline_length(&[]), 0.0);
    assert_eq!(polyline_length(&[(0.0, 0.0), (3.0, 4.0)]), 5.0);
}
