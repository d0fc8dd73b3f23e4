//! Deterministic generators for the sample maps in `maps/`.
//!
//! The maps are part of the repository, and a test regenerates them and compares, so these
//! generators must give the same output on every platform: they use their own small PRNG
//! (SplitMix64) rather than a crate whose stream could change between versions.

use super::{Cell, Grid};

/// SplitMix64 (Steele, Lea & Flood 2014): tiny, fast, and stable across platforms.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform float in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A generated sample map with the file name it is stored under in `maps/`.
#[derive(Debug, Clone)]
pub struct SampleMap {
    /// File stem, which is also the map id the server gives it.
    pub name: String,
    /// The grid.
    pub grid: Grid,
}

impl SampleMap {
    /// Every sample map the project ships: the paper's three random sizes and a warehouse.
    pub fn all() -> Vec<SampleMap> {
        let mut maps: Vec<SampleMap> = [20u32, 50, 80]
            .into_iter()
            .map(|size| SampleMap {
                name: format!("random-{size}x{size}"),
                grid: random_map(size, size, 0.35, size as u64),
            })
            .collect();
        maps.push(SampleMap {
            name: "warehouse".into(),
            grid: warehouse_map(),
        });
        maps
    }
}

/// A seeded random map with about `density` of its cells blocked, like the paper's test maps.
///
/// The start corner (0, 0) and the goal corner (width − 1, height − 1) are kept free, and the
/// seed is advanced until they are connected (8-connected, no corner cutting), so the paper's
/// corner-to-corner experiments always have a path.
pub fn random_map(width: u32, height: u32, density: f64, seed: u64) -> Grid {
    let mut rng = SplitMix64::new(seed);
    loop {
        let mut grid = Grid::from_fn(width, height, |_, _| rng.next_f64() >= density);
        grid.set_free(0, 0, true);
        grid.set_free(width - 1, height - 1, true);
        if connected(&grid, Cell::new(0, 0), Cell::new(width - 1, height - 1)) {
            return grid;
        }
    }
}

/// Whether `goal` is reachable from `start` by legal 8-neighbour moves, by a flood fill.
///
/// Without corner cutting a diagonal step needs both orthogonal cells free, so it never joins
/// cells that two straight steps could not: 8-connectivity is 4-connectivity here, and the fill
/// needs only the four straight neighbours.
fn connected(grid: &Grid, start: Cell, goal: Cell) -> bool {
    let mut seen = vec![false; grid.padded_len()];
    let (stride, goal) = (grid.stride(), grid.padded_index(goal));
    let mut stack = vec![grid.padded_index(start)];
    seen[stack[0]] = true;
    while let Some(p) = stack.pop() {
        if p == goal {
            return true;
        }
        // The blocked border keeps every neighbour index inside the grid.
        for q in [p - stride, p + 1, p + stride, p - 1] {
            if !seen[q] && grid.is_free_padded(q) {
                seen[q] = true;
                stack.push(q);
            }
        }
    }
    false
}

/// A 120 × 80 warehouse: an outer wall with two doors, a loading dock, and blocks of shelving
/// racks (two racks back to back, one cell deep each) separated by one-cell-wide pick aisles
/// and wider cross aisles.
pub fn warehouse_map() -> Grid {
    const W: u32 = 120;
    const H: u32 = 80;
    Grid::from_fn(W, H, |x, y| {
        let wall = x == 0 || y == 0 || x == W - 1 || y == H - 1;
        let door = (y == 0 && (10..14).contains(&x)) || (x == W - 1 && (38..42).contains(&y));
        if wall {
            return door;
        }
        // Loading dock: open floor in the top 12 rows, with a few pillars.
        if y < 12 {
            return !(y == 6 && x % 20 == 10);
        }
        // Cross aisles every 17 rows (3 wide) and a main aisle down the middle (4 wide).
        let cross_aisle = (y - 12) % 17 >= 14;
        let main_aisle = (58..62).contains(&x);
        let side_aisle = !(4..=W - 5).contains(&x);
        if cross_aisle || main_aisle || side_aisle || y > H - 4 {
            return true;
        }
        // Shelving: double racks two cells wide, then a one-cell pick aisle.
        (x - 4) % 3 == 2
    })
}
