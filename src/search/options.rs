//! The switchable elements of Wang et al.'s improved A* (Symmetry 2024, 16(10):1311), each
//! usable on its own with any planner. Section and equation numbers refer to the paper;
//! "§" numbers refer to `../shared/paper/RECONSTRUCTION.md`, which decodes its garbled equations.
//!
//! The names of every option's values, and their parsing, are in `options/names.rs`.

mod names;

pub use names::{Named, UnknownName};

/// When a diagonal step may pass between two cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum CornerRule {
    /// Both orthogonally adjacent cells must be free (Moving AI; safe for a robot of real width).
    #[default]
    NoCut,
    /// Blocked only when both orthogonal cells are obstacles (the paper's Figure 5, §2.4):
    /// touching the corner of a single obstacle is allowed.
    Paper,
}

/// The open list's data structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum OpenListKind {
    /// A binary min-heap (the paper's optimisation, Table 3). The optimal fast path uses a
    /// radix heap instead, which is a min-heap specialised to monotone keys.
    #[default]
    Heap,
    /// A sorted list with insertion in order: the traditional A* the paper starts from.
    List,
}

/// The weight `w` on the heuristic in `f = g + t + w·h` (Eq. 8).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Weight {
    /// A constant; 1 is plain A*, above 1 is weighted A* (faster, paths up to w times longer).
    Fixed(f64),
    /// The paper's adaptive weight w(n) (Eq. 9–12), with the chosen reading of Eq. 9.
    Adaptive(AdaptiveFormula),
    /// Plain A*.
    #[default]
    One,
}

impl Weight {
    /// Whether the weight leaves the heuristic untouched.
    pub fn is_one(self) -> bool {
        match self {
            Weight::One => true,
            Weight::Fixed(w) => w == 1.0,
            Weight::Adaptive(_) => false,
        }
    }
}

/// Readings of the garbled Eq. 9 (§3.3); L, P, V are Eq. 10–12.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AdaptiveFormula {
    /// `exp(L − (P + V))`: the recommended reading, bounded by e and monotone as the prose asks.
    #[default]
    ExpLMinusPPlusV,
    /// `exp(L − P + V)`.
    ExpLMinusPThenPlusV,
    /// `exp(L − P) + V`.
    ExpLMinusPOutsidePlusV,
    /// `exp(L) / (P + V)` (guarded against division by zero).
    ExpLOverPPlusV,
    /// `exp(L / (P + V))` (guarded against division by zero).
    ExpOfLOverPPlusV,
}

/// The turn penalty t(θ) of Eq. 13, quantised to 22.5° steps: 0, 0.25, 0.5, 0.75, 1 for
/// 0°–90° (continuing linearly beyond, where the sixth row of the table is lost).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TurnPenalty {
    /// θ is the angle between the move and the line from the parent to the target: the paper's
    /// text (§3.4).
    Bearing,
    /// θ is the change of heading from the parent's own incoming move (the alternative reading).
    Heading,
}

/// When a bidirectional search stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Meeting {
    /// At the first node reached by both searches (the paper's rule; tested on generated nodes,
    /// §4 variant iii). Fast, but the path can be much longer than optimal.
    FirstMeeting,
    /// When the best meeting cost μ is no larger than the smallest `f` on either side; with an
    /// admissible, consistent heuristic that is A*'s optimal cost.
    Optimal,
}

/// What is done with the found path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Smoothing {
    /// The cell path as found.
    #[default]
    None,
    /// Co-linear node removal (Eq. 14): drop the middle node of every collinear triple.
    Collinear,
    /// Co-linear removal, then a cubic Bezier (Eq. 15) at each turning point, shrunk wherever a
    /// segment of its sampled polyline would enter a blocked cell (checked exactly; touching an
    /// edge or corner is allowed).
    Bezier,
}

/// The turn penalty for an angle in degrees: quantised to 22.5°, then θ / 90.
pub fn turn_penalty_for_angle(degrees: f64) -> f64 {
    (degrees / 22.5).round() * 0.25
}
