//! The OpenAPI 3.1 document, generated from the handlers and wire types.
//!
//! `openapi/openapi.json` is the committed copy; `tests/openapi.rs` fails when it drifts.
//! Regenerate it with `cargo run --release -- openapi > openapi/openapi.json`.

use super::{error, health, limits, maps, metrics, plan, types};
use utoipa::openapi::path::Operation;
use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder};
use utoipa::{Modify, OpenApi};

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
    modifiers(&HeadLimits),
    tags(
        (name = "maps", description = "Upload and manage occupancy grid maps"),
        (name = "plan", description = "Path planning"),
        (name = "operations", description = "Health, readiness and metrics"),
    )
)]
struct ApiDoc;

/// Adds to every operation the 414 and 431 answers of the head [`limits`], which the middleware
/// gives on every route.
struct HeadLimits;

impl Modify for HeadLimits {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let answers = [
            (
                "414",
                format!(
                    "`uri_too_long`: the request target exceeds {} bytes. Past hyper's own limit \
                     (65 534 bytes) the answer is hyper's bare 414, without a body",
                    limits::MAX_URI_BYTES
                ),
            ),
            (
                "431",
                format!(
                    "`headers_too_large`: the headers exceed {} bytes. Past hyper's own limits \
                     (100 headers, or a head over about 400 KiB) the answer is hyper's bare 431, \
                     without a body",
                    limits::MAX_HEADER_BYTES
                ),
            ),
        ];
        for item in openapi.paths.paths.values_mut() {
            let operations: [&mut Option<Operation>; 8] = [
                &mut item.get,
                &mut item.put,
                &mut item.post,
                &mut item.delete,
                &mut item.options,
                &mut item.head,
                &mut item.patch,
                &mut item.trace,
            ];
            for operation in operations.into_iter().flatten() {
                for (status, description) in &answers {
                    let body = ContentBuilder::new()
                        .schema(Some(Ref::from_schema_name("ErrorBody")))
                        .build();
                    let response = ResponseBuilder::new()
                        .description(description.clone())
                        .content("application/json", body)
                        .build();
                    operation
                        .responses
                        .responses
                        .insert(status.to_string(), response.into());
                }
            }
        }
    }
}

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
