//! Obstacle inflation: grow every obstacle by the robot's radius, so a planner can treat the
//! robot as a point (the paper enlarges obstacles to whole cells for the same reason, §2).

use super::{Cell, Grid};

/// The grid with its obstacles grown by `radius` cells.
///
/// A free cell becomes blocked when some blocked cell's centre lies within Euclidean distance
/// `radius` of its centre (distance ≤ radius, so radius 1 blocks the four straight neighbours
/// but not the diagonal ones, whose centres are √2 away). Cells outside the map are **not**
/// obstacles: a robot may drive along the map's edge. Blocked cells stay blocked, so the result
/// is never freer than the input.
///
/// - `grid`: the map.
/// - `radius`: in cells; 0 returns a copy.
///
/// # Method and complexity
/// A disc of radius r is, row by row, a horizontal interval of half-width ⌊√(r² − dy²)⌋. So a
/// cell is within reach of an obstacle iff, for some row offset dy ∈ [−r, r], the row y + dy
/// has a blocked cell within that half-width horizontally. The horizontal distance to the
/// nearest blocked cell is computed once per row with two sweeps, kept in a ring buffer of
/// 2r + 1 rows, and each output row combines them with a branch-free compare the compiler can
/// vectorise.
///
/// Time O(W·H·(2r′ + 1)) and extra memory O(W·(2r′ + 1)) words, with r′ = min(r, H − 1):
/// linear in the map and in the radius, and independent of how many obstacles there are
/// (stamping a disc from every boundary obstacle would cost O(boundary·r²)). Meant for robot
/// radii of a few cells; at r = 3 a 4096 × 4096 map takes well under a second.
pub fn inflate(grid: &Grid, radius: u32) -> Grid {
    match inflate_until(grid, radius, || false) {
        Some(out) => out,
        None => unreachable!("an inflation that is never told to stop finishes"),
    }
}

/// Rows between two polls of `should_stop` in [`inflate_until`]: a few milliseconds of work on
/// an 8192-wide map at a large radius, a few microseconds on a small one.
const ROWS_PER_POLL: usize = 8;

/// [`inflate`] that gives up, answering `None`, once `should_stop` returns true; it is asked
/// every few rows, so that a large inflation can be held to a request's deadline or cancelled.
pub fn inflate_until(
    grid: &Grid,
    radius: u32,
    mut should_stop: impl FnMut() -> bool,
) -> Option<Grid> {
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    if radius == 0 || grid.blocked_cells() == 0 || grid.free_cells() == 0 {
        return Some(grid.clone());
    }
    let reach = (radius as usize).min(h - 1);
    let r2 = radius as u64 * radius as u64;
    // A horizontal distance fits u32 (it is below the width), and so does every useful
    // half-width once clamped to the width.
    let half_width: Vec<u32> = (0..=reach as u64)
        .map(|dy| (r2 - dy * dy).isqrt().min(w as u64) as u32)
        .collect();
    let slots = 2 * reach + 1;
    let mut rows = vec![0u32; slots * w];
    let mut near = vec![false; w];
    let mut out = grid.clone();
    let mut computed = 0;
    for y in 0..h {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        let (lo, hi) = (y.saturating_sub(reach), (y + reach).min(h - 1));
        // Rows are needed in increasing order and at most 2r′ + 1 at a time, so row k can
        // live in slot k mod (2r′ + 1) without clobbering one still in use.
        while computed <= hi {
            let slot = computed % slots;
            horizontal_distances(grid, computed, &mut rows[slot * w..(slot + 1) * w]);
            computed += 1;
        }
        near.fill(false);
        for yy in lo..=hi {
            let limit = half_width[yy.abs_diff(y)];
            let row = &rows[(yy % slots) * w..(yy % slots + 1) * w];
            for (n, &d) in near.iter_mut().zip(row) {
                *n |= d <= limit;
            }
        }
        for (x, _) in near.iter().enumerate().filter(|(_, &n)| n) {
            // Cleared already-blocked cells are a no-op; `set_free` keeps the free count.
            out.set_free(x as u32, y as u32, false);
        }
    }
    Some(out)
}

/// Fills `out[x]` with the distance from `(x, y)` to the nearest blocked cell of row `y`
/// (0 for a blocked cell, `u32::MAX` when the row has none).
fn horizontal_distances(grid: &Grid, y: usize, out: &mut [u32]) {
    let blocked = |x: usize| !grid.is_free(Cell::new(x as u32, y as u32));
    let mut last = None;
    for (x, d) in out.iter_mut().enumerate() {
        if blocked(x) {
            last = Some(x);
        }
        *d = last.map_or(u32::MAX, |l| (x - l) as u32);
    }
    let mut next = None;
    for (x, d) in out.iter_mut().enumerate().rev() {
        if *d == 0 {
            next = Some(x);
        } else if let Some(n) = next {
            *d = (*d).min((n - x) as u32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::generate::SplitMix64;
    use super::*;

    #[test]
    fn inflation_stops_when_told_and_finishes_otherwise() {
        let grid = Grid::from_fn(30, 40, |x, y| (x, y) != (5, 20));
        assert_eq!(inflate_until(&grid, 1, || true), None);
        let mut polls = 0;
        let out = inflate_until(&grid, 1, || {
            polls += 1;
            false
        });
        assert_eq!(out, Some(inflate(&grid, 1)));
        assert_eq!(polls, 40 / ROWS_PER_POLL);
    }

    /// The definition, cell against cell.
    fn brute_force(grid: &Grid, radius: u32) -> Grid {
        let (w, h) = (grid.width(), grid.height());
        let r2 = radius as i64 * radius as i64;
        Grid::from_fn(w, h, |x, y| {
            grid.is_free(Cell::new(x, y))
                && (0..h).all(|by| {
                    (0..w).all(|bx| {
                        let (dx, dy) = (bx as i64 - x as i64, by as i64 - y as i64);
                        grid.is_free(Cell::new(bx, by)) || dx * dx + dy * dy > r2
                    })
                })
        })
    }

    #[test]
    fn matches_brute_force_on_random_grids() {
        let mut rng = SplitMix64::new(2024);
        for _ in 0..400 {
            let w = 1 + (rng.next_u64() % 14) as u32;
            let h = 1 + (rng.next_u64() % 14) as u32;
            let density = rng.next_f64() * 0.5;
            let grid = Grid::from_fn(w, h, |_, _| rng.next_f64() >= density);
            for radius in [0, 1, 2, 3, 4, 20] {
                let fast = inflate(&grid, radius);
                let slow = brute_force(&grid, radius);
                assert_eq!(
                    fast,
                    slow,
                    "{w}x{h}, radius {radius}\n{}",
                    grid.to_movingai()
                );
                assert_eq!(fast.free_cells(), slow.free_cells());
            }
        }
    }

    #[test]
    fn single_obstacle_grows_into_a_disc() {
        let grid = Grid::from_fn(7, 7, |x, y| (x, y) != (3, 3));
        let inflated = inflate(&grid, 2);
        let expected = [
            ".......", //
            "...@...", //
            "..@@@..", //
            ".@@@@@.", //
            "..@@@..", //
            "...@...", //
            ".......", //
        ]
        .join("\n");
        let text = inflated.to_movingai();
        assert_eq!(text.trim_end().rsplit("map\n").next().unwrap(), expected);
    }

    #[test]
    fn the_map_edge_is_not_an_obstacle() {
        let open = Grid::from_fn(5, 3, |_, _| true);
        assert_eq!(inflate(&open, 3), open);
        let closed = Grid::blocked(4, 4);
        assert_eq!(inflate(&closed, 2), closed);
        // A single huge radius blocks everything once there is one obstacle.
        let one = Grid::from_fn(9, 2, |x, y| (x, y) != (8, 1));
        assert_eq!(inflate(&one, u32::MAX).free_cells(), 0);
    }
}
