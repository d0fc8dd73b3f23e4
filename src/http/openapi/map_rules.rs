//! The rules of a `POST /maps` body that the derived schemas miss: a JSON grid has exactly one
//! of `rows` and `cells`, its cells are 0 or 1 and its rows the map characters; a `.map` text
//! starts with its header. What the schema does not say — rows of one length, as many as the
//! header's `height`; `resolution` and `origin` together — is the server's 422 `invalid_map`.

use serde_json::json;
use utoipa::openapi::schema::{ObjectBuilder, Schema, Type};
use utoipa::openapi::{OpenApi, RefOr};
use utoipa::Modify;

/// The characters of a row (`grid::parse`'s classes): free `.` `G` `S`, blocked `@` `O` `T` `W`
/// `#`.
const ROW_PATTERN: &str = "^[.GS@OTW#]+$";

/// A Moving AI `.map` text: header lines (`type`, `height`, `width`, and the optional
/// `resolution` and `origin`, in any order) and the `map` line.
const MOVINGAI_PATTERN: &str =
    "^([ \\t]*(type|height|width|resolution|origin)[ \\t][^\\n]*\\n)+[ \\t]*map[ \\t\\r]*(\\n|$)";

/// Adds the rules to `MapJson` and the `text/plain` body of `POST /maps`.
pub struct MapRules;

impl Modify for MapRules {
    fn modify(&self, openapi: &mut OpenApi) {
        if let Some(components) = openapi.components.as_mut() {
            if let Some(RefOr::T(Schema::Object(grid))) = components.schemas.get_mut("MapJson") {
                grid_rules(grid);
            }
        }
        let text = openapi
            .paths
            .paths
            .get_mut("/maps")
            .and_then(|item| item.post.as_mut())
            .and_then(|operation| operation.request_body.as_mut())
            .and_then(|body| body.content.get_mut("text/plain"));
        if let Some(text) = text {
            text.schema = Some(
                ObjectBuilder::new()
                    .schema_type(Type::String)
                    .pattern(Some(MOVINGAI_PATTERN))
                    .description(Some(
                        "A Moving AI `.map` file: `type octile`, `height H`, `width W` (and \
                         optionally `resolution R`, `origin X Y YAW`), then `map` and H rows \
                         of W characters",
                    ))
                    .into(),
            );
        }
    }
}

/// `rows` xor `cells`, and their contents.
fn grid_rules(grid: &mut utoipa::openapi::schema::Object) {
    let set = |field: &str| json!({"properties": {field: {"type": ["array", "number"]}}, "required": [field]});
    let unset = |field: &str| json!({"properties": {field: {"type": "null"}}});
    // Not stated: `resolution` and `origin` together (422 `invalid_map` otherwise). Each
    // alternative a rule adds multiplies a generator's work on every body that embeds a map.
    let rules = json!([
        {"description": "Exactly one of `rows` and `cells`.",
         "anyOf": [{"allOf": [set("rows"), unset("cells")]}, {"allOf": [set("cells"), unset("rows")]}]},
        {"properties": {
            "rows": {"items": {"pattern": ROW_PATTERN}, "minItems": 1},
            "cells": {"items": {"items": {"enum": [0, 1]}, "minItems": 1}, "minItems": 1},
            "resolution": {"exclusiveMinimum": 0},
            "origin": {"minItems": 3, "maxItems": 3}
        }}
    ]);
    grid.extensions
        .get_or_insert_with(Default::default)
        .insert("allOf".into(), rules);
}
