//! `theta_star` as [`plan`](super::plan) runs it: its weights checked, its outcome turned into
//! the result every planner returns, with its corners as the plan's waypoints.

use super::astar::Counts;
use super::stop::Stop;
use super::theta_star::{theta_star, ThetaOutcome, ThetaParams};
use super::MapView;
use super::{stopped, AnyAngle, Found, PlanError, Query, Scratch, SearchStats};
use std::time::Instant;

/// The largest Theta* weight: far beyond any useful trade-off, and a bound that keeps costs far
/// from where `f64` loses precision.
const MAX_WEIGHT: f64 = 1000.0;

impl ThetaParams {
    /// Whether the weights make a search: finite, `w_euc_cost` in (0, 1000] (the heuristic is
    /// `min(w_euc_cost, 1)` × distance, so a zero length weight would leave it nothing to
    /// estimate), `w_traversal_cost` and `w_heuristic_cost` in [0, 1000].
    pub fn is_valid(&self) -> bool {
        let within = |w: f64| w.is_finite() && (0.0..=MAX_WEIGHT).contains(&w);
        within(self.w_euc_cost)
            && self.w_euc_cost > 0.0
            && within(self.w_traversal_cost)
            && within(self.w_heuristic_cost)
    }
}

/// Runs `theta_star` for `query` (validated, endpoints free and on the map).
pub(super) fn run(
    map: MapView<'_>,
    query: &Query,
    scratch: &mut Scratch,
    stop: &Stop,
    started: Instant,
) -> Result<Found, PlanError> {
    let mut counts = Counts::default();
    // Built on the map's first query, inside this one's search time: that is when it is paid.
    let clearance = map.cones();
    let outcome = theta_star(
        map.grid,
        map.costs,
        clearance,
        &query.theta,
        query.start,
        query.goal,
        &mut scratch.theta,
        stop,
        &mut counts,
    );
    let stats = SearchStats {
        counts,
        search_time: started.elapsed(),
    };
    match outcome {
        ThetaOutcome::Found(found) => Ok(Found {
            path: found.cells,
            stats,
            any_angle: Some(AnyAngle {
                waypoints: found.waypoints,
                length: found.length,
                cost: found.cost,
            }),
            ..Found::default()
        }),
        ThetaOutcome::Exhausted => Err(PlanError::NoPath(stats)),
        ThetaOutcome::Stopped(reason) => Err(stopped(reason, stats)),
    }
}
