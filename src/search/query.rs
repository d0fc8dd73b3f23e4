//! What to plan: the algorithm, the endpoints and the search settings, and which combinations
//! of them a planner can honour.

use super::ThetaParams;
use super::{
    CornerRule, Heuristic, Meeting, Neighborhood, OpenListKind, Smoothing, TurnPenalty, Weight,
};
use crate::grid::Cell;

/// A planning algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Algorithm {
    /// A* with the query's heuristic: optimal when the heuristic is admissible.
    #[default]
    AStar,
    /// Dijkstra's algorithm: A* with a zero heuristic, always optimal, expands the most.
    Dijkstra,
    /// Wang et al.'s improved A* (Symmetry 2024): A* with the paper's elements switched on by
    /// a [`Preset`](super::Preset); not optimal.
    ImprovedAStar,
    /// Jump Point Search: optimal like A*, on 8 neighbours without corner cutting, expanding
    /// only the cells where a shortest path may turn. It takes none of the other settings
    /// except smoothing (see [`Query::validate`]).
    Jps,
    /// Any-angle Lazy Theta* with Nav2's Theta* cost model: straight segments between cell
    /// centres wherever they see each other; not optimal. It takes none of the grid-search
    /// settings except smoothing (see [`Query::validate`]).
    ThetaStar,
}

/// What to plan: endpoints and search settings.
///
/// Every field can be set, but not every combination makes sense; [`Query::validate`] says
/// which do, and [`plan`](super::plan) refuses the others.
#[derive(Debug, Clone, PartialEq)]
pub struct Query {
    /// Where the path starts.
    pub start: Cell,
    /// Where the path ends.
    pub goal: Cell,
    /// Which planner runs.
    pub algorithm: Algorithm,
    /// Which moves are allowed.
    pub neighborhood: Neighborhood,
    /// The A* heuristic; `None` takes [`Heuristic::default_for`] the neighbourhood. Dijkstra
    /// ignores it.
    pub heuristic: Option<Heuristic>,
    /// When a diagonal step may pass between two cells.
    pub corner_rule: CornerRule,
    /// The open list's data structure.
    pub open_list: OpenListKind,
    /// The weight on the heuristic.
    pub weight: Weight,
    /// The paper's turn penalty t(θ), if any.
    pub turn_penalty: Option<TurnPenalty>,
    /// Bidirectional search with this stopping rule, if any.
    pub bidirectional: Option<Meeting>,
    /// Post-processing of the found path.
    pub smoothing: Smoothing,
    /// Whether to return the expanded cells (for pictures).
    pub record_expanded: bool,
    /// On a map with a cost layer, how much a cell's cost weighs against distance: a move into
    /// cell `c` costs its length × (1 + m · cost(c) / 252), Smac 2D's model. 0 plans
    /// geometrically; ignored on a map without a cost layer.
    pub cost_travel_multiplier: f64,
    /// The weights of [`Algorithm::ThetaStar`]; the other planners ignore them.
    pub theta: ThetaParams,
}

/// Smac 2D's default `cost_travel_multiplier`.
pub const DEFAULT_COST_TRAVEL_MULTIPLIER: f64 = 2.0;

/// The largest `cost_travel_multiplier` a query may ask for: beyond it the distance term no
/// longer matters, and the bound keeps a path's cost far from where `f64` loses whole cells.
pub const MAX_COST_TRAVEL_MULTIPLIER: f64 = 1000.0;

/// A combination of settings that no planner honours.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QueryError {
    /// A fixed heuristic weight that is NaN, infinite or negative: `f` would not order nodes.
    #[error("heuristic_weight must be a non-negative number or \"adaptive\", not {0}")]
    InvalidWeight(f64),
    /// `jps` with settings other than [`Query::new`]'s (smoothing and recorded cells aside):
    /// its pruning rules assume 8 neighbours without corner cutting and an exact, unweighted,
    /// one-directional search.
    #[error(
        "jps (also behind the balanced preset) plans on 8 neighbours without corner cutting \
         with its own heuristic; of the options it takes only smoothing"
    )]
    JpsSettings,
    /// A `cost_travel_multiplier` that is not a finite number in 0..=1000.
    #[error("cost_travel_multiplier must be a finite number from 0 to 1000, not {0}")]
    InvalidCostTravelMultiplier(f64),
    /// `jps` on a map with a cost layer: its pruning assumes every move costs its length.
    #[error("jps needs uniform costs; on a cost layer use astar")]
    JpsNeedsUniformCosts,
    /// `theta_star` with grid-search settings: it moves in straight segments, with its own
    /// heuristic, one-directional.
    #[error(
        "theta_star plans any-angle segments with Nav2's heuristic; of the options it takes \
         only smoothing, w_euc_cost and w_traversal_cost"
    )]
    ThetaStarSettings,
    /// Theta* weights out of range.
    #[error(
        "theta_star weights must be finite, w_euc_cost in (0, 1000] and w_traversal_cost in \
         [0, 1000]; got w_euc_cost {w_euc_cost}, w_traversal_cost {w_traversal_cost}"
    )]
    InvalidThetaWeights {
        /// The length weight.
        w_euc_cost: f64,
        /// The cost weight.
        w_traversal_cost: f64,
    },
    /// A cost layer whose size is not its grid's: a bug in whoever paired them, refused rather
    /// than read out of bounds.
    #[error(
        "the cost layer is {layer_width} x {layer_height} but the map is \
         {grid_width} x {grid_height}"
    )]
    CostLayerMismatch {
        /// Grid width.
        grid_width: u32,
        /// Grid height.
        grid_height: u32,
        /// Layer width.
        layer_width: u32,
        /// Layer height.
        layer_height: u32,
    },
}

impl Query {
    /// Optimal A* on eight neighbours with the octile heuristic.
    pub fn new(start: Cell, goal: Cell) -> Self {
        Self {
            start,
            goal,
            algorithm: Algorithm::AStar,
            neighborhood: Neighborhood::Eight,
            heuristic: None,
            corner_rule: CornerRule::NoCut,
            open_list: OpenListKind::Heap,
            weight: Weight::One,
            turn_penalty: None,
            bidirectional: None,
            smoothing: Smoothing::None,
            record_expanded: false,
            cost_travel_multiplier: DEFAULT_COST_TRAVEL_MULTIPLIER,
            theta: ThetaParams::default(),
        }
    }

    /// Whether a planner can run this query as it is written, or what is wrong with it.
    ///
    /// - A [`Weight::Fixed`] weight must be finite and not negative.
    /// - `cost_travel_multiplier` must be finite and within 0..=[`MAX_COST_TRAVEL_MULTIPLIER`]
    ///   (checked on every map, so a query is valid or not whatever map it meets).
    /// - [`Algorithm::Jps`] takes [`Query::new`]'s settings: 8 neighbours, [`CornerRule::NoCut`],
    ///   no heuristic of its own (it uses octile), [`Weight::One`], no turn penalty, not
    ///   bidirectional, the heap open list. Only `smoothing` and `record_expanded` are free.
    ///
    /// A handful of comparisons: cheap enough for every query.
    pub fn validate(&self) -> Result<(), QueryError> {
        if let Weight::Fixed(w) = self.weight {
            if !(w.is_finite() && w >= 0.0) {
                return Err(QueryError::InvalidWeight(w));
            }
        }
        let m = self.cost_travel_multiplier;
        if !(m.is_finite() && (0.0..=MAX_COST_TRAVEL_MULTIPLIER).contains(&m)) {
            return Err(QueryError::InvalidCostTravelMultiplier(m));
        }
        let plain = self.neighborhood == Neighborhood::Eight
            && self.corner_rule == CornerRule::NoCut
            && self.heuristic.is_none()
            && self.weight == Weight::One
            && self.turn_penalty.is_none()
            && self.bidirectional.is_none()
            && self.open_list == OpenListKind::Heap;
        match self.algorithm {
            Algorithm::Jps if !plain => Err(QueryError::JpsSettings),
            Algorithm::ThetaStar if !plain => Err(QueryError::ThetaStarSettings),
            Algorithm::ThetaStar if !self.theta.is_valid() => {
                Err(QueryError::InvalidThetaWeights {
                    w_euc_cost: self.theta.w_euc_cost,
                    w_traversal_cost: self.theta.w_traversal_cost,
                })
            }
            _ => Ok(()),
        }
    }

    /// The heuristic the search really uses.
    pub fn effective_heuristic(&self) -> Heuristic {
        match self.algorithm {
            Algorithm::Dijkstra => Heuristic::Zero,
            Algorithm::Jps => Heuristic::Octile,
            Algorithm::ThetaStar => Heuristic::Euclidean,
            Algorithm::AStar | Algorithm::ImprovedAStar => self
                .heuristic
                .unwrap_or(Heuristic::default_for(self.neighborhood)),
        }
    }

    /// Whether the result is guaranteed to be a shortest path.
    ///
    /// That takes an admissible heuristic, weight 1, no turn penalty, the full neighbourhood (the
    /// 16-8 pruning can skip the best move) and, if bidirectional, the optimal stopping rule.
    pub fn is_optimal(&self) -> bool {
        self.algorithm != Algorithm::ThetaStar
            && self.effective_heuristic().is_admissible(self.neighborhood)
            && self.weight.is_one()
            && self.turn_penalty.is_none()
            && self.neighborhood != Neighborhood::SixteenEight
            && matches!(self.bidirectional, None | Some(Meeting::Optimal))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::Preset;

    fn jps() -> Query {
        Query {
            algorithm: Algorithm::Jps,
            ..Query::new(Cell::new(0, 0), Cell::new(3, 2))
        }
    }

    #[test]
    fn plain_queries_and_presets_are_valid() {
        assert_eq!(
            Query::new(Cell::new(0, 0), Cell::new(1, 1)).validate(),
            Ok(())
        );
        assert_eq!(jps().validate(), Ok(()));
        let smoothed = Query {
            smoothing: Smoothing::Bezier,
            record_expanded: true,
            ..jps()
        };
        assert_eq!(smoothed.validate(), Ok(()));
        for preset in [Preset::Paper, Preset::Balanced] {
            let q = preset.query(Cell::new(0, 0), Cell::new(1, 1));
            assert_eq!(q.validate(), Ok(()), "{preset:?}");
        }
    }

    #[test]
    fn jps_refuses_every_setting_it_cannot_honour() {
        let refused = [
            Query {
                neighborhood: Neighborhood::Four,
                ..jps()
            },
            Query {
                neighborhood: Neighborhood::Sixteen,
                ..jps()
            },
            Query {
                corner_rule: CornerRule::Paper,
                ..jps()
            },
            Query {
                heuristic: Some(Heuristic::Octile),
                ..jps()
            },
            Query {
                weight: Weight::Fixed(1.0),
                ..jps()
            },
            Query {
                turn_penalty: Some(TurnPenalty::Bearing),
                ..jps()
            },
            Query {
                bidirectional: Some(Meeting::Optimal),
                ..jps()
            },
            Query {
                open_list: OpenListKind::List,
                ..jps()
            },
        ];
        for q in refused {
            assert_eq!(q.validate(), Err(QueryError::JpsSettings), "{q:?}");
            // The same settings are fine for A*.
            let astar = Query {
                algorithm: Algorithm::AStar,
                ..q
            };
            assert_eq!(astar.validate(), Ok(()), "{astar:?}");
        }
    }

    #[test]
    fn plan_refuses_an_invalid_query_before_searching() {
        use crate::grid::{parse_rows, MapLimits};
        use crate::search::{plan, PlanError, Scratch, Stop};
        let grid = parse_rows(&["....", ".@@.", "...."], &MapLimits::default()).unwrap();
        let four = Query {
            neighborhood: Neighborhood::Four,
            ..jps()
        };
        let result = plan(&grid, &four, &mut Scratch::default(), &Stop::never());
        assert_eq!(
            result,
            Err(PlanError::InvalidQuery(QueryError::JpsSettings))
        );
        // Before the endpoints too: this goal is off the map.
        let off_map = Query {
            goal: Cell::new(99, 99),
            weight: Weight::Fixed(f64::NAN),
            ..Query::new(Cell::new(0, 0), Cell::new(0, 0))
        };
        let result = plan(&grid, &off_map, &mut Scratch::default(), &Stop::never());
        assert!(
            matches!(result, Err(PlanError::InvalidQuery(QueryError::InvalidWeight(w))) if w.is_nan()),
            "{result:?}"
        );
        // The same query on 8 neighbours plans, optimally.
        let found = plan(&grid, &jps(), &mut Scratch::default(), &Stop::never()).unwrap();
        assert!(found.optimal);
    }

    #[test]
    fn fixed_weights_must_be_finite_and_not_negative() {
        for w in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, -1e-9] {
            let q = Query {
                weight: Weight::Fixed(w),
                ..Query::new(Cell::new(0, 0), Cell::new(1, 1))
            };
            assert!(
                matches!(q.validate(), Err(QueryError::InvalidWeight(got)) if got.to_bits() == w.to_bits()),
                "{w}"
            );
        }
        for w in [0.0, 1.0, 2.5] {
            let q = Query {
                weight: Weight::Fixed(w),
                ..Query::new(Cell::new(0, 0), Cell::new(1, 1))
            };
            assert_eq!(q.validate(), Ok(()), "{w}");
        }
        let message = QueryError::InvalidWeight(-1.0).to_string();
        assert_eq!(
            message,
            "heuristic_weight must be a non-negative number or \"adaptive\", not -1"
        );
    }

    #[test]
    fn cost_travel_multipliers_must_be_finite_and_within_0_to_1000() {
        for m in [f64::NAN, f64::INFINITY, -1e-9, -1.0, 1_000.000_001, 1e9] {
            let q = Query {
                cost_travel_multiplier: m,
                ..Query::new(Cell::new(0, 0), Cell::new(1, 1))
            };
            assert!(
                matches!(q.validate(), Err(QueryError::InvalidCostTravelMultiplier(got)) if got.to_bits() == m.to_bits()),
                "{m}"
            );
            let message = QueryError::InvalidCostTravelMultiplier(m).to_string();
            assert!(message.starts_with("cost_travel_multiplier "), "{message}");
        }
        for m in [0.0, 1e-3, 2.0, 1000.0] {
            let q = Query {
                cost_travel_multiplier: m,
                ..Query::new(Cell::new(0, 0), Cell::new(1, 1))
            };
            assert_eq!(q.validate(), Ok(()), "{m}");
        }
    }
}
