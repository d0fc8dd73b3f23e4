//! Cost tables: the least cost from each of several sources to each of several destinations,
//! OSRM's `table` on an occupancy grid (a fleet manager's robot-to-task assignment input).
//!
//! Three ways to fill an `S × D` table, chosen by [`TableMethod`]:
//! - [`TableMethod::DijkstraPerSource`]: one Dijkstra from each source, stopped once every
//!   destination is settled (`tree.rs`): `S` searches, each at most one pass over the map.
//! - [`TableMethod::DijkstraPerDestination`]: one Dijkstra into each destination on the reverse
//!   graph (mirrored weights on a cost layer), when there are fewer destinations than sources.
//! - [`TableMethod::JpsPerPair`]: one Jump Point Search per pair, `S · D` searches, each far
//!   cheaper than a Dijkstra on open maps (on uniform 8-neighbour grids only).
//!
//! [`MethodChoice::Auto`] picks between the cheaper Dijkstra side and per-pair JPS by
//! measuring: it times one Dijkstra and a few JPS pairs ([`choose`]) and extrapolates both to
//! the whole table. The numbers do not depend on the method: every entry is an optimal
//! path's cost in the exact arithmetic of [`Cost`] (`straight + diagonal·√2`, converted once),
//! and every optimal path between two cells has the same step counts, so all three methods give
//! bit-identical tables (a test checks) — and the same value an optimal `astar` plan's path
//! has, step counts and all.
//!
//! A table is filled row by row ([`TableJob::run_row`]): a row is one search root (a source,
//! or a destination for the reverse method) or, for JPS, one source's pairs. Rows are
//! independent, so callers spread them over threads, each with its own [`Scratch`], pulling
//! the next row from a shared counter ([`TableJob::run_rows`]).
//!
//! # Paths
//! Costs are all a table returns, but every entry has its path at hand, for consumers such as
//! timed itineraries: right after a Dijkstra row, [`TableJob::row_path`] walks the tree's parent
//! directions from any target back to the root (O(path length)), in the forward direction for
//! either orientation; a JPS row's plans carry their paths. That is how a per-pair duration can
//! be computed: [`TableJob::run_rows_measured`] hands each entry's path to a caller's function
//! while the row's search is still in the scratch, so no path is stored and none is planned
//! twice. [`TableQuery::forward_only`] keeps Dijkstra on the sources' side, where a tree's path
//! is the one a single `dijkstra` plan from that source finds (same heap, same ties); a JPS row's
//! paths are `jps` plans'.

mod choose;
mod tree;

pub use self::choose::{choose, PROBE_PAIRS};

use self::tree::{Orientation, Trees};
use super::cost::Cost;
use super::costed::path_costs;
use super::{
    plan_into, Algorithm, MapView, MoveTable, Neighborhood, Plan, PlanError, Query, Scratch, Stop,
    StopReason,
};
use crate::grid::{Cell, CostLayer, Grid};
use std::sync::atomic::{AtomicUsize, Ordering};

/// How a table was (or is to be) filled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableMethod {
    /// One Dijkstra per source.
    DijkstraPerSource,
    /// One Dijkstra per destination, on the reverse graph.
    DijkstraPerDestination,
    /// One Jump Point Search per pair.
    JpsPerPair,
}

impl TableMethod {
    /// The wire name.
    pub fn name(self) -> &'static str {
        match self {
            TableMethod::DijkstraPerSource => "dijkstra_per_source",
            TableMethod::DijkstraPerDestination => "dijkstra_per_destination",
            TableMethod::JpsPerPair => "jps_per_pair",
        }
    }
}

/// What a caller asks of the method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MethodChoice {
    /// Measure and take the cheaper ([`choose`]).
    #[default]
    Auto,
    /// Dijkstra, from whichever side has fewer points (sources on a tie, and always with
    /// [`TableQuery::forward_only`]).
    Dijkstra,
    /// Per-pair JPS; only on uniform 8-neighbour grids.
    Jps,
}

/// A table to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct TableQuery {
    /// Row points. Off-map points are an error ([`TableError`]); blocked ones have no entries.
    pub sources: Vec<Cell>,
    /// Column points, likewise.
    pub destinations: Vec<Cell>,
    /// 4 or 8 neighbours (no corner cutting, as `astar`).
    pub neighborhood: Neighborhood,
    /// On a cost layer, Smac 2D's multiplier ([`Query::cost_travel_multiplier`]).
    pub cost_travel_multiplier: f64,
    /// How to fill it.
    pub method: MethodChoice,
    /// Dijkstra only from the sources, never into the destinations: for callers that read the
    /// entries' paths ([`TableJob::run_rows_measured`]), so that each is the path a single
    /// `dijkstra` plan from its source finds rather than another optimal path of the same cost.
    pub forward_only: bool,
}

/// One entry: the objective and the geometric length of an optimal path, in cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableEntry {
    /// What `astar` minimises: the length on a uniform grid, the length weighted by the cells'
    /// costs on a cost layer (each move's length × the factor of the cell it enters).
    pub cost: f64,
    /// The path's length (1 a straight step, √2 a diagonal one).
    pub length: f64,
}

/// A filled table.
#[derive(Debug, Clone, PartialEq)]
pub struct CostTable {
    /// Number of rows.
    pub sources: usize,
    /// Number of columns.
    pub destinations: usize,
    /// Row-major, `sources × destinations`; `None` where a point is blocked or the
    /// destination cannot be reached.
    pub entries: Vec<Option<TableEntry>>,
    /// How it was filled.
    pub method: TableMethod,
    /// Cells expanded by all its searches.
    pub expanded: u64,
}

impl CostTable {
    /// The entry from source `i` to destination `j`.
    pub fn get(&self, i: usize, j: usize) -> Option<TableEntry> {
        self.entries[i * self.destinations + j]
    }
}

/// Why a table was not computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// A point is off the map.
    #[error("{side}[{index}] ({}, {}) is outside the {width} x {height} map", cell.x, cell.y)]
    OutOfBounds {
        /// `sources` or `destinations`.
        side: &'static str,
        /// Its index there.
        index: usize,
        /// The point.
        cell: Cell,
        /// Map width.
        width: u32,
        /// Map height.
        height: u32,
    },
    /// Per-pair JPS asked for where it does not apply.
    #[error("method \"jps\" needs a uniform-cost map (no cost layer) and 8 neighbours")]
    JpsUnavailable,
    /// The deadline passed or the caller cancelled.
    #[error("the table was stopped before it was complete")]
    Stopped(StopReason),
}

/// A table being filled on one map: the work split into rows.
pub struct TableJob<'a> {
    map: MapView<'a>,
    query: &'a TableQuery,
    method: TableMethod,
    /// The Dijkstra searches; `None` for per-pair JPS.
    trees: Option<Trees<'a>>,
}

/// One row's entries, in its own order: destinations for a source row, sources for a
/// destination row.
pub type Row = Vec<Option<TableEntry>>;

/// What a row hands each entry's path to: `(k, path)`, `k` the entry's place in the row.
type PathHook<'h> = &'h mut dyn FnMut(usize, &[Cell]);

impl<'a> TableJob<'a> {
    /// The job for `query` on `map` by `method` (checked: points on the map, JPS where it
    /// applies). Cheap: one byte per cell for the target marks.
    pub fn new(
        map: impl Into<MapView<'a>>,
        query: &'a TableQuery,
        method: TableMethod,
    ) -> Result<Self, TableError> {
        let map = map.into();
        check_bounds(map.grid(), query)?;
        if method == TableMethod::JpsPerPair && !jps_applies(map, query) {
            return Err(TableError::JpsUnavailable);
        }
        let grid = map.grid();
        let (orientation, targets) = match method {
            TableMethod::JpsPerPair => {
                return Ok(Self {
                    map,
                    query,
                    method,
                    trees: None,
                })
            }
            TableMethod::DijkstraPerSource => (Orientation::Forward, &query.destinations),
            TableMethod::DijkstraPerDestination => (Orientation::Reverse, &query.sources),
        };
        let free = targets.iter().copied().filter(|&c| grid.is_free(c));
        let costs = map.costs().map(|l| (l, query.cost_travel_multiplier));
        let moves = MoveTable::new(grid, query.neighborhood);
        let trees = Trees::new(grid, moves, costs, orientation, free);
        Ok(Self {
            map,
            query,
            method,
            trees: Some(trees),
        })
    }

    /// The method it runs.
    pub fn method(&self) -> TableMethod {
        self.method
    }

    /// Number of rows: sources, or destinations for the reverse method.
    pub fn rows(&self) -> usize {
        match self.method {
            TableMethod::DijkstraPerDestination => self.query.destinations.len(),
            _ => self.query.sources.len(),
        }
    }

    fn roots(&self) -> &[Cell] {
        match self.method {
            TableMethod::DijkstraPerDestination => &self.query.destinations,
            _ => &self.query.sources,
        }
    }

    fn targets(&self) -> &[Cell] {
        match self.method {
            TableMethod::DijkstraPerDestination => &self.query.sources,
            _ => &self.query.destinations,
        }
    }

    /// Fills row `row` into `out` (cleared first); returns the cells expanded.
    pub fn run_row(
        &self,
        row: usize,
        scratch: &mut Scratch,
        stop: &Stop,
        out: &mut Row,
    ) -> Result<u64, StopReason> {
        self.run_row_with(row, scratch, stop, out, None)
    }

    /// [`run_row`](Self::run_row), and with `each`, `each(k, path)` for every entry `k` of the
    /// row that has a path (source first), while the row's search is in the scratch. Without
    /// it, no path is walked on a uniform grid.
    fn run_row_with(
        &self,
        row: usize,
        scratch: &mut Scratch,
        stop: &Stop,
        out: &mut Row,
        mut each: Option<PathHook<'_>>,
    ) -> Result<u64, StopReason> {
        out.clear();
        let root = self.roots()[row];
        let grid = self.map.grid();
        if !grid.is_free(root) {
            out.resize(self.targets().len(), None);
            return Ok(0);
        }
        let Some(trees) = &self.trees else {
            return self.jps_row(root, scratch, stop, out, each);
        };
        let expanded = trees.grow(root, scratch, stop)?;
        let mut path = Vec::new();
        for (k, &target) in self.targets().iter().enumerate() {
            let entry = match self.map.costs() {
                None => trees.cost(scratch, target).map(|cost| TableEntry {
                    cost: cost.value(),
                    length: cost.value(),
                }),
                Some(layer) => trees
                    .path(scratch, root, target, &mut path)
                    .then(|| weighted_entry(&path, layer, self.query.cost_travel_multiplier)),
            };
            if let (Some(each), Some(_)) = (each.as_mut(), entry) {
                // A cost layer's entry has just walked its path.
                if self.map.costs().is_some() || trees.path(scratch, root, target, &mut path) {
                    each(k, &path);
                }
            }
            out.push(entry);
        }
        Ok(expanded)
    }

    /// After [`run_row`](Self::run_row) of `row` on `scratch`, and before the scratch's next
    /// search: the path of the row's entry `k` (source first), written into `path`, or `false`
    /// when the entry is empty. Per-pair JPS rows keep no paths; re-plan the pair instead.
    pub fn row_path(&self, scratch: &Scratch, row: usize, k: usize, path: &mut Vec<Cell>) -> bool {
        let root = self.roots()[row];
        match &self.trees {
            // A blocked root's row ran no search: the scratch holds an earlier one.
            Some(trees) if self.map.grid().is_free(root) => {
                trees.path(scratch, root, self.targets()[k], path)
            }
            _ => {
                path.clear();
                false
            }
        }
    }

    fn jps_row(
        &self,
        source: Cell,
        scratch: &mut Scratch,
        stop: &Stop,
        out: &mut Row,
        mut each: Option<PathHook<'_>>,
    ) -> Result<u64, StopReason> {
        let grid = self.map.grid();
        let mut plan = Plan::default();
        let mut expanded = 0;
        for (k, &goal) in self.query.destinations.iter().enumerate() {
            if !grid.is_free(goal) {
                out.push(None);
                continue;
            }
            let (entry, work) = self.jps_pair(source, goal, scratch, stop, &mut plan)?;
            expanded += work;
            if let (Some(each), Some(_)) = (each.as_mut(), entry) {
                each(k, &plan.path);
            }
            out.push(entry);
        }
        Ok(expanded)
    }

    /// One pair by JPS (both free cells): its entry and the cells expanded.
    fn jps_pair(
        &self,
        source: Cell,
        goal: Cell,
        scratch: &mut Scratch,
        stop: &Stop,
        plan: &mut Plan,
    ) -> Result<(Option<TableEntry>, u64), StopReason> {
        let query = Query {
            algorithm: Algorithm::Jps,
            ..Query::new(source, goal)
        };
        match plan_into(self.map, &query, scratch, stop, plan) {
            Ok(()) => {
                let cost = steps(&plan.path).value();
                let entry = TableEntry { cost, length: cost };
                Ok((Some(entry), plan.stats.counts.expanded))
            }
            Err(PlanError::NoPath(stats)) => Ok((None, stats.counts.expanded)),
            Err(PlanError::Timeout(_)) => Err(StopReason::Deadline),
            Err(PlanError::Cancelled(_)) => Err(StopReason::Cancelled),
            // Checked up front: free cells on the map, JPS settings.
            Err(_) => Ok((None, 0)),
        }
    }

    /// Fills rows until none is left, taking the next row number from `next` (shared with
    /// other threads running the same job): the rows it filled, with their numbers, and the
    /// cells expanded.
    pub fn run_rows(
        &self,
        next: &AtomicUsize,
        scratch: &mut Scratch,
        stop: &Stop,
    ) -> Result<(Vec<(usize, Row)>, u64), StopReason> {
        let mut rows = Vec::new();
        let mut expanded = 0;
        loop {
            let row = next.fetch_add(1, Ordering::Relaxed);
            if row >= self.rows() {
                return Ok((rows, expanded));
            }
            let mut out = Row::with_capacity(self.targets().len());
            expanded += self.run_row(row, scratch, stop, &mut out)?;
            rows.push((row, out));
        }
    }

    /// [`run_rows`](Self::run_rows), with `measure` of every entry's path (source first) beside
    /// each row, in the row's order (`None` where the entry is empty): e.g. the duration of a
    /// timed itinerary along it. [`row_major`] puts them in the table's order.
    #[allow(clippy::type_complexity)]
    pub fn run_rows_measured<T>(
        &self,
        next: &AtomicUsize,
        scratch: &mut Scratch,
        stop: &Stop,
        measure: &dyn Fn(&[Cell]) -> T,
    ) -> Result<(Vec<(usize, Row, Vec<Option<T>>)>, u64), StopReason> {
        let mut rows = Vec::new();
        let mut expanded = 0;
        loop {
            let row = next.fetch_add(1, Ordering::Relaxed);
            if row >= self.rows() {
                return Ok((rows, expanded));
            }
            let mut out = Row::with_capacity(self.targets().len());
            let mut measured: Vec<Option<T>> = Vec::with_capacity(self.targets().len());
            measured.resize_with(self.targets().len(), || None);
            let mut each = |k: usize, path: &[Cell]| measured[k] = Some(measure(path));
            expanded += self.run_row_with(row, scratch, stop, &mut out, Some(&mut each))?;
            rows.push((row, out, measured));
        }
    }

    /// The table from all its rows (each exactly once, in any order).
    pub fn assemble(
        &self,
        rows: impl IntoIterator<Item = (usize, Row)>,
        expanded: u64,
    ) -> CostTable {
        CostTable::from_rows(self.query, self.method, rows, expanded)
    }
}

impl CostTable {
    /// The table of `query` filled by `method` from its rows ([`TableJob::run_rows`]), each
    /// exactly once in any order; rows not given stay empty.
    pub fn from_rows(
        query: &TableQuery,
        method: TableMethod,
        rows: impl IntoIterator<Item = (usize, Row)>,
        expanded: u64,
    ) -> CostTable {
        CostTable {
            sources: query.sources.len(),
            destinations: query.destinations.len(),
            entries: row_major(query, method, rows),
            method,
            expanded,
        }
    }
}

/// Rows of values (each row in its own order, as [`Row`]) filled by `method`, each exactly once
/// in any order, as one row-major `sources × destinations` vector; rows not given stay `None`.
pub fn row_major<T>(
    query: &TableQuery,
    method: TableMethod,
    rows: impl IntoIterator<Item = (usize, Vec<Option<T>>)>,
) -> Vec<Option<T>> {
    let (s, d) = (query.sources.len(), query.destinations.len());
    let mut entries = Vec::with_capacity(s * d);
    entries.resize_with(s * d, || None);
    for (row, values) in rows {
        for (k, value) in values.into_iter().enumerate() {
            let at = match method {
                TableMethod::DijkstraPerDestination => k * d + row,
                _ => row * d + k,
            };
            entries[at] = value;
        }
    }
    entries
}

/// The exact cost of a path of unit moves: its straight and diagonal steps.
fn steps(path: &[Cell]) -> Cost {
    path.windows(2).fold(Cost::ZERO, |total, w| {
        let diagonal = w[0].x != w[1].x && w[0].y != w[1].y;
        total
            + if diagonal {
                Cost::DIAGONAL
            } else {
                Cost::STRAIGHT
            }
    })
}

/// A cost layer's entry for `path`: the objective as a plan reports it ([`path_costs`]), the
/// length exact.
fn weighted_entry(path: &[Cell], layer: &CostLayer, multiplier: f64) -> TableEntry {
    TableEntry {
        cost: path_costs(path, layer, multiplier).0,
        length: steps(path).value(),
    }
}

fn check_bounds(grid: &Grid, query: &TableQuery) -> Result<(), TableError> {
    let sides = [
        ("sources", &query.sources),
        ("destinations", &query.destinations),
    ];
    for (side, points) in sides {
        if let Some((index, &cell)) = points.iter().enumerate().find(|(_, &c)| !grid.contains(c)) {
            return Err(TableError::OutOfBounds {
                side,
                index,
                cell,
                width: grid.width(),
                height: grid.height(),
            });
        }
    }
    Ok(())
}

/// Whether per-pair JPS can fill the table: uniform costs, 8 neighbours.
fn jps_applies(map: MapView<'_>, query: &TableQuery) -> bool {
    map.costs().is_none() && query.neighborhood == Neighborhood::Eight
}

/// Computes the whole table on this thread: [`choose`], then every row.
///
/// # Example
/// ```
/// use gridplan::grid::{parse_rows, Cell, MapLimits};
/// use gridplan::search::{table, MethodChoice, Neighborhood, Scratch, Stop, TableQuery};
///
/// let grid = parse_rows(&["....", ".@@.", "...."], &MapLimits::default()).unwrap();
/// let query = TableQuery {
///     sources: vec![Cell::new(0, 1), Cell::new(1, 1)],
///     destinations: vec![Cell::new(3, 1), Cell::new(0, 0)],
///     neighborhood: Neighborhood::Eight,
///     cost_travel_multiplier: 0.0,
///     method: MethodChoice::Dijkstra,
///     forward_only: false,
/// };
/// let t = table(&grid, &query, &mut Scratch::default(), &Stop::never()).unwrap();
/// // Around the wall in five straight steps; (1, 1) is blocked, so its row is empty.
/// assert_eq!(t.get(0, 0).map(|e| e.cost), Some(5.0));
/// assert_eq!(t.get(0, 1).map(|e| e.cost), Some(1.0));
/// assert_eq!(t.get(1, 0), None);
/// ```
pub fn table<'a>(
    map: impl Into<MapView<'a>>,
    query: &TableQuery,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<CostTable, TableError> {
    let map = map.into();
    let method = choose(map, query, scratch, stop)?;
    let job = TableJob::new(map, query, method)?;
    let (rows, expanded) = job
        .run_rows(&AtomicUsize::new(0), scratch, stop)
        .map_err(TableError::Stopped)?;
    Ok(job.assemble(rows, expanded))
}

/// The cells reachable from `from` (a free cell) with `neighborhood`'s moves, read with
/// `reachable` while the flood is in `scratch`; `Err` when `stop` ended the flood.
pub fn with_reachable<T>(
    grid: &Grid,
    neighborhood: Neighborhood,
    from: Cell,
    scratch: &mut Scratch,
    stop: &Stop,
    reachable: impl FnOnce(&dyn Fn(Cell) -> bool) -> T,
) -> Result<T, StopReason> {
    let trees = Trees::flood(grid, MoveTable::new(grid, neighborhood));
    trees.grow(from, scratch, stop)?;
    let scratch = &*scratch;
    Ok(reachable(&|cell| {
        grid.contains(cell) && trees.settled(scratch, cell)
    }))
}
