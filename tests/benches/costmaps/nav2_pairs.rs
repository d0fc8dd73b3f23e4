//! Start/goal pairs drawn exactly as Nav2's planner benchmark draws them
//! (`tools/planner_benchmarking/metrics.py`): Python's `random` seeded with 33, a start and a
//! goal at least `side_buffer` cells from the border whose cost is below `max_cost`, more than
//! 3 m apart, a random yaw drawn after each (it consumes two draws, so it is drawn here too).
//!
//! Python's `random` is CPython's Mersenne Twister (`mt19937`, seeded as `random.seed(33)`
//! seeds it); `randint(a, b)` is `a + randbelow(b − a + 1)` by rejection on
//! `getrandbits(bit_length)`, both inclusive. The costmap is indexed `[row, col]` with row 0 at
//! the bottom, as ROS stores an OccupancyGrid; the cell frame of gridplan has row 0 on top.

use gridplan::grid::Cell;
use mt19937::MT19937;
use rand_core::Rng;

/// Python's `random` module, as far as the benchmark uses it.
struct PythonRandom(MT19937);

impl PythonRandom {
    /// `random.seed(n)` for a small non-negative `n`.
    fn seed(n: u32) -> Self {
        Self(MT19937::new_with_slice_seed(&[n]))
    }

    /// `random.randint(a, b)`, both ends included.
    fn randint(&mut self, a: u32, b: u32) -> u32 {
        let n = b - a + 1;
        let bits = 32 - n.leading_zeros();
        loop {
            let r = self.0.next_u32() >> (32 - bits);
            if r < n {
                return a + r;
            }
        }
    }

    /// `random.uniform(0, 1)`: one `random()`, two 32-bit draws.
    fn uniform01(&mut self) -> f64 {
        mt19937::gen_res53(&mut self.0)
    }
}

/// The benchmark's settings: Nav2's values.
pub const SEED: u32 = 33;
pub const MAX_COST: u8 = 210;
pub const SIDE_BUFFER: u32 = 100;
pub const MIN_DISTANCE_M: f64 = 3.0;

/// `count` start/goal pairs on a `width` × `height` costmap of `resolution` metres, in
/// gridplan cells; `cost(cell)` is the inflated cost. Pairs come in the order metrics.py draws
/// them (it keeps a pair only when every planner finds a path; a caller drops pairs it cannot
/// plan and may draw more).
///
/// metrics.py reads the resolution from `nav2_msgs/CostmapMetaData`, where it is a `float32`,
/// so the distance test here uses `resolution` rounded to `f32` (0.05 becomes
/// 0.0500000007…): a goal about 3 m away is kept or refused as there.
pub fn draw(
    width: u32,
    height: u32,
    resolution: f64,
    cost: impl Fn(Cell) -> u8,
    count: usize,
) -> Vec<(Cell, Cell)> {
    let resolution = f64::from(resolution as f32);
    let mut random = PythonRandom::seed(SEED);
    // `costmap[row, col]`, row 0 at the bottom.
    let at = |row: u32, col: u32| cost(Cell::new(col, height - 1 - row));
    let pick = |random: &mut PythonRandom| {
        let row = random.randint(SIDE_BUFFER, height - SIDE_BUFFER);
        let col = random.randint(SIDE_BUFFER, width - SIDE_BUFFER);
        (row, col)
    };
    let mut pairs = Vec::with_capacity(count);
    while pairs.len() < count {
        let start = loop {
            let (row, col) = pick(&mut random);
            if at(row, col) < MAX_COST {
                random.uniform01();
                break (row, col);
            }
        };
        let goal = loop {
            let (row, col) = pick(&mut random);
            // As metrics.py computes it: positions first, then their difference.
            let dx = col as f64 * resolution - start.1 as f64 * resolution;
            let dy = row as f64 * resolution - start.0 as f64 * resolution;
            if at(row, col) < MAX_COST && (dx * dx + dy * dy).sqrt() > MIN_DISTANCE_M {
                random.uniform01();
                break (row, col);
            }
        };
        let cell = |(row, col): (u32, u32)| Cell::new(col, height - 1 - row);
        pairs.push((cell(start), cell(goal)));
    }
    pairs
}

/// Checks the generator against CPython 3 — `random.seed(33); [random.randint(100, 1900) for
/// _ in range(5)]` then `random.uniform(0, 1)`, run by hand on this machine (Python 3 here
/// prints `[1268, 442, 1394, 577, 1773] 0.840763325074992`) — so that the
/// benchmark refuses to run on pairs other than Nav2's. (A `harness = false` bench runs no
/// `#[test]`s, so the bench calls this first.)
pub fn check_against_python() {
    let mut random = PythonRandom::seed(33);
    let ints: Vec<u32> = (0..5).map(|_| random.randint(100, 1900)).collect();
    assert_eq!(
        ints,
        [1268, 442, 1394, 577, 1773],
        "randint differs from CPython"
    );
    assert_eq!(
        random.uniform01(),
        0.840763325074992,
        "random() differs from CPython"
    );
}
