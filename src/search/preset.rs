//! Presets: the paper's full method, and our balanced variant.

use super::{
    AdaptiveFormula, Algorithm, CornerRule, Heuristic, Meeting, Neighborhood, OpenListKind, Query,
    TurnPenalty, Weight,
};

/// What is done with the found path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Smoothing {
    /// The cell path as found.
    #[default]
    None,
    /// Co-linear node removal (Eq. 14): drop the middle node of every collinear triple.
    Collinear,
    /// Co-linear removal, then a cubic Bezier (Eq. 15) at each turning point, shrunk wherever it
    /// would touch a blocked cell.
    Bezier,
}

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
    /// Every preset with its wire name.
    pub const ALL: [(Preset, &'static str); 2] =
        [(Preset::Paper, "paper"), (Preset::Balanced, "balanced")];

    /// The settings of this preset for a query from `start` to `goal`.
    pub fn query(self, start: crate::grid::Cell, goal: crate::grid::Cell) -> Query {
        let base = Query {
            algorithm: Algorithm::ImprovedAStar,
            ..Query::new(start, goal)
        };
        match self {
            Preset::Paper => Query {
                neighborhood: Neighborhood::SixteenEight,
                corner_rule: CornerRule::Paper,
                heuristic: Some(Heuristic::Manhattan),
                weight: Weight::Adaptive(AdaptiveFormula::ExpLMinusPPlusV),
                turn_penalty: Some(TurnPenalty::Bearing),
                bidirectional: Some(Meeting::FirstMeeting),
                open_list: OpenListKind::Heap,
                smoothing: super::Smoothing::Bezier,
                ..base
            },
            Preset::Balanced => Query {
                algorithm: Algorithm::Jps,
                smoothing: super::Smoothing::Bezier,
                ..Query::new(start, goal)
            },
        }
    }
}
