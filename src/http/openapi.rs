//! The OpenAPI 3.1 document, generated from the handlers and wire types.
//!
//! `openapi/openapi.json` is the committed copy; `tests/openapi.rs` fails when it drifts.
//! Regenerate it with `cargo run --release -- openapi > openapi/openapi.json`.

use super::{
    batch, compare, error, health, limits, map_export, map_forms, maps, metrics, motion_request,
    plan, types, world,
};
use super::{nearest_free, table};
use utoipa::openapi::path::Operation;
use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder};
use utoipa::{Modify, OpenApi};

mod closed_sets;
mod document_extras;
mod map_rules;
mod other_bodies;
mod plan_rules;
use closed_sets::ClosedSets;
use document_extras::DocumentExtras;
use map_rules::MapRules;
use other_bodies::OtherBodies;
use plan_rules::PlanRules;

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
        map_export::get_map_image, map_export::get_map_yaml,
        plan::create_plan,
        batch::create_batch,
        compare::compare_plans,
        table::create_table, nearest_free::nearest_free_cell,
        health::healthz, health::readyz, metrics::metrics,
    ),
    components(schemas(
        types::MapJson, map_forms::MapUploadJson, map_forms::BundleJson, map_forms::BundleParts,
        map_forms::OccupancyGridJson, maps::MapInfo, maps::FrameInfo, maps::MapList,
        plan::CreatePlanRequest, types::Point, plan::PlanResponse, plan::PlanStats,
        types::FailedSearchStats, plan::CurvePoint, error::ErrorBody, health::Health,
        world::RequestPoint, world::Pose, world::WorldPoint, world::SnapJson, plan::LegJson,
        motion_request::MotionJson, motion_request::SpeedMaskJson, motion_request::ItineraryPoint,
        batch::BatchPlanRequest, batch::BatchPlanResponse, batch::BatchItem, batch::BatchStats,
        compare::ComparePlansRequest, compare::CompareVariant, compare::ComparePlansResponse,
        compare::ComparedVariant, compare::CompareDelta, compare::ChangeJson,
        table::CreateTableRequest, table::TableOptions, table::TableResponse, table::TableStats,
        error::ErrorCodeSchema,
    )),
    modifiers(&HeadLimits, &AccessControl, &BodyTimeout, &ClosedSets, &PlanRules,
        &MapRules, &OtherBodies, &DocumentExtras),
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
            for operation in operations(item) {
                for (status, description) in &answers {
                    add_error_answer(operation, status, description);
                }
            }
        }
    }
}

/// Every operation of a path item.
fn operations(item: &mut utoipa::openapi::PathItem) -> impl Iterator<Item = &mut Operation> {
    [
        &mut item.get,
        &mut item.put,
        &mut item.post,
        &mut item.delete,
        &mut item.options,
        &mut item.head,
        &mut item.patch,
        &mut item.trace,
    ]
    .into_iter()
    .flatten()
}

/// Declares that `operation` may answer `status` with the standard error body.
fn add_error_answer(operation: &mut Operation, status: &str, description: &str) {
    let body = ContentBuilder::new()
        .schema(Some(Ref::from_schema_name("ErrorBody")))
        .build();
    let response = ResponseBuilder::new()
        .description(description)
        .content("application/json", body)
        .build();
    operation
        .responses
        .responses
        .insert(status.to_string(), response.into());
}

/// Adds the bearer security scheme of `--api-keys` and, on every operation but the probes, the
/// optional bearer requirement and the 401, 403 and 429 answers of the access checks.
struct AccessControl;

impl Modify for AccessControl {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{
            HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme,
        };
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(
                        "An API key of `--api-keys`, as `Authorization: Bearer KEY`; needed only \
                         when the server runs with keys",
                    ))
                    .build(),
            ),
        );
        let answers = [
            (
                "401",
                "`unauthorized`: with `--api-keys`, no `Authorization: Bearer KEY` header or an \
                 unknown key; the answer carries `WWW-Authenticate: Bearer`",
            ),
            (
                "403",
                "`forbidden`: with `--api-keys`, the key's role is too low (roles: read plans and \
                 reads, write also uploads and deletes, admin also reads `/metrics`)",
            ),
            (
                "429",
                "`rate_limited`: with `--rate-limit`, the client's budget is spent; `Retry-After` \
                 gives the seconds to wait",
            ),
        ];
        for (path, item) in openapi.paths.paths.iter_mut() {
            if path == "/healthz" || path == "/readyz" {
                continue;
            }
            for operation in operations(item) {
                // A key, or none when the server runs without `--api-keys` (the empty
                // requirement); `/metrics` may be public by `--public-metrics`.
                operation.security = Some(vec![
                    SecurityRequirement::new("bearer", Vec::<String>::new()),
                    SecurityRequirement::default(),
                ]);
                for (status, description) in answers {
                    add_error_answer(operation, status, description);
                }
            }
        }
    }
}

/// Adds the 408 answer of `--body-timeout-ms` to every operation that takes a body. (A head
/// that does not arrive in time is answered 408 too, but before any route is known.)
struct BodyTimeout;

impl Modify for BodyTimeout {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        for item in openapi.paths.paths.values_mut() {
            for operation in operations(item) {
                if operation.request_body.is_some() {
                    add_error_answer(
                        operation,
                        "408",
                        "`request_timeout`: the body did not arrive within `--body-timeout-ms` \
                         of the head; the connection is closed after the answer",
                    );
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
