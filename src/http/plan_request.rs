//! The `POST /plan` request body and its translation into a core [`Query`] and, when it asks
//! for more than one search's worth (via points, tolerances, the closest cell), a [`Route`].
//!
//! Options follow the paper's elements (Wang et al., Symmetry 2024). This module only maps each
//! wire form (a name, a number or a flag) to the core's value; the names, and the rules for
//! combining options, are the core's ([`QueryOptions`]), shared with the command line.
//! Points and lengths in metres become cells through the map's frame ([`super::world`]).

use super::cost_request::{CostRequest, InflationJson};
use super::error::ApiError;
use super::motion_request::{MotionJson, SpeedMaskJson};
use super::types::MapJson;
use super::world::{Endpoint, Geometry, ParsedPoint, RequestFrame, RequestPoint};
use crate::grid::{shorten, Cell};
use crate::route::{OnUnreachable, Route, RouteError};
use crate::search::PlanError;
use crate::search::{
    Algorithm, Named, Query, QueryOptions, ThetaParams, TurnPenalty, UnknownName, Weight,
};
use serde::Deserialize;
use std::str::FromStr;
use utoipa::ToSchema;

/// A number or a word, for options that take either.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum NumberOrName {
    /// A number, e.g. `8` or `1.5`.
    Number(f64),
    /// A name, e.g. `"16-8"` or `"adaptive"`.
    Name(String),
}

/// `true`/`false` or a name, for `turn_penalty`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum FlagOrName {
    /// `true` is the paper's reading (`"bearing"`), `false` none.
    Flag(bool),
    /// `"bearing"`, `"heading"` or `"none"`.
    Name(String),
}

/// A planning request: a map (by id or inline), two cells, and search settings.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"map_id": "random-50x50", "start": {"x": 0, "y": 0},
    "goal": {"x": 49, "y": 49}, "algorithm": "astar", "neighborhood": 8,
    "heuristic": "octile", "timeout_ms": 1000}))]
pub struct CreatePlanRequest {
    /// Id of a stored map. Give this or `map`.
    pub map_id: Option<String>,
    /// An inline map for one-shot requests, in either JSON form; it is not stored.
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub map: Option<MapJson>,
    /// Where the path starts: a cell, or metres with `"frame": "world"`.
    pub start: RequestPoint,
    /// Where the path ends: a cell, or metres with `"frame": "world"`.
    pub goal: RequestPoint,
    /// `cell` (default): points are cells `{x: column, y: row}` from the top-left as the map is
    /// drawn, tolerances in cells. `world`: points `{x, y}` are metres in the map's ROS frame
    /// (y up, the origin's yaw honoured) and tolerances metres; the answer adds `path_world`,
    /// `waypoints_world`, `smoothed_world` and `stats.length_m`. The map needs a frame
    /// (422 `no_frame`); a point off the map is `start_out_of_bounds`, `goal_out_of_bounds` or
    /// `via_out_of_bounds`.
    #[schema(example = "world")]
    pub frame: Option<String>,
    /// Points to pass in order between start and goal (Nav2's ComputePathThroughPoses), at
    /// most 64, in the request's frame: one search per leg, all under one deadline. The answer
    /// adds `legs` and `last_reached_index`. `goal_tolerance` applies to each via point too.
    /// A via point off the map is 422 `via_out_of_bounds`; a blocked one (nothing within the
    /// tolerance) `via_blocked`.
    #[schema(example = json!([{"x": 10, "y": 4}]), max_items = 64)]
    pub via: Option<Vec<RequestPoint>>,
    /// Whether unknown cells (of maps that have them) may be planned through. Default `false`:
    /// a fleet should not drive through unmapped space (Nav2's planners default to `true`).
    pub allow_unknown: Option<bool>,
    /// How far (cells, or metres in the world frame) a start inside an obstacle or its
    /// inflation may move to the nearest free cell. Default 0. The answer says so in
    /// `snapped_start`.
    #[schema(example = 0.5, minimum = 0)]
    pub start_tolerance: Option<f64>,
    /// How far (cells, or metres in the world frame) from a blocked, unknown or unreachable
    /// goal (or via point) the path may end instead: at the reachable free cell nearest to it.
    /// Default 0. The answer says so in `snapped_goal`.
    #[schema(example = 0.5, minimum = 0)]
    pub goal_tolerance: Option<f64>,
    /// `fail` (default): an unreachable goal is `no_path` (`goal_blocked` for a blocked one).
    /// `closest`: the path to the reachable cell closest to the goal instead, with
    /// `"partial": true` (a route stops at its first unreachable via point). Every algorithm
    /// takes it.
    #[schema(example = "closest")]
    pub on_unreachable: Option<String>,
    /// Robot radius in metres: obstacles are grown by ⌈robot_radius / resolution⌉ cells, or by
    /// `inflate` if that is larger. Needs a map with a frame (422 `no_frame`), in either
    /// request frame.
    #[schema(example = 0.22, minimum = 0)]
    pub robot_radius: Option<f64>,
    /// `astar` (default; optimal with an admissible heuristic), `dijkstra`, `jps` (Jump Point
    /// Search: optimal, 8 neighbours without corner cutting, far fewer expansions on open maps),
    /// or `improved_astar` (Wang et al. 2024: every element of the paper on, as set by `preset`).
    #[schema(example = "astar")]
    pub algorithm: Option<String>,
    /// Settings bundle for `improved_astar`: `paper` (its default: the paper's Section 4 as
    /// described) or `balanced` (neighbour pruning that keeps optimality — Jump Point Search —
    /// plus the paper's co-linear removal and Bezier smoothing; the response's `algorithm` is
    /// then `jps`). Explicit options override the preset.
    #[schema(example = "paper")]
    pub preset: Option<String>,
    /// `4`, `8` (default), `16` (8 unit moves plus 8 knight moves of cost √5; a knight move needs
    /// both cells its centre line crosses free, Eq. 7), or `"16-8"`: the paper's 16-neighbour
    /// 8-direction rule (Section 4.1), trying only the 8 moves in the half-plane toward the
    /// target and falling back to all 16 if that finds no path (`stats.fallback_used`).
    /// Costs: 1 straight, √2 diagonal, √5 knight.
    #[schema(inline, example = 8)]
    pub neighborhood: Option<NumberOrName>,
    /// Diagonal steps: `no_cut` (default: both orthogonally adjacent cells free, so paths never
    /// cut a corner) or `paper` (blocked only when both are obstacles, the paper's Figure 5).
    #[schema(example = "no_cut")]
    pub corner_rule: Option<String>,
    /// `octile` (default on 8), `manhattan` (default on 4, and the paper's choice), `euclidean`
    /// (default on 16), `chebyshev`, `zero`. Manhattan overestimates with diagonals, and
    /// octile with knight moves, so their results are not guaranteed shortest there.
    /// Ignored by `dijkstra`.
    #[schema(example = "octile")]
    pub heuristic: Option<String>,
    /// The weight w in f = g + t + w·h (Eq. 8): a number (weighted A*), or `"adaptive"`, the
    /// paper's w(n) = exp(L(n) − (P(n) + V(n))) of Eq. 9–12 (distance ratio, obstacle density
    /// toward the goal from a summed-area table, distance from the start–goal line).
    #[schema(inline, example = "adaptive")]
    pub heuristic_weight: Option<NumberOrName>,
    /// Reading of the garbled Eq. 9 for `heuristic_weight: "adaptive"`: `exp_l_minus_p_plus_v`
    /// (default, exp(L − (P + V))), `exp_l_minus_p_then_plus_v` (exp(L − P + V)),
    /// `exp_l_minus_p_outside_plus_v` (exp(L − P) + V), `exp_l_over_p_plus_v` (exp(L)/(P + V)),
    /// `exp_of_l_over_p_plus_v` (exp(L/(P + V))).
    pub adaptive_formula: Option<String>,
    /// The turn penalty t(θ) of Eq. 13 added to f, θ quantised to 22.5° (t = θ/90°):
    /// `true`/`"bearing"` — θ between the move and the line to the target (the paper's text);
    /// `"heading"` — θ between the move and the previous move; `false`/`"none"`.
    #[schema(inline, example = "bearing")]
    pub turn_penalty: Option<FlagOrName>,
    /// Search from both ends at once, alternating expansions (Section 4.4).
    pub bidirectional: Option<bool>,
    /// When a bidirectional search stops: `first_meeting` (the paper's; default) or `optimal`
    /// (when the best meeting cost is no larger than the smallest f on either side: with an
    /// admissible heuristic, A*'s optimal cost).
    #[schema(example = "first_meeting")]
    pub meeting: Option<String>,
    /// Open list: `heap` (binary min-heap, default; the paper's Table 3 element) or `list`
    /// (a sorted list, the traditional A* the paper starts from).
    #[schema(example = "heap")]
    pub open_list: Option<String>,
    /// Post-processing: `none`, `collinear` (Eq. 14: drop the middle node of every collinear
    /// triple; adds `waypoints`) or `bezier` (collinear removal, then a cubic Bezier, Eq. 15, at
    /// each turning point, shrunk wherever it would enter a blocked cell — checked exactly,
    /// touching an edge or a corner allowed; adds `smoothed`).
    #[schema(example = "none")]
    pub smoothing: Option<String>,
    /// Robot radius in cells (default 0): obstacles are grown by it before planning, the paper's
    /// "regularised and expanded" map (Section 2). Cached per map and radius.
    #[schema(example = 0, maximum = 64)]
    pub inflate: Option<u32>,
    /// Plan on a cost layer with Nav2's inflation: costs rise toward obstacles
    /// (⌊252·exp(−k·(d − inscribed_radius))⌋ at distance d, 253 within the inscribed radius,
    /// 254 on an obstacle) and `astar`, `dijkstra`, `improved_astar` and `theta_star` pay to
    /// cross them. Cached per map and parameters.
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub inflation: Option<InflationJson>,
    /// Use the map's own grey levels as costs (Nav2's `trinary_costmap: false`): an occupancy
    /// value v of 1..99 costs ⌊v/100·254⌋. Default `false`: they are free.
    pub use_map_costs: Option<bool>,
    /// Id of an uploaded keep-out mask (Nav2's keep-out filter mask: its occupied cells are
    /// lethal, not inflated). Same size and frame as the map, else 422 `mask_mismatch`; an
    /// unknown id is 404 `map_not_found`.
    pub keepout_mask: Option<String>,
    /// On a cost layer, cells of this cost or more are blocked (default 253, the inscribed
    /// cost: a circular robot's centre may not enter it; 254 lets it); unknown cells (255)
    /// follow `allow_unknown`. 1..=254.
    #[schema(example = 253, minimum = 1, maximum = 254)]
    pub lethal_cost: Option<i64>,
    /// On a cost layer, a move costs its length × (1 + cost_travel_multiplier · cost / 252)
    /// (Smac 2D's model; default 2.0, 0 plans geometrically). 0..=1000.
    #[schema(example = 2.0, minimum = 0, maximum = 1000)]
    pub cost_travel_multiplier: Option<f64>,
    /// `theta_star`: the weight of a segment's Euclidean length in its cost (Nav2's
    /// `w_euc_cost`, default 1.0), 0..=1000.
    #[schema(exclusive_minimum = 0, maximum = 1000)]
    pub w_euc_cost: Option<f64>,
    /// `theta_star`: the weight of the costs a segment crosses (Nav2's `w_traversal_cost`,
    /// default 2.0), 0..=1000.
    #[schema(minimum = 0, maximum = 1000)]
    pub w_traversal_cost: Option<f64>,
    /// Deadline for the search in milliseconds, capped by the server's `--plan-timeout-ms`
    /// (also the default).
    #[schema(example = 1000, minimum = 0)]
    pub timeout_ms: Option<i64>,
    /// A robot's limits: the answer adds `itinerary`, the waypoints (after co-linear removal,
    /// via points kept) with the time the robot reaches each, and `stats.duration_s`. The
    /// robot drives each straight piece from rest to rest with a trapezoidal speed profile and
    /// turns in place at each waypoint, as Open-RMF schedules a differential-drive robot.
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub motion: Option<MotionJson>,
    /// A Nav2 speed-filter mask capping the speed cell by cell, with its filter info (needs
    /// `motion`). A mask value v of 1..100 limits the speed to v · multiplier + base: percent of
    /// `max_speed` (`percent`; no limit outside 0..100) or a speed (`absolute`, at most
    /// `max_speed`; no limit below 0); a limit of 0, and a value of 0, mean no limit; an unknown
    /// cell keeps the limit in force — all as Nav2's speed filter. Speeds change within the
    /// acceleration limit before a slower cell is entered.
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub speed_mask: Option<SpeedMaskJson>,
}

impl TryFrom<&CreatePlanRequest> for QueryOptions {
    type Error = ApiError;

    /// Each option's wire form to its core value; the names are the core's ([`Named`]).
    fn try_from(r: &CreatePlanRequest) -> Result<Self, ApiError> {
        let neighborhood = r.neighborhood.as_ref().map(|n| match n {
            // 4.0 prints as "4": numbers and their strings are the same names.
            NumberOrName::Number(v) => v.to_string().parse(),
            NumberOrName::Name(name) => name.parse(),
        });
        let heuristic_weight = r.heuristic_weight.as_ref().map(|w| match w {
            NumberOrName::Number(w) => Ok(Weight::Fixed(*w)),
            NumberOrName::Name(name) => Weight::from_name(name),
        });
        let turn_penalty = r.turn_penalty.as_ref().map(|t| match t {
            FlagOrName::Flag(true) => Ok(Some(TurnPenalty::Bearing)),
            FlagOrName::Flag(false) => Ok(None),
            FlagOrName::Name(name) => Option::<TurnPenalty>::from_name(name),
        });
        Ok(QueryOptions {
            algorithm: parse(&r.algorithm)?,
            preset: parse(&r.preset)?,
            neighborhood: neighborhood.transpose()?,
            heuristic: parse(&r.heuristic)?,
            corner_rule: parse(&r.corner_rule)?,
            heuristic_weight: heuristic_weight.transpose()?,
            adaptive_formula: parse(&r.adaptive_formula)?,
            turn_penalty: turn_penalty.transpose()?,
            bidirectional: r.bidirectional,
            meeting: parse(&r.meeting)?,
            open_list: parse(&r.open_list)?,
            smoothing: parse(&r.smoothing)?,
        })
    }
}

impl TryFrom<&CreatePlanRequest> for CostRequest {
    type Error = ApiError;

    fn try_from(r: &CreatePlanRequest) -> Result<Self, ApiError> {
        CostRequest::read(
            r.inflation,
            r.use_map_costs,
            r.keepout_mask.clone(),
            r.lethal_cost,
            r.cost_travel_multiplier,
        )
    }
}

/// What a request asks of its points, read before the map is known: the frame, the points,
/// and the route settings, every value checked (400 `invalid_request`).
#[derive(Debug, Clone)]
pub struct RouteRequest {
    /// The frame of the points and lengths.
    pub frame: RequestFrame,
    /// The start.
    pub start: ParsedPoint,
    /// The via points, in order.
    pub via: Vec<ParsedPoint>,
    /// The goal.
    pub goal: ParsedPoint,
    /// In the request's unit.
    pub start_tolerance: f64,
    /// In the request's unit.
    pub goal_tolerance: f64,
    /// `fail` or `closest`.
    pub on_unreachable: OnUnreachable,
    /// Metres.
    pub robot_radius: Option<f64>,
    /// Whether unknown cells are traversable.
    pub allow_unknown: bool,
}

impl TryFrom<&CreatePlanRequest> for RouteRequest {
    type Error = ApiError;

    fn try_from(r: &CreatePlanRequest) -> Result<Self, ApiError> {
        let frame = RequestFrame::parse(r.frame.as_deref())?;
        let via = r.via.as_deref().unwrap_or_default();
        if via.len() > Route::MAX_VIA {
            return Err(ApiError::InvalidRequest(format!(
                "via takes at most {} points, got {}",
                Route::MAX_VIA,
                via.len()
            )));
        }
        let length = |value: Option<f64>, name: &str, unit: &str| match value {
            None => Ok(0.0),
            Some(v) if v.is_finite() && v >= 0.0 => Ok(v),
            Some(v) => Err(ApiError::InvalidRequest(format!(
                "{name} must be a finite number of {unit} from 0, got {v}"
            ))),
        };
        let on_unreachable = match r.on_unreachable.as_deref() {
            None | Some("fail") => OnUnreachable::Fail,
            Some("closest") => OnUnreachable::Closest,
            Some(other) => {
                return Err(ApiError::InvalidRequest(format!(
                    "on_unreachable must be \"fail\" or \"closest\", got {:?}",
                    shorten(other)
                )))
            }
        };
        let via = via
            .iter()
            .enumerate()
            .map(|(i, p)| ParsedPoint::read(p, &Endpoint::Via(i).name(), frame))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            frame,
            start: ParsedPoint::read(&r.start, "start", frame)?,
            via,
            goal: ParsedPoint::read(&r.goal, "goal", frame)?,
            start_tolerance: length(r.start_tolerance, "start_tolerance", frame.unit())?,
            goal_tolerance: length(r.goal_tolerance, "goal_tolerance", frame.unit())?,
            on_unreachable,
            robot_radius: match r.robot_radius {
                None => None,
                radius => Some(length(radius, "robot_radius", "metres")?),
            },
            allow_unknown: r.allow_unknown.unwrap_or(false),
        })
    }
}

impl RouteRequest {
    /// Whether one search answers it: no via points, tolerances or closest cell. Such a
    /// request runs as a plain plan, exactly as fast as before routes existed.
    pub fn is_single_search(&self) -> bool {
        self.via.is_empty()
            && self.start_tolerance == 0.0
            && self.goal_tolerance == 0.0
            && self.on_unreachable == OnUnreachable::Fail
    }

    /// The route on the map of `geometry`, with `query`'s settings: points and tolerances in
    /// cells.
    pub fn route(&self, query: Query, geometry: &Geometry) -> Result<Route, ApiError> {
        let frame = self.frame;
        let via = self
            .via
            .iter()
            .enumerate()
            .map(|(i, &p)| geometry.locate(p, Endpoint::Via(i)))
            .collect::<Result<_, _>>()?;
        let start = geometry.locate(self.start, Endpoint::Start)?;
        let goal = geometry.locate(self.goal, Endpoint::Goal)?;
        Ok(Route {
            query: Query {
                start: start.cell,
                goal: goal.cell,
                ..query
            },
            start,
            via,
            goal,
            start_tolerance: geometry.cells(self.start_tolerance, "start_tolerance", frame)?,
            goal_tolerance: geometry.cells(self.goal_tolerance, "goal_tolerance", frame)?,
            on_unreachable: self.on_unreachable,
        })
    }

    /// A failed route as the client sees it: the via point, the tolerance in the request's unit,
    /// and Nav2's `last_reached_index` when the request had via points.
    pub fn failed(&self, e: RouteError) -> ApiError {
        let via = self.via.len();
        let leg_failed = !matches!(
            e.error,
            PlanError::StartOutOfBounds { .. }
                | PlanError::GoalOutOfBounds { .. }
                | PlanError::InvalidQuery(_)
        );
        let mut message = match (&e.error, e.at_via) {
            (
                PlanError::GoalOutOfBounds {
                    cell,
                    width,
                    height,
                },
                true,
            ) => format!(
                "via[{}] ({}, {}) is outside the {width} x {height} map",
                e.leg, cell.x, cell.y
            ),
            (PlanError::GoalBlocked(cell), true) => {
                format!("via[{}] ({}, {}) is a blocked cell", e.leg, cell.x, cell.y)
            }
            (error, _) if via > 0 && leg_failed => {
                let from = match e.leg {
                    0 => "the start".to_string(),
                    leg => format!("via[{}]", leg - 1),
                };
                let to = match e.at_via {
                    true => format!("via[{}]", e.leg),
                    false => "the goal".into(),
                };
                let leg = format!("leg {} of {}", e.leg + 1, via + 1);
                match error {
                    PlanError::NoPath(_) => format!("{leg}: {to} cannot be reached from {from}"),
                    error => format!("{leg} ({from} to {to}): {error}"),
                }
            }
            (error, _) => error.to_string(),
        };
        if e.tolerance.is_some() {
            let unit = self.frame.unit();
            let (name, value, what) = match e.error {
                PlanError::StartBlocked(_) => ("start_tolerance", self.start_tolerance, "free"),
                PlanError::GoalBlocked(_) => ("goal_tolerance", self.goal_tolerance, "free"),
                _ => ("goal_tolerance", self.goal_tolerance, "reachable free"),
            };
            message.push_str(&format!(
                ", and no {what} cell lies within the {name} of {value} {unit}"
            ));
        }
        ApiError::Route {
            last_reached_index: (via > 0 && leg_failed).then(|| e.last_reached_index()),
            at_via: e.at_via,
            error: e.error,
            message,
        }
    }
}

/// The query's settings with placeholder endpoints: the points become cells once the map is
/// known. Checks everything the core checks (400 `invalid_request`), costmap settings
/// included, before any map is looked at.
pub fn query_settings(r: &CreatePlanRequest, costs: &CostRequest) -> Result<Query, ApiError> {
    let options = QueryOptions::try_from(r)?;
    let mut query = options.query(Cell::new(0, 0), Cell::new(0, 0))?;
    if let Some(m) = costs.cost_travel_multiplier {
        query.cost_travel_multiplier = m;
    }
    if r.w_euc_cost.is_some() || r.w_traversal_cost.is_some() {
        if query.algorithm != Algorithm::ThetaStar {
            return Err(ApiError::InvalidRequest(
                "w_euc_cost and w_traversal_cost apply to algorithm \"theta_star\" only".into(),
            ));
        }
        let defaults = ThetaParams::default();
        query.theta = ThetaParams::with_weights(
            r.w_euc_cost.unwrap_or(defaults.w_euc_cost),
            r.w_traversal_cost.unwrap_or(defaults.w_traversal_cost),
        );
    }
    query
        .validate()
        .map_err(|e| ApiError::InvalidRequest(e.to_string()))?;
    Ok(query)
}

/// An optional name, parsed by the core.
fn parse<T: FromStr<Err = UnknownName>>(name: &Option<String>) -> Result<Option<T>, UnknownName> {
    name.as_deref().map(str::parse).transpose()
}
