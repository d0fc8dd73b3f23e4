//! Presets: the paper's full method, and our balanced variant.

use super::{
    AdaptiveFormula, Algorithm, CornerRule, Heuristic, Meeting, Neighborhood, OpenListKind, Query,
    Smoothing, TurnPenalty, Weight,
};
use crate::grid::Cell;

/// A bundle of settings for `improved_astar`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Preset {
    /// Every element of the paper as it describes them (Section 4): 16-neighbour 8-direction
    /// moves, the paper's corner rule, Manhattan heuristic with the adaptive weight, the turn
    /// penalty, bidirectional search stopping at the first meeting, and Bezier smoothing.
    #[default]
    Paper,
    /// Our answer to the paper's trade-off: prune neighbours without giving up optimality —
    /// Jump Point Search instead of the 16-8 rule — then the paper's co-linear removal and
    /// Bezier smoothing. Optimal path length, far fewer expansions than A* on street, room and
    /// maze maps; see the README's trade-off chart for the settings tried.
    Balanced,
}

impl Preset {
    /// The settings of this preset for a query from `start` to `goal`.
    pub fn query(self, start: Cell, goal: Cell) -> Query {
        match self {
            Preset::Paper => Query {
                algorithm: Algorithm::ImprovedAStar,
                neighborhood: Neighborhood::SixteenEight,
                corner_rule: CornerRule::Paper,
                heuristic: Some(Heuristic::Manhattan),
                weight: Weight::Adaptive(AdaptiveFormula::ExpLMinusPPlusV),
                turn_penalty: Some(TurnPenalty::Bearing),
                bidirectional: Some(Meeting::FirstMeeting),
                open_list: OpenListKind::Heap,
                smoothing: Smoothing::Bezier,
                ..Query::new(start, goal)
            },
            Preset::Balanced => Query {
                algorithm: Algorithm::Jps,
                smoothing: Smoothing::Bezier,
                ..Query::new(start, goal)
            },
        }
    }
}
