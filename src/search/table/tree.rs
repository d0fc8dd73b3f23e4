//! One-to-many shortest paths: a Dijkstra search from one root that stops once every target
//! is settled, leaving its shortest-path tree in the [`Scratch`] for the paths to be read back.
//!
//! On a uniform grid the costs are exact ([`Cost`]) and the open list is the A*'s radix heap
//! (Dijkstra pops non-decreasing keys, all it needs), so a settled target's cost is the very
//! `Cost` every optimal A* path to it has: the same straight and diagonal step counts.
//!
//! On a cost layer a move costs its length times the factor of the cell it enters (Smac 2D's
//! model, `costed.rs`). A *reverse* search — rooted at a destination, to answer a column of the
//! table — walks the forward moves backwards, so like the backward half of the bidirectional
//! planner (`general.rs`) its edge from `a` to `b` mirrors the forward move `b → a` and pays the
//! factor of `a`, the cell the forward move enters. The grid's moves themselves are symmetric (a
//! diagonal needs the same two orthogonal cells free either way), so both directions see the
//! same graph and a reverse tree's path, read backwards, is a forward path of the same cost.
//! The weights are the cost-aware A*'s, rounded to its power-of-two quantum and summed as whole
//! quanta in its one-word labels (`costed.rs` explains why the sums are then exact), so a tree
//! and an A* search rank paths alike; the table's entry is then read along the tree's path with
//! unrounded weights, as `/plan` reports its `path_cost`.

use super::super::cost::Cost;
use super::super::costed::Quantum;
use super::super::moves::{Direction, MoveTable};
use super::super::open_list::Entry;
use super::super::scratch::Scratch;
use super::super::stop::{Stop, StopReason};
use crate::grid::{Cell, CostLayer, Grid};

/// Which way a tree's edges run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Orientation {
    /// From the root (a source) outwards: the cost to each target.
    Forward,
    /// Into the root (a destination): the cost from each target.
    Reverse,
}

/// What is shared by every search of one table: the grid, its moves and weights, and which
/// cells are targets.
pub(crate) struct Trees<'a> {
    pub grid: &'a Grid,
    pub moves: MoveTable,
    /// Move weights by cost byte entered, straight then diagonal; `None` on a uniform grid.
    /// They are the cost-aware A*'s rounded weights, counted in quanta (see
    /// [`costed`](crate::search::costed)): the same tree ties, and exact sums.
    pub weights: Option<(&'a CostLayer, Box<[[u64; 256]; 2]>)>,
    pub orientation: Orientation,
    /// Per padded cell: whether it is a target (1) or not (0).
    is_target: Vec<u8>,
    /// Distinct free targets: how many settled cells end a search.
    distinct_targets: usize,
}

impl<'a> Trees<'a> {
    /// The searches toward `targets` (free cells on the map; blocked ones are never settled
    /// and must not be passed).
    pub fn new(
        grid: &'a Grid,
        moves: MoveTable,
        costs: Option<(&'a CostLayer, f64)>,
        orientation: Orientation,
        targets: impl Iterator<Item = Cell>,
    ) -> Self {
        let mut is_target = vec![0u8; grid.padded_len()];
        let mut distinct_targets = 0;
        for cell in targets {
            let i = grid.padded_index(cell);
            distinct_targets += usize::from(is_target[i] == 0);
            is_target[i] = 1;
        }
        let weights = costs.map(|(layer, multiplier)| {
            let quantum = Quantum::for_search(grid, multiplier);
            let table = |length: f64| quantum.weights(length, multiplier);
            (
                layer,
                Box::new([table(1.0), table(std::f64::consts::SQRT_2)]),
            )
        });
        Self {
            grid,
            moves,
            weights,
            orientation,
            is_target,
            distinct_targets,
        }
    }

    /// A search that settles everything reachable: no targets, no early stop (what the cells
    /// reachable from a point are, for the nearest free cell that is reachable).
    pub fn flood(grid: &'a Grid, moves: MoveTable) -> Self {
        Self {
            distinct_targets: usize::MAX,
            ..Self::new(grid, moves, None, Orientation::Forward, std::iter::empty())
        }
    }

    /// Whether the last search (from any root) settled `cell`, an on-map cell.
    pub fn settled(&self, scratch: &Scratch, cell: Cell) -> bool {
        scratch.was_closed(self.grid.padded_index(cell))
    }

    /// Searches from `root` (a free cell) until every target is settled or nothing is left;
    /// returns the number of cells expanded. Afterwards [`cost`](Self::cost) and
    /// [`path`](Self::path) read the tree, until the scratch's next search.
    pub fn grow(&self, root: Cell, scratch: &mut Scratch, stop: &Stop) -> Result<u64, StopReason> {
        match &self.weights {
            None => self.grow_uniform(root, scratch, stop),
            Some((layer, weights)) => self.grow_weighted(root, layer, weights, scratch, stop),
        }
    }

    fn grow_uniform(
        &self,
        root: Cell,
        scratch: &mut Scratch,
        stop: &Stop,
    ) -> Result<u64, StopReason> {
        let grid = self.grid;
        scratch.begin(grid.padded_len());
        let steps = Direction::ALL.map(|d| match d.is_diagonal() {
            true => Cost::DIAGONAL,
            false => Cost::STRAIGHT,
        });
        let root = grid.padded_index(root);
        scratch.reach(root, Cost::ZERO, 0);
        scratch.open.push(0.0, root as u32);
        let (mut left, mut expanded) = (self.distinct_targets, 0u64);
        if left == 0 {
            return Ok(0);
        }
        while let Some(Entry { cell, .. }) = scratch.open.pop() {
            let cell = cell as usize;
            if scratch.is_closed(cell) {
                continue; // a stale duplicate of a cell already settled at lower cost
            }
            scratch.close(cell);
            expanded += 1;
            if self.is_target[cell] != 0 {
                left -= 1;
                if left == 0 {
                    break;
                }
            }
            if expanded % Stop::CHECK_EVERY == 1 {
                if let Some(reason) = stop.check() {
                    return Err(reason);
                }
            }
            let g = scratch.cost(cell);
            let mut legal = self.moves.legal[grid.neighbour_mask(cell) as usize];
            while legal != 0 {
                let d = legal.trailing_zeros() as usize;
                legal &= legal - 1;
                let next = (cell as isize + self.moves.offsets[d]) as usize;
                let next_g = g + steps[d];
                if scratch.is_seen(next)
                    && (scratch.is_closed(next) || next_g.value() >= scratch.cost(next).value())
                {
                    continue;
                }
                scratch.reach(next, next_g, d as u32);
                scratch.open.push(next_g.value(), next as u32);
            }
        }
        Ok(expanded)
    }

    fn grow_weighted(
        &self,
        root: Cell,
        layer: &CostLayer,
        weights: &[[u64; 256]; 2],
        scratch: &mut Scratch,
        stop: &Stop,
    ) -> Result<u64, StopReason> {
        let grid = self.grid;
        scratch.begin_costed(grid.padded_len());
        let costs = layer.costs();
        let width = layer.width() as usize;
        let stride = grid.stride();
        // The layer is unpadded: padded (x, y) is layer (x − 1, y − 1).
        let layer_index = |padded: usize| (padded / stride - 1) * width + (padded % stride - 1);
        let kind = Direction::ALL.map(|d| usize::from(d.is_diagonal()));
        let reverse = self.orientation == Orientation::Reverse;
        let root = grid.padded_index(root);
        let mut labels = scratch.costed.view();
        let open = &mut scratch.open;
        labels.open(root, labels.open_word(0), 0);
        open.push_key(0, root as u32);
        let (mut left, mut expanded) = (self.distinct_targets, 0u64);
        if left == 0 {
            return Ok(0);
        }
        while let Some(Entry { cell, .. }) = open.pop() {
            let cell = cell as usize;
            // `None`: a stale duplicate of a cell already settled.
            let Some(g) = labels.open_g(cell) else {
                continue;
            };
            labels.close(cell);
            expanded += 1;
            if self.is_target[cell] != 0 {
                left -= 1;
                if left == 0 {
                    break;
                }
            }
            if expanded % Stop::CHECK_EVERY == 1 {
                if let Some(reason) = stop.check() {
                    return Err(reason);
                }
            }
            // A reverse edge pays for entering the cell it comes from (the mirrored forward move).
            let here = usize::from(costs[layer_index(cell)]);
            let mut legal = self.moves.legal[grid.neighbour_mask(cell) as usize];
            while legal != 0 {
                let d = legal.trailing_zeros() as usize;
                legal &= legal - 1;
                let next = (cell as isize + self.moves.offsets[d]) as usize;
                let entered = if reverse {
                    here
                } else {
                    usize::from(costs[layer_index(next)])
                };
                let next_g = g + weights[kind[d]][entered];
                let word = labels.open_word(next_g);
                if labels.no_better(next, word) {
                    continue;
                }
                labels.open(next, word, d);
                open.push_key(next_g, next as u32);
            }
        }
        Ok(expanded)
    }

    /// The exact cost to `target` on a uniform grid, when the last search settled it.
    pub fn cost(&self, scratch: &Scratch, target: Cell) -> Option<Cost> {
        let i = self.grid.padded_index(target);
        scratch.was_closed(i).then(|| scratch.cost(i))
    }

    /// The tree path between `root` (of the last search) and `target` in the forward
    /// direction (source first), written into `path`; `false` when the last search did not
    /// settle `target`. O(path length): the tree stores each cell's parent direction.
    pub fn path(&self, scratch: &Scratch, root: Cell, target: Cell, path: &mut Vec<Cell>) -> bool {
        path.clear();
        let grid = self.grid;
        let root = grid.padded_index(root);
        let mut cell = grid.padded_index(target);
        if !scratch.was_closed(cell) {
            return false;
        }
        path.push(target);
        while cell != root {
            // Only a stale label (a target left from an earlier search) can lead past the
            // map's cells without meeting the root.
            if path.len() > grid.padded_len() {
                path.clear();
                return false;
            }
            let d = match self.weights {
                None => scratch.direction(cell) as usize,
                Some(_) => scratch.costed.direction(cell),
            };
            cell = (cell as isize - self.moves.offsets[d]) as usize;
            path.push(grid.cell_at(cell));
        }
        if self.orientation == Orientation::Forward {
            path.reverse();
        }
        true
    }
}
