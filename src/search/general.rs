//! The general planner: every element of the paper's improved A*, switchable one by one.
//!
//! It handles what the fast optimal A* ([`super::astar`]) does not: 16-neighbour moves and the
//! 16-neighbour 8-direction pruning, the paper's corner rule, weighted and adaptive heuristics,
//! the turn penalty, bidirectional search, and a sorted-list open list for the paper's baseline.
//! Costs are `f64` here (knight moves add √5), and the open list is a binary min-heap ordered on
//! `f` with ties toward larger `g`: with inconsistent evaluation functions `f` is not monotone,
//! so the radix heap of the fast path does not apply.
//!
//! On a cost layer each move's length is multiplied by the factor of the cell the FORWARD move
//! enters (Smac 2D's model, see `costed.rs`). The backward search of bidirectional mode walks
//! the forward moves in reverse, so its edge from `a` to `b` mirrors the forward move `b → a` and
//! costs `a`'s factor: both halves then measure the same forward path, and a meeting's
//! `g_forward + g_backward` is that path's cost.

use super::adaptive::{AdaptiveWeight, ObstacleSums};
use super::astar::Counts;
use super::costed::factor;
use super::moves16::{is_legal, move_count, toward_target, Move, MOVES};
use super::options::{turn_penalty_for_angle, Meeting, OpenListKind, TurnPenalty, Weight};
use super::stop::{Stop, StopReason};
use super::{Heuristic, Neighborhood, Query};
use crate::grid::{Cell, CostLayer, Grid};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

const GENERATION_SHIFT: u32 = 5;
const CLOSED_BIT: u32 = 1 << 4;
const DIRECTION_MASK: u32 = 0x0F;

#[derive(Debug, Clone, Copy)]
struct Item {
    f: f64,
    g: f64,
    cell: u32,
}

impl PartialEq for Item {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Item {
    /// Greater pops first: smaller `f`, then larger `g`, then the smaller cell index.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&other.g))
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

/// The open list of one search direction.
#[derive(Debug, Default)]
struct Open {
    kind: OpenListKind,
    heap: BinaryHeap<Item>,
    /// Sorted so that the best item is last; insertion is O(n), as in a list-based A*.
    list: Vec<Item>,
}

impl Open {
    fn reset(&mut self, kind: OpenListKind) {
        self.kind = kind;
        self.heap.clear();
        self.list.clear();
    }

    fn push(&mut self, item: Item) {
        match self.kind {
            OpenListKind::Heap => self.heap.push(item),
            OpenListKind::List => {
                let at = self.list.partition_point(|x| x < &item);
                self.list.insert(at, item);
            }
        }
    }

    fn pop(&mut self) -> Option<Item> {
        match self.kind {
            OpenListKind::Heap => self.heap.pop(),
            OpenListKind::List => self.list.pop(),
        }
    }

    fn min_f(&self) -> Option<f64> {
        match self.kind {
            OpenListKind::Heap => self.heap.peek().map(|i| i.f),
            OpenListKind::List => self.list.last().map(|i| i.f),
        }
    }

    fn memory_bytes(&self) -> usize {
        (self.heap.capacity() + self.list.capacity()) * std::mem::size_of::<Item>()
    }
}

/// Search memory of one direction, reused between queries through generation stamps.
#[derive(Debug, Default)]
struct Side {
    generation: u32,
    stamps: Vec<u32>,
    costs: Vec<f64>,
    open: Open,
}

impl Side {
    fn begin(&mut self, padded_len: usize, kind: OpenListKind) {
        if self.stamps.len() < padded_len {
            self.stamps.resize(padded_len, 0);
            self.costs.resize(padded_len, 0.0);
        }
        if self.generation == u32::MAX >> GENERATION_SHIFT {
            self.stamps.fill(0);
            self.generation = 0;
        }
        self.generation += 1;
        self.open.reset(kind);
    }
    fn seen(&self, i: usize) -> bool {
        self.stamps[i] >> GENERATION_SHIFT == self.generation
    }
    fn closed(&self, i: usize) -> bool {
        self.stamps[i] & !DIRECTION_MASK == self.generation << GENERATION_SHIFT | CLOSED_BIT
    }
    fn direction(&self, i: usize) -> usize {
        (self.stamps[i] & DIRECTION_MASK) as usize
    }
    fn reach(&mut self, i: usize, g: f64, direction: usize) {
        self.stamps[i] = self.generation << GENERATION_SHIFT | direction as u32;
        self.costs[i] = g;
    }
    fn close(&mut self, i: usize) {
        self.stamps[i] |= CLOSED_BIT;
    }
}

/// Memory of the general planner: per-cell labels and an open list for each search direction.
#[derive(Debug, Default)]
pub struct GeneralScratch {
    sides: [Side; 2],
}

impl GeneralScratch {
    /// Whether the last one-directional search closed the cell at padded index `i`
    /// ([`Reached`](super::Reached) reads it after a search that found no path).
    pub(crate) fn closed_forward(&self, i: usize) -> bool {
        let side = &self.sides[0];
        i < side.stamps.len() && side.closed(i)
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.sides
            .iter()
            .map(|s| s.stamps.capacity() * 4 + s.costs.capacity() * 8 + s.open.memory_bytes())
            .sum()
    }
}

/// What the general planner found.
#[derive(Debug, Default)]
pub(crate) struct GeneralResult {
    /// The path from start to goal, if found.
    pub path: Option<Vec<Cell>>,
    /// Why the search stopped early, if it did.
    pub stopped: Option<StopReason>,
    /// Node counts, forward then backward.
    pub counts: [Counts; 2],
    /// The cell where the two searches met.
    pub meeting: Option<Cell>,
    /// Whether the pruned 16-8 neighbourhood failed and all 16 moves were used instead.
    pub fallback_used: bool,
    /// Expanded cells, forward then backward, when the query asks to record them.
    pub expanded: [Vec<Cell>; 2],
}

/// Runs the general planner. With the 16-8 neighbourhood, an exhausted search is repeated with
/// all 16 moves — the pruned neighbourhood can miss paths that lead away from the target — and
/// the result says so.
///
/// `costs`, when given, is a layer of the grid's size whose costs weigh the moves.
pub(crate) fn search(
    grid: &Grid,
    costs: Option<&CostLayer>,
    query: &Query,
    scratch: &mut GeneralScratch,
    stop: &Stop,
) -> GeneralResult {
    let sums = matches!(query.weight, Weight::Adaptive(_)).then(|| ObstacleSums::new(grid));
    let weights = costs.map(|layer| Weights::new(layer, query.cost_travel_multiplier));
    let mut result = run(
        grid,
        query,
        query.neighborhood,
        scratch,
        stop,
        sums.as_ref(),
        weights.as_ref(),
    );
    if result.path.is_none()
        && result.stopped.is_none()
        && query.neighborhood == Neighborhood::SixteenEight
    {
        let mut first = result;
        result = run(
            grid,
            query,
            Neighborhood::Sixteen,
            scratch,
            stop,
            sums.as_ref(),
            weights.as_ref(),
        );
        result.fallback_used = true;
        for side in 0..2 {
            result.counts[side].expanded += first.counts[side].expanded;
            result.counts[side].generated += first.counts[side].generated;
            let mut expanded = std::mem::take(&mut first.expanded[side]);
            expanded.append(&mut result.expanded[side]);
            result.expanded[side] = expanded;
        }
    }
    result
}

/// A cost layer read for move weights: the factor of each cost byte, and the layer's costs.
struct Weights<'a> {
    factors: [f64; 256],
    costs: &'a [u8],
    width: usize,
}

impl<'a> Weights<'a> {
    fn new(layer: &'a CostLayer, multiplier: f64) -> Self {
        Self {
            factors: std::array::from_fn(|c| factor(multiplier, c as u8)),
            costs: layer.costs(),
            width: layer.width() as usize,
        }
    }

    /// The factor of entering `cell`.
    #[inline]
    fn of(&self, cell: Cell) -> f64 {
        self.factors[usize::from(self.costs[cell.y as usize * self.width + cell.x as usize])]
    }
}

/// Per-direction settings: where it starts, what it aims at, and its weight.
struct Direction {
    source: Cell,
    target: Cell,
    adaptive: Option<AdaptiveWeight>,
}

fn angle_degrees(a: (f64, f64), b: (f64, f64)) -> f64 {
    let norm = (a.0.hypot(a.1)) * (b.0.hypot(b.1));
    if norm == 0.0 {
        return 0.0;
    }
    ((a.0 * b.0 + a.1 * b.1) / norm)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn run(
    grid: &Grid,
    query: &Query,
    neighborhood: Neighborhood,
    scratch: &mut GeneralScratch,
    stop: &Stop,
    sums: Option<&ObstacleSums>,
    weights: Option<&Weights>,
) -> GeneralResult {
    let mut result = GeneralResult::default();
    let heuristic = query.effective_heuristic();
    let fixed_weight = match query.weight {
        Weight::Fixed(w) => w,
        _ => 1.0,
    };
    let bidirectional = query.bidirectional.is_some();
    let make = |source: Cell, target: Cell| Direction {
        source,
        target,
        adaptive: match query.weight {
            Weight::Adaptive(formula) => Some(AdaptiveWeight::new(source, target, formula)),
            _ => None,
        },
    };
    let dirs = [make(query.start, query.goal), make(query.goal, query.start)];
    let moves: &[Move] = &MOVES[..move_count(neighborhood)];
    let pruned = neighborhood == Neighborhood::SixteenEight;
    let padded_len = grid.padded_len();
    let sides_used = if bidirectional { 2 } else { 1 };

    let evaluate =
        |side: usize, g: f64, cell: Cell, parent: Cell, m: Move, incoming: Option<Move>| {
            let dir = &dirs[side];
            let dx = cell.x.abs_diff(dir.target.x) as f64;
            let dy = cell.y.abs_diff(dir.target.y) as f64;
            let h = heuristic.estimate(dx, dy);
            let w = match (&dir.adaptive, sums) {
                (Some(a), Some(s)) => a.weight(s, cell),
                _ => fixed_weight,
            };
            let t = match query.turn_penalty {
                None => 0.0,
                Some(TurnPenalty::Bearing) => {
                    let to_target = (
                        dir.target.x as f64 - parent.x as f64,
                        dir.target.y as f64 - parent.y as f64,
                    );
                    turn_penalty_for_angle(angle_degrees((m.dx as f64, m.dy as f64), to_target))
                }
                Some(TurnPenalty::Heading) => incoming.map_or(0.0, |i| {
                    turn_penalty_for_angle(angle_degrees(
                        (m.dx as f64, m.dy as f64),
                        (i.dx as f64, i.dy as f64),
                    ))
                }),
            };
            g + t + w * h
        };

    for (side, s) in scratch.sides.iter_mut().enumerate().take(sides_used) {
        s.begin(padded_len, query.open_list);
        let source = dirs[side].source;
        let i = grid.padded_index(source);
        s.reach(i, 0.0, 0);
        let dx = source.x.abs_diff(dirs[side].target.x) as f64;
        let dy = source.y.abs_diff(dirs[side].target.y) as f64;
        let w = match (&dirs[side].adaptive, sums) {
            (Some(a), Some(sm)) => a.weight(sm, source),
            _ => fixed_weight,
        };
        s.open.push(Item {
            f: w * heuristic.estimate(dx, dy),
            g: 0.0,
            cell: i as u32,
        });
        result.counts[side].generated += 1;
    }
    let source_index = [
        grid.padded_index(query.start),
        grid.padded_index(query.goal),
    ];

    // Best meeting so far, for the optimal stopping rule.
    let mut best: Option<(f64, usize)> = None;
    let mut turn = 0usize;
    loop {
        let side = if bidirectional { turn % 2 } else { 0 };
        turn += 1;
        if let (Some(Meeting::Optimal), Some((mu, meet))) = (query.bidirectional, best) {
            let done = (0..2).any(|s| scratch.sides[s].open.min_f().is_none_or(|f| f >= mu));
            if done {
                return finish(grid, scratch, &source_index, meet, true, result);
            }
        }
        let Some(item) = scratch.sides[side].open.pop() else {
            if let Some((_, meet)) = best {
                return finish(grid, scratch, &source_index, meet, true, result);
            }
            return result; // exhausted
        };
        let cell_index = item.cell as usize;
        let (this, other) = split(&mut scratch.sides, side);
        if this.closed(cell_index) {
            continue;
        }
        let cell = grid.cell_at(cell_index);
        if !bidirectional && cell == dirs[0].target {
            return finish(grid, scratch, &source_index, cell_index, false, result);
        }
        if bidirectional
            && other.seen(cell_index)
            && query.bidirectional == Some(Meeting::FirstMeeting)
        {
            return finish(grid, scratch, &source_index, cell_index, true, result);
        }
        this.close(cell_index);
        result.counts[side].expanded += 1;
        if query.record_expanded {
            result.expanded[side].push(cell);
        }
        if result.counts[side].expanded % Stop::CHECK_EVERY == 1 {
            if let Some(reason) = stop.check() {
                result.stopped = Some(reason);
                return result;
            }
        }
        let g = this.costs[cell_index];
        let incoming =
            (cell_index != source_index[side]).then(|| MOVES[this.direction(cell_index)]);
        let target = dirs[side].target;
        let d = (
            target.x as i64 - cell.x as i64,
            target.y as i64 - cell.y as i64,
        );
        for (k, &m) in moves.iter().enumerate() {
            if pruned && d != (0, 0) && !toward_target(m, d) {
                continue;
            }
            if !is_legal(grid, cell.x as i64, cell.y as i64, m, query.corner_rule) {
                continue;
            }
            let next = Cell::new(
                (cell.x as i64 + m.dx as i64) as u32,
                (cell.y as i64 + m.dy as i64) as u32,
            );
            let next_index = grid.padded_index(next);
            let step = match weights {
                None => m.cost,
                // Forward the move enters `next`; backward it mirrors the forward move
                // `next → cell`, which enters `cell`.
                Some(w) => m.cost * w.of(if side == 0 { next } else { cell }),
            };
            let next_g = g + step;
            if this.seen(next_index)
                && (this.closed(next_index) || next_g >= this.costs[next_index])
            {
                continue;
            }
            this.reach(next_index, next_g, k);
            result.counts[side].generated += 1;
            if bidirectional && other.seen(next_index) {
                match query.bidirectional {
                    Some(Meeting::FirstMeeting) => {
                        return finish(grid, scratch, &source_index, next_index, true, result);
                    }
                    _ => {
                        let mu = next_g + other.costs[next_index];
                        if best.is_none_or(|(b, _)| mu < b) {
                            best = Some((mu, next_index));
                        }
                    }
                }
            }
            let f = evaluate(side, next_g, next, cell, m, incoming);
            this.open.push(Item {
                f,
                g: next_g,
                cell: next_index as u32,
            });
        }
    }
}

fn split(sides: &mut [Side; 2], side: usize) -> (&mut Side, &mut Side) {
    let (a, b) = sides.split_at_mut(1);
    if side == 0 {
        (&mut a[0], &mut b[0])
    } else {
        (&mut b[0], &mut a[0])
    }
}

/// The chain of cells from `cell` back to the source of `side`.
fn chain(grid: &Grid, side: &Side, source: usize, cell: usize) -> Vec<Cell> {
    let mut out = vec![grid.cell_at(cell)];
    let mut at = grid.cell_at(cell);
    let mut index = cell;
    while index != source {
        let m = MOVES[side.direction(index)];
        at = Cell::new(
            (at.x as i64 - m.dx as i64) as u32,
            (at.y as i64 - m.dy as i64) as u32,
        );
        index = grid.padded_index(at);
        out.push(at);
    }
    out
}

fn finish(
    grid: &Grid,
    scratch: &GeneralScratch,
    source_index: &[usize; 2],
    meet: usize,
    bidirectional: bool,
    mut result: GeneralResult,
) -> GeneralResult {
    let mut path = chain(grid, &scratch.sides[0], source_index[0], meet);
    path.reverse();
    if bidirectional {
        let back = chain(grid, &scratch.sides[1], source_index[1], meet);
        path.extend_from_slice(&back[1..]);
        result.meeting = Some(grid.cell_at(meet));
    }
    result.path = Some(path);
    result
}

/// Whether the query needs the general planner rather than the fast optimal A*.
pub(crate) fn needed(query: &Query) -> bool {
    !matches!(query.neighborhood, Neighborhood::Four | Neighborhood::Eight)
        || query.corner_rule != super::CornerRule::NoCut
        || matches!(query.weight, Weight::Adaptive(_))
        || query.turn_penalty.is_some()
        || query.bidirectional.is_some()
        || query.open_list != OpenListKind::Heap
        || query.heuristic == Some(Heuristic::Manhattan)
            && query.neighborhood == Neighborhood::Eight
}
