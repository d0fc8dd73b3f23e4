//! The JSON map body of `POST /maps` (`rows` or `cells`, with an optional frame): decoding and building the grid never
//! panic, and every error message stays short however long the input.
#![no_main]

use gridplan::grid::MapLimits;
use gridplan::http::types::MapJson;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(map) = serde_json::from_slice::<MapJson>(data) else {
        return;
    };
    let limits = MapLimits { max_cells: 1 << 16 };
    if let Err(e) = map.into_map(&limits) {
        // Echoes of client input are bounded (about 100 characters each).
        assert!(
            e.to_string().len() < 1024,
            "error message too long: {}",
            e.to_string().len()
        );
    }
});
