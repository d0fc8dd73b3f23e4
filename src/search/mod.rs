//! The planners. Pure Rust and deterministic: no HTTP, no async runtime, no I/O.
//!
//! [`plan`] is the single entry point: it validates the query and its endpoints, runs the chosen
//! algorithm with reusable [`Scratch`] memory, and measures the search.
//!
//! On a map with a cost layer ([`MapView::with_costs`], [`PreparedMap::with_costs`]) `astar` and
//! `dijkstra` run the cost-aware A* of `costed.rs` and `improved_astar` weighs its moves the same
//! way; `jps` is refused. Without a layer the fast planners are untouched: the choice is made
//! once per query, never per node.

mod adaptive;
mod any_angle;
mod astar;
mod cone_slot;
mod cost;
mod costed;
mod general;
mod heuristic;
mod jps;
mod jump_table;
mod moves;
mod moves16;
mod open_list;
mod options;
mod paper_metrics;
mod prepared;
mod preset;
mod query;
mod query_options;
mod reached;
mod scratch;
mod stop;
mod table;
mod theta_star;

pub use adaptive::{AdaptiveWeight, ObstacleSums};
pub use astar::Counts;
pub use cone_slot::{Admission, ConeSlot};
pub use cost::Cost;
pub(crate) use costed::path_costs;
pub use costed::PathCosts;
pub use general::GeneralScratch;
pub use heuristic::Heuristic;
pub use jump_table::JumpTable;
pub use moves::{Direction, MoveTable, Neighborhood};
pub use moves16::{is_legal, toward_target, Move, MOVES};
pub use options::{
    turn_penalty_for_angle, AdaptiveFormula, CornerRule, Meeting, Named, OpenListKind, Smoothing,
    TurnPenalty, UnknownName, Weight,
};
pub use paper_metrics::{Change, PaperDelta, PaperMetrics};
pub use prepared::{MapView, PreparedMap};
pub use preset::Preset;
pub use query::{
    Algorithm, Query, QueryError, DEFAULT_COST_TRAVEL_MULTIPLIER, MAX_COST_TRAVEL_MULTIPLIER,
};
pub use query_options::{OptionsError, QueryOptions};
pub use reached::Reached;
pub use scratch::{Scratch, BYTES_PER_CELL, COSTED_BYTES_PER_CELL};
pub use stop::{Stop, StopReason};
pub use table::{
    choose as choose_table_method, row_major as table_row_major, table, with_reachable, CostTable,
    MethodChoice, Row, TableEntry, TableError, TableJob, TableMethod, TableQuery, PROBE_PAIRS,
};
pub use theta_star::ThetaParams;

use crate::grid::{Cell, CostLayer, Grid};
use crate::path;
use std::time::{Duration, Instant};

/// Work done by one search.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SearchStats {
    /// Node counts.
    pub counts: Counts,
    /// Time spent in the search itself (not validation or conversion).
    pub search_time: Duration,
}

/// A found path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// The cells from start to goal, each a legal move from the one before.
    pub path: Vec<Cell>,
    /// Length of the path in cells (1 per straight step, √2 per diagonal, √5 per knight move),
    /// on a cost layer too.
    pub cost: f64,
    /// On a cost layer, the objective: each move's length × (1 + m · cost / 252) for the cell
    /// it enters, summed along the path. `None` without a layer.
    pub weighted_cost: Option<f64>,
    /// On a cost layer, the costs of the path's cells (start and goal included).
    pub path_costs: Option<PathCosts>,
    /// Number of direction changes along the path.
    pub inflection_nodes: usize,
    /// Whether the path is guaranteed shortest (least-cost, on a cost layer).
    pub optimal: bool,
    /// Work done.
    pub stats: SearchStats,
    /// The path after co-linear node removal (Eq. 14), when smoothing was asked for.
    pub waypoints: Option<Vec<Cell>>,
    /// The Bezier-smoothed curve (Eq. 15) in cell coordinates, when asked for.
    pub smoothed: Option<Vec<(f64, f64)>>,
    /// Where the two searches met, for bidirectional search.
    pub meeting: Option<Cell>,
    /// Expanded nodes per direction (forward, backward), for bidirectional search.
    pub expanded_per_direction: Option<[u64; 2]>,
    /// Whether the pruned 16-8 neighbourhood failed and all 16 moves were used.
    pub fallback_used: bool,
    /// Expanded cells (forward, backward) when the query recorded them.
    pub expanded_cells: [Vec<Cell>; 2],
}

/// Why no plan was returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The start is off the map.
    #[error("start ({}, {}) is outside the {width} x {height} map", cell.x, cell.y)]
    StartOutOfBounds {
        /// The start.
        cell: Cell,
        /// Map width.
        width: u32,
        /// Map height.
        height: u32,
    },
    /// The goal is off the map.
    #[error("goal ({}, {}) is outside the {width} x {height} map", cell.x, cell.y)]
    GoalOutOfBounds {
        /// The goal.
        cell: Cell,
        /// Map width.
        width: u32,
        /// Map height.
        height: u32,
    },
    /// The start cell is an obstacle.
    #[error("start ({}, {}) is a blocked cell", .0.x, .0.y)]
    StartBlocked(Cell),
    /// The goal cell is an obstacle.
    #[error("goal ({}, {}) is a blocked cell", .0.x, .0.y)]
    GoalBlocked(Cell),
    /// The goal cannot be reached from the start.
    #[error("the goal cannot be reached from the start")]
    NoPath(SearchStats),
    /// The deadline passed before the search finished.
    #[error("the search hit its deadline before finding a path")]
    Timeout(SearchStats),
    /// The caller cancelled the search.
    #[error("the search was cancelled")]
    Cancelled(SearchStats),
    /// The query combines settings no planner honours ([`Query::validate`]).
    #[error(transparent)]
    InvalidQuery(#[from] QueryError),
}

/// Plans a path on `map` as `query` asks.
///
/// - `map`: a [`PreparedMap`] (its artefacts, such as the jump table, speed the search up) or a
///   bare [`Grid`] (planned on as it is).
/// - `scratch`: reused memory; keep one per thread.
/// - `stop`: can end the search early.
///
/// To reuse the returned path's memory as well, call [`plan_into`].
///
/// # Example
/// ```
/// use gridplan::grid::{parse_rows, Cell, MapLimits};
/// use gridplan::search::{plan, Query, Scratch, Stop};
///
/// let grid = parse_rows(&["....", ".@@.", "...."], &MapLimits::default()).unwrap();
/// let query = Query::new(Cell::new(0, 1), Cell::new(3, 1));
/// let plan = plan(&grid, &query, &mut Scratch::default(), &Stop::never()).unwrap();
/// assert_eq!(plan.path.first(), Some(&Cell::new(0, 1)));
/// // Around the wall: diagonals past its ends would cut a corner, so five straight steps.
/// assert!((plan.cost - 5.0).abs() < 1e-9);
/// ```
pub fn plan<'a>(
    map: impl Into<MapView<'a>>,
    query: &Query,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<Plan, PlanError> {
    let mut out = Plan::default();
    plan_into(map, query, scratch, stop, &mut out)?;
    Ok(out)
}

/// [`plan`], writing the result into `out` and reusing the memory of its `path`.
///
/// This is the allocation-free form for callers that plan in a loop: once `out.path` and the
/// scratch's own path buffer have grown to the longest path seen, an `astar`, `dijkstra` or
/// `jps` query without smoothing or recorded cells allocates nothing at all (a test counts).
/// On error `out` is left as it was, apart from its path's memory moving into `scratch`.
pub fn plan_into<'a>(
    map: impl Into<MapView<'a>>,
    query: &Query,
    scratch: &mut Scratch,
    stop: &Stop,
    out: &mut Plan,
) -> Result<(), PlanError> {
    plan_view(map.into(), query, scratch, stop, out)
}

/// [`plan_into`] on the view: one copy of the planner whatever the caller's map type.
fn plan_view(
    map: MapView<'_>,
    query: &Query,
    scratch: &mut Scratch,
    stop: &Stop,
    out: &mut Plan,
) -> Result<(), PlanError> {
    query.validate()?;
    let grid = map.grid;
    if let Some(layer) = map.costs {
        check_layer(grid, layer, query)?;
    }
    validate_endpoints(grid, query)?;
    // The caller's buffer becomes the one the search writes into; the scratch keeps whichever
    // buffer is not returned, so the two trade places query by query without allocating.
    if out.path.capacity() > scratch.path.capacity() {
        std::mem::swap(&mut out.path, &mut scratch.path);
    }
    let started = Instant::now();
    let found = if query.start == query.goal {
        // Already there; every planner agrees, and none needs to search.
        let mut path = std::mem::take(&mut scratch.path);
        path.clear();
        path.push(query.start);
        Found {
            path,
            meeting: query.bidirectional.map(|_| query.start),
            expanded_per_direction: query.bidirectional.map(|_| [0, 0]),
            ..Found::default()
        }
    } else if query.algorithm == Algorithm::ThetaStar {
        any_angle::run(map, query, scratch, stop, started)?
    } else if query.algorithm == Algorithm::Jps {
        let moves = MoveTable::new(grid, query.neighborhood);
        let mut counts = Counts::default();
        let outcome = jps::jps(
            grid,
            map.jump_table,
            &moves,
            query.start,
            query.goal,
            scratch,
            stop,
            &mut counts,
        );
        fast_result(outcome, counts, started)?
    } else if general::needed(query) {
        let result = general::search(grid, map.costs, query, &mut scratch.general, stop);
        let counts = Counts {
            expanded: result.counts[0].expanded + result.counts[1].expanded,
            generated: result.counts[0].generated + result.counts[1].generated,
        };
        let stats = SearchStats {
            counts,
            search_time: started.elapsed(),
        };
        match (result.path, result.stopped) {
            (Some(path), _) => Found {
                path,
                any_angle: None,
                stats,
                meeting: result.meeting,
                expanded_per_direction: query
                    .bidirectional
                    .map(|_| [result.counts[0].expanded, result.counts[1].expanded]),
                fallback_used: result.fallback_used,
                expanded_cells: result.expanded,
            },
            (None, Some(reason)) => return Err(stopped(reason, stats)),
            (None, None) => return Err(PlanError::NoPath(stats)),
        }
    } else if let Some(layer) = map.costs {
        let moves = MoveTable::new(grid, query.neighborhood);
        let mut counts = Counts::default();
        let outcome = costed::astar(
            grid,
            layer,
            &moves,
            query.effective_heuristic(),
            fixed_weight(query),
            query.cost_travel_multiplier,
            query.start,
            query.goal,
            scratch,
            stop,
            &mut counts,
        );
        with_closed_cells(fast_result(outcome, counts, started)?, grid, scratch, query)
    } else {
        let moves = MoveTable::new(grid, query.neighborhood);
        let mut counts = Counts::default();
        let weight = fixed_weight(query);
        let outcome = astar::astar(
            grid,
            &moves,
            query.effective_heuristic(),
            weight,
            query.start,
            query.goal,
            scratch,
            stop,
            &mut counts,
        );
        with_closed_cells(fast_result(outcome, counts, started)?, grid, scratch, query)
    };
    let previous = std::mem::replace(out, found.into_plan(grid, map.costs, query));
    // Keep the old path's memory for the next query.
    if previous.path.capacity() > scratch.path.capacity() {
        scratch.path = previous.path;
    }
    Ok(())
}

/// The weight of the fast planners: fixed or 1 (they never run adaptive weights).
fn fixed_weight(query: &Query) -> f64 {
    match query.weight {
        Weight::Fixed(w) => w,
        Weight::One | Weight::Adaptive(_) => 1.0,
    }
}

/// Whether `query` can run on `grid` with cost layer `layer`: not `jps`, and the layer must have
/// the grid's size.
fn check_layer(grid: &Grid, layer: &CostLayer, query: &Query) -> Result<(), QueryError> {
    if query.algorithm == Algorithm::Jps {
        return Err(QueryError::JpsNeedsUniformCosts);
    }
    if (layer.width(), layer.height()) != (grid.width(), grid.height()) {
        return Err(QueryError::CostLayerMismatch {
            grid_width: grid.width(),
            grid_height: grid.height(),
            layer_width: layer.width(),
            layer_height: layer.height(),
        });
    }
    Ok(())
}

/// The result of the fast planners (A*, JPS), which share their outcome type.
fn fast_result(
    outcome: astar::Outcome,
    counts: Counts,
    started: Instant,
) -> Result<Found, PlanError> {
    let stats = SearchStats {
        counts,
        search_time: started.elapsed(),
    };
    match outcome {
        astar::Outcome::Found(path) => Ok(Found {
            path,
            stats,
            ..Found::default()
        }),
        astar::Outcome::Exhausted => Err(PlanError::NoPath(stats)),
        astar::Outcome::Stopped(reason) => Err(stopped(reason, stats)),
    }
}

/// With `record_expanded` (a picture), the cells a fast A* closed, read back from its scratch
/// after the search, so that the picture shows the very search the JSON answer reports: routing
/// such queries to the general planner instead ran a search with other tie-breaking (127 244
/// expanded cells pictured against 127 242 reported on Paris_1_512). Costs one pass over the
/// map, only when a picture is drawn; the cells come in map order, not expansion order.
fn with_closed_cells(mut found: Found, grid: &Grid, scratch: &Scratch, query: &Query) -> Found {
    if query.record_expanded {
        found.expanded_cells[0] = (0..grid.padded_len())
            .filter(|&i| scratch.was_closed(i))
            .map(|i| grid.cell_at(i))
            .collect();
    }
    found
}

fn stopped(reason: StopReason, stats: SearchStats) -> PlanError {
    match reason {
        StopReason::Deadline => PlanError::Timeout(stats),
        StopReason::Cancelled => PlanError::Cancelled(stats),
    }
}

/// What an any-angle search adds to its cells: its corners, the polyline's length and the
/// objective it minimised.
struct AnyAngle {
    waypoints: Vec<Cell>,
    length: f64,
    cost: f64,
}

/// A search's raw result before metrics and post-processing.
#[derive(Default)]
struct Found {
    path: Vec<Cell>,
    /// For `theta_star`.
    any_angle: Option<AnyAngle>,
    stats: SearchStats,
    meeting: Option<Cell>,
    expanded_per_direction: Option<[u64; 2]>,
    fallback_used: bool,
    expanded_cells: [Vec<Cell>; 2],
}

impl Found {
    fn into_plan(self, grid: &Grid, costs: Option<&CostLayer>, query: &Query) -> Plan {
        // An any-angle path's corners are its waypoints whatever the smoothing; the grid
        // planners' come from co-linear removal.
        let corners = |path: &[Cell]| match &self.any_angle {
            Some(any) => any.waypoints.clone(),
            None => path::remove_collinear(path),
        };
        let (waypoints, smoothed) = match (query.smoothing, &self.any_angle) {
            (Smoothing::None, None) => (None, None),
            (Smoothing::None | Smoothing::Collinear, _) => (Some(corners(&self.path)), None),
            (Smoothing::Bezier, _) => {
                let waypoints = corners(&self.path);
                let curve = path::bezier_smooth(grid, &waypoints);
                (Some(waypoints), Some(curve))
            }
        };
        let (mut weighted_cost, path_costs) = costs
            .map(|layer| costed::path_costs(&self.path, layer, query.cost_travel_multiplier))
            .unzip();
        let cost = match &self.any_angle {
            Some(any) => {
                // Theta*'s own objective (Nav2's), not the grid planners' model.
                weighted_cost = Some(any.cost);
                any.length
            }
            None => path::path_cost(&self.path),
        };
        Plan {
            cost,
            weighted_cost,
            path_costs,
            // An any-angle path turns only at its corners, not at the raster's steps.
            inflection_nodes: match &self.any_angle {
                Some(any) => any.waypoints.len().saturating_sub(2),
                None => path::inflection_nodes(&self.path),
            },
            optimal: query.is_optimal(),
            path: self.path,
            stats: self.stats,
            waypoints,
            smoothed,
            meeting: self.meeting,
            expanded_per_direction: self.expanded_per_direction,
            fallback_used: self.fallback_used,
            expanded_cells: self.expanded_cells,
        }
    }
}

fn validate_endpoints(grid: &Grid, query: &Query) -> Result<(), PlanError> {
    let (width, height) = (grid.width(), grid.height());
    if !grid.contains(query.start) {
        return Err(PlanError::StartOutOfBounds {
            cell: query.start,
            width,
            height,
        });
    }
    if !grid.contains(query.goal) {
        return Err(PlanError::GoalOutOfBounds {
            cell: query.goal,
            width,
            height,
        });
    }
    if !grid.is_free(query.start) {
        return Err(PlanError::StartBlocked(query.start));
    }
    if !grid.is_free(query.goal) {
        return Err(PlanError::GoalBlocked(query.goal));
    }
    Ok(())
}
