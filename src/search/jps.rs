//! Jump Point Search (Harabor & Grastien, AAAI 2011) for 8-neighbour uniform-cost grids where
//! diagonal steps never cut corners.
//!
//! JPS expands only "jump points" — cells where an optimal path may have to turn — and skips the
//! straight and diagonal runs between them, which on open maps removes most of A*'s work while
//! staying optimal.
//!
//! # Rules without corner cutting
//! Forbidding corner cuts (a diagonal needs both orthogonal cells free) changes the original
//! rules, which assumed corners could be cut:
//! - **Diagonal moves have no forced neighbours.** An obstacle beside a diagonal run cannot make
//!   a cell reachable only through the run's cell, because the run itself may not pass it.
//!   A node reached diagonally (say NE) continues N, E and NE.
//! - **Straight moves are forced at the end of a wall.** Moving E into cell c, the cell N of c is
//!   forced when it is free but the cell NW of c (behind it) is blocked: coming from the west, N
//!   of c cannot be reached diagonally (that would cut the blocked NW corner), so the optimal way
//!   there turns at c. The node then continues E, N and NE (likewise S and SE below).
//! - **A diagonal run stops at a cell from which a straight run finds a jump point**, as usual.
//!
//! # Speed
//! Horizontal runs are scanned 64 cells at a time on the bitset (the block-based jumping of
//! "Improving Jump Point Search", Harabor & Grastien, ICAPS 2014): one word each of the row and
//! of the rows above and below gives every forced cell and the first obstacle at once. Vertical
//! runs are scanned the same way on the grid's transposed (column-major) copy.
//!
//! Costs are exact ([`Cost`]) and the open list is the radix heap of the A*, so JPS returns the
//! same optimal cost as A*. The path is expanded back to the full cell sequence.

use super::astar::{Counts, Outcome};
use super::cost::Cost;
use super::jump_table::{components, is_far, JumpTable};
use super::moves::{Direction, MoveTable};
use super::open_list::Entry;
use super::scratch::Scratch;
use super::stop::Stop;
use super::Heuristic;
use crate::grid::{Cell, Grid};

const N: u8 = 1 << Direction::N as u8;
const E: u8 = 1 << Direction::E as u8;
const S: u8 = 1 << Direction::S as u8;
const W: u8 = 1 << Direction::W as u8;
const NE: u8 = 1 << Direction::NE as u8;
const SE: u8 = 1 << Direction::SE as u8;
const SW: u8 = 1 << Direction::SW as u8;
const NW: u8 = 1 << Direction::NW as u8;

/// The directions a node continues in, given the direction it was reached by and which of its
/// neighbours are free (`free`, in [`Grid::neighbour_mask`] order). Legality (the corner rule)
/// is applied by the caller.
fn successors(reached_by: Direction, free: u8) -> u8 {
    let has = |bit: u8| free & bit != 0;
    match reached_by {
        Direction::E => {
            E | if has(N) && !has(NW) { N | NE } else { 0 }
                | if has(S) && !has(SW) { S | SE } else { 0 }
        }
        Direction::W => {
            W | if has(N) && !has(NE) { N | NW } else { 0 }
                | if has(S) && !has(SE) { S | SW } else { 0 }
        }
        Direction::S => {
            S | if has(W) && !has(NW) { W | SW } else { 0 }
                | if has(E) && !has(NE) { E | SE } else { 0 }
        }
        Direction::N => {
            N | if has(W) && !has(SW) { W | NW } else { 0 }
                | if has(E) && !has(SE) { E | NE } else { 0 }
        }
        Direction::NE => N | E | NE,
        Direction::SE => S | E | SE,
        Direction::SW => S | W | SW,
        Direction::NW => N | W | NW,
    }
}

/// Whether a cell entered by the straight move `d` is a jump point: a wall beside the run ends
/// there (`free` is the cell's [`Grid::neighbour_mask`]).
pub(super) fn is_forced(d: Direction, free: u8) -> bool {
    successors(d, free) != 1 << d as u8
}

/// Where the jumps from a cell land: scanned online, or looked up in a [`JumpTable`].
trait Jumps {
    /// First jump point (or the goal) strictly beyond `from` along the straight direction `d`.
    fn straight(&self, from: usize, d: Direction) -> Option<usize>;
    /// First jump point (or the goal) along the diagonal `d` from `from`.
    fn diagonal(&self, from: usize, d: Direction) -> Option<usize>;
}

/// The grid seen by the online jump functions.
struct Jumper<'a> {
    grid: &'a Grid,
    moves: &'a MoveTable,
    stride: usize,
    goal: usize,
    /// The goal's index in the transposed layout.
    goal_transposed: usize,
}

impl<'a> Jumper<'a> {
    fn new(grid: &'a Grid, moves: &'a MoveTable, goal: usize) -> Self {
        Self {
            grid,
            moves,
            stride: grid.stride(),
            goal,
            goal_transposed: grid.transposed_index(goal),
        }
    }

    /// First jump point after `from` scanning towards higher indices of a bit layout in which
    /// the neighbouring lines are `s` apart: east along a row (`s` = row stride), or south down
    /// a column of the transposed layout (`s` = column stride). One 64-bit window each of the
    /// line and of the lines beside it gives every forced cell and the first obstacle at once.
    fn scan_forward(
        &self,
        from: usize,
        s: usize,
        goal: usize,
        window: impl Fn(usize) -> u64,
    ) -> Option<usize> {
        let mut p = from + 1;
        loop {
            let line = window(p);
            // Forced: free beside the cell while the cell behind that one is blocked.
            let forced =
                (window(p - s) & !window(p - s - 1)) | (window(p + s) & !window(p + s - 1));
            let goal_bit = if goal >= p && goal - p < 64 {
                1u64 << (goal - p)
            } else {
                0
            };
            let stop = (forced & line) | goal_bit;
            let (first_stop, first_wall) = (stop.trailing_zeros(), (!line).trailing_zeros());
            if first_stop < first_wall {
                return Some(p + first_stop as usize);
            }
            if first_wall < 64 {
                return None;
            }
            p += 64;
        }
    }

    /// Like [`scan_forward`](Self::scan_forward) towards lower indices: west, or north.
    fn scan_backward(
        &self,
        from: usize,
        s: usize,
        goal: usize,
        window: impl Fn(usize) -> u64,
    ) -> Option<usize> {
        let mut p = from - 1;
        loop {
            let line = window(p);
            let forced =
                (window(p - s) & !window(p - s + 1)) | (window(p + s) & !window(p + s + 1));
            let goal_bit = if goal <= p && p - goal < 64 {
                1u64 << (p - goal)
            } else {
                0
            };
            let stop = (forced & line) | goal_bit;
            let (first_stop, first_wall) = (stop.trailing_zeros(), (!line).trailing_zeros());
            if first_stop < first_wall {
                return Some(p - first_stop as usize);
            }
            if first_wall < 64 {
                return None;
            }
            p -= 64;
        }
    }

    /// First jump point strictly east of `from` on its row, if any.
    fn east(&self, from: usize) -> Option<usize> {
        self.scan_forward(from, self.stride, self.goal, |i| self.grid.bits_from(i))
    }

    /// First jump point strictly west of `from` on its row, if any.
    fn west(&self, from: usize) -> Option<usize> {
        self.scan_backward(from, self.stride, self.goal, |i| self.grid.bits_before(i))
    }

    /// First jump point strictly south (`down`) or north of `from` in its column, scanned on the
    /// grid's transposed bitset.
    fn vertical(&self, from: usize, down: bool) -> Option<usize> {
        let g = self.grid;
        let (t, s, goal) = (
            g.transposed_index(from),
            g.column_stride(),
            self.goal_transposed,
        );
        let found = if down {
            self.scan_forward(t, s, goal, |i| g.column_bits_from(i))
        } else {
            self.scan_backward(t, s, goal, |i| g.column_bits_before(i))
        };
        found.map(|t| g.untransposed_index(t))
    }
}

impl Jumps for Jumper<'_> {
    fn straight(&self, from: usize, d: Direction) -> Option<usize> {
        match d {
            Direction::E => self.east(from),
            Direction::W => self.west(from),
            Direction::N => self.vertical(from, false),
            Direction::S => self.vertical(from, true),
            _ => unreachable!("straight() takes a straight direction"),
        }
    }

    /// First jump point along the diagonal `d` from `from`, if any: the goal, or a cell from
    /// which one of the two straight components finds a jump point.
    fn diagonal(&self, from: usize, d: Direction) -> Option<usize> {
        let (horizontal, vertical) = components(d);
        let bit = 1u8 << d as u8;
        let offset = self.moves.offsets[d as usize];
        let mut p = from;
        loop {
            if self.moves.legal[self.grid.neighbour_mask(p) as usize] & bit == 0 {
                return None;
            }
            p = (p as isize + offset) as usize;
            if p == self.goal
                || self.straight(p, horizontal).is_some()
                || self.straight(p, vertical).is_some()
            {
                return Some(p);
            }
        }
    }
}

/// The jumps looked up in a map's [`JumpTable`]; only the goal is checked here. `FAR_RUNS` is
/// whether the table has [far](is_far) entries (a side over [`JumpTable::MAX_RUN`] cells); on
/// all other maps the far branch is compiled out, leaving the lookups exactly as they were.
struct TableJumper<'a, const FAR_RUNS: bool> {
    table: &'a JumpTable,
    offsets: [isize; 8],
    stride: usize,
    goal: usize,
    /// The goal's padded column and row.
    goal_x: usize,
    goal_y: usize,
}

impl<'a, const FAR_RUNS: bool> TableJumper<'a, FAR_RUNS> {
    fn new(table: &'a JumpTable, moves: &MoveTable, stride: usize, goal: usize) -> Self {
        Self {
            table,
            offsets: moves.offsets,
            stride,
            goal,
            goal_x: goal % stride,
            goal_y: goal / stride,
        }
    }

    /// How many steps along `d` from `from` the goal lies, if it lies on that ray at all.
    #[inline(always)]
    fn goal_steps(&self, from: usize, d: Direction) -> Option<usize> {
        let (x, y) = (from % self.stride, from / self.stride);
        match d {
            Direction::E => (y == self.goal_y && self.goal_x > x).then(|| self.goal_x - x),
            Direction::W => (y == self.goal_y && self.goal_x < x).then(|| x - self.goal_x),
            Direction::S => (x == self.goal_x && self.goal_y > y).then(|| self.goal_y - y),
            Direction::N => (x == self.goal_x && self.goal_y < y).then(|| y - self.goal_y),
            _ => None,
        }
    }

    #[inline(always)]
    fn step(&self, from: usize, d: Direction, k: usize) -> usize {
        (from as isize + self.offsets[d as usize] * k as isize) as usize
    }

    /// [`Jumps::straight`] from a cell whose entry is [far](is_far): the goal if it lies within
    /// the run's first `MAX_RUN` steps, else whatever the lookup `MAX_RUN` steps on finds.
    #[cold]
    #[inline(never)]
    fn straight_far(&self, from: usize, d: Direction) -> Option<usize> {
        let run = JumpTable::MAX_RUN as usize;
        if self.goal_steps(from, d).is_some_and(|j| j <= run) {
            return Some(self.goal);
        }
        self.straight(self.step(from, d, run), d)
    }
}

impl<const FAR_RUNS: bool> Jumps for TableJumper<'_, FAR_RUNS> {
    #[inline(always)]
    fn straight(&self, from: usize, d: Direction) -> Option<usize> {
        let distance = self.table.get(from, d);
        if FAR_RUNS && is_far(distance) {
            return self.straight_far(from, d);
        }
        if let Some(j) = self.goal_steps(from, d) {
            if j <= distance.unsigned_abs() as usize {
                return Some(self.goal);
            }
        }
        (distance > 0).then(|| self.step(from, d, distance as usize))
    }

    /// Diagonal entries are never [far](is_far): no map in the table's size has a side that long.
    #[inline(always)]
    fn diagonal(&self, from: usize, d: Direction) -> Option<usize> {
        let distance = self.table.get(from, d);
        debug_assert!(!is_far(distance), "a diagonal run longer than MAX_RUN");
        let reach = distance.unsigned_abs() as usize;
        // Steps towards the goal along each axis of `d`; both positive when the goal lies in
        // the quadrant the run heads into.
        let (x, y) = (from % self.stride, from / self.stride);
        let along_x = (self.goal_x as isize - x as isize) * d.dx() as isize;
        let along_y = (self.goal_y as isize - y as isize) * d.dy() as isize;
        if along_x > 0 && along_y > 0 {
            let m = along_x.min(along_y) as usize;
            if m <= reach {
                // At step m the run crosses the goal's row or column: the only cell from which
                // a straight run can see the goal.
                let p = self.step(from, d, m);
                let (horizontal, vertical) = components(d);
                let sees_goal = if along_x == along_y {
                    true // p is the goal
                } else if along_y < along_x {
                    self.straight(p, horizontal) == Some(self.goal)
                } else {
                    self.straight(p, vertical) == Some(self.goal)
                };
                if sees_goal || m == reach && distance > 0 {
                    return Some(p);
                }
            }
        }
        (distance > 0).then(|| self.step(from, d, reach))
    }
}

/// Steps from `from` to `to` along direction `d` (they lie on one line): the column
/// difference for horizontal moves, the row difference for all others.
fn steps_between(from: usize, to: usize, d: Direction, stride: usize) -> u32 {
    match d {
        Direction::E | Direction::W => from.abs_diff(to) as u32,
        _ => (from / stride).abs_diff(to / stride) as u32,
    }
}

/// Runs JPS from `start` to `goal` (free on-map cells) with the octile heuristic, on the map's
/// [`JumpTable`] when it has one and with online scans otherwise.
#[allow(clippy::too_many_arguments)] // the search's inputs, each used in the hot loop
pub(crate) fn jps(
    grid: &Grid,
    jump_table: Option<&JumpTable>,
    moves: &MoveTable,
    start: Cell,
    goal: Cell,
    scratch: &mut Scratch,
    stop: &Stop,
    counts: &mut Counts,
) -> Outcome {
    let stride = grid.stride();
    let goal_index = grid.padded_index(goal);
    match jump_table {
        Some(table) if table.has_far_runs() => {
            let jumper = TableJumper::<true>::new(table, moves, stride, goal_index);
            search(grid, moves, &jumper, start, goal, scratch, stop, counts)
        }
        Some(table) => {
            let jumper = TableJumper::<false>::new(table, moves, stride, goal_index);
            search(grid, moves, &jumper, start, goal, scratch, stop, counts)
        }
        None => {
            let jumper = Jumper::new(grid, moves, goal_index);
            search(grid, moves, &jumper, start, goal, scratch, stop, counts)
        }
    }
}

/// The search loop, one copy per kind of [`Jumps`].
#[allow(clippy::too_many_arguments)]
fn search(
    grid: &Grid,
    moves: &MoveTable,
    jumper: &impl Jumps,
    start: Cell,
    goal: Cell,
    scratch: &mut Scratch,
    stop: &Stop,
    counts: &mut Counts,
) -> Outcome {
    scratch.begin(grid.padded_len());
    let stride = grid.stride();
    let start_index = grid.padded_index(start);
    let goal_index = grid.padded_index(goal);
    let (goal_x, goal_y) = (goal_index % stride, goal_index / stride);
    let f_at = |g: Cost, p: usize| {
        Heuristic::Octile.f(
            g,
            (p % stride).abs_diff(goal_x) as u32,
            (p / stride).abs_diff(goal_y) as u32,
        )
    };

    scratch.reach(start_index, Cost::ZERO, 0);
    scratch
        .open
        .push(f_at(Cost::ZERO, start_index), start_index as u32);
    counts.generated += 1;

    // Deliberately kept apart from A*'s loop (`astar::search`), which has the same head and relax
    // step: sharing both through `#[inline(always)]` helpers cost +1.1 % / +1.2 % instructions
    // here (callgrind, `plan_view` inclusive, Paris_1_512 / random512-20-0, 2026-12-15), over the
    // 1 % budget — spills in `plan_view`, where both copies of this loop inline.
    while let Some(Entry { cell, .. }) = scratch.open.pop() {
        let cell = cell as usize;
        if scratch.is_closed(cell) {
            continue; // a stale duplicate
        }
        if cell == goal_index {
            let buffer = std::mem::take(&mut scratch.path);
            return Outcome::Found(reconstruct(
                grid,
                moves,
                scratch,
                start_index,
                goal_index,
                buffer,
            ));
        }
        scratch.close(cell);
        counts.expanded += 1;
        if counts.expanded % Stop::CHECK_EVERY == 1 {
            if let Some(reason) = stop.check() {
                return Outcome::Stopped(reason);
            }
        }
        let g = scratch.cost(cell);
        let free = grid.neighbour_mask(cell);
        let mut dirs = moves.legal[free as usize];
        if cell != start_index {
            dirs &= successors(Direction::ALL[scratch.direction(cell) as usize], free);
        }
        while dirs != 0 {
            let d = Direction::ALL[dirs.trailing_zeros() as usize];
            dirs &= dirs - 1;
            let found = if d.is_diagonal() {
                jumper.diagonal(cell, d)
            } else {
                jumper.straight(cell, d)
            };
            let Some(next) = found else { continue };
            let k = steps_between(cell, next, d, stride);
            let next_g = g + if d.is_diagonal() {
                Cost::new(0, k)
            } else {
                Cost::new(k, 0)
            };
            if scratch.is_seen(next)
                && (scratch.is_closed(next) || next_g.value() >= scratch.cost(next).value())
            {
                continue;
            }
            scratch.reach(next, next_g, d as u32);
            scratch.open.push(f_at(next_g, next), next as u32);
            counts.generated += 1;
        }
    }
    Outcome::Exhausted
}

/// The full cell path: each jump point's segment is walked back cell by cell along the direction
/// that reached it, until a reached cell whose cost plus the walked distance equals the jump
/// point's cost — its parent, or a cell that is just as good a parent. Costs are exact, so that
/// test never errs.
fn reconstruct(
    grid: &Grid,
    moves: &MoveTable,
    scratch: &Scratch,
    start: usize,
    goal: usize,
    mut path: Vec<Cell>,
) -> Vec<Cell> {
    path.clear();
    path.push(grid.cell_at(goal));
    let mut jump_point = goal;
    while jump_point != start {
        let d = Direction::ALL[scratch.direction(jump_point) as usize];
        let step = if d.is_diagonal() {
            Cost::DIAGONAL
        } else {
            Cost::STRAIGHT
        };
        let target = scratch.cost(jump_point);
        let mut walked = Cost::ZERO;
        let mut p = jump_point;
        loop {
            p = (p as isize - moves.offsets[d as usize]) as usize;
            walked = walked + step;
            path.push(grid.cell_at(p));
            if scratch.is_seen(p) && scratch.cost(p) + walked == target {
                break;
            }
        }
        jump_point = p;
    }
    path.reverse();
    path
}

#[cfg(test)]
#[path = "jps_tests.rs"]
mod tests;
