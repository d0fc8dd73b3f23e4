//! One leg of a route: from a free cell to a point, snapping the goal when it must (see the
//! module doc of [`route`](super) for the method).

use super::nearest::{distance, nearest, SLACK};
use super::{Leg, Route, RouteError, RoutePoint, Snap};
use crate::grid::{Cell, Grid};
use crate::search::{
    plan_into, MapView, Plan, PlanError, Query, Reached, Scratch, SearchStats, Stop,
};

/// A planned leg, and whether it stopped short of its tolerance (a closest cell).
pub(super) struct PlannedLeg {
    pub leg: Leg,
    pub partial: bool,
}

/// Why a leg failed, before the route says which leg it was.
pub(super) struct LegError {
    error: PlanError,
    tolerance: Option<f64>,
}

impl LegError {
    pub(super) fn into_route_error(self, leg: usize, at_via: bool) -> RouteError {
        RouteError {
            error: self.error,
            leg,
            at_via,
            tolerance: self.tolerance,
        }
    }
}

impl From<PlanError> for LegError {
    fn from(error: PlanError) -> Self {
        Self {
            error,
            tolerance: None,
        }
    }
}

/// The route's start cell: its own when free, else the nearest free cell within the start
/// tolerance (reachability is not asked: the robot is there, and the nearest free cell is
/// where it can get out to).
pub(super) fn snap_start(grid: &Grid, route: &Route) -> Result<(Cell, Option<Snap>), RouteError> {
    let start = route.start;
    if grid.is_free(start.cell) {
        return Ok((start.cell, None));
    }
    let blocked = |tolerance| RouteError {
        error: PlanError::StartBlocked(start.cell),
        leg: 0,
        at_via: false,
        tolerance,
    };
    let tolerance = as_radius(route.start_tolerance);
    if tolerance == 0.0 {
        return Err(blocked(None));
    }
    match nearest(grid, start, tolerance, |c| grid.is_free(c)) {
        Some((cell, distance)) => Ok((cell, Some(Snap { cell, distance }))),
        None => Err(blocked(Some(tolerance))),
    }
}

/// A tolerance as a search radius: negative or NaN is none (the HTTP edge refuses them; the
/// core must not scan the whole map for them).
fn as_radius(tolerance: f64) -> f64 {
    if tolerance > 0.0 {
        tolerance
    } else {
        0.0
    }
}

/// Plans from `from` (free) to `to` (on the map) as the route says.
pub(super) fn plan_leg(
    map: MapView<'_>,
    route: &Route,
    from: Cell,
    to: RoutePoint,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<PlannedLeg, LegError> {
    let grid = map.grid();
    let tolerance = as_radius(route.goal_tolerance);
    let closest = route.on_unreachable == super::OnUnreachable::Closest;
    let snapping = tolerance > 0.0 || closest;
    // How far from the goal a cell may lie: beyond the tolerance only for the closest cell.
    let radius = if closest { f64::INFINITY } else { tolerance };
    let not_within = |error: PlanError| LegError {
        error,
        tolerance: (tolerance > 0.0).then_some(tolerance),
    };
    let target = if grid.is_free(to.cell) {
        to.cell
    } else if !snapping {
        return Err(PlanError::GoalBlocked(to.cell).into());
    } else {
        match nearest(grid, to, radius, |c| grid.is_free(c)) {
            Some((cell, _)) => cell,
            None => return Err(not_within(PlanError::GoalBlocked(to.cell))),
        }
    };
    let mut search = Searches::new(map, &route.query, scratch, stop);
    let stats = match search.plan(from, target) {
        Ok(plan) => return Ok(finish(plan, to, tolerance, Default::default())),
        Err(PlanError::NoPath(stats)) if snapping => stats,
        Err(e) => return Err(e.into()),
    };
    let mut spent = Spent::default();
    spent.add(&stats);
    let found = {
        let reached = search.reached(&mut spent)?;
        nearest(grid, to, radius, |c| reached.contains(c))
    };
    let Some((cell, _)) = found else {
        return Err(not_within(PlanError::NoPath(
            spent.total(SearchStats::default()),
        )));
    };
    let plan = search.plan(from, cell).map_err(|e| match e {
        PlanError::NoPath(s) => LegError::from(PlanError::NoPath(spent.total(s))),
        e => e.into(),
    })?;
    Ok(finish(plan, to, tolerance, spent))
}

/// The leg's result: where it ended against where it was asked to, and all the work done.
fn finish(mut plan: Plan, to: RoutePoint, tolerance: f64, spent: Spent) -> PlannedLeg {
    let end = *plan.path.last().unwrap_or(&to.cell);
    plan.stats.counts.expanded += spent.expanded;
    plan.stats.counts.generated += spent.generated;
    plan.stats.search_time += spent.time;
    if end == to.cell {
        return PlannedLeg {
            leg: Leg {
                plan,
                snapped_goal: None,
            },
            partial: false,
        };
    }
    let d = distance(to.point, end);
    PlannedLeg {
        leg: Leg {
            plan,
            snapped_goal: Some(Snap {
                cell: end,
                distance: d,
            }),
        },
        partial: d > tolerance + SLACK,
    }
}

/// Work done by searches whose result was not the leg's plan.
#[derive(Default)]
struct Spent {
    expanded: u64,
    generated: u64,
    time: std::time::Duration,
}

impl Spent {
    fn add(&mut self, stats: &SearchStats) {
        self.expanded += stats.counts.expanded;
        self.generated += stats.counts.generated;
        self.time += stats.search_time;
    }

    /// `last` with everything spent before it added.
    fn total(&self, mut last: SearchStats) -> SearchStats {
        last.counts.expanded += self.expanded;
        last.counts.generated += self.generated;
        last.search_time += self.time;
        last
    }
}

/// The searches of one leg, sharing the map, settings, scratch and deadline.
struct Searches<'m, 's> {
    map: MapView<'m>,
    query: &'s Query,
    scratch: &'s mut Scratch,
    stop: &'s Stop,
    /// The query of the last search, which [`Reached`] must be read with.
    last: Query,
}

impl<'m, 's> Searches<'m, 's> {
    fn new(map: MapView<'m>, query: &'s Query, scratch: &'s mut Scratch, stop: &'s Stop) -> Self {
        Self {
            map,
            query,
            scratch,
            stop,
            last: query.clone(),
        }
    }

    fn plan(&mut self, from: Cell, to: Cell) -> Result<Plan, PlanError> {
        self.last = Query {
            start: from,
            goal: to,
            ..self.query.clone()
        };
        let mut plan = Plan::default();
        plan_into(self.map, &self.last, self.scratch, self.stop, &mut plan).map(|()| plan)
    }

    /// The cells the leg's start reaches, after the last search found no path: read from that
    /// search when it was exhaustive, else from a flood with its moves run now (its work added
    /// to `spent`).
    fn reached(&mut self, spent: &mut Spent) -> Result<Reached<'_>, LegError> {
        if !self.last.exhausts_reachable() {
            self.last = self.last.flood();
            let mut plan = Plan::default();
            match plan_into(self.map, &self.last, self.scratch, self.stop, &mut plan) {
                Err(PlanError::NoPath(stats)) => spent.add(&stats),
                // The planner missed a path its flood found; answer as the planner did.
                Ok(()) => {
                    spent.add(&plan.stats);
                    let stats = spent.total(SearchStats::default());
                    return Err(PlanError::NoPath(stats).into());
                }
                Err(e) => return Err(e.into()),
            }
        }
        Reached::after(self.map.grid(), &self.last, self.scratch)
            .ok_or_else(|| PlanError::NoPath(spent.total(SearchStats::default())).into())
    }
}
