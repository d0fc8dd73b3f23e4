//! The harness judges every planner's paths, so it is judged too: the checker in
//! `tests/common/check.rs` must refuse each kind of illegal path, and the reference Dijkstra
//! must give known distances. A checker that accepted everything would make every path test
//! pass vacuously.

mod common;

use common::{check_path, reference_cost, reference_distances, rows, Corners, Rules};
use std::f64::consts::SQRT_2;

#[test]
fn legal_paths_are_accepted_with_their_length() {
    let map = rows(&["...", "...", "..."]);
    let path = [(0, 0), (1, 1), (2, 1), (2, 2)];
    let cost = check_path(&map, &path, (0, 0), (2, 2), 8).unwrap();
    assert!((cost - (SQRT_2 + 2.0)).abs() < 1e-12, "{cost}");
    assert_eq!(check_path(&map, &[(1, 1)], (1, 1), (1, 1), 4), Ok(0.0));
    let knight = check_path(&map, &[(0, 0), (2, 1)], (0, 0), (2, 1), 16).unwrap();
    assert!((knight - 5f64.sqrt()).abs() < 1e-12, "{knight}");
}

/// Asserts that `path`, judged from its own first to its own last cell, is refused.
fn refused(map: &[String], path: &[(i64, i64)], neighbours: u8) {
    let (start, goal) = (path[0], path[path.len() - 1]);
    assert!(
        check_path(map, path, start, goal, neighbours).is_err(),
        "{path:?} on {neighbours} neighbours should be refused on {map:?}"
    );
}

#[test]
fn illegal_paths_are_refused() {
    let open = rows(&["...", "...", "..."]);
    // Wrong endpoints, or none at all.
    assert!(check_path(&open, &[(0, 0), (1, 0)], (0, 0), (2, 0), 8).is_err());
    assert!(check_path(&open, &[(1, 0), (2, 0)], (0, 0), (2, 0), 8).is_err());
    assert!(check_path(&open, &[], (0, 0), (0, 0), 8).is_err());
    // A jump, a pause, a step off the map.
    refused(&open, &[(0, 0), (2, 0)], 8);
    refused(&open, &[(0, 0), (0, 0), (1, 0)], 8);
    refused(&open, &[(0, 0), (-1, 0), (0, 0)], 8);
    // A diagonal on four neighbours, a knight move on eight.
    refused(&open, &[(0, 0), (1, 1)], 4);
    refused(&open, &[(0, 0), (2, 1)], 8);
    // Through an obstacle, past its corner, and a knight move over it.
    let pillar = rows(&["...", ".@.", "..."]);
    refused(&pillar, &[(1, 0), (1, 1), (1, 2)], 8);
    refused(&pillar, &[(0, 0), (1, 0), (2, 1)], 8);
    refused(&pillar, &[(0, 0), (2, 1)], 16);
}

#[test]
fn the_paper_corner_rule_allows_touching_one_obstacle() {
    let one = rows(&[".@", ".."]);
    let both = rows(&[".@", "@."]);
    let paper = Rules {
        corners: Corners::OneSideFree,
        ..Rules::new(8)
    };
    let diagonal = [(0, 0), (1, 1)];
    assert!(check_path(&one, &diagonal, (0, 0), (1, 1), 8).is_err());
    assert!(check_path(&one, &diagonal, (0, 0), (1, 1), paper).is_ok());
    assert!(check_path(&both, &diagonal, (0, 0), (1, 1), paper).is_err());
}

#[test]
fn reference_dijkstra_gives_known_distances() {
    // Around a wall: the diagonals past its ends would cut corners.
    let map = rows(&["....", ".@@.", "...."]);
    assert_eq!(reference_cost(&map, (0, 1), (3, 1), 8), Some(5.0));
    assert_eq!(reference_cost(&map, (0, 1), (3, 1), 4), Some(5.0));
    let dist = reference_distances(&map, (0, 0), 8);
    assert_eq!(dist[1][1], None, "a blocked cell is unreachable");
    assert_eq!(
        dist[2][3],
        Some(5.0),
        "no diagonal squeezes past the wall's ends"
    );
    let open = rows(&["...", "...", "..."]);
    let diagonal = reference_cost(&open, (0, 0), (2, 2), 8).unwrap();
    assert!((diagonal - 2.0 * SQRT_2).abs() < 1e-12, "{diagonal}");
    assert_eq!(reference_cost(&open, (0, 0), (2, 2), 4), Some(4.0));
    let walled = rows(&[".@.", ".@.", ".@."]);
    assert_eq!(reference_cost(&walled, (0, 0), (2, 2), 8), None);
}
