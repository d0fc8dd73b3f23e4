//! The tests' one door to the core planner.
//!
//! Why a door: tests plan on bare grids (`gridplan::search::plan` takes anything that converts
//! into a `MapView`: a `&Grid` without derived artefacts, or a `&PreparedMap` with its jump
//! table). Should that change again, it lands here rather than in every test file; tests that
//! are about the prepared map itself (tests/jps.rs) use it directly.

use gridplan::grid::Grid;
use gridplan::scen::{run_scenarios, RunSummary, Scenario};
use gridplan::search::{plan, plan_into, Plan, PlanError, Query, Scratch, Stop};

/// Plans `query` on `grid` with fresh memory and no deadline.
pub fn plan_on(grid: &Grid, query: &Query) -> Result<Plan, PlanError> {
    plan_with(grid, query, &mut Scratch::default(), &Stop::never())
}

/// Plans `query` on `grid` reusing `scratch`, stopping as `stop` says.
pub fn plan_with(
    grid: &Grid,
    query: &Query,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<Plan, PlanError> {
    plan(grid, query, scratch, stop)
}

/// Plans `query` on `grid` with no deadline, reusing both `scratch` and the path memory of
/// `out`: the allocation-free form.
pub fn plan_reusing(
    grid: &Grid,
    query: &Query,
    scratch: &mut Scratch,
    out: &mut Plan,
) -> Result<(), PlanError> {
    plan_into(grid, query, scratch, &Stop::never(), out)
}

/// Runs every scenario on `grid` with `template`'s options, comparing against the published
/// optimum.
pub fn run_scenarios_on(grid: &Grid, scenarios: &[Scenario], template: &Query) -> RunSummary {
    run_scenarios(grid, scenarios, template)
}
