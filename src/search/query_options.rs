//! Planning options as a caller gives them, each one optional, and the rules that turn them into
//! a [`Query`]: the ones the HTTP API and the command line share.

use super::{
    AdaptiveFormula, Algorithm, CornerRule, Heuristic, Meeting, Neighborhood, OpenListKind, Preset,
    Query, QueryError, Smoothing, TurnPenalty, Weight,
};
use crate::grid::Cell;

/// The options of one planning request; `None` leaves a setting to the algorithm or preset.
///
/// [`QueryOptions::query`] builds the [`Query`]: `improved_astar` starts from its [`Preset`]
/// (`paper` by default), every other algorithm from [`Query::new`], and each option given
/// overrides what it starts from.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QueryOptions {
    /// The planner; `astar` when `None`.
    pub algorithm: Option<Algorithm>,
    /// The starting settings of `improved_astar`, and only of it.
    pub preset: Option<Preset>,
    /// The moves. Without a `heuristic` the search takes this neighbourhood's default one
    /// ([`Heuristic::default_for`]) — except under `improved_astar`, whose preset keeps its own.
    pub neighborhood: Option<Neighborhood>,
    /// The A* heuristic.
    pub heuristic: Option<Heuristic>,
    /// When a diagonal may pass between two cells.
    pub corner_rule: Option<CornerRule>,
    /// The weight on the heuristic; `Weight::Adaptive` takes `adaptive_formula` when given.
    pub heuristic_weight: Option<Weight>,
    /// The reading of Eq. 9; only with an adaptive weight (given, or from the preset).
    pub adaptive_formula: Option<AdaptiveFormula>,
    /// The turn penalty: `Some(None)` switches a preset's off.
    pub turn_penalty: Option<Option<TurnPenalty>>,
    /// Search from both ends; `true` keeps a preset's stopping rule, or takes the first meeting.
    pub bidirectional: Option<bool>,
    /// When a bidirectional search stops; only when the search is bidirectional.
    pub meeting: Option<Meeting>,
    /// The open list.
    pub open_list: Option<OpenListKind>,
    /// Post-processing of the path.
    pub smoothing: Option<Smoothing>,
}

/// Options that do not make a query.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptionsError {
    /// A preset with an algorithm other than `improved_astar`.
    #[error("`preset` applies to algorithm \"improved_astar\" only")]
    PresetNeedsImprovedAStar,
    /// An adaptive formula without an adaptive weight.
    #[error("adaptive_formula needs heuristic_weight \"adaptive\"")]
    FormulaNeedsAdaptiveWeight,
    /// A stopping rule for a search that is not bidirectional.
    #[error("meeting needs bidirectional: true")]
    MeetingNeedsBidirectional,
    /// The options combine into a query no planner honours.
    #[error(transparent)]
    Query(#[from] QueryError),
}

impl QueryOptions {
    /// The query from `start` to `goal` these options ask for, validated
    /// ([`Query::validate`]).
    ///
    /// # Example
    /// ```
    /// use gridplan::grid::Cell;
    /// use gridplan::search::{Algorithm, Neighborhood, OptionsError, QueryError, QueryOptions};
    ///
    /// let options = QueryOptions {
    ///     algorithm: Some(Algorithm::Jps),
    ///     neighborhood: Some(Neighborhood::Four),
    ///     ..QueryOptions::default()
    /// };
    /// let refused = options.query(Cell::new(0, 0), Cell::new(5, 5));
    /// assert_eq!(refused, Err(OptionsError::Query(QueryError::JpsSettings)));
    /// ```
    pub fn query(&self, start: Cell, goal: Cell) -> Result<Query, OptionsError> {
        let algorithm = self.algorithm.unwrap_or_default();
        let mut q = match (algorithm, self.preset) {
            (Algorithm::ImprovedAStar, preset) => preset.unwrap_or_default().query(start, goal),
            (_, Some(_)) => return Err(OptionsError::PresetNeedsImprovedAStar),
            (algorithm, None) => Query {
                algorithm,
                ..Query::new(start, goal)
            },
        };
        // Outside the presets `q.heuristic` is `None`, so an explicit neighbourhood without an
        // explicit heuristic gets that neighbourhood's default.
        if let Some(neighborhood) = self.neighborhood {
            q.neighborhood = neighborhood;
        }
        if let Some(heuristic) = self.heuristic {
            q.heuristic = Some(heuristic);
        }
        if let Some(rule) = self.corner_rule {
            q.corner_rule = rule;
        }
        if let Some(weight) = self.heuristic_weight {
            q.weight = weight;
        }
        if let Some(formula) = self.adaptive_formula {
            match q.weight {
                Weight::Adaptive(_) => q.weight = Weight::Adaptive(formula),
                Weight::Fixed(_) | Weight::One => {
                    return Err(OptionsError::FormulaNeedsAdaptiveWeight)
                }
            }
        }
        if let Some(penalty) = self.turn_penalty {
            q.turn_penalty = penalty;
        }
        if let Some(on) = self.bidirectional {
            q.bidirectional = on.then_some(q.bidirectional.unwrap_or(Meeting::FirstMeeting));
        }
        if let Some(meeting) = self.meeting {
            if q.bidirectional.is_none() {
                return Err(OptionsError::MeetingNeedsBidirectional);
            }
            q.bidirectional = Some(meeting);
        }
        if let Some(open_list) = self.open_list {
            q.open_list = open_list;
        }
        if let Some(smoothing) = self.smoothing {
            q.smoothing = smoothing;
        }
        q.validate()?;
        Ok(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const START: Cell = Cell::new(0, 0);
    const GOAL: Cell = Cell::new(7, 3);

    fn query(options: QueryOptions) -> Result<Query, OptionsError> {
        options.query(START, GOAL)
    }

    #[test]
    fn no_options_is_plain_astar() {
        assert_eq!(query(QueryOptions::default()), Ok(Query::new(START, GOAL)));
    }

    #[test]
    fn improved_astar_starts_from_its_preset_and_options_override_it() {
        let improved = QueryOptions {
            algorithm: Some(Algorithm::ImprovedAStar),
            ..QueryOptions::default()
        };
        assert_eq!(query(improved), Ok(Preset::Paper.query(START, GOAL)));
        let q = query(QueryOptions {
            neighborhood: Some(Neighborhood::Eight),
            turn_penalty: Some(None),
            bidirectional: Some(false),
            ..improved
        })
        .unwrap();
        assert_eq!(q.neighborhood, Neighborhood::Eight);
        // The preset's heuristic stays with a new neighbourhood.
        assert_eq!(q.heuristic, Some(Heuristic::Manhattan));
        assert_eq!((q.turn_penalty, q.bidirectional), (None, None));
        let q = query(QueryOptions {
            adaptive_formula: Some(AdaptiveFormula::ExpLOverPPlusV),
            meeting: Some(Meeting::Optimal),
            ..improved
        })
        .unwrap();
        assert_eq!(q.weight, Weight::Adaptive(AdaptiveFormula::ExpLOverPPlusV));
        assert_eq!(q.bidirectional, Some(Meeting::Optimal));
        let balanced = QueryOptions {
            preset: Some(Preset::Balanced),
            ..improved
        };
        assert_eq!(query(balanced).unwrap().algorithm, Algorithm::Jps);
    }

    #[test]
    fn a_neighbourhood_brings_its_default_heuristic() {
        let q = query(QueryOptions {
            neighborhood: Some(Neighborhood::Four),
            ..QueryOptions::default()
        })
        .unwrap();
        assert_eq!(q.effective_heuristic(), Heuristic::Manhattan);
        let q = query(QueryOptions {
            neighborhood: Some(Neighborhood::Four),
            heuristic: Some(Heuristic::Octile),
            ..QueryOptions::default()
        })
        .unwrap();
        assert_eq!(q.effective_heuristic(), Heuristic::Octile);
    }

    #[test]
    fn options_that_need_another_option_are_refused() {
        let cases = [
            (
                QueryOptions {
                    preset: Some(Preset::Paper),
                    ..QueryOptions::default()
                },
                OptionsError::PresetNeedsImprovedAStar,
            ),
            (
                QueryOptions {
                    adaptive_formula: Some(AdaptiveFormula::ExpLMinusPPlusV),
                    heuristic_weight: Some(Weight::Fixed(2.0)),
                    ..QueryOptions::default()
                },
                OptionsError::FormulaNeedsAdaptiveWeight,
            ),
            (
                QueryOptions {
                    meeting: Some(Meeting::Optimal),
                    ..QueryOptions::default()
                },
                OptionsError::MeetingNeedsBidirectional,
            ),
            (
                QueryOptions {
                    algorithm: Some(Algorithm::ImprovedAStar),
                    bidirectional: Some(false),
                    meeting: Some(Meeting::Optimal),
                    ..QueryOptions::default()
                },
                OptionsError::MeetingNeedsBidirectional,
            ),
            (
                QueryOptions {
                    heuristic_weight: Some(Weight::Fixed(-1.0)),
                    ..QueryOptions::default()
                },
                OptionsError::Query(QueryError::InvalidWeight(-1.0)),
            ),
            (
                QueryOptions {
                    algorithm: Some(Algorithm::ImprovedAStar),
                    preset: Some(Preset::Balanced),
                    corner_rule: Some(CornerRule::Paper),
                    ..QueryOptions::default()
                },
                OptionsError::Query(QueryError::JpsSettings),
            ),
        ];
        for (options, error) in cases {
            assert_eq!(query(options), Err(error), "{options:?}");
        }
    }

    #[test]
    fn bidirectional_takes_the_first_meeting_unless_told() {
        let on = QueryOptions {
            bidirectional: Some(true),
            ..QueryOptions::default()
        };
        assert_eq!(
            query(on).unwrap().bidirectional,
            Some(Meeting::FirstMeeting)
        );
        let optimal = QueryOptions {
            meeting: Some(Meeting::Optimal),
            ..on
        };
        assert_eq!(
            query(optimal).unwrap().bidirectional,
            Some(Meeting::Optimal)
        );
    }
}
