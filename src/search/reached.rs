//! What a search that found no path leaves behind: the set of cells it reached.
//!
//! When the open list of a one-directional A*-family search empties, the search has closed
//! every cell reachable from the start — its generation stamps in the [`Scratch`] say which.
//! Reading them afterwards answers "which cells can the start reach?" exactly, for the price
//! of the failed search already paid, and costs the searches that succeed nothing at all: the
//! loops are untouched. Route planning uses it to snap an unreachable goal to the nearest
//! reachable cell and to stop a route at the cell closest to its goal.
//!
//! Jump Point Search closes only jump points and a bidirectional search may stop when either
//! side runs dry, so neither leaves the full set: [`Query::flood`] is the exhaustive query with
//! their moves to run instead.

use super::{general, Algorithm, Neighborhood, Query, Scratch};
use crate::grid::{Cell, Grid};

/// The cells the last search on a [`Scratch`] closed.
///
/// Valid only right after [`plan_into`](super::plan_into) returned
/// [`PlanError::NoPath`](super::PlanError::NoPath) for a query that
/// [exhausts](Query::exhausts_reachable), on the same grid and scratch: then it is exactly the
/// set of cells reachable from the start under the query's moves.
#[derive(Clone, Copy)]
pub struct Reached<'a> {
    grid: &'a Grid,
    scratch: &'a Scratch,
    /// Whether the general planner ran (its labels are separate from the fast planners').
    general: bool,
}

impl<'a> Reached<'a> {
    /// The cells `query`'s failed search on `grid` left closed in `scratch`, or `None` when the
    /// query does not [exhaust](Query::exhausts_reachable) what it can reach.
    pub fn after(grid: &'a Grid, query: &Query, scratch: &'a Scratch) -> Option<Self> {
        query.exhausts_reachable().then(|| Self {
            grid,
            scratch,
            general: general::needed(query),
        })
    }

    /// Whether the search reached `cell` (`false` off the map).
    pub fn contains(&self, cell: Cell) -> bool {
        if !self.grid.contains(cell) {
            return false;
        }
        let index = self.grid.padded_index(cell);
        if self.general {
            self.scratch.general.closed_forward(index)
        } else {
            self.scratch.was_closed(index)
        }
    }
}

impl Query {
    /// Whether a search for this query that finds no path has closed every cell reachable
    /// from the start: true for one-directional A*, Dijkstra and the paper's planner (the
    /// 16-8 neighbourhood falls back to all 16 moves before giving up), false for `jps` and
    /// bidirectional search.
    pub fn exhausts_reachable(&self) -> bool {
        self.algorithm != Algorithm::Jps && self.bidirectional.is_none()
    }

    /// The exhaustive search with this query's moves: Dijkstra on the same neighbourhood (the
    /// 16-8 rule's fallback, all 16, for it) and corner rule, one-directional, nothing else.
    /// It reaches exactly the cells this query can plan to, and
    /// [exhausts](Self::exhausts_reachable) them.
    pub fn flood(&self) -> Query {
        let neighborhood = match self.neighborhood {
            Neighborhood::SixteenEight => Neighborhood::Sixteen,
            n => n,
        };
        Query {
            algorithm: Algorithm::Dijkstra,
            neighborhood,
            corner_rule: self.corner_rule,
            ..Query::new(self.start, self.goal)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{parse_rows, MapLimits};
    use crate::search::{
        plan, CornerRule, Meeting, PlanError, Preset, Scratch, Stop, TurnPenalty, Weight,
    };

    /// Two rooms: the left one (columns 0–2) and the right one (columns 4–6), a wall between.
    fn rooms() -> Grid {
        let rows = [".......", "...@...", "...@...", "...@...", "...@..."];
        let mut grid = parse_rows(&rows, &MapLimits::default()).unwrap();
        grid.set_free(3, 0, false);
        grid
    }

    fn reached_set(grid: &Grid, query: &Query) -> Vec<Cell> {
        let mut scratch = Scratch::default();
        let result = plan(grid, query, &mut scratch, &Stop::never());
        assert!(matches!(result, Err(PlanError::NoPath(_))), "{result:?}");
        let reached = Reached::after(grid, query, &scratch).expect("an exhaustive query");
        (0..grid.height())
            .flat_map(|y| (0..grid.width()).map(move |x| Cell::new(x, y)))
            .filter(|&c| reached.contains(c))
            .collect()
    }

    #[test]
    fn a_failed_search_reached_exactly_the_start_component() {
        let grid = rooms();
        let left: Vec<Cell> = (0..5)
            .flat_map(|y| (0..3).map(move |x| Cell::new(x, y)))
            .collect();
        let (start, goal) = (Cell::new(1, 2), Cell::new(5, 2));
        let queries = [
            Query::new(start, goal),
            Query {
                algorithm: Algorithm::Dijkstra,
                ..Query::new(start, goal)
            },
            Query {
                weight: Weight::Fixed(2.5),
                ..Query::new(start, goal)
            },
            Query {
                turn_penalty: Some(TurnPenalty::Heading),
                corner_rule: CornerRule::Paper,
                ..Query::new(start, goal)
            },
            Query {
                bidirectional: None,
                ..Preset::Paper.query(start, goal)
            },
        ];
        for query in queries {
            assert_eq!(reached_set(&grid, &query), left, "{query:?}");
        }
    }

    #[test]
    fn jps_and_bidirectional_searches_are_not_exhaustive_but_their_flood_is() {
        let (start, goal) = (Cell::new(1, 2), Cell::new(5, 2));
        let jps = Preset::Balanced.query(start, goal);
        let paper = Preset::Paper.query(start, goal);
        let optimal = Query {
            bidirectional: Some(Meeting::Optimal),
            ..Query::new(start, goal)
        };
        for query in [jps, paper, optimal] {
            assert!(!query.exhausts_reachable(), "{query:?}");
            let flood = query.flood();
            assert!(flood.exhausts_reachable());
            assert_eq!((flood.start, flood.goal), (start, goal));
            assert_eq!(flood.corner_rule, query.corner_rule);
            assert_ne!(flood.neighborhood, Neighborhood::SixteenEight);
            assert_eq!(flood.validate(), Ok(()));
            assert_eq!(reached_set(&rooms(), &flood).len(), 15, "{query:?}");
        }
    }

    #[test]
    fn nothing_off_the_map_is_reached() {
        let grid = rooms();
        let query = Query::new(Cell::new(1, 2), Cell::new(5, 2));
        let mut scratch = Scratch::default();
        let _ = plan(&grid, &query, &mut scratch, &Stop::never());
        let reached = Reached::after(&grid, &query, &scratch).unwrap();
        assert!(reached.contains(Cell::new(0, 0)));
        assert!(!reached.contains(Cell::new(7, 0)) && !reached.contains(Cell::new(0, 5)));
        assert!(!reached.contains(Cell::new(3, 2)), "a wall cell");
    }
}
