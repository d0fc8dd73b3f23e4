//! What the handlers' annotations cannot say: the `servers` entry, `/openapi.json` itself, the
//! response headers every route may send (`x-request-id`; `Retry-After` on 429 and 503;
//! `WWW-Authenticate` on 401), and links from an uploaded map to the operations that take its
//! id, so that clients and conformance tools can follow them.

use super::operations;
use utoipa::openapi::extensions::Extensions;
use utoipa::openapi::header::HeaderBuilder;
use utoipa::openapi::link::LinkBuilder;
use utoipa::openapi::path::{HttpMethod, OperationBuilder, PathItem};
use utoipa::openapi::response::ResponseBuilder;
use utoipa::openapi::schema::{ObjectBuilder, Type};
use utoipa::openapi::server::ServerBuilder;
use utoipa::openapi::{ContentBuilder, OpenApi, RefOr};
use utoipa::Modify;

/// Adds the server, the `/openapi.json` path, the headers and the links.
pub struct DocumentExtras;

impl Modify for DocumentExtras {
    fn modify(&self, openapi: &mut OpenApi) {
        openapi.servers = Some(vec![ServerBuilder::new()
            .url("http://localhost:8080")
            .description(Some(
                "A server started with the default `--addr` (0.0.0.0:8080) on this machine",
            ))
            .build()]);
        add_document_path(openapi);
        add_headers(openapi);
        add_map_links(openapi);
    }
}

/// `GET /openapi.json`, which serves this document.
fn add_document_path(openapi: &mut OpenApi) {
    let document = ContentBuilder::new()
        .schema(Some(ObjectBuilder::new().schema_type(Type::Object)))
        .build();
    let operation = OperationBuilder::new()
        .tag("operations")
        .operation_id(Some("openapi_document"))
        .summary(Some("This OpenAPI 3.1 document"))
        .response(
            "200",
            ResponseBuilder::new()
                .description("The document, as committed in `openapi/openapi.json`")
                .content("application/json", document),
        )
        .build();
    openapi.paths.paths.insert(
        "/openapi.json".into(),
        PathItem::new(HttpMethod::Get, operation),
    );
}

/// Declares `x-request-id` on every answer and `Retry-After` / `WWW-Authenticate` where they
/// are sent. None is `required`: hyper's bare 414 and 431 carry none.
fn add_headers(openapi: &mut OpenApi) {
    let string = || ObjectBuilder::new().schema_type(Type::String);
    let request_id = HeaderBuilder::new()
        .schema(string())
        .description(Some(
            "The request's id: the client's own `x-request-id` when it sent one, else one the \
             server made; the logs carry the same id",
        ))
        .build();
    let retry_after = HeaderBuilder::new()
        .schema(
            ObjectBuilder::new()
                .schema_type(Type::Integer)
                .minimum(Some(0)),
        )
        .description(Some("Seconds to wait before retrying"))
        .build();
    let authenticate = HeaderBuilder::new()
        .schema(string())
        .description(Some(
            "`Bearer`: send an API key as `Authorization: Bearer KEY`",
        ))
        .build();
    for item in openapi.paths.paths.values_mut() {
        for operation in operations(item) {
            for (status, response) in operation.responses.responses.iter_mut() {
                let RefOr::T(response) = response else {
                    continue;
                };
                response
                    .headers
                    .insert("x-request-id".into(), request_id.clone());
                if status == "429" || status == "503" {
                    response
                        .headers
                        .insert("Retry-After".into(), retry_after.clone());
                }
                if status == "401" {
                    response
                        .headers
                        .insert("WWW-Authenticate".into(), authenticate.clone());
                }
            }
        }
    }
}

/// From an upload's answer (201 or 200) to the operations that take the map's id in their path.
/// (`POST /plan` takes it in the body; conformance tools infer that link from `map_id`.)
fn add_map_links(openapi: &mut OpenApi) {
    let link = |operation: &str, description: &str| {
        let mut link = LinkBuilder::new()
            .parameter("id", "$response.body#/id")
            .description(description)
            .build();
        // utoipa 5 writes `operation_id` (snake case) for the field: the key goes in as the
        // link's one extension instead, so that it is spelled as OpenAPI spells it.
        link.extensions = Some(Extensions::from_iter([("operationId", operation)]));
        link
    };
    let links = [
        ("GetMap", link("get_map", "The map's metadata")),
        ("DeleteMap", link("delete_map", "Remove the map")),
    ];
    let Some(upload) = openapi
        .paths
        .paths
        .get_mut("/maps")
        .and_then(|item| item.post.as_mut())
    else {
        return;
    };
    for status in ["200", "201"] {
        if let Some(RefOr::T(response)) = upload.responses.responses.get_mut(status) {
            for (name, link) in &links {
                response.links.insert((*name).into(), link.clone().into());
            }
        }
    }
}
