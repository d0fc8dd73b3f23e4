//! The rules of the other bodies and of the query parameters, as [`super::plan_rules`] gives
//! them for `POST /plan`: list sizes, closed sets, ranges, and the options of a compare variant
//! typed as `/plan`'s (the server refuses the whole comparison for a bad one).

use super::plan_rules::{cell_points, one_map, option_rules_ref};
use serde_json::{json, Value};
use utoipa::openapi::schema::{AdditionalProperties, Schema};
use utoipa::openapi::{OpenApi, RefOr};
use utoipa::Modify;

/// Fields utoipa lists as required that the server takes as optional.
const OPTIONAL: [(&str, &str); 2] = [
    ("BatchPlanRequest", "defaults"),
    ("CompareVariant", "options"),
];

/// Adds the rules.
pub struct OtherBodies;

impl Modify for OtherBodies {
    fn modify(&self, openapi: &mut OpenApi) {
        parameters(openapi);
        let Some(components) = openapi.components.as_mut() else {
            return;
        };
        let plan_options = plan_options(&components.schemas);
        for name in ["BundleParts", "MapMetaData"] {
            // The server refuses other parts and keys; say so.
            if let Some(RefOr::T(Schema::Object(object))) = components.schemas.get_mut(name) {
                object.additional_properties =
                    Some(Box::new(AdditionalProperties::FreeForm(false)));
            }
        }

        let mut patch = |name: &str, patches: Value, rules: Value| {
            let Some(RefOr::T(Schema::Object(object))) = components.schemas.get_mut(name) else {
                return;
            };
            // `value_type = Object` on an `Option` makes utoipa list the field as required.
            object
                .required
                .retain(|field| !OPTIONAL.contains(&(name, field.as_str())));
            for (field, patch) in patches.as_object().into_iter().flatten() {
                if let Some(property) = object.properties.get_mut(field) {
                    *property = merged(property, patch);
                }
            }
            if rules.as_array().is_some_and(|r| !r.is_empty()) {
                object
                    .extensions
                    .get_or_insert_with(Default::default)
                    .insert("allOf".into(), rules);
            }
        };
        patch(
            "BatchPlanRequest",
            json!({
                "defaults": {"type": ["object", "null"]},
                "items": {"minItems": 1, "maxItems": crate::config::DEFAULT_MAX_BATCH}
            }),
            json!([one_map()]),
        );
        // Fields the server reads past, whatever they hold.
        patch(
            "MapMetaData",
            json!({"map_load_time": {"oneOf": [{}]}}),
            json!([]),
        );
        patch(
            "OccupancyGridJson",
            json!({"header": {"oneOf": [{}]}}),
            json!([]),
        );
        patch(
            "SpeedMaskJson",
            json!({"type": {"enum": ["percent", "absolute"]}}),
            json!([]),
        );
        patch(
            "BatchItem",
            json!({"id": {"oneOf": [{"type": "integer"}, {"type": "string", "maxLength": 100}]}}),
            json!([]),
        );
        patch(
            "ComparePlansRequest",
            json!({"variants": {"minItems": 2, "maxItems": 16}}),
            json!([one_map(), cell_points(&["start", "goal"], &[])]),
        );
        patch(
            "CompareVariant",
            json!({
                "name": {"minLength": 1, "maxLength": 100},
                "options": {"oneOf": [plan_options, {"type": "null"}]}
            }),
            json!([]),
        );
        patch(
            "CreateTableRequest",
            json!({"sources": {"minItems": 1}, "destinations": {"minItems": 1}}),
            json!([cell_points(&[], &["sources", "destinations"])]),
        );
        patch(
            "TableOptions",
            json!({
                "method": {"enum": ["auto", "dijkstra", "jps", null]},
                "neighborhood": {"enum": [4, 8, "4", "8", null]},
                "robot_radius": {"minimum": 0},
                "inflate": {"maximum": 64},
                "lethal_cost": {"minimum": 1, "maximum": 254},
                "cost_travel_multiplier": {"minimum": 0, "maximum": 1000},
                "timeout_ms": {"minimum": 0}
            }),
            json!([{
                "description": "`jps` needs 8 neighbours and uniform costs.",
                "anyOf": [
                    {"properties": {"method": {"enum": ["auto", "dijkstra", null]}}},
                    {"properties": {
                        "neighborhood": {"enum": [8, "8", null]},
                        "inflation": {"type": "null"},
                        "use_map_costs": {"enum": [false, null]},
                        "keepout_mask": {"type": "null"}
                    }}
                ]
            }]),
        );
    }
}

/// `/plan`'s options as a compare variant takes them: the request's fields but the shared
/// ones, none other, and the rules between options.
fn plan_options(schemas: &std::collections::BTreeMap<String, RefOr<Schema>>) -> Value {
    let Some(plan) = schemas
        .get("CreatePlanRequest")
        .and_then(|s| serde_json::to_value(s).ok())
    else {
        return json!({"type": "object"});
    };
    let mut properties = plan["properties"].as_object().cloned().unwrap_or_default();
    for shared in ["map_id", "map", "start", "goal"] {
        properties.remove(shared);
    }
    json!({
        "type": "object",
        "properties": properties,
        "additionalProperties": false,
        "allOf": [option_rules_ref()]
    })
}

/// `property` with the keys of `patch` set (an `enum` of a nullable field keeps `null`).
fn merged(property: &RefOr<Schema>, patch: &Value) -> RefOr<Schema> {
    let Ok(mut value) = serde_json::to_value(property) else {
        return property.clone();
    };
    if let (Value::Object(map), Value::Object(patch)) = (&mut value, patch) {
        for (key, v) in patch {
            map.insert(key.clone(), v.clone());
        }
        // An untagged `oneOf` replaces the field's own type.
        if patch.contains_key("oneOf") || patch.contains_key("enum") {
            map.remove("type");
            map.remove("format");
            map.remove("items");
        }
    }
    // utoipa reads a `oneOf` object as a plain object (its `Schema` is untagged): the patched
    // field goes in through a one-key extension of an empty object.
    match &value {
        Value::Object(map) if map.contains_key("oneOf") || map.contains_key("enum") => {
            let mut object = utoipa::openapi::schema::Object::new();
            object.schema_type = utoipa::openapi::schema::SchemaType::AnyValue;
            let mut extensions = utoipa::openapi::extensions::Extensions::default();
            extensions.insert("allOf".into(), json!([value]));
            object.extensions = Some(extensions);
            RefOr::T(Schema::Object(object))
        }
        _ => serde_json::from_value(value).unwrap_or_else(|_| property.clone()),
    }
}

/// Closed sets and ranges of the query parameters.
fn parameters(openapi: &mut OpenApi) {
    let cell = json!({"type": "integer", "minimum": 0, "maximum": u32::MAX});
    let table: [(&str, &str, Value); 12] = [
        (
            "/plan",
            "format",
            json!({"type": "string", "enum": ["json", "svg"]}),
        ),
        (
            "/plan/compare",
            "format",
            json!({"type": "string", "enum": ["json", "svg"]}),
        ),
        (
            "/maps/{id}/image",
            "format",
            json!({"type": "string", "enum": ["pgm", "png"]}),
        ),
        (
            "/maps/{id}/image",
            "mode",
            json!({"type": "string", "enum": ["trinary", "raw"]}),
        ),
        (
            "/maps/{id}/yaml",
            "format",
            json!({"type": "string", "enum": ["pgm", "png"]}),
        ),
        (
            "/maps/{id}/yaml",
            "mode",
            json!({"type": "string", "enum": ["trinary", "raw"]}),
        ),
        ("/maps/{id}/nearest_free", "x", cell.clone()),
        ("/maps/{id}/nearest_free", "y", cell.clone()),
        (
            "/maps/{id}/nearest_free",
            "frame",
            json!({"type": "string", "enum": ["cell", "world"]}),
        ),
        (
            "/maps/{id}/nearest_free",
            "max_distance",
            json!({"type": "number", "minimum": 0}),
        ),
        (
            "/maps/{id}/nearest_free",
            "robot_radius",
            json!({"type": "number", "minimum": 0}),
        ),
        (
            "/maps/{id}/nearest_free",
            "inflate",
            json!({"type": "integer", "minimum": 0, "maximum": 64}),
        ),
    ];
    tie_from_parameters(openapi, cell.clone());
    map_yaml_answer(openapi);
    for (path, name, schema) in table {
        let Some(item) = openapi.paths.paths.get_mut(path) else {
            continue;
        };
        let Some(operation) = item.get.as_mut().or(item.post.as_mut()) else {
            continue;
        };
        for parameter in operation.parameters.iter_mut().flatten() {
            if parameter.name == name {
                if let Ok(schema) = serde_json::from_value(schema.clone()) {
                    parameter.schema = Some(schema);
                }
            }
        }
    }
}

/// `from_x` and `from_y` of `nearest_free` come together (400 otherwise): declared as one
/// exploded object parameter `from`, which a client sends as `from_x=…&from_y=…` (OpenAPI has
/// no other way to tie two query parameters).
fn tie_from_parameters(openapi: &mut OpenApi, cell: Value) {
    let Some(operation) = openapi
        .paths
        .paths
        .get_mut("/maps/{id}/nearest_free")
        .and_then(|item| item.get.as_mut())
    else {
        return;
    };
    let Some(parameters) = operation.parameters.as_mut() else {
        return;
    };
    let Some(at) = parameters.iter().position(|p| p.name == "from_x") else {
        return;
    };
    parameters.retain(|p| p.name != "from_x" && p.name != "from_y");
    let from = json!({
        "name": "from",
        "in": "query",
        "description": "`from_x` and `from_y`, given together: only cells reachable from this \
            point (8 neighbours, no corner cutting) count. It must be a free cell on the map.",
        "required": false,
        "style": "form",
        "explode": true,
        "schema": {
            "type": "object",
            "properties": {"from_x": cell, "from_y": cell},
            "required": ["from_x", "from_y"],
            "additionalProperties": false
        }
    });
    if let Ok(from) = serde_json::from_value(from) {
        parameters.insert(at, from);
    }
}

/// The map YAML `GET /maps/{id}/yaml` answers, as the object a YAML reader makes of it.
fn map_yaml_answer(openapi: &mut OpenApi) {
    let Some(RefOr::T(answer)) = openapi
        .paths
        .paths
        .get_mut("/maps/{id}/yaml")
        .and_then(|item| item.get.as_mut())
        .and_then(|operation| operation.responses.responses.get_mut("200"))
    else {
        return;
    };
    let Some(content) = answer.content.get_mut("application/yaml") else {
        return;
    };
    let number = json!({"type": "number"});
    let yaml = json!({
        "type": "object",
        "description": "Nav2's map YAML, as map_saver writes it",
        "properties": {
            "image": {"type": "string"},
            "mode": {"type": "string", "enum": ["trinary", "raw"]},
            "resolution": number,
            "origin": {"type": "array", "items": number, "minItems": 3, "maxItems": 3},
            "negate": {"type": "integer", "enum": [0, 1]},
            "occupied_thresh": number,
            "free_thresh": number
        },
        "required": ["image", "mode", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"]
    });
    if let Ok(yaml) = serde_json::from_value(yaml) {
        content.schema = Some(yaml);
        // The example as the schema sees it: the YAML read.
        content.example = Some(json!({
            "image": "5d2a7b0c9e4f1a36.pgm", "mode": "trinary", "resolution": 0.1,
            "origin": [2.0, 3.0, 1.0], "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196
        }));
    }
}
