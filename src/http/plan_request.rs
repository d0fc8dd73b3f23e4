//! The `POST /plan` request body and its translation into a core [`Query`].
//!
//! Options follow the paper's elements (Wang et al., Symmetry 2024). This module only maps each
//! wire form (a name, a number or a flag) to the core's value; the names, and the rules for
//! combining options, are the core's ([`QueryOptions`]), shared with the command line.

use super::error::ApiError;
use super::types::{MapJson, Point};
use crate::search::{Named, Query, QueryOptions, TurnPenalty, UnknownName, Weight};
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
    pub map: Option<MapJson>,
    /// Where the path starts.
    pub start: Point,
    /// Where the path ends.
    pub goal: Point,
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
    /// each turning point, shrunk wherever it would touch a blocked cell; adds `smoothed`).
    #[schema(example = "none")]
    pub smoothing: Option<String>,
    /// Robot radius in cells (default 0): obstacles are grown by it before planning, the paper's
    /// "regularised and expanded" map (Section 2). Cached per map and radius.
    #[schema(example = 0)]
    pub inflate: Option<u32>,
    /// Deadline for the search in milliseconds, capped by the server's `--plan-timeout-ms`
    /// (also the default).
    #[schema(example = 1000)]
    pub timeout_ms: Option<i64>,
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

impl TryFrom<&CreatePlanRequest> for Query {
    type Error = ApiError;

    /// The core query this request asks for, or `invalid_request` saying what is wrong.
    fn try_from(r: &CreatePlanRequest) -> Result<Self, ApiError> {
        let options = QueryOptions::try_from(r)?;
        Ok(options.query(r.start.into(), r.goal.into())?)
    }
}

/// An optional name, parsed by the core.
fn parse<T: FromStr<Err = UnknownName>>(name: &Option<String>) -> Result<Option<T>, UnknownName> {
    name.as_deref().map(str::parse).transpose()
}
