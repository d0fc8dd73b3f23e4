//! Benchmark: a 100 × 100 cost table on Moving AI's Paris_1_512 (issue 11's target: under 1 s on
//! the 2-core machine, at least 10× faster than 10 000 single `astar` plans and no slower than
//! 10 000 `jps` plans, in the same run).
//!
//! Points: the starts of 100 scenarios spread over the file are the sources, their goals the
//! destinations (all in the map's one large component). Before anything is timed the table is
//! checked: every entry against `astar`'s plan of the same pair (the same straight and diagonal
//! step counts, so the same exact cost), and each scenario's own pair against its published
//! optimal length.
//!
//! Timed, each the median of [`REPEATS`] runs, the contenders alternating inside each run:
//! - the table as the service runs it (`auto`: the method measured and chosen, then the rows
//!   shared out over two threads, one [`Scratch`] each), and on one thread with each method
//!   forced;
//! - 10 000 `astar` plans and 10 000 `jps` plans of the same pairs on one thread, through
//!   [`plan_into`] with a reused scratch, as a worker runs `/plan`.
//!
//! Run: `cargo bench --bench table` (about a minute on the 2-core machine, most of it in the
//! `astar` plans). Under `cargo test --benches` it checks the table and runs each contender once
//! on a 10 × 10 table.

use gridplan::scen::matches_optimal;
use gridplan::search::{
    choose_table_method, plan_into, Algorithm, MethodChoice, Neighborhood, Plan, PreparedMap,
    Query, Scratch, Stop, TableJob, TableMethod, TableQuery,
};
use std::sync::atomic::AtomicUsize;
use std::time::{Duration, Instant};

#[path = "../common/movingai.rs"]
mod movingai;

const REPEATS: usize = 3;
const THREADS: usize = 2;

fn main() {
    // `cargo test --benches` passes `--bench`-less arguments; `cargo bench` passes `--bench`.
    let full = std::env::args().any(|a| a == "--bench");
    let n = if full { 100 } else { 10 };
    let (grid, scenarios) = movingai::load("Paris_1_512");
    let picked = movingai::spread(&scenarios, n);
    let map = PreparedMap::new(grid);
    let query = TableQuery {
        sources: picked.iter().map(|s| s.start).collect(),
        destinations: picked.iter().map(|s| s.goal).collect(),
        neighborhood: Neighborhood::Eight,
        cost_travel_multiplier: 0.0,
        method: MethodChoice::Auto,
        forward_only: false,
    };
    verify(&map, &query, &picked);
    let mut runs: Vec<[Duration; 5]> = Vec::new();
    let mut chosen = Vec::new();
    for _ in 0..if full { REPEATS } else { 1 } {
        let (auto, method) = parallel_table(&map, &query);
        chosen.push(method.name());
        runs.push([
            auto,
            single_table(&map, &query, TableMethod::DijkstraPerSource),
            single_table(&map, &query, TableMethod::JpsPerPair),
            plans(&map, &query, Algorithm::AStar),
            plans(&map, &query, Algorithm::Jps),
        ]);
    }
    let median = |k: usize| {
        let mut times: Vec<Duration> = runs.iter().map(|r| r[k]).collect();
        times.sort();
        times[times.len() / 2]
    };
    let pairs = n * n;
    let names = [
        format!(
            "table, auto, {THREADS} threads (chose {})",
            chosen.join(", ")
        ),
        "table, dijkstra_per_source, 1 thread".to_string(),
        "table, jps_per_pair, 1 thread".to_string(),
        format!("{pairs} astar plans, 1 thread"),
        format!("{pairs} jps plans, 1 thread"),
    ];
    println!(
        "\nParis_1_512, {n} x {n} table, median of {} runs:",
        runs.len()
    );
    for (k, name) in names.iter().enumerate() {
        println!("  {name:<58} {:>10.1} ms", median(k).as_secs_f64() * 1e3);
    }
    let ratio = |k: usize| median(k).as_secs_f64() / median(0).as_secs_f64();
    println!(
        "  table (auto) is {:.1}x faster than the astar plans and {:.2}x the speed of the jps plans",
        ratio(3),
        ratio(4)
    );
}

/// Every entry against `astar`, and each scenario's own pair against its optimal length.
fn verify(map: &PreparedMap, query: &TableQuery, picked: &[gridplan::scen::Scenario]) {
    let mut scratch = Scratch::default();
    for method in [TableMethod::DijkstraPerSource, TableMethod::JpsPerPair] {
        let job = TableJob::new(map, query, method).expect("points on the map");
        let (rows, expanded) = job
            .run_rows(&AtomicUsize::new(0), &mut scratch, &Stop::never())
            .expect("never stopped");
        let table = job.assemble(rows, expanded);
        let mut plan = Plan::default();
        for (i, &start) in query.sources.iter().enumerate() {
            for (j, &goal) in query.destinations.iter().enumerate() {
                let q = Query::new(start, goal);
                plan_into(map, &q, &mut scratch, &Stop::never(), &mut plan).expect("a path");
                let entry = table.get(i, j).expect("an entry");
                assert!(
                    (entry.cost - plan.cost).abs() <= 1e-9 * plan.cost.max(1.0),
                    "{method:?} ({i}, {j}): {} against astar's {}",
                    entry.cost,
                    plan.cost
                );
            }
            let s = &picked[i];
            let own = table.get(i, i).expect("an entry").cost;
            assert!(matches_optimal(own, s.optimal), "{own} vs {}", s.optimal);
        }
    }
    println!("verified: both methods agree with astar on every pair and with the scenarios' optimal lengths");
}

/// The table as the service fills it: the method chosen, then the rows over two threads.
fn parallel_table(map: &PreparedMap, query: &TableQuery) -> (Duration, TableMethod) {
    let started = Instant::now();
    let method =
        choose_table_method(map, query, &mut Scratch::default(), &Stop::never()).expect("a method");
    let job = TableJob::new(map, query, method).expect("points on the map");
    let next = AtomicUsize::new(0);
    let expanded: u64 = std::thread::scope(|s| {
        let workers: Vec<_> = (0..THREADS)
            .map(|_| {
                s.spawn(|| {
                    let mut scratch = Scratch::default();
                    job.run_rows(&next, &mut scratch, &Stop::never())
                        .expect("never stopped")
                        .1
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("a worker"))
            .sum()
    });
    std::hint::black_box(expanded);
    (started.elapsed(), method)
}

fn single_table(map: &PreparedMap, query: &TableQuery, method: TableMethod) -> Duration {
    let started = Instant::now();
    let job = TableJob::new(map, query, method).expect("points on the map");
    let (rows, expanded) = job
        .run_rows(
            &AtomicUsize::new(0),
            &mut Scratch::default(),
            &Stop::never(),
        )
        .expect("never stopped");
    std::hint::black_box(job.assemble(rows, expanded));
    started.elapsed()
}

fn plans(map: &PreparedMap, query: &TableQuery, algorithm: Algorithm) -> Duration {
    let mut scratch = Scratch::default();
    let mut plan = Plan::default();
    let started = Instant::now();
    for &start in &query.sources {
        for &goal in &query.destinations {
            let q = Query {
                algorithm,
                ..Query::new(start, goal)
            };
            plan_into(map, &q, &mut scratch, &Stop::never(), &mut plan).expect("a path");
            std::hint::black_box(plan.cost);
        }
    }
    started.elapsed()
}
