//! The free cell nearest to a point, optionally among those reachable from another: the core
//! of `GET /maps/{id}/nearest_free`, built from the ring scan that snaps goals
//! ([`nearest`](super::nearest::nearest)) and the table's flood ([`with_reachable`]).

use super::nearest::nearest;
use super::{RoutePoint, Snap};
use crate::grid::{Cell, Grid};
use crate::search::{with_reachable, Neighborhood, Scratch, Stop, StopReason};

/// The free cell whose centre is nearest to `around`'s point, no farther than `max_distance`
/// cells, or `None`; ties go to the smaller row, then the smaller column (as goal snapping
/// breaks them). With `from` (a free on-map cell) only cells reachable from it with 8-neighbour
/// moves that cut no corner count: one flood of `from`'s component first, then the ring scan.
///
/// Complexity: O(d²) cell tests for a cell `d` away (at most one pass over the map), plus the
/// flood, O(n log n) for a component of `n` cells, when `from` is given.
pub fn nearest_free(
    grid: &Grid,
    around: RoutePoint,
    max_distance: f64,
    from: Option<Cell>,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<Option<Snap>, StopReason> {
    let found = match from {
        None => nearest(grid, around, max_distance, |c| grid.is_free(c)),
        Some(from) => with_reachable(grid, Neighborhood::Eight, from, scratch, stop, |reached| {
            nearest(grid, around, max_distance, |c| {
                grid.is_free(c) && reached(c)
            })
        })?,
    };
    Ok(found.map(|(cell, distance)| Snap { cell, distance }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{parse_rows, MapLimits};

    #[test]
    fn the_nearest_free_cell_and_the_nearest_reachable_one() {
        // A wall splits the map; the point sits in the wall next to the right room.
        let grid = parse_rows(&["..@..", "..@..", "..@.."], &MapLimits::default()).unwrap();
        let around = RoutePoint::cell(Cell::new(2, 1));
        let (mut scratch, stop) = (Scratch::default(), Stop::never());
        let any = nearest_free(&grid, around, 5.0, None, &mut scratch, &stop).unwrap();
        assert_eq!(
            any,
            Some(Snap {
                cell: Cell::new(1, 1),
                distance: 1.0
            })
        );
        let right = Some(Cell::new(4, 2));
        let reachable = nearest_free(&grid, around, 5.0, right, &mut scratch, &stop).unwrap();
        assert_eq!(
            reachable,
            Some(Snap {
                cell: Cell::new(3, 1),
                distance: 1.0
            })
        );
        assert_eq!(
            nearest_free(&grid, around, 0.5, None, &mut scratch, &stop),
            Ok(None)
        );
    }
}
