//! `gridplan plan`: one plan from the command line, with the options of `POST /plan` as flags,
//! printed as JSON with the keys of the API's answer and optionally drawn as SVG.

use crate::config::PlanArgs;
use crate::draw::plan_svg;
use crate::grid::{inflate, parse_movingai, Cell, MapLimits};
use crate::path::polyline_length;
use crate::search::{plan, Plan, Query, Scratch, Stop};
use serde_json::{json, Map, Value};
use std::time::Instant;

/// `X,Y` to a cell.
pub(super) fn parse_cell(text: &str) -> Result<Cell, String> {
    let (x, y) = text
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, got {text:?}"))?;
    let number = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("expected X,Y with whole numbers, got {text:?}"))
    };
    Ok(Cell::new(number(x)?, number(y)?))
}

/// Plans on a `.map` file and prints the plan as JSON; with `--svg`, writes the picture too.
pub fn run_plan(args: &PlanArgs) -> Result<(), String> {
    let received = Instant::now();
    let text =
        std::fs::read_to_string(&args.map).map_err(|e| format!("{}: {e}", args.map.display()))?;
    let grid = parse_movingai(
        &text,
        &MapLimits {
            max_cells: u64::MAX,
        },
    )
    .map_err(|e| format!("{}: {e}", args.map.display()))?;
    let mut query = args
        .plan
        .options()
        .query(parse_cell(&args.start)?, parse_cell(&args.goal)?)
        .map_err(|e| e.to_string())?;
    query.record_expanded = args.svg.is_some();
    let grid = match args.inflate {
        0 => grid,
        r => inflate(&grid, r),
    };
    let found =
        plan(&grid, &query, &mut Scratch::default(), &Stop::never()).map_err(|e| e.to_string())?;
    if let Some(path) = &args.svg {
        std::fs::write(path, plan_svg(&grid, &query, &found))
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    super::print_line(&plan_json(&query, &found, received).to_string());
    Ok(())
}

/// The plan with the keys of `POST /plan`'s answer: `algorithm`, `optimal`, `path`, `waypoints`
/// and `smoothed` when there are any, and `stats`.
fn plan_json(query: &Query, plan: &Plan, received: Instant) -> Value {
    let cells = |cells: &[Cell]| -> Vec<Value> {
        cells.iter().map(|c| json!({"x": c.x, "y": c.y})).collect()
    };
    let mut stats = json!({
        "path_cost": plan.cost,
        "path_nodes": plan.path.len(),
        "inflection_nodes": plan.inflection_nodes,
        "expanded_nodes": plan.stats.counts.expanded,
        "generated_nodes": plan.stats.counts.generated,
        "search_time_us": round_micros(plan.stats.search_time.as_secs_f64() * 1e6),
        "fallback_used": plan.fallback_used,
    });
    let optional = [
        (
            "smoothed_length",
            plan.smoothed.as_deref().map(|c| json!(polyline_length(c))),
        ),
        (
            "meeting_node",
            plan.meeting.map(|c| json!({"x": c.x, "y": c.y})),
        ),
        (
            "expanded_forward",
            plan.expanded_per_direction.map(|e| json!(e[0])),
        ),
        (
            "expanded_backward",
            plan.expanded_per_direction.map(|e| json!(e[1])),
        ),
    ];
    insert_some(&mut stats, optional);
    let mut body = json!({
        "algorithm": query.algorithm.name(),
        "optimal": plan.optimal,
        "path": cells(&plan.path),
    });
    let curve = plan.smoothed.as_ref().map(|curve| {
        let points: Vec<Value> = curve
            .iter()
            .map(|&(x, y)| json!({"x": x, "y": y}))
            .collect();
        Value::from(points)
    });
    insert_some(
        &mut body,
        [
            (
                "waypoints",
                plan.waypoints.as_deref().map(|w| cells(w).into()),
            ),
            ("smoothed", curve),
        ],
    );
    stats["total_time_us"] = json!(round_micros(received.elapsed().as_secs_f64() * 1e6));
    body["stats"] = stats;
    body
}

/// Adds the present values to a JSON object, leaving the absent ones out as the API does.
fn insert_some<const N: usize>(object: &mut Value, entries: [(&str, Option<Value>); N]) {
    let map: &mut Map<String, Value> = object.as_object_mut().expect("a JSON object");
    for (key, value) in entries {
        if let Some(value) = value {
            map.insert(key.to_string(), value);
        }
    }
}

/// Microseconds rounded to 0.1 µs, as the server sends every `*_time_us` (no float noise such
/// as `186.39399999999998`).
fn round_micros(us: f64) -> f64 {
    (us * 10.0).round() / 10.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::parse_rows;
    use crate::search::{Algorithm, QueryOptions, Smoothing};

    #[test]
    fn cells_are_two_whole_numbers() {
        assert_eq!(parse_cell("3, 4"), Ok(Cell::new(3, 4)));
        assert!(parse_cell("3").is_err());
        assert!(parse_cell("-1,2").is_err());
    }

    #[test]
    fn the_json_has_the_keys_of_the_api_answer() {
        let grid = parse_rows(&["....", ".@@.", "...."], &MapLimits::default()).unwrap();
        let options = QueryOptions {
            algorithm: Some(Algorithm::ImprovedAStar),
            smoothing: Some(Smoothing::Bezier),
            ..QueryOptions::default()
        };
        let query = options.query(Cell::new(0, 0), Cell::new(3, 2)).unwrap();
        let found = plan(&grid, &query, &mut Scratch::default(), &Stop::never()).unwrap();
        let body = plan_json(&query, &found, Instant::now());
        assert_eq!(body["algorithm"], "improved_astar");
        assert_eq!(body["optimal"], false);
        assert_eq!(body["path"][0], json!({"x": 0, "y": 0}));
        assert!(body["waypoints"].is_array() && body["smoothed"].is_array());
        let stats = &body["stats"];
        for key in [
            "path_cost",
            "path_nodes",
            "inflection_nodes",
            "expanded_nodes",
            "generated_nodes",
            "search_time_us",
            "total_time_us",
            "smoothed_length",
            "fallback_used",
            "meeting_node",
            "expanded_forward",
            "expanded_backward",
        ] {
            assert!(!stats[key].is_null(), "{key} in {stats}");
        }
        // Plain A* has no smoothing and no meeting: those keys are left out.
        let query = Query::new(Cell::new(0, 0), Cell::new(3, 2));
        let found = plan(&grid, &query, &mut Scratch::default(), &Stop::never()).unwrap();
        let body = plan_json(&query, &found, Instant::now());
        assert_eq!(body["optimal"], true);
        let keys: Vec<&String> = body.as_object().unwrap().keys().collect();
        assert_eq!(keys, ["algorithm", "optimal", "path", "stats"]);
        assert!(body["stats"].get("meeting_node").is_none());
    }
}
