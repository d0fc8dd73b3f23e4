//! Nav2 bundle images (PGM, PNG, BMP, whatever the bytes are) under each mode: decoding never
//! panics and stays within the cell limit, and an accepted map exported as a raw-mode bundle
//! loads back to the same map (the same content id), as `--data-dir` relies on.
#![no_main]

use gridplan::grid::{export_image, export_yaml, load_nav2, parse_map_yaml};
use gridplan::grid::{ExportMode, ImageKind, MapLimits};
use libfuzzer_sys::fuzz_target;

/// One YAML per mode, picked by the first byte; the rest is the image.
const YAMLS: [&str; 4] = [
    "image: m.pgm\nresolution: 0.05\norigin: [1.0, -2.0, 0.5]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    "image: m.pgm\nmode: scale\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 1\noccupied_thresh: 0.9\nfree_thresh: 0.1\n",
    "image: m.pgm\nmode: raw\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n",
    "image: m.pgm\nmode: trinary\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: true\noccupied_thresh: 0.5\nfree_thresh: 0.4\n",
];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, image)) = data.split_first() else {
        return;
    };
    let yaml = parse_map_yaml(YAMLS[usize::from(pick) % YAMLS.len()]).expect("a valid YAML");
    let limits = MapLimits { max_cells: 1 << 16 };
    let Ok(map) = load_nav2(&yaml, image, &limits) else {
        return;
    };
    let grid = map.grid();
    assert!(u64::from(grid.width()) * u64::from(grid.height()) <= limits.max_cells);
    let frame = *map.frame().expect("a bundle has a frame");
    let exported = export_image(&map.parts(), ExportMode::Raw, ImageKind::Pgm);
    let again_yaml = parse_map_yaml(&export_yaml(&frame, "m.pgm", ExportMode::Raw))
        .expect("the exported YAML parses");
    let again = load_nav2(&again_yaml, &exported, &limits).expect("the export loads");
    assert_eq!(
        again.content_id(),
        map.content_id(),
        "a raw export changed the map"
    );
});
