//! The optimal planners' memory promises, checked rather than claimed:
//!
//! - after warm-up, an `astar`, `dijkstra` or `jps` query through `plan_into` makes no heap
//!   allocation at all (a counting global allocator sees every one);
//! - a worker's search memory stays within 12 bytes per map cell, open list and path buffer
//!   included, on every Moving AI map of 256 × 256 cells or more.
//!
//! The allocator counts per thread, so the test harness's own threads do not disturb the count.

mod common;

use common::movingai::{self, MAPS};
use common::plan_reusing;
use gridplan::grid::Grid;
use gridplan::scen::{matches_optimal, Scenario};
use gridplan::search::{Algorithm, Plan, Query, Scratch, BYTES_PER_CELL};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting the allocations made by each thread.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: the counter may already be gone while a thread shuts down.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every call is passed straight to `System`; counting touches only a thread-local
// `Cell`, which neither allocates nor re-enters the allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// A map and `n` of its scenarios spread over the file.
fn load(name: &str, n: usize) -> (Grid, Vec<Scenario>) {
    let (grid, all) = movingai::load(name);
    (grid, movingai::spread(&all, n))
}

fn query(s: &Scenario, algorithm: Algorithm) -> Query {
    Query {
        algorithm,
        ..Query::new(s.start, s.goal)
    }
}

/// Runs every scenario once, checking each answer, and returns the allocations made.
fn run_all(
    grid: &Grid,
    scenarios: &[Scenario],
    algorithm: Algorithm,
    scratch: &mut Scratch,
    out: &mut Plan,
) -> u64 {
    let before = allocations();
    for s in scenarios {
        plan_reusing(grid, &query(s, algorithm), scratch, out)
            .unwrap_or_else(|e| panic!("{algorithm:?} {:?} -> {:?}: {e}", s.start, s.goal));
        assert!(
            matches_optimal(out.cost, s.optimal),
            "{algorithm:?} {:?} -> {:?}: cost {} against optimum {}",
            s.start,
            s.goal,
            out.cost,
            s.optimal
        );
    }
    allocations() - before
}

#[test]
fn the_allocator_counts_this_threads_allocations() {
    // Guards the test below against a counter that never moves.
    let before = allocations();
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(16));
    drop(v);
    assert_eq!(allocations() - before, 1);
}

#[test]
fn optimal_queries_allocate_nothing_after_warm_up() {
    for name in ["Paris_1_512", "maze512-4-6", "random512-40-0", "arena"] {
        let (grid, scenarios) = load(name, 60);
        for algorithm in [Algorithm::AStar, Algorithm::Jps, Algorithm::Dijkstra] {
            let mut scratch = Scratch::default();
            let mut out = Plan::default();
            // Warm-up: the arrays, open-list buckets and both path buffers reach their size.
            run_all(&grid, &scenarios, algorithm, &mut scratch, &mut out);
            run_all(&grid, &scenarios, algorithm, &mut scratch, &mut out);
            let made = run_all(&grid, &scenarios, algorithm, &mut scratch, &mut out);
            assert_eq!(
                made,
                0,
                "{name}: {algorithm:?} made {made} allocations over {} queries after warm-up",
                scenarios.len()
            );
        }
    }
}

#[test]
fn search_memory_stays_within_twelve_bytes_per_cell() {
    assert_eq!(BYTES_PER_CELL, 10, "a 2-byte stamp and an 8-byte cost");
    for name in MAPS {
        let (grid, scenarios) = load(name, 40);
        let cells = grid.width() as usize * grid.height() as usize;
        let padded = (grid.width() as usize + 2) * (grid.height() as usize + 2);
        for algorithm in [Algorithm::AStar, Algorithm::Jps] {
            let mut scratch = Scratch::default();
            let mut out = Plan::default();
            run_all(&grid, &scenarios, algorithm, &mut scratch, &mut out);
            let total = scratch.memory_bytes();
            let open_and_path = total - BYTES_PER_CELL * padded;
            assert!(
                total >= BYTES_PER_CELL * padded,
                "{name}: the per-cell arrays cover the padded grid"
            );
            // The one-cell border and a few kilobytes of open-list chunks dominate on the small
            // maps (37 x 37 to 81 x 65); the promise is about the maps where memory matters.
            if cells >= 256 * 256 {
                let per_cell = total as f64 / cells as f64;
                assert!(
                    per_cell <= 12.0,
                    "{name}: {algorithm:?} holds {total} bytes, {per_cell:.2} per cell \
                     ({open_and_path} in the open list and path buffer)"
                );
            }
        }
    }
}
