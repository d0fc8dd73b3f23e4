//! `gridplan plan`: one plan from the command line, with the options of `POST /plan`, printed
//! as the same JSON and optionally drawn as SVG.

use crate::config::PlanArgs;
use crate::draw::plan_svg;
use crate::grid::{inflate, parse_movingai, MapLimits};
use crate::http::plan::PlanResponse;
use crate::http::plan_request::CreatePlanRequest;
use crate::search::{plan, Scratch, Stop};
use std::time::Instant;

fn parse_cell(text: &str) -> Result<serde_json::Value, String> {
    let (x, y) = text
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, got {text:?}"))?;
    let number = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("expected X,Y with whole numbers, got {text:?}"))
    };
    Ok(serde_json::json!({"x": number(x)?, "y": number(y)?}))
}

/// A `POST /plan` body from `--options` JSON plus the given fields, so the command line takes
/// exactly the options the API does.
pub(super) fn options_request(
    options: Option<&str>,
    start: serde_json::Value,
    goal: serde_json::Value,
    algorithm: Option<&str>,
) -> Result<CreatePlanRequest, String> {
    let mut body: serde_json::Value = match options {
        Some(json) => serde_json::from_str(json).map_err(|e| format!("--options: {e}"))?,
        None => serde_json::json!({}),
    };
    let object = body
        .as_object_mut()
        .ok_or("--options must be a JSON object")?;
    object.insert("start".into(), start);
    object.insert("goal".into(), goal);
    object.insert("map_id".into(), "cli".into());
    if let Some(name) = algorithm {
        object.entry("algorithm").or_insert(name.into());
    }
    serde_json::from_value(body).map_err(|e| format!("--options: {e}"))
}

/// Plans on a `.map` file and prints the JSON response; with `--svg`, writes the picture too.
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
    let request = options_request(
        args.options.as_deref(),
        parse_cell(&args.start)?,
        parse_cell(&args.goal)?,
        None,
    )?;
    let mut query = request.query().map_err(|e| e.to_string())?;
    query.record_expanded = args.svg.is_some();
    let grid = match request.inflate.unwrap_or(0) {
        0 => grid,
        r => inflate(&grid, r),
    };
    let found =
        plan(&grid, &query, &mut Scratch::default(), &Stop::never()).map_err(|e| e.to_string())?;
    if let Some(path) = &args.svg {
        std::fs::write(path, plan_svg(&grid, &query, &found))
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let response = PlanResponse::new(&query, found, received);
    println!(
        "{}",
        serde_json::to_string(&response).expect("responses serialise")
    );
    Ok(())
}
