//! The OpenAPI 3.1 document, generated from the handlers and wire types.
//!
//! `openapi/openapi.json` is the committed copy; `tests/openapi.rs` fails when it drifts.
//! Regenerate it with `cargo run --release -- openapi > openapi/openapi.json`.

use super::{error, health, maps, metrics, plan, types};
use utoipa::OpenApi;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "gridplan",
        description = "Path planning on occupancy grid maps for mobile-robot fleets. Upload a map, \
            get a content-derived id, and ask `POST /plan` for a path between two cells. \
            Cells are `{x, y}`: x the column (0 = left), y the row (0 = the first row of the map).",
        license(name = "MIT OR Apache-2.0")
    ),
    paths(
        maps::create_map, maps::list_maps, maps::get_map, maps::delete_map,
        plan::create_plan,
        health::healthz, health::readyz, metrics::metrics,
    ),
    components(schemas(
        types::MapJson, maps::MapInfo, maps::MapList,
        plan::CreatePlanRequest, types::Point, plan::PlanResponse, plan::PlanStats,
        types::FailedSearchStats, plan::CurvePoint, error::ErrorBody, health::Health,
    )),
    tags(
        (name = "maps", description = "Upload and manage occupancy grid maps"),
        (name = "plan", description = "Path planning"),
        (name = "operations", description = "Health, readiness and metrics"),
    )
)]
struct ApiDoc;

/// The OpenAPI document.
pub fn document() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

/// The document as the pretty-printed JSON committed in `openapi/openapi.json`.
pub fn document_json() -> String {
    let mut json = document()
        .to_pretty_json()
        .expect("the document serialises");
    json.push('\n');
    json
}
