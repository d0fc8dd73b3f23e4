//! The names of option values, as the HTTP API and the command line spell them.
//!
//! Each option has one table here, declared with `names!`, and every caller parses and prints
//! through it: [`Named::from_name`] and [`FromStr`] look a name up, `name()` gives it back, and
//! an unknown name is an [`UnknownName`] that lists the known ones. The `name()` methods are an
//! exhaustive `match`, so a new variant without a name does not compile.

use super::{AdaptiveFormula, CornerRule, Meeting, OpenListKind, Smoothing, TurnPenalty, Weight};
use crate::grid::shorten;
use crate::search::{Algorithm, Heuristic, Neighborhood, Preset};
use std::str::FromStr;

/// A name that is not one of an option's values.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {option} {:?}; known: {known}", shorten(value))]
pub struct UnknownName {
    /// The option, e.g. `heuristic`.
    pub option: &'static str,
    /// The name given; the message quotes at most its first
    /// [`QUOTED_CHARS`](crate::grid::QUOTED_CHARS) characters.
    pub value: String,
    /// What the option accepts, comma-separated.
    pub known: String,
}

/// A value of an option that has a name.
pub trait Named: Copy + PartialEq + 'static {
    /// The option, as the API and the command line call it (`corner_rule`).
    const OPTION: &'static str;
    /// Every value with its name, in the order error messages list them.
    const NAMES: &'static [(Self, &'static str)];

    /// The name of this value.
    fn name(self) -> &'static str;

    /// The value called `text` (exact and case-sensitive).
    fn from_name(text: &str) -> Result<Self, UnknownName> {
        Self::NAMES
            .iter()
            .find(|(_, name)| *name == text)
            .map(|(value, _)| *value)
            .ok_or_else(|| UnknownName {
                option: Self::OPTION,
                value: text.to_string(),
                known: Self::known_names(),
            })
    }

    /// The names, comma-separated, for messages.
    fn known_names() -> String {
        let names: Vec<&str> = Self::NAMES.iter().map(|(_, name)| *name).collect();
        names.join(", ")
    }
}

/// Declares the names of an enum's values: the [`Named`] table, an inherent `name()` (so callers
/// need not import the trait), and [`FromStr`].
macro_rules! names {
    ($ty:ident, $option:literal, { $($variant:ident => $name:literal,)+ }) => {
        impl Named for $ty {
            const OPTION: &'static str = $option;
            const NAMES: &'static [(Self, &'static str)] = &[$(($ty::$variant, $name)),+];

            fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }
        }

        impl $ty {
            /// The name of this value, as the API and the command line spell it.
            pub fn name(self) -> &'static str {
                Named::name(self)
            }
        }

        impl FromStr for $ty {
            type Err = UnknownName;

            fn from_str(text: &str) -> Result<Self, UnknownName> {
                Self::from_name(text)
            }
        }
    };
}

names!(Algorithm, "algorithm", {
    AStar => "astar",
    Dijkstra => "dijkstra",
    ImprovedAStar => "improved_astar",
    Jps => "jps",
    ThetaStar => "theta_star",
});

names!(Preset, "preset", {
    Paper => "paper",
    Balanced => "balanced",
});

names!(Neighborhood, "neighborhood", {
    Four => "4",
    Eight => "8",
    Sixteen => "16",
    SixteenEight => "16-8",
});

names!(Heuristic, "heuristic", {
    Octile => "octile",
    Manhattan => "manhattan",
    Euclidean => "euclidean",
    Chebyshev => "chebyshev",
    Zero => "zero",
});

names!(CornerRule, "corner_rule", {
    NoCut => "no_cut",
    Paper => "paper",
});

names!(OpenListKind, "open_list", {
    Heap => "heap",
    List => "list",
});

names!(Meeting, "meeting", {
    FirstMeeting => "first_meeting",
    Optimal => "optimal",
});

names!(Smoothing, "smoothing", {
    None => "none",
    Collinear => "collinear",
    Bezier => "bezier",
});

names!(AdaptiveFormula, "adaptive_formula", {
    ExpLMinusPPlusV => "exp_l_minus_p_plus_v",
    ExpLMinusPThenPlusV => "exp_l_minus_p_then_plus_v",
    ExpLMinusPOutsidePlusV => "exp_l_minus_p_outside_plus_v",
    ExpLOverPPlusV => "exp_l_over_p_plus_v",
    ExpOfLOverPPlusV => "exp_of_l_over_p_plus_v",
});

/// The turn penalty is optional, and "none" is one of its names: the table is over
/// `Option<TurnPenalty>`, parsed with [`Named::from_name`] (`FromStr` cannot be implemented for
/// `Option`).
impl Named for Option<TurnPenalty> {
    const OPTION: &'static str = "turn_penalty";
    const NAMES: &'static [(Self, &'static str)] = &[
        (Some(TurnPenalty::Bearing), "bearing"),
        (Some(TurnPenalty::Heading), "heading"),
        (None, "none"),
    ];

    fn name(self) -> &'static str {
        match self {
            Some(TurnPenalty::Bearing) => "bearing",
            Some(TurnPenalty::Heading) => "heading",
            None => "none",
        }
    }
}

impl TurnPenalty {
    /// The name of this reading (`bearing`, `heading`); no penalty is called `none`.
    pub fn name(self) -> &'static str {
        Named::name(Some(self))
    }
}

/// What `heuristic_weight` accepts, for messages.
const WEIGHT_KNOWN: &str = "a non-negative number, adaptive";
/// The name of the adaptive weight.
const ADAPTIVE: &str = "adaptive";

impl Weight {
    /// The weight called `text`: `adaptive` (with the default [`AdaptiveFormula`]) is the only
    /// name; numbers are parsed by [`FromStr`].
    pub fn from_name(text: &str) -> Result<Self, UnknownName> {
        if text == ADAPTIVE {
            Ok(Weight::Adaptive(AdaptiveFormula::default()))
        } else {
            Err(UnknownName {
                option: "heuristic_weight",
                value: text.to_string(),
                known: WEIGHT_KNOWN.to_string(),
            })
        }
    }

    /// The name of a named weight (`adaptive`); a number has none.
    pub fn name(self) -> Option<&'static str> {
        match self {
            Weight::Adaptive(_) => Some(ADAPTIVE),
            Weight::Fixed(_) | Weight::One => None,
        }
    }
}

impl FromStr for Weight {
    type Err = UnknownName;

    /// `adaptive` or a number; whether the number is usable (finite, not negative) is for
    /// [`Query::validate`](crate::search::Query::validate) to say.
    fn from_str(text: &str) -> Result<Self, UnknownName> {
        match text.trim().parse::<f64>() {
            Ok(w) => Ok(Weight::Fixed(w)),
            Err(_) => Weight::from_name(text),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;
    use std::fmt::Debug;

    /// Every name parses back to its value, `name()` gives it, and names are distinct.
    fn round_trips<T: Named + Debug>() {
        let mut seen = HashSet::new();
        for &(value, name) in T::NAMES {
            assert_eq!(T::from_name(name), Ok(value), "{name}");
            assert_eq!(value.name(), name);
            assert!(seen.insert(name), "{name} twice in {}", T::OPTION);
        }
        let error = T::from_name("no-such-name").unwrap_err();
        assert_eq!(error.option, T::OPTION);
        assert_eq!(error.known, T::known_names());
    }

    #[test]
    fn every_name_round_trips() {
        round_trips::<Algorithm>();
        round_trips::<Preset>();
        round_trips::<Neighborhood>();
        round_trips::<Heuristic>();
        round_trips::<CornerRule>();
        round_trips::<OpenListKind>();
        round_trips::<Meeting>();
        round_trips::<Smoothing>();
        round_trips::<AdaptiveFormula>();
        round_trips::<Option<TurnPenalty>>();
    }

    #[test]
    fn from_str_is_the_table_lookup() {
        assert_eq!("improved_astar".parse(), Ok(Algorithm::ImprovedAStar));
        assert_eq!("balanced".parse(), Ok(Preset::Balanced));
        assert_eq!("16-8".parse(), Ok(Neighborhood::SixteenEight));
        assert_eq!("4".parse(), Ok(Neighborhood::Four));
        assert_eq!("euclidean".parse(), Ok(Heuristic::Euclidean));
        assert_eq!("paper".parse(), Ok(CornerRule::Paper));
        assert_eq!("list".parse(), Ok(OpenListKind::List));
        assert_eq!("optimal".parse(), Ok(Meeting::Optimal));
        assert_eq!("collinear".parse(), Ok(Smoothing::Collinear));
        assert_eq!(
            "exp_l_over_p_plus_v".parse(),
            Ok(AdaptiveFormula::ExpLOverPPlusV)
        );
        assert_eq!(
            Option::<TurnPenalty>::from_name("heading"),
            Ok(Some(TurnPenalty::Heading))
        );
        assert_eq!(Option::<TurnPenalty>::from_name("none"), Ok(None));
        assert_eq!(TurnPenalty::Bearing.name(), "bearing");
    }

    #[test]
    fn names_are_case_sensitive_and_errors_list_the_known_ones() {
        let error = "AStar".parse::<Algorithm>().unwrap_err();
        assert_eq!(
            error.to_string(),
            r#"unknown algorithm "AStar"; known: astar, dijkstra, improved_astar, jps, theta_star"#
        );
        let error = "16-4".parse::<Neighborhood>().unwrap_err();
        assert_eq!(
            error.to_string(),
            r#"unknown neighborhood "16-4"; known: 4, 8, 16, 16-8"#
        );
        assert!("eight".parse::<Neighborhood>().is_err());
        // A long name is quoted shortened; the field keeps it whole.
        let long = "b".repeat(1 << 20);
        let error = long.parse::<Algorithm>().unwrap_err();
        assert_eq!(error.value.len(), 1 << 20);
        let message = error.to_string();
        assert!(message.len() < 250, "{} bytes", message.len());
        assert!(message.ends_with(
            "(1048576 bytes)\"; known: astar, dijkstra, improved_astar, jps, theta_star"
        ));
    }

    #[test]
    fn weights_are_numbers_or_adaptive() {
        assert_eq!("1.5".parse(), Ok(Weight::Fixed(1.5)));
        assert_eq!(
            "adaptive".parse(),
            Ok(Weight::Adaptive(AdaptiveFormula::ExpLMinusPPlusV))
        );
        // Numbers parse; whether they are usable is the query's to judge.
        assert_eq!("-1".parse(), Ok(Weight::Fixed(-1.0)));
        let error = "heavy".parse::<Weight>().unwrap_err();
        assert_eq!(error.option, "heuristic_weight");
        assert!(error.to_string().contains("non-negative number"), "{error}");
        // The name lookup alone takes no numbers: the API sends those as JSON numbers.
        assert!(Weight::from_name("1").is_err());
        assert_eq!(
            Weight::Adaptive(AdaptiveFormula::default()).name(),
            Some("adaptive")
        );
        assert_eq!(Weight::Fixed(2.0).name(), None);
    }
}
