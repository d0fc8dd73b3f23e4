//! Closed sets as enums: every option that takes one of a few names gets them as a JSON Schema
//! `enum`, taken from the tables the server parses with ([`Named`], [`MapFormat::ALL`]), so the
//! document cannot offer a name the server refuses nor miss one it takes.
//!
//! utoipa writes these fields as plain strings (the wire type is `Option<String>`, parsed later
//! for a clear message); this modifier adds the names after the fact, keeping each field's
//! description and example.

use crate::maps::MapFormat;
use crate::search::{
    AdaptiveFormula, Algorithm, CornerRule, Heuristic, Meeting, Named, Neighborhood, OpenListKind,
    Preset, Smoothing, TurnPenalty,
};
use serde_json::{json, Value};
use utoipa::openapi::schema::{OneOf, Schema};
use utoipa::openapi::{OpenApi, RefOr};
use utoipa::Modify;

/// The names of a [`Named`] option.
fn names<T: Named>() -> Vec<Value> {
    T::NAMES.iter().map(|(_, name)| json!(name)).collect()
}

/// What each closed-set field of a request (or answer) holds, by field name: plain names, or a
/// `oneOf` for the fields that also take a number or a flag.
fn field_schema(field: &str) -> Option<Value> {
    let strings = |names: Vec<Value>| json!({"type": "string", "enum": names});
    let schema = match field {
        "algorithm" => strings(names::<Algorithm>()),
        "preset" => strings(names::<Preset>()),
        "heuristic" => strings(names::<Heuristic>()),
        "corner_rule" => strings(names::<CornerRule>()),
        "open_list" => strings(names::<OpenListKind>()),
        "meeting" => strings(names::<Meeting>()),
        "smoothing" => strings(names::<Smoothing>()),
        "adaptive_formula" => strings(names::<AdaptiveFormula>()),
        "frame" => strings(vec![json!("cell"), json!("world")]),
        "on_unreachable" => strings(vec![json!("fail"), json!("closest")]),
        "format" => strings(MapFormat::ALL.iter().map(|f| json!(f.name())).collect()),
        "turn_penalty" => json!({"oneOf": [
            {"type": "boolean", "description": "`true` is `bearing`, `false` is `none`"},
            strings(names::<Option<TurnPenalty>>()),
        ]}),
        // The numbers, and their names as strings: the server reads `8` and `"8"` alike.
        "neighborhood" => {
            let numbers: Vec<Value> = Neighborhood::NAMES
                .iter()
                .filter_map(|(_, name)| name.parse::<u64>().ok())
                .map(|n| json!(n))
                .collect();
            json!({"oneOf": [
                {"type": "integer", "enum": numbers},
                strings(names::<Neighborhood>()),
            ]})
        }
        "heuristic_weight" => json!({"oneOf": [
            {"type": "number", "minimum": 0,
             "description": "A fixed weight: 1 is plain A*, above 1 greedier (weighted A*), \
                 below 1 closer to Dijkstra"},
            {"type": "string", "enum": ["adaptive"],
             "description": "The paper's adaptive weight (Eq. 9-12)"},
        ]}),
        _ => return None,
    };
    Some(schema)
}

/// The component schemas whose fields get their closed sets: the requests that take options,
/// and the answers that echo them.
const SCHEMAS: [&str; 7] = [
    "CreatePlanRequest",
    "ComparePlansRequest",
    "CompareVariant",
    "CreateTableRequest",
    "TableOptions",
    "PlanResponse",
    "MapInfo",
];

/// Adds the enums of [`field_schema`] to the fields of [`SCHEMAS`].
pub struct ClosedSets;

impl Modify for ClosedSets {
    fn modify(&self, openapi: &mut OpenApi) {
        let Some(components) = openapi.components.as_mut() else {
            return;
        };
        for name in SCHEMAS {
            let Some(RefOr::T(Schema::Object(object))) = components.schemas.get_mut(name) else {
                continue;
            };
            for (field, property) in object.properties.iter_mut() {
                // A field that refers to a schema (`MapInfo.frame`) is not a name.
                if matches!(property, RefOr::Ref(_)) || refers(property) {
                    continue;
                }
                if let Some(schema) = field_schema(field) {
                    *property = with_closed_set(property, schema);
                }
            }
        }
    }
}

/// Whether `property` is (or may be) a reference to another schema.
fn refers(property: &RefOr<Schema>) -> bool {
    serde_json::to_string(property).is_ok_and(|json| json.contains("\"$ref\""))
}

/// `property` with its type replaced by `closed` (the field's description, example and
/// nullability kept).
fn with_closed_set(property: &RefOr<Schema>, closed: Value) -> RefOr<Schema> {
    let Ok(old) = serde_json::to_value(property) else {
        return property.clone();
    };
    let nullable = old.to_string().contains(r#""null""#);
    // utoipa puts an `Option<T>` field's description beside its `oneOf`, or in a branch.
    let kept = |key: &str| {
        old.get(key)
            .or_else(|| {
                old.get("oneOf")?
                    .as_array()?
                    .iter()
                    .find_map(|branch| branch.get(key))
            })
            .cloned()
    };
    let mut branches: Vec<Value> = match closed.get("oneOf") {
        Some(Value::Array(branches)) => branches.clone(),
        _ => vec![closed],
    };
    if nullable {
        branches.push(json!({"type": "null"}));
    }
    let parsed: Result<Vec<RefOr<Schema>>, _> =
        branches.into_iter().map(serde_json::from_value).collect();
    let Ok(mut parsed) = parsed else {
        return property.clone();
    };
    if parsed.len() == 1 {
        let mut only = parsed.remove(0);
        if let RefOr::T(Schema::Object(object)) = &mut only {
            object.description = kept("description").and_then(|d| d.as_str().map(String::from));
            object.example = kept("example");
            object.examples = kept("examples")
                .and_then(|e| e.as_array().cloned())
                .unwrap_or_default();
        }
        return only;
    }
    let mut one_of = OneOf::new();
    one_of.items = parsed;
    one_of.description = kept("description").and_then(|d| d.as_str().map(String::from));
    one_of.example = kept("example");
    one_of.examples = kept("examples")
        .and_then(|e| e.as_array().cloned())
        .unwrap_or_default();
    RefOr::T(Schema::OneOf(one_of))
}
