//! The timing core (`gridplan::path::itinerary`) against closed forms and properties.
//!
//! Closed forms, worked out by hand: a straight piece of length L at top speed v takes L / v
//! without an acceleration limit, L / v + v / a with one when it reaches v, 2·√(L / a) when it
//! does not; a turn in place by θ takes θ / ω. A speed mask at 50 % doubles the time spent in
//! its cells — also along a diagonal, which crosses only the cells on it, not those it touches
//! at their corners. Properties on random polylines, limits and masks (fixed seed): times
//! strictly increase, the duration is at least length / max_speed, and limits and masks never
//! make a robot faster.
//!
//! Run: `cargo test --test motion`.

use gridplan::grid::{Cell, MapData};
use gridplan::path::{
    itinerary, FilterType, MotionError, MotionLimits, SpeedFilter, SpeedMask, Timed,
};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};
use std::f64::consts::{PI, SQRT_2};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

fn cells(points: &[(u32, u32)]) -> Vec<Cell> {
    points.iter().map(|&(x, y)| Cell::new(x, y)).collect()
}

fn limits(v: f64, a: Option<f64>, w: Option<f64>) -> MotionLimits {
    MotionLimits::new(v, a, w).expect("valid limits")
}

fn duration(times: &[Timed]) -> f64 {
    times.last().map_or(0.0, |t| t.arrive)
}

/// The arrival times along `points` (cell size 1) without a mask.
fn arrivals(points: &[(u32, u32)], limits: &MotionLimits) -> Vec<f64> {
    let times = itinerary(&cells(points), 1.0, limits, None).expect("an itinerary");
    times.iter().map(|t| t.arrive).collect()
}

fn assert_times(got: &[f64], expected: &[f64]) {
    let same = got.len() == expected.len() && got.iter().zip(expected).all(|(g, e)| close(*g, *e));
    assert!(same, "times {got:?}, expected {expected:?}");
}

/// A `width` × `height` mask of occupancy values, `value(x, y)` per cell.
fn mask_map(width: u32, height: u32, value: impl Fn(u32, u32) -> i8) -> MapData {
    let values: Vec<i8> = (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| value(x, y))
        .collect();
    MapData::from_occupancy(width, height, &values)
}

const PERCENT: SpeedFilter = SpeedFilter {
    kind: FilterType::Percent,
    base: 0.0,
    multiplier: 1.0,
};

#[test]
fn straight_pieces_take_their_closed_form_times() {
    // 10 cells of 5 cm: 0.5 m at 0.5 m/s.
    let line = cells(&[(0, 0), (10, 0)]);
    let time = |l: &MotionLimits| duration(&itinerary(&line, 0.05, l, None).unwrap());
    assert!(close(time(&limits(0.5, None, None)), 1.0));
    // A trapezoid: L / v + v / a = 1 + 1.
    assert!(close(time(&limits(0.5, Some(0.5), None)), 2.0));
    // A triangle: 10 m/s is never reached within 0.5 m at 0.5 m/s²: 2·√(0.5 / 0.5).
    assert!(close(time(&limits(10.0, Some(0.5), None)), 2.0));
    // Exactly reached at the middle: the two forms agree (L = v² / a).
    assert!(close(time(&limits(0.5, Some(1.0), None)), 0.5 / 0.5 + 0.5));
    // Turning rates do not matter without a turn; a diagonal is √2 per cell.
    assert!(close(time(&limits(0.5, None, Some(0.1))), 1.0));
    let diagonal = arrivals(&[(0, 0), (7, 7)], &limits(2.0, None, None));
    assert_times(&diagonal, &[0.0, 7.0 * SQRT_2 / 2.0]);
    let single = itinerary(&cells(&[(3, 3)]), 1.0, &limits(1.0, None, None), None).unwrap();
    assert_eq!(
        single,
        [Timed {
            arrive: 0.0,
            depart: 0.0
        }]
    );
}

#[test]
fn l_shaped_paths_add_their_turns() {
    let l = [(0, 0), (20, 0), (20, 5)];
    assert_times(&arrivals(&l, &limits(2.0, None, None)), &[0.0, 10.0, 12.5]);
    let yaw = limits(2.0, None, Some(0.25));
    assert_times(&arrivals(&l, &yaw), &[0.0, 10.0, 12.5 + 2.0 * PI]);
    let times = itinerary(&cells(&l), 1.0, &yaw, None).unwrap();
    assert!(
        close(times[1].depart, 10.0 + 2.0 * PI),
        "the turn is spent at the corner"
    );
    assert_eq!(times[0].depart, 0.0, "no turn at the start");
    assert_eq!(times[2].depart, times[2].arrive, "none at the goal");
    // Both limits: (20/2 + 2/1) + (5/2 + 2/1), plus the quarter turn.
    let both = limits(2.0, Some(1.0), Some(0.25));
    assert_times(&arrivals(&l, &both), &[0.0, 12.0, 16.5 + 2.0 * PI]);
    // Turns by 45° and 180°.
    let eighth = arrivals(&[(0, 0), (4, 0), (7, 3)], &limits(1.0, None, Some(1.0)));
    assert_times(&eighth, &[0.0, 4.0, 4.0 + PI / 4.0 + 3.0 * SQRT_2]);
    let back = arrivals(&[(0, 0), (4, 0), (1, 0)], &limits(1.0, None, Some(1.0)));
    assert_times(&back, &[0.0, 4.0, 4.0 + PI + 3.0]);
}

#[test]
fn a_mask_at_half_speed_doubles_the_time_spent_in_it() {
    let l = limits(1.0, None, None);
    // Columns 10..20 at 50 %: x from 9.5 to 19.5 of a line from 0 to 30.
    let band = mask_map(31, 3, |x, _| if (10..20).contains(&x) { 50 } else { 0 });
    let mask = SpeedMask {
        map: band.parts(),
        filter: PERCENT,
    };
    let line = cells(&[(0, 1), (30, 1)]);
    let times = itinerary(&line, 1.0, &l, Some(&mask)).unwrap();
    assert!(close(duration(&times), 20.0 + 2.0 * 10.0));
    // A diagonal through a 50 % square crosses its cells (3, 3), (4, 4), (5, 5) only: 3√2 of
    // its 9√2 are slow.
    let square = mask_map(10, 10, |x, y| {
        if (3..6).contains(&x) && (3..6).contains(&y) {
            50
        } else {
            0
        }
    });
    let mask = SpeedMask {
        map: square.parts(),
        filter: PERCENT,
    };
    let diagonal = cells(&[(0, 0), (9, 9)]);
    let times = itinerary(&diagonal, 1.0, &l, Some(&mask)).unwrap();
    assert!(close(duration(&times), 6.0 * SQRT_2 + 2.0 * 3.0 * SQRT_2));
    // The cells beside the diagonal, which it touches only at their corners, do not slow it.
    let beside = mask_map(10, 10, |x, y| if x.abs_diff(y) == 1 { 1 } else { 0 });
    let mask = SpeedMask {
        map: beside.parts(),
        filter: PERCENT,
    };
    let times = itinerary(&diagonal, 1.0, &l, Some(&mask)).unwrap();
    assert!(close(duration(&times), 9.0 * SQRT_2));
}

#[test]
fn the_slow_zone_is_braked_for_and_left_accelerating() {
    // 2 cells/s, 1 cell/s²; 50 % from x = 9.5 to 19.5 of 0..29: 6 s + 10 s + 6 s (see
    // tests/http_motion.rs for the pieces).
    let band = mask_map(30, 1, |x, _| if (10..20).contains(&x) { 50 } else { 0 });
    let mask = SpeedMask {
        map: band.parts(),
        filter: PERCENT,
    };
    let line = cells(&[(0, 0), (29, 0)]);
    let times = itinerary(&line, 1.0, &limits(2.0, Some(1.0), None), Some(&mask)).unwrap();
    assert!(close(duration(&times), 22.0));
    // A one-cell zone: the robot brakes to its cap before it and speeds up again after it.
    let dot = mask_map(30, 1, |x, _| if x == 15 { 50 } else { 0 });
    let mask = SpeedMask {
        map: dot.parts(),
        filter: PERCENT,
    };
    let with_dot = itinerary(&line, 1.0, &limits(2.0, Some(1.0), None), Some(&mask)).unwrap();
    // Up to 2, down to 1 at 14.5 (3 s, 3.5 cells, then 11 cells in 5.5 s), 1 s at 1, back up
    // and down after 15.5 (1 s, 1.5 cells; 2 s, 2 cells; 10 cells in 5 s).
    assert!(close(duration(&with_dot), 3.0 + 5.5 + 1.0 + 3.0 + 5.0));
}

#[test]
fn unknown_cells_keep_the_limit_in_force_across_turns() {
    // 25 % at the first corner's column, unknown after it: the rest of the route stays slow.
    let map = mask_map(12, 12, |x, y| match (x, y) {
        (0..=4, 0) => 0,
        (5, 0) => 25,
        _ => -1,
    });
    let mask = SpeedMask {
        map: map.parts(),
        filter: PERCENT,
    };
    let route = cells(&[(0, 0), (5, 0), (5, 10)]);
    let times = itinerary(&route, 1.0, &limits(1.0, None, None), Some(&mask)).unwrap();
    // 4.5 cells free, 0.5 slow; then 10 cells slow (the unknown ones keep 25 %).
    assert!(close(duration(&times), 4.5 + 0.5 * 4.0 + 10.0 * 4.0));
    // Nav2's bringup filter (100 − v %): 100 (occupied) is 0 %, which is no limit.
    let bringup = SpeedFilter {
        kind: FilterType::Percent,
        base: 100.0,
        multiplier: -1.0,
    };
    let walls = mask_map(10, 1, |_, _| 100);
    let mask = SpeedMask {
        map: walls.parts(),
        filter: bringup,
    };
    let line = cells(&[(0, 0), (9, 0)]);
    let times = itinerary(&line, 1.0, &limits(1.0, None, None), Some(&mask)).unwrap();
    assert!(close(duration(&times), 9.0));
}

#[test]
fn bad_limits_and_overflowing_times_are_errors() {
    for (v, a, w, name) in [
        (0.0, None, None, "max_speed"),
        (-1.0, None, None, "max_speed"),
        (f64::NAN, None, None, "max_speed"),
        (f64::INFINITY, None, None, "max_speed"),
        (1.0, Some(0.0), None, "max_acceleration"),
        (1.0, None, Some(-0.5), "max_yaw_rate"),
    ] {
        match MotionLimits::new(v, a, w) {
            Err(MotionError::InvalidLimit { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{v} {a:?} {w:?}: {other:?}"),
        }
    }
    let line = cells(&[(0, 0), (1000, 0)]);
    let crawl = limits(1e-307, None, None);
    assert_eq!(
        itinerary(&line, 1.0, &crawl, None),
        Err(MotionError::Overflow)
    );
    let l = limits(1.0, None, None);
    assert!(matches!(
        itinerary(&line, 0.0, &l, None),
        Err(MotionError::InvalidLimit { .. })
    ));
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x6d6f_7469_6f6e), // "motion"
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Side of the random masks; polylines stay on them.
const SIDE: u32 = 24;

/// A random polyline of distinct consecutive cells on the mask.
fn polyline() -> impl Strategy<Value = Vec<Cell>> {
    vec((0..SIDE, 0..SIDE), 1..8).prop_map(|points| {
        let mut out: Vec<Cell> = Vec::new();
        for (x, y) in points {
            let cell = Cell::new(x, y);
            if out.last() != Some(&cell) {
                out.push(cell);
            }
        }
        out
    })
}

fn length(points: &[Cell]) -> f64 {
    points
        .windows(2)
        .map(|w| {
            let dx = f64::from(w[1].x) - f64::from(w[0].x);
            let dy = f64::from(w[1].y) - f64::from(w[0].y);
            dx.hypot(dy)
        })
        .sum()
}

proptest! {
    #![proptest_config(config(300))]

    /// Times strictly increase, the duration is at least length / max_speed, and an
    /// acceleration limit, a yaw rate or a mask never shortens it.
    #[test]
    fn times_increase_and_limits_only_slow_the_robot(
        points in polyline(),
        speed in 0.05f64..5.0,
        accel in proptest::option::of(0.05f64..5.0),
        yaw in proptest::option::of(0.1f64..3.0),
        cell_size in prop_oneof![Just(1.0), Just(0.05)],
        values in vec(prop_oneof![Just(-1i8), Just(0), 1i8..=100], (SIDE * SIDE) as usize),
        absolute in any::<bool>(),
        base in -50.0f64..100.0,
        multiplier in -2.0f64..2.0,
    ) {
        let mask_data = MapData::from_occupancy(SIDE, SIDE, &values);
        let filter = SpeedFilter {
            kind: if absolute { FilterType::Absolute } else { FilterType::Percent },
            base,
            multiplier,
        };
        let mask = SpeedMask { map: mask_data.parts(), filter };
        let plain = limits(speed, None, None);
        let full = limits(speed, accel, yaw);
        let run = |l: &MotionLimits, m: Option<&SpeedMask<'_>>| {
            itinerary(&points, cell_size, l, m).expect("finite times")
        };
        let fastest = run(&plain, None);
        let floor = length(&points) * cell_size / speed;
        prop_assert!(close(duration(&fastest), floor), "{} vs {floor}", duration(&fastest));
        for times in [run(&full, None), run(&plain, Some(&mask)), run(&full, Some(&mask))] {
            prop_assert_eq!(times.len(), points.len());
            prop_assert_eq!(times[0].arrive, 0.0);
            for (before, after) in times.iter().zip(&times[1..]) {
                prop_assert!(before.arrive <= before.depart);
                prop_assert!(before.depart < after.arrive, "{:?}", times);
            }
            prop_assert!(duration(&times) >= floor * (1.0 - 1e-12));
        }
        // The mask alone, and acceleration alone, only add time to the same limits.
        let masked = duration(&run(&full, Some(&mask)));
        prop_assert!(masked >= duration(&run(&full, None)) * (1.0 - 1e-12));
        prop_assert!(duration(&run(&limits(speed, accel, None), None)) >= floor * (1.0 - 1e-12));
    }
}
