//! The Nav2 bundle loader on real robot maps (`../shared/robot-maps/`): Nav2's own expectation
//! for its test map in three image formats, the independently computed cell counts of the
//! others, and `scale` and `raw` modes.
//!
//! Run: `cargo test --test robot_maps`.

mod common;

use common::NAV2_TESTMAP;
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

/// A bundle of `image` under a YAML with the given mode, negation and thresholds.
fn crafted(image: &[u8], mode: &str, negate: &str, occupied: f64, free: f64) -> MapData {
    let yaml = format!(
        "image: x\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: {negate}\n\
         occupied_thresh: {occupied}\nfree_thresh: {free}\nmode: {mode}\n"
    );
    let yaml = parse_map_yaml(&yaml).unwrap();
    load_nav2(&yaml, image, &MapLimits::default()).unwrap()
}

#[test]
fn raw_mode_reads_grey_levels_as_values() {
    // An ASCII PGM (P2): 0..100 are values, anything else unknown.
    let pgm = b"P2\n# raw occupancy\n6 1\n255\n0 1 42 100 101 255\n";
    let map = crafted(pgm, "raw", "0", 0.65, 0.25);
    assert_eq!(values(&map), [0, 1, 42, 100, -1, -1]);
    // Negation and thresholds do not apply in raw mode.
    assert_eq!(values(&crafted(pgm, "raw", "1", 0.9, 0.1)), values(&map));
    assert_eq!(map.counts().graded, 2);
}

#[test]
fn scale_mode_grades_the_levels_between_the_thresholds() {
    // p = 1 − v/255: 255 → 0 (free), 0 → 1 (occupied), 128 → 0.498, 200 → 0.216.
    let pgm = b"P2\n5 1\n255\n255 0 128 200 230\n";
    let map = crafted(pgm, "scale", "0", 0.65, 0.196);
    // (0.498 − 0.196) / 0.454 · 100 = 66.5 → 67; (0.216 − 0.196) / 0.454 · 100 = 4.3 → 4;
    // p = 0.098 ≤ 0.196 → free.
    assert_eq!(values(&map), [0, 100, 67, 4, 0]);
    let trinary = crafted(pgm, "trinary", "0", 0.65, 0.196);
    assert_eq!(values(&trinary), [0, 100, -1, -1, 0]);
    // Negated: p = v/255, white is occupied.
    let negated = crafted(pgm, "trinary", "true", 0.65, 0.196);
    assert_eq!(values(&negated), [100, 0, -1, 100, 100]);
}

#[test]
fn sixteen_bit_grey_and_alpha_images_read_as_nav2_reads_them() {
    // A 16-bit binary PGM: 65535 is white, 0 black, 257·205 Nav2's unknown grey.
    let mut pgm = b"P5\n3 1\n65535\n".to_vec();
    for v in [65535u16, 0, 257 * 205] {
        pgm.extend_from_slice(&v.to_be_bytes());
    }
    assert_eq!(
        values(&crafted(&pgm, "trinary", "0", 0.65, 0.196)),
        [0, 100, -1]
    );
    // Grey with alpha, 8 and 16 bits: a pixel not fully opaque is unknown.
    let encode = |image: image::DynamicImage| {
        let mut out = std::io::Cursor::new(Vec::new());
        image.write_to(&mut out, image::ImageFormat::Png).unwrap();
        out.into_inner()
    };
    let la8 = image::GrayAlphaImage::from_raw(3, 1, vec![255, 255, 0, 255, 255, 254]).unwrap();
    let png = encode(image::DynamicImage::ImageLumaA8(la8));
    assert_eq!(
        values(&crafted(&png, "trinary", "0", 0.65, 0.196)),
        [0, 100, -1]
    );
    let la16: image::ImageBuffer<image::LumaA<u16>, Vec<u16>> =
        image::ImageBuffer::from_raw(2, 1, vec![65535, 65535, 0, 65534]).unwrap();
    let png = encode(image::DynamicImage::ImageLumaA16(la16));
    assert_eq!(values(&crafted(&png, "trinary", "0", 0.65, 0.196)), [0, -1]);
    // RGB turns grey by luma: pure green (149) is p = 0.416 (unknown), pure blue (29) p = 0.886.
    let rgb = image::RgbImage::from_raw(2, 1, vec![0, 255, 0, 0, 0, 255]).unwrap();
    let png = encode(image::DynamicImage::ImageRgb8(rgb));
    assert_eq!(
        values(&crafted(&png, "trinary", "0", 0.65, 0.196)),
        [-1, 100]
    );
}

#[test]
fn palette_pngs_read_their_colours_and_transparency_as_nav2_does() {
    // Indices 0..4: white, black, pure green (luma 149: p = 0.416, unknown), Nav2's unknown grey
    // 205, and white made transparent by the tRNS chunk (alpha 0: unknown).
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, 5, 1);
        encoder.set_color(png::ColorType::Indexed);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_palette(vec![
            255, 255, 255, 0, 0, 0, 0, 255, 0, 205, 205, 205, 255, 255, 255,
        ]);
        encoder.set_trns(vec![255, 255, 255, 255, 0]);
        let mut writer = encoder.write_header().unwrap();
        writer.write_image_data(&[0, 1, 2, 3, 4]).unwrap();
    }
    assert_eq!(
        values(&crafted(&png_bytes, "trinary", "0", 0.65, 0.196)),
        [0, 100, -1, -1, -1]
    );
}
