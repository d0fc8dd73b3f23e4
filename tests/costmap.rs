//! The cost layer against independent brute force: the exact distance transform against a scan
//! of every source, and `CostLayer::build` against Nav2's rules written out cell by cell on the
//! robot maps of `../shared/robot-maps/` and on random maps.
//!
//! Run: `cargo test --test costmap`; the build-time figure of the README:
//! `cargo test --release --test costmap -- --ignored --nocapture`.

use gridplan::grid::{
    load_nav2, parse_map_yaml, Cell, CostLayer, CostLayerError, CostSpec, DistanceField, Frame,
    Inflation, MapData, MapLimits, Origin,
};
use std::path::Path;

const DIR: &str = "../shared/robot-maps";

fn load(yaml: &str) -> MapData {
    let path = Path::new(DIR).join(yaml);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{yaml}: {e}"));
    let parsed = parse_map_yaml(&text).unwrap();
    let image = std::fs::read(Path::new(DIR).join(parsed.image.as_deref().unwrap())).unwrap();
    load_nav2(&parsed, &image, &MapLimits::default()).unwrap()
}

/// SplitMix64, so the random maps are the same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// The map's Nav2 occupancy values, row-major.
fn occupancy(map: &MapData) -> Vec<i8> {
    let parts = map.parts();
    let (w, h) = (map.grid().width(), map.grid().height());
    (0..h)
        .flat_map(|y| (0..w).map(move |x| Cell::new(x, y)))
        .map(|c| parts.occupancy(c))
        .collect()
}

fn build(map: &MapData, spec: &CostSpec<'_>) -> CostLayer {
    CostLayer::build(map.parts(), spec, || false)
        .expect("no mask, no mismatch")
        .expect("never told to stop")
}

fn spec(
    inflation_radius: f64,
    cost_scaling_factor: f64,
    inscribed_radius: f64,
) -> CostSpec<'static> {
    CostSpec {
        inflation: Some(Inflation {
            inflation_radius,
            cost_scaling_factor,
            inscribed_radius,
        }),
        ..CostSpec::default()
    }
}

// ---------------------------------------------------------------- the distance transform

/// Squared distance to the nearest source by scanning every source.
fn nearest_source(w: usize, h: usize, sources: &[bool]) -> Vec<u32> {
    let list: Vec<(i64, i64)> = (0..w * h)
        .filter(|&i| sources[i])
        .map(|i| ((i % w) as i64, (i / w) as i64))
        .collect();
    (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            list.iter()
                .map(|&(sx, sy)| ((sx - x).pow(2) + (sy - y).pow(2)) as u32)
                .min()
                .unwrap_or(u32::MAX)
        })
        .collect()
}

#[test]
fn the_distance_field_is_the_nearest_source_on_random_grids() {
    let mut rng = Rng(7);
    let mut sizes = vec![
        (1, 1),
        (1, 57),
        (57, 1),
        (2, 40),
        (40, 2),
        (64, 64),
        (33, 65),
    ];
    sizes.extend((0..60).map(|_| (1 + rng.below(30) as u32, 1 + rng.below(30) as u32)));
    for (w, h) in sizes {
        // Densities from none to all, and the sparse ones where the envelope is longest.
        for per_mille in [0, 1, 10, 100, 500, 990, 1000] {
            let n = (w * h) as usize;
            let sources: Vec<bool> = (0..n).map(|_| rng.below(1000) < per_mille).collect();
            let field = DistanceField::compute(w, h, |i| sources[i]);
            let expected = nearest_source(w as usize, h as usize, &sources);
            for (i, &d2) in expected.iter().enumerate() {
                let cell = Cell::new(i as u32 % w, i as u32 / w);
                assert_eq!(field.squared(cell), d2, "{w}x{h} at {per_mille}‰, {cell:?}");
                let d = if d2 == u32::MAX {
                    f64::INFINITY
                } else {
                    f64::from(d2).sqrt()
                };
                assert_eq!(field.distance(cell), d);
            }
            assert!(field.memory_bytes() >= 4 * n);
        }
    }
}

#[test]
fn far_sources_are_found_across_a_long_map() {
    // Two sources 3000 cells apart on a thin map: the middle is 1500 from each.
    let (w, h) = (3001, 3);
    let field = DistanceField::compute(w, h, |i| i == 0 || i == 2 * w as usize + 3000);
    assert_eq!(field.squared(Cell::new(1500, 1)), 1500 * 1500 + 1);
    assert_eq!(field.squared(Cell::new(3000, 0)), 4);
}

// ---------------------------------------------------------------- Nav2's rules, written out

/// Squared distance from each cell to the nearest lethal cell, when it is at most
/// `reach` cells away (a window scan); `None` beyond.
fn lethal_within(values: &[i8], w: usize, h: usize, reach: i64) -> Vec<Option<i64>> {
    let mut out = vec![None; w * h];
    for (i, near) in out.iter_mut().enumerate() {
        let (x, y) = ((i % w) as i64, (i / w) as i64);
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                let (bx, by) = (x + dx, y + dy);
                let d2 = dx * dx + dy * dy;
                if bx < 0 || by < 0 || bx >= w as i64 || by >= h as i64 || d2 > reach * reach {
                    continue;
                }
                if values[by as usize * w + bx as usize] == 100 && near.is_none_or(|n| d2 < n) {
                    *near = Some(d2);
                }
            }
        }
    }
    out
}

/// Nav2's cost of one cell: static layer, then inflation layer, from its occupancy value and
/// the squared distance to the nearest lethal cell within the inflation radius.
fn nav2_cell(value: i8, near: Option<i64>, use_map_costs: bool, res: f64, inf: &Inflation) -> u8 {
    let base = match value {
        -1 => 255,
        100 => 254,
        // ⌊v / 100 · 254⌋ in integers (no v in 1..99 but 50 makes it whole).
        v if use_map_costs => (254 * v as u32 / 100) as u8,
        _ => 0,
    };
    let Some(d2) = near else { return base };
    let d = (d2 as f64).sqrt();
    let inflated = if d2 == 0 {
        254
    } else if d * res <= inf.inscribed_radius {
        253
    } else {
        (252.0 * (-inf.cost_scaling_factor * (d * res - inf.inscribed_radius)).exp()) as u8
    };
    match base {
        255 if inflated >= 253 => inflated,
        255 => 255,
        _ => base.max(inflated),
    }
}

/// Checks the built layer of `map` cell by cell for each inflation, and its clearance.
fn check_inflation(name: &str, map: &MapData, inflations: &[Inflation], use_map_costs: bool) {
    let (w, h) = (map.grid().width() as usize, map.grid().height() as usize);
    let res = map.frame().map_or(1.0, Frame::resolution);
    let values = occupancy(map);
    let reach = |inf: &Inflation| (inf.inflation_radius / res).ceil() as i64;
    let widest = inflations.iter().map(reach).max().unwrap();
    let near = lethal_within(&values, w, h, widest);
    for inf in inflations {
        let spec = CostSpec {
            inflation: Some(*inf),
            use_map_costs,
            keepout: None,
        };
        let layer = build(map, &spec);
        let r2 = reach(inf).pow(2);
        for (i, (&value, &n)) in values.iter().zip(&near).enumerate() {
            let n = n.filter(|&d2| d2 <= r2);
            let expected = nav2_cell(value, n, use_map_costs, res, inf);
            assert_eq!(
                layer.costs()[i],
                expected,
                "{name} {inf:?}: cell ({}, {}) value {value}, d² {n:?}",
                i % w,
                i / w
            );
        }
        // Where a lethal cell is within reach, the clearance is that distance.
        for (i, &n) in near.iter().enumerate() {
            let cell = Cell::new((i % w) as u32, (i / w) as u32);
            if let Some(d2) = n {
                assert_eq!(
                    layer.clearance(cell),
                    Some((d2 as f64).sqrt()),
                    "{name} {cell:?}"
                );
            } else {
                assert!(
                    layer.clearance(cell).unwrap() > widest as f64,
                    "{name} {cell:?}"
                );
            }
        }
    }
}

fn inflation(inflation_radius: f64, cost_scaling_factor: f64, inscribed_radius: f64) -> Inflation {
    Inflation {
        inflation_radius,
        cost_scaling_factor,
        inscribed_radius,
    }
}

#[test]
fn inflation_is_nav2s_formula_cell_by_cell_on_ten_by_ten() {
    let map = load("TenByTen.yaml");
    assert_eq!(map.frame().unwrap().resolution(), 1.0);
    let cases = [
        Inflation::NAV2_DEFAULT,
        inflation(3.0, 1.0, 1.0),
        inflation(4.5, 0.5, 1.5),
        inflation(2.0, 3.0, 2.0),
    ];
    check_inflation("TenByTen", &map, &cases, false);
}

#[test]
fn inflation_is_nav2s_formula_cell_by_cell_on_depot() {
    let map = load("depot.yaml");
    let cases = [
        Inflation::NAV2_DEFAULT,
        inflation(0.55, 3.0, 0.0),
        inflation(0.5, 3.0, 0.22),
        inflation(0.3, 1.0, 0.1),
    ];
    check_inflation("depot", &map, &cases, false);
}

/// A random map of free, occupied, unknown and graded cells.
fn random_map(rng: &mut Rng, w: u32, h: u32) -> MapData {
    let density = rng.below(40);
    let values: Vec<i8> = (0..w * h)
        .map(|_| match rng.below(100) {
            r if r < density => 100,
            r if r < density + 5 => -1,
            r if r < density + 25 => 1 + rng.below(99) as i8,
            _ => 0,
        })
        .collect();
    MapData::from_occupancy(w, h, &values)
}

#[test]
fn inflation_is_nav2s_formula_cell_by_cell_on_random_maps() {
    let mut rng = Rng(11);
    for round in 0..40 {
        let (w, h) = (1 + rng.below(40) as u32, 1 + rng.below(40) as u32);
        let map = random_map(&mut rng, w, h);
        let name = format!("random {w}x{h} #{round}");
        let cells = [inflation(3.0, 1.0, 1.0), inflation(6.5, 0.4, 0.0)];
        check_inflation(&name, &map, &cells, round % 2 == 0);
        let origin = Origin {
            x: -1.5,
            y: 2.0,
            yaw: 0.3,
        };
        let framed = map.with_frame(Some(Frame::new(0.1, origin).unwrap()));
        let metres = [inflation(0.55, 3.0, 0.15), inflation(0.25, 10.0, 0.0)];
        check_inflation(&name, &framed, &metres, round % 2 == 1);
    }
}

#[test]
fn graded_costs_on_depot_speed_follow_the_static_layer() {
    let map = load("depot_speed.yaml");
    let values = occupancy(&map);
    let graded = values.iter().filter(|v| (1..100).contains(*v)).count();
    assert_eq!(graded as u64, map.counts().graded);
    assert!(graded > 50_000, "depot_speed is a scale-mode map");
    for use_map_costs in [true, false] {
        let spec = CostSpec {
            use_map_costs,
            ..CostSpec::default()
        };
        let layer = build(&map, &spec);
        for (i, &value) in values.iter().enumerate() {
            let expected = nav2_cell(value, None, use_map_costs, 1.0, &Inflation::NAV2_DEFAULT);
            assert_eq!(
                layer.costs()[i],
                expected,
                "use_map_costs {use_map_costs}, cell {i}"
            );
        }
        let in_between = layer
            .costs()
            .iter()
            .filter(|c| (1..=252).contains(*c))
            .count();
        assert_eq!(in_between, if use_map_costs { graded } else { 0 });
    }
    // The cost layer on top: graded values and inflation combine by the larger.
    let inflations = [inflation(0.55, 3.0, 0.1)];
    check_inflation("depot_speed", &map, &inflations, true);
}

// ---------------------------------------------------------------- keep-out masks

#[test]
fn keepout_zones_on_depot_are_lethal_and_not_inflated() {
    let map = load("depot.yaml");
    let mask = load("depot_keepout.yaml");
    let mask_values = occupancy(&mask);
    let map_values = occupancy(&map);
    let occupied = |i: usize| mask_values[i] == 100;
    let newly = (0..map_values.len())
        .filter(|&i| occupied(i) && map_values[i] != 100)
        .count();
    assert!(newly > 20_000, "the mask closes off a real zone: {newly}");
    for base in [CostSpec::default(), spec(0.55, 3.0, 0.0)] {
        let without = build(&map, &base);
        let with_mask = CostSpec {
            keepout: Some(mask.parts()),
            ..base
        };
        let with = build(&map, &with_mask);
        for (i, (&a, &b)) in with.costs().iter().zip(without.costs()).enumerate() {
            let expected = if occupied(i) { 254 } else { b };
            assert_eq!(a, expected, "cell {i}");
        }
        let lethal = |l: &CostLayer| l.costs().iter().filter(|&&c| c == 254).count();
        assert_eq!(lethal(&with) - lethal(&without), newly);
        // Clearance is the map's, not the zone's.
        assert_eq!(with.distance_field(), without.distance_field());
    }
}

#[test]
fn masks_of_another_size_or_frame_are_refused() {
    let map = load("depot.yaml");
    let mismatch = |mask: &MapData| {
        let spec = CostSpec {
            keepout: Some(mask.parts()),
            ..CostSpec::default()
        };
        match CostLayer::build(map.parts(), &spec, || false) {
            Err(CostLayerError::MaskMismatch(message)) => message,
            Ok(_) => panic!("a mismatched mask was accepted"),
        }
    };
    let small = mismatch(&load("TenByTen.yaml"));
    assert!(
        small.contains("10 x 10") && small.contains("604 x 307"),
        "{small}"
    );
    let keepout = load("depot_keepout.yaml");
    let origin = Origin {
        x: 0.05,
        y: 0.0,
        yaw: 0.0,
    };
    let shifted = keepout
        .clone()
        .with_frame(Some(Frame::new(0.05, origin).unwrap()));
    let message = mismatch(&shifted);
    assert!(
        message.contains("origin [0.05, 0, 0]") && message.contains("origin [0, 0, 0]"),
        "{message}"
    );
    let frameless = mismatch(&keepout.clone().with_frame(None));
    assert!(frameless.contains("none"), "{frameless}");
    // A frame equal up to rounding is the same frame.
    let origin = Origin { x: 1e-12, ..origin };
    let close = keepout.with_frame(Some(Frame::new(0.05, origin).unwrap()));
    let spec = CostSpec {
        keepout: Some(close.parts()),
        ..CostSpec::default()
    };
    assert!(CostLayer::build(map.parts(), &spec, || false).is_ok());
}

// ---------------------------------------------------------------- stopping

#[test]
fn every_poll_of_the_build_can_stop_it() {
    let mut rng = Rng(3);
    let map = random_map(&mut rng, 50, 70);
    let mask = random_map(&mut rng, 50, 70);
    let spec = CostSpec {
        keepout: Some(mask.parts()),
        ..spec(4.0, 1.0, 1.0)
    };
    let mut polls = 0;
    let full = CostLayer::build(map.parts(), &spec, || {
        polls += 1;
        false
    });
    assert!(full.unwrap().is_some());
    // Static layer, two sweeps and the rows of the transform, inflation, mask: 70 rows each.
    assert!(polls >= 5 * 70 / 8, "{polls}");
    for stop_at in 1..=polls {
        let mut n = 0;
        let stopped = CostLayer::build(map.parts(), &spec, || {
            n += 1;
            n >= stop_at
        });
        assert_eq!(stopped, Ok(None), "stopping at poll {stop_at}");
        assert_eq!(n, stop_at, "no poll after the stop");
    }
}

// ---------------------------------------------------------------- the build-time figure

/// The README's figure: the whole layer of `100by100_10` (2000 × 2000 at 5 cm) with Nav2's
/// radius and the Smac README's k = 3.0. No assertion on time; it prints the median of ten.
#[test]
#[ignore = "a measurement; run in release with --ignored --nocapture"]
fn build_time_on_100by100_10() {
    let map = load("100by100_10.yaml");
    let spec = spec(0.55, 3.0, 0.0);
    let mut times = Vec::new();
    let mut layer = None;
    for _ in 0..10 {
        let start = std::time::Instant::now();
        layer = Some(build(&map, &spec));
        times.push(start.elapsed());
    }
    times.sort();
    let layer = layer.unwrap();
    let cells = 2000.0 * 2000.0;
    println!(
        "100by100_10 cost layer: median {:.1} ms (min {:.1}, max {:.1}) over 10 builds; {:.2} bytes/cell",
        times[5].as_secs_f64() * 1e3,
        times[0].as_secs_f64() * 1e3,
        times[9].as_secs_f64() * 1e3,
        layer.memory_bytes() as f64 / cells
    );
}
