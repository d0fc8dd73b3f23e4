//! How cost grows with the map (issue 10): cost-aware `astar` on generated warehouse sites of
//! 1000², 2000², 4000² and 6000 × 4000 cells at 5 cm (the last a 300 m × 200 m hall), with the
//! benchmark's inflation. Per site: the cost layer's build time, the costed map's memory, the
//! corner-to-corner plan and [`PAIRS`] random pairs of free cells.

use super::chart::{self, Series};
use super::warehouse;
use crate::{costed_variant, median, ms, ours, percentile, Worker, INFLATION};
use gridplan::grid::{Cell, ConeClearance, CostLayer, CostSpec, Frame, Origin};
use gridplan::search::{PreparedMap, Query};
use mt19937::MT19937;
use rand_core::Rng;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The sites, width × height in cells.
pub const SIZES: [(u32, u32); 4] = [(1000, 1000), (2000, 2000), (4000, 4000), (6000, 4000)];
/// Random pairs per site.
pub const PAIRS: usize = 20;
/// The seed of the random pairs (CPython's Mersenne Twister, as `random.seed(7)`).
pub const SEED: u32 = 7;

/// One site ready to plan on.
pub struct Site {
    pub width: u32,
    pub height: u32,
    /// As stored: the occupancy grid in its 5 cm frame.
    pub base: PreparedMap,
    /// As the service plans on it: the inflated cost layer and its costed grid.
    pub costed: PreparedMap,
    pub corners: (Cell, Cell),
    /// Random pairs of free cells, each with a path.
    pub pairs: Vec<(Cell, Cell)>,
    /// Drawn pairs dropped for having no path.
    pub dropped: usize,
}

impl Site {
    pub fn new(width: u32, height: u32, pairs: usize, worker: &mut Worker) -> Self {
        let frame = Frame::new(
            warehouse::RESOLUTION,
            Origin {
                x: 0.0,
                y: 0.0,
                yaw: 0.0,
            },
        )
        .expect("5 cm is a valid resolution");
        let base = PreparedMap::plain(warehouse::site(width, height)).with_frame(Some(frame));
        let costed = costed_variant().build(&base);
        let mut random = MT19937::new_with_slice_seed(&[SEED]);
        let mut free_cell = || loop {
            let cell = Cell::new(random.next_u32() % width, random.next_u32() % height);
            if costed.grid().is_free(cell) {
                return cell;
            }
        };
        let (mut kept, mut dropped) = (Vec::with_capacity(pairs), 0);
        while kept.len() < pairs {
            let pair = (free_cell(), free_cell());
            match ours(&costed, &Query::new(pair.0, pair.1), worker) {
                Some(_) => kept.push(pair),
                None => dropped += 1,
            }
        }
        Self {
            width,
            height,
            corners: warehouse::corners(width, height),
            base,
            costed,
            pairs: kept,
            dropped,
        }
    }

    pub fn name(&self) -> String {
        format!("{} x {}", self.width, self.height)
    }

    fn cells(&self) -> f64 {
        self.width as f64 * self.height as f64
    }

    /// The corner-to-corner query.
    pub fn corner_query(&self) -> Query {
        Query::new(self.corners.0, self.corners.1)
    }
}

/// What one site measured.
pub struct Row {
    name: String,
    cells: f64,
    layer_build: Duration,
    map_bytes_per_cell: f64,
    layer_bytes_per_cell: f64,
    corner: Duration,
    corner_expanded: u64,
    corner_length_m: f64,
    random: Duration,
    random_p95: Duration,
    random_expanded: u64,
    pairs: usize,
    dropped: usize,
}

/// Times the layer build (median of `builds`), the corner-to-corner plan and each random pair
/// (medians of `repetitions`, corner and pairs alternating).
pub fn measure(site: &Site, builds: usize, repetitions: usize, worker: &mut Worker) -> Row {
    let spec = CostSpec {
        inflation: Some(INFLATION),
        ..Default::default()
    };
    let layer_builds = (0..builds)
        .map(|_| {
            let t = Instant::now();
            black_box(CostLayer::build(site.base.parts(), &spec, || false).ok());
            t.elapsed()
        })
        .collect();
    let corner = site.corner_query();
    let mut corner_times = Vec::new();
    let mut pair_times = vec![Vec::new(); site.pairs.len()];
    let mut pair_expanded = vec![0; site.pairs.len()];
    let (mut corner_expanded, mut corner_length) = (0, 0.0);
    for _ in 0..repetitions {
        let t = Instant::now();
        black_box(ours(&site.costed, &corner, worker)).expect("the corners are connected");
        corner_times.push(t.elapsed());
        corner_expanded = worker.plan.stats.counts.expanded;
        corner_length = worker.plan.cost;
        for (i, &(s, g)) in site.pairs.iter().enumerate() {
            let t = Instant::now();
            black_box(ours(&site.costed, &Query::new(s, g), worker)).expect("checked");
            pair_times[i].push(t.elapsed());
            pair_expanded[i] = worker.plan.stats.counts.expanded;
        }
    }
    let per_pair: Vec<Duration> = pair_times.into_iter().map(median).collect();
    let layer = site.costed.costs().expect("the costed map has its layer");
    Row {
        name: site.name(),
        cells: site.cells(),
        layer_build: median(layer_builds),
        // As the map counts once a `theta_star` query has built its field: the most it holds.
        map_bytes_per_cell: (site.costed.memory_bytes() - site.costed.cone_bytes()
            + ConeClearance::memory_bytes_for(site.costed.grid()))
            as f64
            / site.cells(),
        layer_bytes_per_cell: layer.memory_bytes() as f64 / site.cells(),
        corner: median(corner_times),
        corner_expanded,
        corner_length_m: corner_length * warehouse::RESOLUTION,
        random: median(per_pair.clone()),
        random_p95: percentile(per_pair, 95),
        random_expanded: median(pair_expanded),
        pairs: site.pairs.len(),
        dropped: site.dropped,
    }
}

/// The table, the chart and the targets.
pub fn print(rows: &[Row], repetitions: usize, builds: usize) {
    let pairs = rows.first().map_or(0, |r| r.pairs);
    let dropped: usize = rows.iter().map(|r| r.dropped).sum();
    println!(
        "\nHow cost grows: warehouse sites at 5 cm, inflation 0.55 m, k 3.0, cost-aware astar; \
         times are medians of {repetitions} runs (layer: of {builds} builds); {pairs} random \
         free pairs a site (MT19937 seed {SEED}; {dropped} drawn pairs dropped for no path)"
    );
    println!(
        "{:<12} {:>6} {:>9} {:>7} {:>7} | {:>9} {:>9} {:>7} | {:>8} {:>8} {:>8}",
        "site",
        "Mcells",
        "layer",
        "B/cell",
        "layerB",
        "corner",
        "expanded",
        "m",
        "random",
        "p95",
        "expanded"
    );
    for r in rows {
        println!(
            "{:<12} {:>6.1} {:>9} {:>7.2} {:>7.2} | {:>9} {:>9} {:>7.1} | {:>8} {:>8} {:>8}",
            r.name,
            r.cells / 1e6,
            ms(r.layer_build),
            r.map_bytes_per_cell,
            r.layer_bytes_per_cell,
            ms(r.corner),
            r.corner_expanded,
            r.corner_length_m,
            ms(r.random),
            ms(r.random_p95),
            r.random_expanded,
        );
    }
    println!(
        "B/cell: the costed map per cell as PreparedMap::memory_bytes counts it once a \
         theta_star query has built its cone field (grid, cost layer, distance field, cone \
         field); layerB: the cost layer alone"
    );
    let to_ms = |d: Duration| d.as_secs_f64() * 1e3;
    let series = [
        Series {
            mark: 'C',
            label: "corner to corner",
            points: rows.iter().map(|r| (r.cells, to_ms(r.corner))).collect(),
        },
        Series {
            mark: 'R',
            label: "random pairs (median)",
            points: rows.iter().map(|r| (r.cells, to_ms(r.random))).collect(),
        },
        Series {
            mark: 'L',
            label: "cost layer build",
            points: rows
                .iter()
                .map(|r| (r.cells, to_ms(r.layer_build)))
                .collect(),
        },
    ];
    let guide = rows.first().map(|r| (r.cells, to_ms(r.layer_build)));
    println!("\n{}", chart::render(&series, 60, guide));
    if let Some(last) = rows.iter().find(|r| r.name == "6000 x 4000") {
        crate::target(
            "6000 x 4000 corner-to-corner cost-aware astar < 1 s",
            last.corner < Duration::from_secs(1),
            &ms(last.corner),
        );
    }
    let worst = rows
        .iter()
        .map(|r| r.map_bytes_per_cell)
        .fold(0.0, f64::max);
    crate::target(
        "costed map (layer included) < 16 bytes per cell on every site",
        worst < 16.0,
        &format!("at most {worst:.2}"),
    );
}
