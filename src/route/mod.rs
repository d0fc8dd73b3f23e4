//! Routes: several searches that together answer one request.
//!
//! A [`Route`] goes from a start through via points, in order, to a goal (Nav2's
//! ComputePathThroughPoses), one leg per search. It may snap a blocked start out to the
//! nearest free cell, snap a blocked or unreachable goal (or via point) to the nearest
//! reachable free cell within a tolerance, and end at the reachable cell closest to an
//! unreachable goal instead of failing. All of it runs as one job: one scratch, one deadline,
//! one cancel flag.
//!
//! Pure planning logic like the rest of the core: cells and continuous cell coordinates, no
//! metres (the HTTP edge converts with the map's frame), no HTTP types.
//!
//! # How a leg finds its goal
//! Exact, and with at most three searches, not one per candidate cell:
//! 1. The target is the goal cell when it is free, else the free cell nearest to the goal
//!    point within the tolerance (any distance with [`OnUnreachable::Closest`]), found ring by
//!    ring around it.
//! 2. Plan to the target. Found: done — it is the nearest free cell, and it is reachable.
//! 3. No path: the failed search has closed every cell the leg's start can reach
//!    ([`Reached`]; for `jps` and bidirectional search an exhaustive flood with the same moves
//!    runs first). The answer is the reached cell nearest to the goal point within the
//!    tolerance (any distance, when closest), found ring by ring again; plan to it.
//!
//! A snapped goal within the tolerance is a full success; a closest cell beyond it makes the
//! route `partial` and ends it there.

mod leg;
mod nearest;

// The nearest free cell on its own (`GET /maps/{id}/nearest_free`).
mod free;
pub use free::nearest_free;

use crate::grid::{Cell, CostLayer, Grid};
use crate::path;
use crate::search::{self, MapView, Plan, PlanError, Query, Scratch, SearchStats, Stop};

/// A point to plan from or to: the cell it lies in and where in it, in continuous cell
/// coordinates (cell centres at whole numbers), so that distances are measured from the point
/// a client asked for, not from its cell's centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoutePoint {
    /// The cell the point lies in.
    pub cell: Cell,
    /// The point, within half a cell of `cell`'s centre on each axis.
    pub point: (f64, f64),
}

impl RoutePoint {
    /// The centre of `cell`.
    pub fn cell(cell: Cell) -> Self {
        Self {
            cell,
            point: (f64::from(cell.x), f64::from(cell.y)),
        }
    }
}

/// What to do when a leg's goal cannot be reached (nor any cell within the tolerance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OnUnreachable {
    /// Fail with the search's error (`no_path`, or `goal_blocked` for a blocked goal).
    #[default]
    Fail,
    /// Plan to the reachable cell closest to the goal (Euclidean distance from the goal point)
    /// and end the route there, marked partial.
    Closest,
}

/// A route to plan: one leg from `start` to the first via point, …, the last to `goal`.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The search settings of every leg; its `start` and `goal` are ignored.
    pub query: Query,
    /// Where the route starts.
    pub start: RoutePoint,
    /// Points passed in order between start and goal.
    pub via: Vec<RoutePoint>,
    /// Where it ends.
    pub goal: RoutePoint,
    /// How far (cells) a blocked start may move to the nearest free cell; 0 = not at all.
    pub start_tolerance: f64,
    /// How far (cells) from a via point or the goal a leg may end instead, when that point is
    /// blocked or unreachable; 0 = exactly there.
    pub goal_tolerance: f64,
    /// What to do when a leg cannot get within its tolerance.
    pub on_unreachable: OnUnreachable,
}

impl Route {
    /// Most via points a route takes: each is a search, and all run under one deadline.
    pub const MAX_VIA: usize = 64;

    /// A route from `query.start` to `query.goal` with no via points, tolerances or fallback:
    /// the same plan as the query alone.
    pub fn new(query: Query) -> Self {
        Self {
            start: RoutePoint::cell(query.start),
            goal: RoutePoint::cell(query.goal),
            query,
            via: Vec::new(),
            start_tolerance: 0.0,
            goal_tolerance: 0.0,
            on_unreachable: OnUnreachable::Fail,
        }
    }
}

/// A cell a point was moved to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snap {
    /// The cell planned from or to instead.
    pub cell: Cell,
    /// Distance in cells from the requested point to that cell's centre.
    pub distance: f64,
}

/// One leg of a planned route.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Its plan; the stats count every search the leg took (a failed first try, a flood).
    pub plan: Plan,
    /// Where the leg ended instead of its via point or goal, when it was moved.
    pub snapped_goal: Option<Snap>,
}

/// A planned route.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutePlan {
    /// The legs joined: each leg's path after the first without its first cell (the junction),
    /// likewise the waypoints and the smoothed curve (each leg smoothed on its own, so the
    /// route passes every via point); costs and node counts summed.
    pub plan: Plan,
    /// The legs planned, in order.
    pub legs: Vec<Leg>,
    /// Where the route started instead of its start, when that was blocked.
    pub snapped_start: Option<Snap>,
    /// Whether the route stopped short at the cell closest to an unreachable via point or goal.
    pub partial: bool,
}

impl RoutePlan {
    /// Nav2's `last_reached_index`: −1 when every via point and the goal were reached, else
    /// the index (in the via list, the goal last) of the last one reached — −1 again for a
    /// partial route that reached none.
    pub fn last_reached_index(&self) -> i64 {
        if self.partial {
            self.legs.len() as i64 - 2
        } else {
            -1
        }
    }
}

/// Why a route was not planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{error}")]
pub struct RouteError {
    /// What went wrong, as for a single plan; `GoalOutOfBounds` and `GoalBlocked` of a leg
    /// that ends at a via point are about that via point.
    pub error: PlanError,
    /// The leg that failed (0 for errors about the start or the whole query); the legs before
    /// it were planned.
    pub leg: usize,
    /// Whether that leg ends at a via point rather than the goal.
    pub at_via: bool,
    /// The tolerance (cells) within which no usable cell was found, when snapping was tried.
    pub tolerance: Option<f64>,
}

impl RouteError {
    /// Nav2's `last_reached_index`: the index of the last via point reached, −1 for none.
    pub fn last_reached_index(&self) -> i64 {
        self.leg as i64 - 1
    }

    fn at(leg: usize, at_via: bool, error: PlanError) -> Self {
        Self {
            error,
            leg,
            at_via,
            tolerance: None,
        }
    }
}

/// Plans `route` on `map`: its legs in order, each on the previous one's end.
///
/// Every endpoint is checked before any search: a start, via point or goal off the map fails
/// at once. `stop` bounds the whole route. Complexity: a leg costs one search, or for a
/// goal that needs snapping at most three (see the module doc) plus ring scans of O(d²) cells
/// for a cell `d` cells from the goal.
pub fn plan_route<'a>(
    map: impl Into<MapView<'a>>,
    route: &Route,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<RoutePlan, RouteError> {
    let map = map.into();
    let grid = map.grid();
    route
        .query
        .validate()
        .map_err(|e| RouteError::at(0, false, e.into()))?;
    check_bounds(grid, route)?;
    let (start, snapped_start) = leg::snap_start(grid, route)?;
    let costs = map
        .costs()
        .map(|layer| (layer, route.query.cost_travel_multiplier));
    let mut legs: Vec<Leg> = Vec::with_capacity(route.via.len() + 1);
    let mut from = start;
    let targets = route.via.iter().chain(std::iter::once(&route.goal));
    for (index, &to) in targets.enumerate() {
        let at_via = index < route.via.len();
        let leg = leg::plan_leg(map, route, from, to, scratch, stop)
            .map_err(|e| e.into_route_error(index, at_via))?;
        let reached = !leg.partial;
        from = *leg.leg.plan.path.last().unwrap_or(&from);
        legs.push(leg.leg);
        if !reached {
            return Ok(join(legs, snapped_start, true, costs));
        }
    }
    Ok(join(legs, snapped_start, false, costs))
}

fn check_bounds(grid: &Grid, route: &Route) -> Result<(), RouteError> {
    let (width, height) = (grid.width(), grid.height());
    if !grid.contains(route.start.cell) {
        let error = PlanError::StartOutOfBounds {
            cell: route.start.cell,
            width,
            height,
        };
        return Err(RouteError::at(0, false, error));
    }
    let targets = route.via.iter().chain(std::iter::once(&route.goal));
    for (index, to) in targets.enumerate() {
        if !grid.contains(to.cell) {
            let error = PlanError::GoalOutOfBounds {
                cell: to.cell,
                width,
                height,
            };
            return Err(RouteError::at(index, index < route.via.len(), error));
        }
    }
    Ok(())
}

/// The route's joined plan from its legs (at least one). On a cost layer (`costs`: the layer and
/// the query's multiplier) the path's cell costs are those of the joined path.
fn join(
    legs: Vec<Leg>,
    snapped_start: Option<Snap>,
    partial: bool,
    costs: Option<(&CostLayer, f64)>,
) -> RoutePlan {
    let plans = || legs.iter().map(|l| &l.plan);
    let mut path: Vec<Cell> = Vec::with_capacity(plans().map(|p| p.path.len()).sum());
    let mut waypoints = plans().all(|p| p.waypoints.is_some()).then(Vec::new);
    let mut smoothed = plans().all(|p| p.smoothed.is_some()).then(Vec::new);
    let mut stats = SearchStats::default();
    let mut per_direction = true;
    let mut expanded_per_direction = [0, 0];
    let mut expanded_cells: [Vec<Cell>; 2] = [Vec::new(), Vec::new()];
    for (i, plan) in plans().enumerate() {
        // Every leg after the first starts where the one before ended: skip the junction.
        let skip = usize::from(i > 0);
        path.extend(plan.path.iter().skip(skip));
        if let (Some(all), Some(own)) = (&mut waypoints, &plan.waypoints) {
            all.extend(own.iter().skip(skip));
        }
        if let (Some(all), Some(own)) = (&mut smoothed, &plan.smoothed) {
            all.extend(own.iter().skip(skip));
        }
        stats.counts.expanded += plan.stats.counts.expanded;
        stats.counts.generated += plan.stats.counts.generated;
        stats.search_time += plan.stats.search_time;
        match plan.expanded_per_direction {
            Some([f, b]) => {
                expanded_per_direction[0] += f;
                expanded_per_direction[1] += b;
            }
            None => per_direction = false,
        }
        for (all, own) in expanded_cells.iter_mut().zip(&plan.expanded_cells) {
            all.extend_from_slice(own);
        }
    }
    let single = (legs.len() == 1).then(|| &legs[0].plan);
    let plan = Plan {
        cost: plans().map(|p| p.cost).fold(0.0, |a, b| a + b),
        // The objective adds up leg by leg (each move belongs to one leg, and a `theta_star`
        // leg's is Theta*'s own); the cell costs are read along the joined path, so that a
        // junction cell counts once in the mean.
        weighted_cost: plans()
            .map(|p| p.weighted_cost)
            .try_fold(0.0, |a, b| b.map(|b| a + b)),
        path_costs: costs.map(|(layer, multiplier)| search::path_costs(&path, layer, multiplier).1),
        inflection_nodes: path::inflection_nodes(&path),
        optimal: plans().all(|p| p.optimal),
        path,
        stats,
        waypoints,
        smoothed,
        meeting: single.and_then(|p| p.meeting),
        expanded_per_direction: per_direction.then_some(expanded_per_direction),
        fallback_used: plans().any(|p| p.fallback_used),
        expanded_cells,
    };
    RoutePlan {
        plan,
        legs,
        snapped_start,
        partial,
    }
}
