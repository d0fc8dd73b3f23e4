//! The paper's five metrics of a plan (Wang et al., Symmetry 2024, Tables 2–6) and how one
//! configuration's figures change against another's: what `gridplan paper` tabulates and
//! `POST /plan/compare` answers in `delta`, computed in one place so both agree.

use super::Plan;
use std::time::Duration;

/// One plan's figures in the paper's five columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperMetrics {
    /// Search time in microseconds (the paper's "time"; ours excludes any plotting).
    pub time_us: f64,
    /// The path's cost: its length, or on a cost layer the objective the planner minimised.
    pub path_cost: f64,
    /// Expanded nodes (the paper's "traversal nodes").
    pub expanded_nodes: u64,
    /// Cells on the path, start and goal included.
    pub path_nodes: u64,
    /// Direction changes along the path.
    pub inflection_nodes: u64,
}

/// How one figure changed against the baseline's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Change {
    /// Ours minus the baseline's.
    pub difference: f64,
    /// The difference in percent of the baseline's figure; `None` when that is 0.
    pub percent: Option<f64>,
}

/// [`Change`] of every one of the five metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperDelta {
    /// Of [`PaperMetrics::time_us`].
    pub time_us: Change,
    /// Of [`PaperMetrics::path_cost`].
    pub path_cost: Change,
    /// Of [`PaperMetrics::expanded_nodes`].
    pub expanded_nodes: Change,
    /// Of [`PaperMetrics::path_nodes`].
    pub path_nodes: Change,
    /// Of [`PaperMetrics::inflection_nodes`].
    pub inflection_nodes: Change,
}

impl PaperMetrics {
    /// The figures of `plan`, timed at `time` (a single run's search time, or a median).
    pub fn of(plan: &Plan, time: Duration) -> Self {
        Self {
            time_us: time.as_secs_f64() * 1e6,
            path_cost: plan.weighted_cost.unwrap_or(plan.cost),
            expanded_nodes: plan.stats.counts.expanded,
            path_nodes: plan.path.len() as u64,
            inflection_nodes: plan.inflection_nodes as u64,
        }
    }

    /// How these figures changed against `base`'s, metric by metric.
    pub fn against(&self, base: &PaperMetrics) -> PaperDelta {
        PaperDelta {
            time_us: Change::of(self.time_us, base.time_us),
            path_cost: Change::of(self.path_cost, base.path_cost),
            expanded_nodes: Change::of(self.expanded_nodes as f64, base.expanded_nodes as f64),
            path_nodes: Change::of(self.path_nodes as f64, base.path_nodes as f64),
            inflection_nodes: Change::of(
                self.inflection_nodes as f64,
                base.inflection_nodes as f64,
            ),
        }
    }
}

impl Change {
    /// `ours` against `base`, as the paper's Δ columns count: the relative change
    /// `ours / base − 1`, in percent.
    pub fn of(ours: f64, base: f64) -> Self {
        Self {
            difference: ours - base,
            percent: (base != 0.0).then(|| (ours / base - 1.0) * 100.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_are_differences_and_percentages_of_the_baseline() {
        let base = PaperMetrics {
            time_us: 200.0,
            path_cost: 50.0,
            expanded_nodes: 100,
            path_nodes: 40,
            inflection_nodes: 0,
        };
        let ours = PaperMetrics {
            time_us: 150.0,
            path_cost: 55.0,
            expanded_nodes: 25,
            path_nodes: 40,
            inflection_nodes: 3,
        };
        let delta = ours.against(&base);
        assert_eq!(delta.time_us.difference, -50.0);
        assert_eq!(delta.time_us.percent, Some(-25.0));
        assert!((delta.path_cost.percent.unwrap() - 10.0).abs() < 1e-9);
        assert_eq!(delta.expanded_nodes.percent, Some(-75.0));
        assert_eq!(delta.path_nodes.percent, Some(0.0));
        assert_eq!(delta.inflection_nodes.difference, 3.0);
        assert_eq!(delta.inflection_nodes.percent, None);
        assert_eq!(base.against(&base).time_us.percent, Some(0.0));
    }
}
