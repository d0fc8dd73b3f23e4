//! The Nav2 map YAML reader: any text gives a map description or a typed error naming the key
//! at fault, never a panic, and every accepted frame is finite with a positive resolution.
#![no_main]

use gridplan::grid::parse_map_yaml;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(yaml) = parse_map_yaml(text) {
        let frame = yaml.frame;
        assert!(frame.resolution() > 0.0 && frame.resolution().is_finite());
        assert!(yaml.free_thresh < yaml.occupied_thresh, "{yaml:?}");
    }
});
