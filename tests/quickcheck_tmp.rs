use gridplan::grid::*;
use gridplan::scen::*;
use gridplan::search::*;
use ordered_float::OrderedFloat;
#[test]
fn t() {
    for name in ["Paris_1_512", "random512-20-0"] {
        let g = parse_movingai(
            &std::fs::read_to_string(format!("../shared/movingai/{name}.map")).unwrap(),
            &MapLimits::default(),
        )
        .unwrap();
        let s = parse_scen(
            &std::fs::read_to_string(format!("../shared/movingai/{name}.map.scen")).unwrap(),
        )
        .unwrap();
        let s: Vec<_> = s.into_iter().step_by(10).collect();
        let r = run_scenarios(&g, &s, &Query::new(Cell::new(0, 0), Cell::new(0, 0)));
        println!(
            "{name}: {} {} {:?} {:?} {} {:?}",
            r.scenarios,
            r.mismatches,
            r.search_time,
            r.median_search,
            r.expanded_nodes,
            r.mismatch_examples.first()
        );
        if std::env::var("SKIP").is_ok() {
            continue;
        }
        let t = std::time::Instant::now();
        for sc in &s {
            let goal = (sc.goal.x as i32, sc.goal.y as i32);
            let free =
                |x: i32, y: i32| x >= 0 && y >= 0 && g.is_free(Cell::new(x as u32, y as u32));
            let r = pathfinding::prelude::astar(
                &(sc.start.x as i32, sc.start.y as i32),
                |&(x, y)| {
                    let mut v = Vec::with_capacity(8);
                    for (dx, dy) in [
                        (0, -1),
                        (1, 0),
                        (0, 1),
                        (-1, 0),
                        (1, -1),
                        (1, 1),
                        (-1, 1),
                        (-1, -1),
                    ] {
                        let (nx, ny) = (x + dx, y + dy);
                        if !free(nx, ny) {
                            continue;
                        }
                        if dx != 0 && dy != 0 && !(free(x + dx, y) && free(x, y + dy)) {
                            continue;
                        }
                        v.push((
                            (nx, ny),
                            OrderedFloat(if dx != 0 && dy != 0 {
                                std::f64::consts::SQRT_2
                            } else {
                                1.0
                            }),
                        ));
                    }
                    v
                },
                |&(x, y)| {
                    let dx = (x - goal.0).abs() as f64;
                    let dy = (y - goal.1).abs() as f64;
                    OrderedFloat(dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy))
                },
                |&p| p == goal,
            );
            assert!(matches_optimal(r.unwrap().1 .0, sc.optimal));
        }
        println!("pathfinding {name}: {:?}", t.elapsed());
    }
}
