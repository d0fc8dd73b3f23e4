//! The Nav2 bundle loader on real robot maps (`../shared/robot-maps/`): Nav2's own expectation
//! for its test map in three image formats, the independently computed cell counts of the
//! others, and `scale` and `raw` modes.
//!
//! Run: `cargo test --test robot_maps`.

use gridplan::grid::{load_nav2, occupancy, parse_map_yaml, Cell, CellCounts, MapData, MapLimits};
use gridplan::maps::load_nav2_file;
use std::path::Path;

const DIR: &str = "../shared/robot-maps";

fn load(yaml: &str) -> MapData {
    load_nav2_file(&Path::new(DIR).join(yaml), &MapLimits::default())
        .unwrap_or_else(|e| panic!("{yaml}: {e}"))
}

/// The map's occupancy values, row-major from the top-left.
fn values(map: &MapData) -> Vec<i8> {
    let grid = map.grid();
    (0..grid.height())
        .flat_map(|y| (0..grid.width()).map(move |x| Cell::new(x, y)))
        .map(|cell| occupancy(grid, map.unknown(), map.graded(), cell))
        .collect()
}

/// Nav2's `g_valid_image_content` (nav2_map_server/test/test_constants.cpp), lower-left first.
#[rustfmt::skip]
const NAV2_TESTMAP: [i8; 100] = [
      0,  0,  0,  0,  0,  0,  0,  0,  0,  0,
    100,100,100,100,  0,  0,100,100,100,  0,
    100,100,100,100,  0,  0,100,100,100,  0,
    100,  0,  0,  0,  0,  0,  0,  0,  0,  0,
    100,  0,  0,  0,  0,  0,  0,  0,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,  0,  0,  0,  0,
];

#[test]
fn nav2s_test_map_loads_to_nav2s_grid_in_png_pgm_and_bmp() {
    // Cells count from the top-left, so ROS's lower-left-first rows come in reverse order.
    let expected: Vec<i8> = NAV2_TESTMAP.chunks(10).rev().flatten().copied().collect();
    let text = std::fs::read_to_string(Path::new(DIR).join("testmap.yaml")).unwrap();
    let yaml = parse_map_yaml(&text).unwrap();
    let mut ids = Vec::new();
    for ext in ["png", "pgm", "bmp"] {
        let image = std::fs::read(Path::new(DIR).join(format!("testmap.{ext}"))).unwrap();
        let map = load_nav2(&yaml, &image, &MapLimits::default()).unwrap();
        assert_eq!(values(&map), expected, "testmap.{ext}");
        let frame = map.frame().expect("a bundle has a frame");
        assert_eq!(frame.resolution(), 0.1);
        let origin = frame.origin();
        assert_eq!((origin.x, origin.y, origin.yaw), (2.0, 3.0, 1.0));
        ids.push(map.content_id());
    }
    assert!(
        ids.iter().all(|id| *id == ids[0]),
        "one map, one id: {ids:?}"
    );
    // The file loader finds testmap.png through the YAML's `image` key.
    assert_eq!(load("testmap.yaml").content_id(), ids[0]);
}

#[test]
fn every_map_has_the_readmes_cell_counts() {
    let counts = |free, occupied, unknown, graded| CellCounts {
        free: free + graded,
        occupied,
        unknown,
        graded,
    };
    for (yaml, width, height, expected) in [
        ("depot.yaml", 604, 307, counts(179481, 5947, 0, 0)),
        ("depot_keepout.yaml", 604, 307, counts(154215, 31213, 0, 0)),
        ("depot_speed.yaml", 604, 307, counts(123746, 3735, 0, 57947)),
        ("tb3_sandbox.yaml", 384, 384, counts(7903, 870, 138683, 0)),
        (
            "turtlebot3_world/map.yaml",
            384,
            384,
            counts(7939, 795, 138722, 0),
        ),
        ("TenByTen.yaml", 10, 10, counts(78, 20, 2, 0)),
        ("smoothers_world.yaml", 300, 300, counts(79424, 10576, 0, 0)),
        (
            "100by100_10.yaml",
            2000,
            2000,
            counts(3586940, 413060, 0, 0),
        ),
    ] {
        let map = load(yaml);
        assert_eq!(
            (map.grid().width(), map.grid().height()),
            (width, height),
            "{yaml}"
        );
        assert_eq!(map.counts(), expected, "{yaml}");
    }
}

/// Component labels of the free cells (4-connected, which 8-connected search can only join
/// further), row-major; `u32::MAX` for blocked cells.
fn components(grid: &gridplan::grid::Grid) -> Vec<u32> {
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    let mut label = vec![u32::MAX; w * h];
    let mut next = 0;
    for start in 0..w * h {
        let cell = Cell::new((start % w) as u32, (start / w) as u32);
        if label[start] != u32::MAX || !grid.is_free(cell) {
            continue;
        }
        let mut stack = vec![start];
        label[start] = next;
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            let around = [
                (x.wrapping_sub(1), y),
                (x + 1, y),
                (x, y.wrapping_sub(1)),
                (x, y + 1),
            ];
            for (nx, ny) in around {
                if nx < w
                    && ny < h
                    && label[ny * w + nx] == u32::MAX
                    && grid.is_free(Cell::new(nx as u32, ny as u32))
                {
                    label[ny * w + nx] = next;
                    stack.push(ny * w + nx);
                }
            }
        }
        next += 1;
    }
    label
}

#[test]
fn allow_unknown_plans_through_unmapped_space_on_tb3_sandbox() {
    use gridplan::maps::Variant;
    use gridplan::search::{plan, PlanError, PreparedMap, Query, Scratch, Stop};
    let base = PreparedMap::from_data(load("tb3_sandbox.yaml"));
    let open = Variant {
        allow_unknown: true,
        ..Variant::BASE
    }
    .build(&base);
    // A free cell, and a cell that only unknown space connects to it: free in another
    // component of the map as mapped if there is one, else unknown itself.
    let (mapped, opened) = (components(base.grid()), components(open.grid()));
    let w = base.grid().width() as usize;
    let cell = |i: usize| Cell::new((i % w) as u32, (i / w) as u32);
    let mut first_in: std::collections::HashMap<u32, usize> = Default::default();
    let mut pair = None;
    for i in (0..mapped.len()).filter(|&i| mapped[i] != u32::MAX) {
        let first = *first_in.entry(opened[i]).or_insert(i);
        if mapped[first] != mapped[i] {
            pair = Some((first, i));
            break;
        }
    }
    let (start, goal) = pair.unwrap_or_else(|| {
        let unknown = base.unknown().unwrap();
        let goal = (0..opened.len())
            .find(|&i| unknown.contains(cell(i)) && first_in.contains_key(&opened[i]))
            .expect("some unknown cell borders the mapped free space");
        (first_in[&opened[goal]], goal)
    });
    let query = Query::new(cell(start), cell(goal));
    let mut scratch = Scratch::default();
    let closed = plan(&base, &query, &mut scratch, &Stop::never());
    assert!(
        matches!(
            closed,
            Err(PlanError::NoPath(_) | PlanError::GoalBlocked(_))
        ),
        "{closed:?}"
    );
    let path = plan(&open, &query, &mut scratch, &Stop::never())
        .expect("a path through unknown space")
        .path;
    let unknown = base.unknown().expect("the sandbox is mostly unknown");
    assert!(
        path.iter().any(|c| unknown.contains(*c)),
        "it crosses unknown cells"
    );
    assert!(path.iter().all(|c| open.grid().is_free(*c)));
}
