//! The rules of `POST /plan`'s body that one field's schema cannot state: which fields combine
//! (`preset` only with `improved_astar`, `meeting` only bidirectionally, `jps` and
//! `theta_star` only with their fixed settings, ...), exactly one of `map_id` and `map`, and
//! cells, not metres, in the cell frame. They are the checks of
//! [`QueryOptions::query`](crate::search::QueryOptions::query), [`Query::validate`](
//! crate::search::Query::validate) and the handler, written as JSON Schema, so that a request
//! the document allows is one the server does not refuse with 400 (a generator that follows the
//! document makes valid plans) and the other way round.
//!
//! utoipa has no keyword for them; the rules go in as one `allOf` beside the derived
//! `properties` (JSON Schema 2020-12, which OpenAPI 3.1 uses).

use serde_json::{json, Value};
use utoipa::openapi::extensions::Extensions;
use utoipa::openapi::schema::{AdditionalProperties, Object, Schema, SchemaType, Type};
use utoipa::openapi::{OpenApi, RefOr};
use utoipa::Modify;

/// `{"properties": {field: schema}, "required": [field]}`: the field is given as `schema`.
fn given(field: &str, schema: Value) -> Value {
    json!({"properties": {field: schema}, "required": [field]})
}

/// The field is absent or null (the server reads both as not given).
fn unset(fields: &[&str]) -> Value {
    let properties: serde_json::Map<String, Value> = fields
        .iter()
        .map(|field| (field.to_string(), json!({"type": "null"})))
        .collect();
    json!({ "properties": properties })
}

/// The rules of a plan request, in the order the server checks them. Each "A needs B" is
/// written `anyOf: [not A, B]` with "not A" spelled out (absent or null, the other names):
/// generators handle that better than `if`/`then` or `not`.
fn plan_rules() -> Value {
    json!([
        one_map(),
        cell_points(&["start", "goal"], &["via"]),
        option_rules_ref(),
        {"$ref": format!("#/components/schemas/{MOTION_RULE}")}
    ])
}

/// The name of the component that holds [`motion_rule`].
const MOTION_RULE: &str = "PlanMotionRule";

/// `speed_mask` needs `motion`.
fn motion_rule() -> Value {
    json!({
        "description": "`speed_mask` needs `motion`.",
        "anyOf": [unset(&["speed_mask"]), given("motion", json!({"type": "object"}))]
    })
}

/// The name of the component that holds [`option_rules`].
const OPTION_RULES: &str = "PlanOptionRules";

/// A reference to [`option_rules`]: a generator expands each rule's alternatives times every
/// other rule's, and a reference keeps the product small.
pub fn option_rules_ref() -> Value {
    json!({"$ref": format!("#/components/schemas/{OPTION_RULES}")})
}

/// Exactly one of `map_id` and `map`.
pub fn one_map() -> Value {
    // `anyOf` of two exclusive branches, not `oneOf`: the same values, and generators need no
    // complement of each branch.
    json!({
        "description": "Exactly one of `map_id` and `map`.",
        "anyOf": [
            {"allOf": [given("map_id", json!({"type": "string"})), unset(&["map"])]},
            {"allOf": [given("map", json!({"type": "object"})), unset(&["map_id"])]}
        ]
    })
}

/// In the cell frame (no `frame`, or `cell`) the `points` and the items of the `lists` are
/// whole cells from 0 ([`Point`](crate::http::types::Point)); in the world frame any metres.
pub fn cell_points(points: &[&str], lists: &[&str]) -> Value {
    let point = json!({"$ref": "#/components/schemas/Point"});
    let mut properties = serde_json::Map::new();
    for field in points {
        properties.insert(field.to_string(), point.clone());
    }
    for field in lists {
        properties.insert(field.to_string(), json!({"items": point}));
    }
    json!({
        "description": "In the cell frame (the default) points are whole cells from 0.",
        "anyOf": [given("frame", json!({"const": "world"})), {"properties": properties}]
    })
}

/// The rules between the search options (also those of a compare variant), as one choice by
/// algorithm: a generator multiplies the branches of separate rules out, and this keeps them
/// few.
fn option_rules() -> Value {
    let fixed_settings = json!({"properties": {
        "neighborhood": {"enum": [8, "8", null]},
        "corner_rule": {"enum": ["no_cut", null]},
        "heuristic": {"type": "null"},
        "heuristic_weight": {"type": "null"},
        "turn_penalty": {"enum": [false, "none", null]},
        "bidirectional": {"enum": [false, null]},
        "open_list": {"enum": ["heap", null]}
    }});
    let no_cost_layer = json!({"properties": {
        "inflation": {"type": "null"},
        "use_map_costs": {"enum": [false, null]},
        "keepout_mask": {"type": "null"}
    }});
    let algorithm = |names: Value| json!({"properties": {"algorithm": {"enum": names}}});
    // `adaptive_formula` needs the adaptive weight; `meeting` a bidirectional search.
    // With `preset`'s defaults (`required` false) the field may also be left out.
    let needs = |option: &str, field: &str, value: Value, required: bool| {
        let mut has = json!({"properties": {field: value}});
        if required {
            has["required"] = json!([field]);
        }
        json!({"anyOf": [unset(&[option]), has]})
    };
    let formula_needs =
        |weight: Value, required| needs("adaptive_formula", "heuristic_weight", weight, required);
    let meeting_needs =
        |bidirectional: Value, required| needs("meeting", "bidirectional", bidirectional, required);
    json!({
        "description": "Options that combine, by algorithm. `astar` and `dijkstra`: no \
            `preset`; `adaptive_formula` only with `heuristic_weight: \"adaptive\"`, `meeting` \
            only with `bidirectional: true`. `improved_astar` with the `paper` preset (the \
            default): the same, but the preset's adaptive weight and bidirectional search count \
            when not overridden. `jps` (also `improved_astar` with `balanced`) and \
            `theta_star`: the plain settings only (8 neighbours, `no_cut`, their own heuristic, \
            no weight, no turn penalty, one direction, the heap); `jps` needs uniform costs. \
            `w_euc_cost` and `w_traversal_cost` are for `theta_star` only.",
        "anyOf": [
            {"allOf": [
                algorithm(json!(["astar", "dijkstra", null])),
                unset(&["preset", "w_euc_cost", "w_traversal_cost"]),
                formula_needs(json!({"const": "adaptive"}), true),
                meeting_needs(json!({"const": true}), true)
            ]},
            {"allOf": [
                given("algorithm", json!({"const": "improved_astar"})),
                {"properties": {"preset": {"enum": ["paper", null]}}},
                unset(&["w_euc_cost", "w_traversal_cost"]),
                formula_needs(json!({"enum": ["adaptive", null]}), false),
                meeting_needs(json!({"enum": [true, null]}), false)
            ]},
            {"allOf": [
                given("algorithm", json!({"const": "improved_astar"})),
                given("preset", json!({"const": "balanced"})),
                fixed_settings,
                unset(&["w_euc_cost", "w_traversal_cost", "adaptive_formula", "meeting"])
            ]},
            {"allOf": [
                given("algorithm", json!({"const": "jps"})),
                fixed_settings,
                no_cost_layer,
                unset(&["preset", "w_euc_cost", "w_traversal_cost", "adaptive_formula", "meeting"])
            ]},
            {"allOf": [
                given("algorithm", json!({"const": "theta_star"})),
                fixed_settings,
                unset(&["preset", "adaptive_formula", "meeting"])
            ]}
        ]
    })
}

/// A rule as a component: an object whose one extension is `allOf: [rule]`. utoipa's `Schema`
/// has no `anyOf` beside other keys; and client generators read such a component as a model
/// without fields of its own (they take the properties of inline `allOf` members and leave
/// their `anyOf` to the server), where a top-level `anyOf` would make them build a union.
fn rule_schema(rule: Value) -> Object {
    let mut schema = Object::new();
    schema.schema_type = SchemaType::Type(Type::Object);
    schema.description = rule["description"].as_str().map(String::from);
    let mut extensions = Extensions::default();
    extensions.insert("allOf".into(), json!([rule]));
    schema.extensions = Some(extensions);
    schema
}

/// Adds [`plan_rules`] to `CreatePlanRequest`.
pub struct PlanRules;

impl Modify for PlanRules {
    fn modify(&self, openapi: &mut OpenApi) {
        let Some(components) = openapi.components.as_mut() else {
            return;
        };
        for (name, rule) in [(OPTION_RULES, option_rules()), (MOTION_RULE, motion_rule())] {
            components
                .schemas
                .insert(name.into(), RefOr::T(Schema::Object(rule_schema(rule))));
        }
        // Its `Deserialize` is written by hand (objects only), so utoipa cannot see its
        // `deny_unknown_fields`.
        if let Some(RefOr::T(Schema::Object(object))) = components.schemas.get_mut("RequestPoint") {
            object.additional_properties = Some(Box::new(AdditionalProperties::FreeForm(false)));
        }
        if let Some(RefOr::T(Schema::Object(object))) =
            components.schemas.get_mut("CreatePlanRequest")
        {
            // One key only: `Extensions` is a hash map, and one key keeps the output stable.
            object
                .extensions
                .get_or_insert_with(Default::default)
                .insert("allOf".into(), plan_rules());
        }
    }
}
