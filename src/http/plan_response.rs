//! The `POST /plan` answer: the path in cells, the same in metres for world-frame requests,
//! and, for routes, the legs and what was snapped.
//!
//! A cell-frame plan without route features answers exactly as before: every field added
//! since is skipped unless the request asked for what fills it.

use super::error::ApiError;
use super::motion_request::{Itinerary, ItineraryPoint};
use super::types::{micros, Point};
use super::world::{snap_json, Pose, RequestFrame, SnapJson, ToWorld};
use crate::grid::Grid;
use crate::route::RoutePlan;
use crate::search::{Plan, PlanError, Query};
use serde::Serialize;
use std::time::Instant;
use utoipa::ToSchema;

/// The paper's five metrics plus generated nodes.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"path_cost": 52.38, "path_nodes": 45, "inflection_nodes": 7,
    "expanded_nodes": 812, "generated_nodes": 2301, "search_time_us": 93.1, "total_time_us": 120.4,
    "fallback_used": false}))]
pub struct PlanStats {
    /// The objective the planner minimised: the path length in cells (1 per straight step,
    /// √2 per diagonal, √5 per knight move), or on a cost layer the length weighted by the
    /// costs crossed (see `cost_travel_multiplier`; `theta_star`: Nav2's Theta* cost).
    pub path_cost: f64,
    /// Geometric length in cells, on a cost layer or for `theta_star` (where it differs from
    /// `path_cost`): the any-angle polyline for `theta_star`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Number of cells on the path, start and goal included.
    pub path_nodes: usize,
    /// Number of direction changes along the path (the paper's "inflection nodes").
    pub inflection_nodes: usize,
    /// Nodes expanded by the search (the paper's "traversal nodes"); for a route, by all its
    /// searches, snapping included.
    pub expanded_nodes: u64,
    /// Nodes put on the open list.
    pub generated_nodes: u64,
    /// Microseconds spent in the search (all of a route's searches).
    pub search_time_us: f64,
    /// Microseconds from receiving the request to building the response; for a leg, its own
    /// search time.
    pub total_time_us: f64,
    /// Length of the smoothed curve, with `smoothing: "bezier"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed_length: Option<f64>,
    /// Whether the 16-8 neighbourhood found no path and all 16 moves were used instead.
    pub fallback_used: bool,
    /// Where the two searches met, for bidirectional search (of a route of one leg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub meeting_node: Option<Point>,
    /// Nodes expanded by the forward search, for bidirectional search.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expanded_forward: Option<u64>,
    /// Nodes expanded by the backward search, for bidirectional search.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expanded_backward: Option<u64>,
    /// Geometric path length in metres (cells × resolution), in the world frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// On a cost layer: the highest cost of a cell on the path (Nav2's 0..255 scale).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_cost: Option<u8>,
    /// On a cost layer: the mean cost of the path's cells, start and goal included.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_cost: Option<f64>,
    /// On a cost layer: the smallest distance from a path cell's centre to an obstacle cell's
    /// centre, in cells (absent when the map has no obstacle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance: Option<f64>,
    /// `min_clearance` in metres, in the world frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
    /// Length of the smoothed curve in metres, in the world frame with `smoothing: "bezier"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed_length_m: Option<f64>,
    /// With `motion`: seconds from the start to the goal (the itinerary's last `t`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

impl PlanStats {
    fn new(plan: &Plan, world: Option<ToWorld<'_>>) -> Self {
        let smoothed_length = plan.smoothed.as_deref().map(crate::path::polyline_length);
        let metres = |cells: f64| world.map(|w| w.frame.metres(cells));
        let costs = plan.path_costs.as_ref();
        let min_clearance = costs.and_then(|c| c.min_clearance);
        Self {
            path_cost: plan.weighted_cost.unwrap_or(plan.cost),
            // Wherever the objective is not the length: a cost layer, or Theta*'s own model.
            length: plan.weighted_cost.map(|_| plan.cost),
            path_nodes: plan.path.len(),
            inflection_nodes: plan.inflection_nodes,
            expanded_nodes: plan.stats.counts.expanded,
            generated_nodes: plan.stats.counts.generated,
            search_time_us: micros(plan.stats.search_time),
            total_time_us: 0.0,
            smoothed_length,
            fallback_used: plan.fallback_used,
            meeting_node: plan.meeting.map(Point::from),
            expanded_forward: plan.expanded_per_direction.map(|e| e[0]),
            expanded_backward: plan.expanded_per_direction.map(|e| e[1]),
            length_m: metres(plan.cost),
            smoothed_length_m: smoothed_length.and_then(metres),
            max_cost: costs.map(|c| c.max_cost),
            mean_cost: costs.map(|c| c.mean_cost),
            min_clearance,
            min_clearance_m: min_clearance.and_then(metres),
            duration_s: None,
        }
    }
}

/// A point of a smoothed curve, in cell coordinates: cell centres are at whole numbers.
#[derive(Debug, Serialize, ToSchema)]
pub struct CurvePoint {
    /// Column coordinate.
    pub x: f64,
    /// Row coordinate.
    pub y: f64,
}

/// One leg of a route with via points.
#[derive(Debug, Serialize, ToSchema)]
pub struct LegJson {
    /// Its cells, from the leg's start to its end.
    pub path: Vec<Point>,
    /// The same in metres, in the world frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_world: Option<Vec<Pose>>,
    /// Its metrics; `path_cost` is the leg's cost, `total_time_us` its own search time.
    pub stats: PlanStats,
    /// Where the leg ended instead of its via point (or goal), when that was blocked or out of
    /// reach.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapped_goal: Option<SnapJson>,
}

/// A found path.
#[derive(Debug, Serialize, ToSchema)]
pub struct PlanResponse {
    /// The algorithm that ran.
    #[schema(example = "astar")]
    pub algorithm: &'static str,
    /// Whether the path is guaranteed to be a shortest one (for a route: each leg is).
    pub optimal: bool,
    /// The cells from start to goal found by the search, each one legal move from the previous.
    pub path: Vec<Point>,
    /// The path after co-linear node removal (Eq. 14), with `smoothing` `collinear` or `bezier`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<Point>>,
    /// The Bezier-smoothed curve (Eq. 15) from start to goal, sampled at most 0.1 cells apart
    /// and collision-free, with `smoothing: "bezier"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed: Option<Vec<CurvePoint>>,
    /// Metrics of the path and the search.
    pub stats: PlanStats,
    /// In the world frame: the centres of `path`'s cells in metres, each with the direction of
    /// travel, as the poses of a `nav_msgs/Path`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_world: Option<Vec<Pose>>,
    /// In the world frame: `waypoints` in metres, each heading to the next.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waypoints_world: Option<Vec<Pose>>,
    /// In the world frame: `smoothed` in metres, each point heading to the next.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed_world: Option<Vec<Pose>>,
    /// With `on_unreachable: "closest"`: whether the path stops short, at the reachable cell
    /// closest to a goal (or via point) that cannot be reached within the tolerance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub partial: Option<bool>,
    /// Where the path starts instead of `start`, which was blocked (`start_tolerance`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapped_start: Option<SnapJson>,
    /// Where the path ends instead of `goal`, which was blocked or out of reach
    /// (`goal_tolerance`, or the closest cell of a partial path).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapped_goal: Option<SnapJson>,
    /// With `via`: each leg, start to the first via point, …, the last to the goal (fewer
    /// when partial). `path` is them joined, the junction cells once.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub legs: Option<Vec<LegJson>>,
    /// With `via`, as Nav2's ComputePathThroughPoses counts: −1 when every via point and the
    /// goal were reached; for a partial path, the index in `via` of the last one reached (−1:
    /// none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub last_reached_index: Option<i64>,
    /// With `motion`: the waypoints from start to goal (each leg's, with `via`), each with the
    /// time the robot reaches it; in metres in the world frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub itinerary: Option<Vec<ItineraryPoint>>,
}

/// What a route's answer shows beyond its joined plan.
#[derive(Debug, Clone, Copy)]
pub struct RouteShape {
    /// How many via points the request had (any: then `legs` and `last_reached_index`).
    pub via: usize,
    /// Whether it asked for `on_unreachable: "closest"` (then `partial`).
    pub closest: bool,
    /// The request's frame (units of the snaps' distances).
    pub frame: RequestFrame,
}

impl PlanResponse {
    /// The response for `plan`, timed from `received`; with `world`, in metres too.
    pub fn new(query: &Query, plan: Plan, world: Option<ToWorld<'_>>, received: Instant) -> Self {
        let mut response = Self::build(query, plan, world);
        response.stats.total_time_us = micros(received.elapsed());
        response
    }

    /// The response for a planned route, timed from `received`.
    pub fn route(
        query: &Query,
        route: RoutePlan,
        shape: RouteShape,
        world: Option<ToWorld<'_>>,
        received: Instant,
    ) -> Self {
        let last_reached_index = route.last_reached_index();
        let RoutePlan {
            plan,
            legs,
            snapped_start,
            partial,
        } = route;
        let snap = |s: &crate::route::Snap| snap_json(s, world, shape.frame);
        // The last leg's snap is about the goal only when the route got to its last leg.
        let reached_last_leg = legs.len() == shape.via + 1;
        let goal_snap = legs.last().and_then(|l| l.snapped_goal.as_ref()).map(snap);
        let mut response = Self::build(query, plan, world);
        response.snapped_start = snapped_start.as_ref().map(snap);
        response.snapped_goal = goal_snap.filter(|_| reached_last_leg);
        response.partial = (shape.closest || partial).then_some(partial);
        if shape.via > 0 {
            response.last_reached_index = Some(last_reached_index);
            let legs = legs.into_iter().map(|leg| {
                let mut stats = PlanStats::new(&leg.plan, world);
                stats.total_time_us = stats.search_time_us;
                LegJson {
                    path_world: world.map(|w| w.cell_poses(&leg.plan.path)),
                    path: leg.plan.path.iter().copied().map(Point::from).collect(),
                    stats,
                    snapped_goal: leg.snapped_goal.as_ref().map(snap),
                }
            });
            response.legs = Some(legs.collect());
        }
        response.stats.total_time_us = micros(received.elapsed());
        response
    }

    fn build(query: &Query, plan: Plan, world: Option<ToWorld<'_>>) -> Self {
        let stats = PlanStats::new(&plan, world);
        let cell_points = |cells: &[crate::grid::Cell]| {
            cells
                .iter()
                .map(|c| (f64::from(c.x), f64::from(c.y)))
                .collect::<Vec<_>>()
        };
        let (path_world, waypoints_world, smoothed_world) = match world {
            None => (None, None, None),
            Some(w) => (
                Some(w.cell_poses(&plan.path)),
                plan.waypoints
                    .as_deref()
                    .map(|p| w.poses(cell_points(p).into_iter())),
                plan.smoothed.as_deref().map(|c| w.poses(c.iter().copied())),
            ),
        };
        Self {
            algorithm: query.algorithm.name(),
            optimal: plan.optimal,
            path: plan.path.into_iter().map(Point::from).collect(),
            waypoints: plan
                .waypoints
                .map(|w| w.into_iter().map(Point::from).collect()),
            smoothed: plan
                .smoothed
                .map(|c| c.into_iter().map(|(x, y)| CurvePoint { x, y }).collect()),
            stats,
            path_world,
            waypoints_world,
            smoothed_world,
            partial: None,
            snapped_start: None,
            snapped_goal: None,
            legs: None,
            last_reached_index: None,
            itinerary: None,
        }
    }

    /// The response with `itinerary` (from `motion`), if any.
    pub fn timed(mut self, itinerary: Option<Itinerary>) -> Self {
        if let Some(itinerary) = itinerary {
            self.stats.duration_s = Some(itinerary.duration_s);
            self.itinerary = Some(itinerary.points);
        }
        self
    }

    /// About how many bytes its JSON takes, to size the buffer once.
    pub fn estimated_json_bytes(&self) -> usize {
        // About 20 bytes per `{"x":..,"y":..}`, 48 per float point, 70 per pose, 320 for the
        // stats.
        let poses = |p: &Option<Vec<Pose>>| 70 * p.as_ref().map_or(0, Vec::len);
        let legs = self.legs.as_ref().map_or(0, |legs| {
            legs.iter()
                .map(|l| 400 + 20 * l.path.len() + poses(&l.path_world))
                .sum()
        });
        320 + 20 * self.path.len()
            + 20 * self.waypoints.as_ref().map_or(0, Vec::len)
            + 48 * self.smoothed.as_ref().map_or(0, Vec::len)
            + poses(&self.path_world)
            + poses(&self.waypoints_world)
            + poses(&self.smoothed_world)
            + 64 * self.itinerary.as_ref().map_or(0, Vec::len)
            + legs
    }
}

/// `us` microseconds rounded to 0.1 µs, as every `*_time_us` field is sent: the clock's
/// nanoseconds past that are noise, and a sum of rounded times is rounded again, so that no
/// answer shows `186.39399999999998`. serde_json then writes the shortest decimal of the
/// result (`186.4`).
pub fn round_micros(us: f64) -> f64 {
    (us * 10.0).round() / 10.0
}

/// `error` explained when inflation caused it: a start, goal or via point that the search found
/// blocked on the map inflated by `inflate` cells, but that is free on `map` itself, becomes
/// [`ApiError::BlockedByInflation`] (the same code, with the reason `inflated` and a message
/// saying so). Any other error is returned as it was.
pub(super) fn explain_inflated(error: ApiError, map: &Grid, inflate: u32) -> ApiError {
    if inflate == 0 {
        return error;
    }
    let (plan_error, at_via, message) = match &error {
        ApiError::Plan(e) => (e, false, None),
        ApiError::Route {
            error: e,
            at_via,
            message,
            last_reached_index: _,
        } => (e, *at_via, Some(message.as_str())),
        _ => return error,
    };
    let (cell, what) = match plan_error {
        PlanError::StartBlocked(cell) => (*cell, "start"),
        PlanError::GoalBlocked(cell) if at_via => (*cell, "via point"),
        PlanError::GoalBlocked(cell) => (*cell, "goal"),
        _ => return error,
    };
    // With a tolerance, the message is about the cells around the point too.
    if !map.is_free(cell) || message.is_some_and(|m| m.contains("tolerance")) {
        return error;
    }
    let named = match message {
        // A route's message names the via point (`via[1] (4, 2) is a blocked cell`).
        Some(m) => m
            .split(" is a blocked cell")
            .next()
            .unwrap_or(m)
            .to_string(),
        None => format!("{what} ({}, {})", cell.x, cell.y),
    };
    ApiError::BlockedByInflation {
        code: error.code(),
        message: format!(
            "{named} is a free cell of the map, but within {inflate} cells of an obstacle: \
             the inflation (`inflate` or `robot_radius`) blocks it"
        ),
    }
}
