//! `nav_msgs/OccupancyGrid` as JSON: decoding and reading never panic, values outside −1..100
//! and data of the wrong length are errors, and an accepted grid has the size it declared.
#![no_main]

use gridplan::grid::MapLimits;
use gridplan::http::map_forms::OccupancyGridJson;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(grid) = serde_json::from_slice::<OccupancyGridJson>(data) else {
        return;
    };
    let (width, height) = (grid.info.width, grid.info.height);
    let limits = MapLimits { max_cells: 1 << 16 };
    if let Ok((map, _)) = grid.into_map(&limits) {
        assert_eq!(
            (
                u64::from(map.grid().width()),
                u64::from(map.grid().height())
            ),
            (width as u64, height as u64)
        );
        assert!(map.frame().is_some());
    }
});
