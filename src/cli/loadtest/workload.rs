//! What the load generator asks for: a seeded map and a pool of start/goal pairs that are known
//! to have a path, turned into request bytes once, before any timing starts.
//!
//! Every pair is planned locally with the library first, with the same options the requests
//! carry, so that an error answer under load is the server's doing and never the workload's.

use crate::grid::{random_map, Cell, Grid};
use crate::search::{plan, Query, QueryOptions, Scratch, Stop, Weight};
use serde_json::{json, Map, Value};

/// Share of blocked cells in the generated maps: enough obstacles that paths bend, few enough
/// that a random pair 20 cells apart is usually connected.
pub const DENSITY: f64 = 0.2;

/// The generated map: a square of `size` cells with [`DENSITY`] obstacles from `seed`.
pub fn map(size: u32, seed: u64) -> Grid {
    random_map(size, size, DENSITY, seed)
}

/// How the pairs are spread.
#[derive(Debug, Clone, Copy)]
pub enum Spread {
    /// Start anywhere, goal about this many cells away (straight-line distance within ±10%).
    Apart(f64),
    /// Start in the top-left corner block, goal in the bottom-right one: the longest plans the
    /// map offers, for overload.
    Corners,
}

/// Start/goal pairs known to have a path, and what their searches cost here.
pub struct Pairs {
    /// The pairs.
    pub pairs: Vec<(Cell, Cell)>,
    /// Mean search time of the pairs, planned once each in this process on one thread: what
    /// the search costs without a server around it, to compare with the server's figures.
    pub mean_search: std::time::Duration,
}

/// `count` start/goal pairs on free cells with a path between them under `template`'s options.
///
/// Fails when the map cannot provide them (too small, or too blocked for the distance).
pub fn pairs(
    grid: &Grid,
    template: &Query,
    spread: Spread,
    count: usize,
    seed: u64,
) -> Result<Pairs, String> {
    // xorshift64* (Vigna 2016): the pairs need only be spread and repeatable, not stable across
    // versions like the sample maps, so a three-line generator does.
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut below = |n: u32| {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) as u32 % n
    };
    let mut scratch = Scratch::default();
    let (w, h) = (grid.width(), grid.height());
    let mut out = Vec::with_capacity(count);
    let mut searched = std::time::Duration::ZERO;
    let mut tries = 0usize;
    while out.len() < count {
        tries += 1;
        if tries > count * 200 + 10_000 {
            return Err(format!(
                "found only {} of {count} connected pairs on the {w} x {h} map; use a larger map or a shorter distance",
                out.len()
            ));
        }
        let (start, goal) = match spread {
            Spread::Apart(distance) => {
                let start = Cell::new(below(w), below(h));
                let angle = f64::from(below(3600)) / 3600.0 * std::f64::consts::TAU;
                let reach = distance * (0.9 + 0.2 * f64::from(below(1000)) / 1000.0);
                let gx = f64::from(start.x) + reach * angle.cos();
                let gy = f64::from(start.y) + reach * angle.sin();
                if gx < 0.0 || gy < 0.0 || gx >= f64::from(w) || gy >= f64::from(h) {
                    continue;
                }
                (start, Cell::new(gx as u32, gy as u32))
            }
            Spread::Corners => {
                let (bw, bh) = ((w / 8).max(1), (h / 8).max(1));
                (
                    Cell::new(below(bw), below(bh)),
                    Cell::new(w - 1 - below(bw), h - 1 - below(bh)),
                )
            }
        };
        if !grid.is_free(start) || !grid.is_free(goal) || start == goal {
            continue;
        }
        let query = Query {
            start,
            goal,
            ..template.clone()
        };
        if let Ok(found) = plan(grid, &query, &mut scratch, &Stop::never()) {
            searched += found.stats.search_time;
            out.push((start, goal));
        }
    }
    Ok(Pairs {
        mean_search: searched / count as u32,
        pairs: out,
    })
}

/// The options of `POST /plan` that `options` gives, as the JSON object of a request body: each
/// value under its core name, the neighbourhood and a fixed weight as JSON numbers.
pub fn options_json(options: &QueryOptions) -> Value {
    let name = |name: Option<&'static str>| name.map(Value::from);
    let neighborhood = options.neighborhood.map(|n| match n.name().parse::<u32>() {
        Ok(moves) => json!(moves),
        Err(_) => json!(n.name()),
    });
    let weight = options.heuristic_weight.map(|w| match (w, w.name()) {
        (_, Some(name)) => json!(name),
        (Weight::Fixed(w), None) => json!(w),
        (_, None) => json!(1.0),
    });
    let fields = [
        ("algorithm", name(options.algorithm.map(|a| a.name()))),
        ("preset", name(options.preset.map(|p| p.name()))),
        ("neighborhood", neighborhood),
        ("heuristic", name(options.heuristic.map(|h| h.name()))),
        ("corner_rule", name(options.corner_rule.map(|c| c.name()))),
        ("heuristic_weight", weight),
        (
            "adaptive_formula",
            name(options.adaptive_formula.map(|f| f.name())),
        ),
        (
            "turn_penalty",
            name(options.turn_penalty.map(crate::search::Named::name)),
        ),
        ("bidirectional", options.bidirectional.map(Value::from)),
        ("meeting", name(options.meeting.map(|m| m.name()))),
        ("open_list", name(options.open_list.map(|o| o.name()))),
        ("smoothing", name(options.smoothing.map(|s| s.name()))),
    ];
    let object: Map<String, Value> = fields
        .into_iter()
        .filter_map(|(key, value)| Some((key.to_string(), value?)))
        .collect();
    Value::Object(object)
}

/// The `POST /plan` body for one pair: `options` (a JSON object) plus map id, start and goal.
pub fn plan_body(options: &Value, map_id: &str, (start, goal): (Cell, Cell)) -> Vec<u8> {
    let mut body = options.clone();
    if let Some(object) = body.as_object_mut() {
        object.insert("map_id".into(), map_id.into());
        object.insert("start".into(), json!({"x": start.x, "y": start.y}));
        object.insert("goal".into(), json!({"x": goal.x, "y": goal.y}));
    }
    body.to_string().into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_free_connected_and_about_the_asked_distance_apart() {
        let grid = map(100, 7);
        let template = Query::new(Cell::new(0, 0), Cell::new(0, 0));
        let found = pairs(&grid, &template, Spread::Apart(20.0), 50, 7).unwrap();
        assert!(found.mean_search > std::time::Duration::ZERO);
        let found = found.pairs;
        assert_eq!(found.len(), 50);
        for &(s, g) in &found {
            assert!(grid.is_free(s) && grid.is_free(g));
            let d = (f64::from(s.x) - f64::from(g.x)).hypot(f64::from(s.y) - f64::from(g.y));
            assert!((17.0..=23.0).contains(&d), "{s:?} -> {g:?} is {d} apart");
        }
        let jps = QueryOptions {
            algorithm: Some(crate::search::Algorithm::Jps),
            ..QueryOptions::default()
        };
        let body = plan_body(&options_json(&jps), "m", found[0]);
        let value: Value = serde_json::from_slice(&body).unwrap();
        assert_eq!(value["algorithm"], "jps");
        assert_eq!(value["map_id"], "m");
        assert_eq!(value["start"]["x"], found[0].0.x);
    }

    #[test]
    fn options_become_the_wire_forms_of_post_plan() {
        use crate::search::{
            AdaptiveFormula, Algorithm, Meeting, Neighborhood, Preset, Smoothing, TurnPenalty,
        };
        assert_eq!(options_json(&QueryOptions::default()), json!({}));
        let options = QueryOptions {
            algorithm: Some(Algorithm::ImprovedAStar),
            preset: Some(Preset::Paper),
            neighborhood: Some(Neighborhood::Eight),
            heuristic_weight: Some(Weight::Adaptive(AdaptiveFormula::default())),
            adaptive_formula: Some(AdaptiveFormula::ExpLOverPPlusV),
            turn_penalty: Some(None),
            bidirectional: Some(true),
            meeting: Some(Meeting::Optimal),
            smoothing: Some(Smoothing::Collinear),
            ..QueryOptions::default()
        };
        assert_eq!(
            options_json(&options),
            json!({"algorithm": "improved_astar", "preset": "paper", "neighborhood": 8,
                "heuristic_weight": "adaptive", "adaptive_formula": "exp_l_over_p_plus_v",
                "turn_penalty": "none", "bidirectional": true, "meeting": "optimal",
                "smoothing": "collinear"})
        );
        let options = QueryOptions {
            neighborhood: Some(Neighborhood::SixteenEight),
            heuristic_weight: Some(Weight::Fixed(1.5)),
            turn_penalty: Some(Some(TurnPenalty::Heading)),
            ..QueryOptions::default()
        };
        assert_eq!(
            options_json(&options),
            json!({"neighborhood": "16-8", "heuristic_weight": 1.5, "turn_penalty": "heading"})
        );
    }
}
