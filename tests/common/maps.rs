//! Map builders on text rows (`.` free, `@` blocked, as in Moving AI files): the form the HTTP
//! tests upload and the checker in [`super::check`] reads, so neither depends on the crate's
//! parser.

use std::sync::OnceLock;

/// Moving AI `.map` text for `rows`, with the given line ending.
pub fn map_text(rows: &[String], eol: &str) -> String {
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

/// A 5 × 5 map whose centre (2, 2) is walled in: from any other free cell there is no path to
/// it, and a search from outside expands the 16 cells of the outer ring before giving up.
pub fn ring() -> Vec<String> {
    rows(&[".....", ".@@@.", ".@.@.", ".@@@.", "....."])
}

/// The `cells` (0 free, 1 obstacle) form of `rows`.
pub fn cells(rows: &[String]) -> Vec<Vec<u8>> {
    rows.iter()
        .map(|r| r.bytes().map(|b| u8::from(!is_free_char(b))).collect())
        .collect()
}

/// Whether a map character means a free cell (Moving AI: `.`, `G` and `S`).
pub fn is_free_char(b: u8) -> bool {
    matches!(b, b'.' | b'G' | b'S')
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

/// An open `n × n` map with a full-height wall in column `n / 2`: no path crosses it, so a
/// search from the left half must expand the whole left half before giving up.
pub fn walled_rows(n: usize) -> Vec<String> {
    let mut row = ".".repeat(n);
    row.replace_range(n / 2..n / 2 + 1, "@");
    vec![row; n]
}

/// The 3000 × 3000 walled map as `.map` text, built once per test binary: large enough that a
/// search across the wall runs long enough to time out, be shed or be caught in flight.
pub fn walled_3000_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| map_text(&walled_rows(3000), "\n"))
}

/// 20 × 10, walls with gaps, so that paths turn; (6, 2) is a wall cell.
pub fn walled_warehouse_rows() -> Vec<String> {
    rows(&[
        "....................",
        "....................",
        "......@@@@@@@@......",
        "......@......@......",
        "......@......@......",
        "..............@.....",
        "@@@@@@@@@.....@.....",
        "........@.....@.....",
        "........@...........",
        "..........@@@@@@@@@@",
    ])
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
