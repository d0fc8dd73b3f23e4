//! The robot-map half of the benchmark: Nav2's pairs on `100by100_10`, the four contenders,
//! the check that the crate and our `astar` reach the same objective, and the summary table.

use crate::{costed_variant, crate_astar, median, ms, nav2_pairs, ours, percentile, target};
use crate::{Worker, INFLATION};
use gridplan::grid::Cell;
use gridplan::search::{Algorithm, PreparedMap, Preset, Query, DEFAULT_COST_TRAVEL_MULTIPLIER};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The contenders, in table order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Planner {
    PathfindingAstar,
    Astar,
    ThetaStar,
    ImprovedAstar,
}

impl Planner {
    pub const ALL: [Planner; 4] = [
        Planner::PathfindingAstar,
        Planner::Astar,
        Planner::ThetaStar,
        Planner::ImprovedAstar,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Planner::PathfindingAstar => "pathfinding astar",
            Planner::Astar => "gridplan astar",
            Planner::ThetaStar => "gridplan theta_star",
            Planner::ImprovedAstar => "gridplan improved_astar",
        }
    }

    fn query(self, (start, goal): (Cell, Cell)) -> Query {
        match self {
            Planner::ThetaStar => Query {
                algorithm: Algorithm::ThetaStar,
                ..Query::new(start, goal)
            },
            Planner::ImprovedAstar => Preset::Paper.query(start, goal),
            _ => Query::new(start, goal),
        }
    }
}

/// What one contender found on one pair.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// The objective (weighted cost).
    objective: f64,
    /// Geometric length in cells.
    length: f64,
    expanded: u64,
}

/// The costed robot map and its pairs, each with every contender's outcome.
pub struct Workload {
    costed: PreparedMap,
    resolution: f64,
    pub pairs: Vec<(Cell, Cell)>,
    /// `outcomes[planner][pair]`.
    outcomes: Vec<Vec<Outcome>>,
    /// Pairs drawn, and dropped because some contender found no path.
    drawn: usize,
    dropped: usize,
    /// The largest relative difference between the crate's and our objective.
    worst_difference: f64,
}

impl Workload {
    /// Draws `count` pairs as metrics.py does on the inflated costs of `base`, keeping those on
    /// which every contender finds a path (drawing more for the others), and checks that the
    /// crate reaches our `astar`'s objective on each.
    pub fn new(base: &PreparedMap, count: usize, worker: &mut Worker) -> Self {
        let costed = costed_variant().build(base);
        let resolution = base.frame().expect("a Nav2 map has a frame").resolution();
        let mut workload = Self {
            costed,
            resolution,
            pairs: Vec::with_capacity(count),
            outcomes: vec![Vec::new(); Planner::ALL.len()],
            drawn: 0,
            dropped: 0,
            worst_difference: 0.0,
        };
        while workload.pairs.len() < count {
            // The draw is deterministic, so a longer draw extends the shorter one.
            let wanted = workload.drawn + count - workload.pairs.len();
            let (w, h) = (
                workload.costed.grid().width(),
                workload.costed.grid().height(),
            );
            let layer = workload
                .costed
                .costs()
                .expect("the costed map has its layer");
            let drawn = nav2_pairs::draw(w, h, resolution, |c| layer.cost(c), wanted);
            for &pair in &drawn[workload.drawn..] {
                workload.admit(pair, worker);
            }
            workload.drawn = wanted;
        }
        workload
    }

    /// Keeps `pair` if every contender plans it, after checking the crate's objective.
    fn admit(&mut self, pair: (Cell, Cell), worker: &mut Worker) {
        let found: Option<Vec<Outcome>> = Planner::ALL
            .iter()
            .map(|&planner| self.run(planner, pair, worker))
            .collect();
        let Some(found) = found else {
            self.dropped += 1;
            return;
        };
        let (theirs, astar) = (found[0].objective, found[1].objective);
        let difference = (theirs - astar).abs() / astar.max(theirs);
        assert!(
            difference <= 1e-9,
            "pair {pair:?}: pathfinding's objective {theirs} is not gridplan astar's {astar}"
        );
        self.worst_difference = self.worst_difference.max(difference);
        for (all, outcome) in self.outcomes.iter_mut().zip(found) {
            all.push(outcome);
        }
        self.pairs.push(pair);
    }

    /// One contender on one pair; `None` when it finds no path.
    pub fn run(
        &self,
        planner: Planner,
        pair: (Cell, Cell),
        worker: &mut Worker,
    ) -> Option<Outcome> {
        if planner == Planner::PathfindingAstar {
            let layer = self.costed.costs().expect("the costed map has its layer");
            let found = crate_astar::astar(
                self.costed.grid(),
                layer,
                DEFAULT_COST_TRAVEL_MULTIPLIER,
                pair.0,
                pair.1,
            )?;
            return Some(Outcome {
                objective: found.objective,
                length: found.length,
                expanded: found.expanded,
            });
        }
        let objective = ours(&self.costed, &planner.query(pair), worker)?;
        Some(Outcome {
            objective,
            length: worker.plan.cost,
            expanded: worker.plan.stats.counts.expanded,
        })
    }

    /// Per contender and pair, the median time of `repetitions` runs, the contenders
    /// alternating on each pair (in an order that rotates) so that machine noise hits them
    /// alike.
    pub fn measure(&self, repetitions: usize, worker: &mut Worker) -> Vec<Vec<Duration>> {
        let n = Planner::ALL.len();
        let mut times = vec![vec![Vec::with_capacity(repetitions); self.pairs.len()]; n];
        for rep in 0..repetitions {
            for (i, &pair) in self.pairs.iter().enumerate() {
                for k in 0..n {
                    let p = (k + rep + i) % n;
                    let t = Instant::now();
                    black_box(self.run(Planner::ALL[p], black_box(pair), worker));
                    times[p][i].push(t.elapsed());
                }
            }
        }
        times
            .into_iter()
            .map(|per_pair| per_pair.into_iter().map(median).collect())
            .collect()
    }

    /// The summary table, the layer's figures and the targets.
    pub fn print(
        &self,
        times: &[Vec<Duration>],
        repetitions: usize,
        (layer_build, variant_build): (Duration, Duration),
        builds: usize,
    ) {
        let cells = self.costed.grid().width() as f64 * self.costed.grid().height() as f64;
        println!(
            "\n100by100_10 (2000 x 2000, 5 cm), inflation {} m, k {}, inscribed {}, \
             cost_travel_multiplier {DEFAULT_COST_TRAVEL_MULTIPLIER}: {} Nav2 pairs \
             (metrics.py's draw, seed {}; {} drawn, {} dropped for no path); per pair the \
             median of {repetitions} runs, contenders alternating",
            INFLATION.inflation_radius,
            INFLATION.cost_scaling_factor,
            INFLATION.inscribed_radius,
            self.pairs.len(),
            nav2_pairs::SEED,
            self.drawn,
            self.dropped,
        );
        println!(
            "{:<24} {:>10} {:>10} {:>11} {:>9} {:>8} {:>9} {:>9}",
            "planner", "median", "p95", "total", "expanded", "length m", "crate/x", "(median)"
        );
        let total = |p: usize| times[p].iter().sum::<Duration>();
        let crate_total = total(0).as_secs_f64();
        let crate_median = median(times[0].clone()).as_secs_f64();
        for (p, planner) in Planner::ALL.iter().enumerate() {
            let outcomes = &self.outcomes[p];
            let med = median(times[p].clone());
            println!(
                "{:<24} {:>10} {:>10} {:>11} {:>9} {:>8.2} {:>8.1}x {:>8.1}x",
                planner.name(),
                ms(med),
                ms(percentile(times[p].clone(), 95)),
                ms(total(p)),
                median(outcomes.iter().map(|o| o.expanded).collect()),
                median_f64(outcomes.iter().map(|o| o.length).collect()) * self.resolution,
                crate_total / total(p).as_secs_f64(),
                crate_median / med.as_secs_f64(),
            );
        }
        println!(
            "objective check: pathfinding = gridplan astar on all {} pairs (largest relative \
             difference {:.1e}); crate/x: the crate's time over x's, summed over the pairs \
             (and of the medians)",
            self.pairs.len(),
            self.worst_difference
        );
        let layer = self.costed.costs().expect("the costed map has its layer");
        println!(
            "cost layer: build {} (median of {builds}; whole costed variant with its grid {}); \
             {:.2} bytes a cell (costs 1, distance field 4), costed map {:.2} bytes a cell",
            ms(layer_build),
            ms(variant_build),
            layer.memory_bytes() as f64 / cells,
            self.costed.memory_bytes() as f64 / cells,
        );
        let astar = median(times[1].clone());
        let theta = median(times[2].clone());
        let speedup = crate_total / total(1).as_secs_f64();
        target(
            "astar >= 5x the pathfinding crate (summed time)",
            speedup >= 5.0,
            &format!("{speedup:.1}x"),
        );
        target(
            "astar median < 25 ms (Nav2 publishes 243 ms for Smac 2D, other hardware)",
            astar < Duration::from_millis(25),
            &ms(astar),
        );
        target(
            "theta_star median < 10 ms (Nav2 publishes ~46 ms, other hardware)",
            theta < Duration::from_millis(10),
            &ms(theta),
        );
        target(
            "cost layer build for 2000 x 2000 < 60 ms",
            layer_build < Duration::from_millis(60),
            &ms(layer_build),
        );
    }
}

fn median_f64(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}
