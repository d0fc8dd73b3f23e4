//! The Moving AI `.map` text parser: any bytes give a grid or a typed error, never a panic, and
//! an accepted grid prints back to text that parses to the same grid.
#![no_main]

use gridplan::grid::{parse_movingai, MapLimits};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // A small limit keeps each run fast; the size check itself is part of what is fuzzed.
    let limits = MapLimits { max_cells: 1 << 16 };
    if let Ok(grid) = parse_movingai(text, &limits) {
        let again = parse_movingai(&grid.to_movingai(), &limits).expect("a printed map parses");
        assert_eq!(grid, again, "printing and parsing changed the grid");
        assert_eq!(grid.content_id(), again.content_id());
    }
});
