//! Helpers shared by the HTTP tests: map builders, an independent path checker and a plain
//! reference Dijkstra, none of which uses the crate's own grid or search code.
//!
//! Each test binary uses a different subset, hence the `dead_code` allowance.
#![allow(dead_code)]

use serde_json::Value;
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;
use std::f64::consts::SQRT_2;

/// Costs of two shortest paths on the test maps agree far closer than this.
pub const TOLERANCE: f64 = 1e-6;

/// Moving AI `.map` text for `rows`, with the given line ending.
pub fn movingai(rows: &[String], eol: &str) -> String {
    let height = rows.len();
    let width = rows.first().map_or(0, String::len);
    let mut out = format!("type octile{eol}height {height}{eol}width {width}{eol}map{eol}");
    out.reserve((width + eol.len()) * height);
    for row in rows {
        out.push_str(row);
        out.push_str(eol);
    }
    out
}

/// String rows from literals.
pub fn rows(lines: &[&str]) -> Vec<String> {
    lines.iter().map(|s| s.to_string()).collect()
}

/// A 5 × 3 map: 12 free cells, 3 blocked.
pub fn demo() -> Vec<String> {
    rows(&[".....", ".@@..", "...@."])
}

/// The `cells` (0 free, 1 obstacle) form of `rows`.
pub fn cells(rows: &[String]) -> Vec<Vec<u8>> {
    rows.iter()
        .map(|r| r.bytes().map(|b| u8::from(!is_free_char(b))).collect())
        .collect()
}

fn is_free_char(b: u8) -> bool {
    matches!(b, b'.' | b'G' | b'S')
}

/// An open `n × n` map with a full-height wall in column `n / 2`: no path crosses it, so a
/// search from the left half must expand the whole left half before giving up.
pub fn walled_rows(n: usize) -> Vec<String> {
    let mut row = ".".repeat(n);
    row.replace_range(n / 2..n / 2 + 1, "@");
    vec![row; n]
}

/// An open `n × n` map.
pub fn open_rows(n: usize) -> Vec<String> {
    vec![".".repeat(n); n]
}

/// A deterministic pseudo-random map (`blocked_percent` of cells blocked), from a fixed seed.
pub fn random_rows(width: usize, height: usize, blocked_percent: u64, seed: u64) -> Vec<String> {
    let mut state = seed;
    (0..height)
        .map(|_| {
            (0..width)
                .map(|_| {
                    // SplitMix64: good enough spread for a test map, and stable forever.
                    state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
                    let mut z = state;
                    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                    z ^= z >> 31;
                    if z % 100 < blocked_percent {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect()
}

/// Whether `(x, y)` is on the map and free.
pub fn free(rows: &[String], x: i64, y: i64) -> bool {
    if x < 0 || y < 0 {
        return false;
    }
    rows.get(y as usize)
        .and_then(|r| r.as_bytes().get(x as usize))
        .is_some_and(|&b| is_free_char(b))
}

/// The `(x, y)` cells of a JSON path `[{"x":..,"y":..}, ...]`.
pub fn path_cells(path: &Value) -> Vec<(i64, i64)> {
    path.as_array()
        .expect("path is an array")
        .iter()
        .map(|p| {
            let obj = p.as_object().expect("path point is an object");
            assert_eq!(obj.len(), 2, "a path point has exactly x and y: {p}");
            (
                p["x"].as_i64().expect("x is an integer"),
                p["y"].as_i64().expect("y is an integer"),
            )
        })
        .collect()
}

/// Checks that `path` goes from `start` to `goal` over free cells, each step a legal move of
/// the neighbourhood (4 or 8) that never cuts a corner; returns its length (1 straight, √2
/// diagonal).
pub fn check_path(
    rows: &[String],
    path: &[(i64, i64)],
    start: (i64, i64),
    goal: (i64, i64),
    neighborhood: u8,
) -> f64 {
    assert_eq!(path.first(), Some(&start), "path starts at the start");
    assert_eq!(path.last(), Some(&goal), "path ends at the goal");
    for &(x, y) in path {
        assert!(free(rows, x, y), "path cell ({x}, {y}) is not a free cell");
    }
    let mut cost = 0.0;
    for pair in path.windows(2) {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        let (dx, dy) = (x1 - x0, y1 - y0);
        assert!(
            dx.abs() <= 1 && dy.abs() <= 1 && (dx, dy) != (0, 0),
            "step ({x0}, {y0}) -> ({x1}, {y1}) is not a move to a neighbour"
        );
        if dx != 0 && dy != 0 {
            assert_eq!(
                neighborhood, 8,
                "diagonal step ({x0}, {y0}) -> ({x1}, {y1}) on a 4-neighbourhood"
            );
            assert!(
                free(rows, x0 + dx, y0) && free(rows, x0, y0 + dy),
                "diagonal step ({x0}, {y0}) -> ({x1}, {y1}) cuts a corner"
            );
            cost += SQRT_2;
        } else {
            cost += 1.0;
        }
    }
    cost
}

/// Number of direction changes along a path.
pub fn direction_changes(path: &[(i64, i64)]) -> usize {
    let steps: Vec<(i64, i64)> = path
        .windows(2)
        .map(|p| (p[1].0 - p[0].0, p[1].1 - p[0].1))
        .collect();
    steps.windows(2).filter(|s| s[0] != s[1]).count()
}

#[derive(PartialEq)]
struct Entry(f64, usize);

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// Textbook Dijkstra from `start`: the shortest distance to every cell (`None` if
/// unreachable), with the same move rules as [`check_path`].
pub fn reference_distances(
    rows: &[String],
    start: (i64, i64),
    neighborhood: u8,
) -> Vec<Vec<Option<f64>>> {
    let height = rows.len();
    let width = rows.first().map_or(0, String::len);
    let mut dist = vec![vec![None; width]; height];
    let mut heap = BinaryHeap::new();
    let index = |x: i64, y: i64| y as usize * width + x as usize;
    heap.push(Reverse(Entry(0.0, index(start.0, start.1))));
    while let Some(Reverse(Entry(d, i))) = heap.pop() {
        let (x, y) = ((i % width) as i64, (i / width) as i64);
        if dist[y as usize][x as usize].is_some() {
            continue;
        }
        dist[y as usize][x as usize] = Some(d);
        for dy in -1..=1i64 {
            for dx in -1..=1i64 {
                let diagonal = dx != 0 && dy != 0;
                if (dx, dy) == (0, 0) || (diagonal && neighborhood == 4) {
                    continue;
                }
                let (nx, ny) = (x + dx, y + dy);
                if !free(rows, nx, ny) {
                    continue;
                }
                if diagonal && !(free(rows, x + dx, y) && free(rows, x, y + dy)) {
                    continue;
                }
                if dist[ny as usize][nx as usize].is_none() {
                    let step = if diagonal { SQRT_2 } else { 1.0 };
                    heap.push(Reverse(Entry(d + step, index(nx, ny))));
                }
            }
        }
    }
    dist
}

/// The reachable cell farthest from `start` on 8 neighbours, and its distance.
pub fn farthest_reachable(rows: &[String], start: (i64, i64)) -> ((i64, i64), f64) {
    let dist = reference_distances(rows, start, 8);
    let mut best = (start, 0.0);
    for (y, row) in dist.iter().enumerate() {
        for (x, d) in row.iter().enumerate() {
            if let Some(d) = *d {
                if d > best.1 {
                    best = ((x as i64, y as i64), d);
                }
            }
        }
    }
    best
}

/// Asserts that `body` is an error body: exactly a string `code` equal to `code`, a non-empty
/// string `message`, and only the optional fields documented for that code.
pub fn assert_error_shape(body: &Value, code: &str) {
    let obj = body
        .as_object()
        .unwrap_or_else(|| panic!("error body is not an object: {body}"));
    assert_eq!(
        obj.get("code").and_then(Value::as_str),
        Some(code),
        "error code in {body}"
    );
    let message = obj
        .get("message")
        .and_then(Value::as_str)
        .unwrap_or_else(|| panic!("error body has no string message: {body}"));
    assert!(!message.is_empty(), "empty error message: {body}");
    let optional: &[&str] = match code {
        "invalid_map" => &["row", "column"],
        "no_path" | "plan_timeout" | "cancelled" => &["stats"],
        _ => &[],
    };
    for key in obj.keys() {
        assert!(
            key == "code" || key == "message" || optional.contains(&key.as_str()),
            "unexpected field {key:?} in a {code} error body: {body}"
        );
    }
    if matches!(code, "no_path" | "plan_timeout") {
        let stats = obj
            .get("stats")
            .and_then(Value::as_object)
            .unwrap_or_else(|| panic!("{code} needs a stats object: {body}"));
        assert!(stats["expanded_nodes"].is_u64());
        assert!(stats["generated_nodes"].is_u64());
        assert!(stats["search_time_us"].as_f64().is_some_and(|t| t >= 0.0));
    }
    for key in ["row", "column"] {
        if let Some(v) = obj.get(key) {
            assert!(v.is_u64(), "{key} must be a non-negative integer: {body}");
        }
    }
}
