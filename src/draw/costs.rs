//! The cost layer, painted under the obstacles, the expanded cells and the path: what a
//! cost-aware planner pays to cross, so a reader sees why a path keeps off the walls.
//!
//! * Graded costs 1..=252 fall into [`LEVELS`] bands of (nearly) equal width — 1–51, 52–102,
//!   103–153, 154–204, 205–252 — since a move's price grows linearly with the cost. Each band
//!   `k` is one translucent path of the warm [`COST`] colour covering every drawn cell whose
//!   cost is in band `k` *or higher*: the bands nest, so their opacities stack and a costlier
//!   cell is darker, and a row that crosses a wall's inflation gives one run per band instead
//!   of one on each side of the wall.
//! * Inscribed cells (253) — where a circular robot's centre puts its body on an obstacle —
//!   are an opaque light purple on top of the bands: a different hue, not a sixth band, as
//!   at the default `lethal_cost` the planner may not enter them at all.
//! * Lethal cells (254) are obstacles; the grid blocks them and `draw_blocked` paints them.
//!   Should the grid leave one free (a keep-out zone applied to the costs only), it is painted
//!   in the obstacles' colour here, so the zone does not look like open floor.
//! * Unknown cells (255) the grid leaves free (`allow_unknown`) are light grey; those it
//!   blocks are obstacles like any other.
//!
//! On big maps each `block × block` block of cells (the same blocks as the obstacles') takes
//! the **highest** cost among its cells, not the mean: a one-cell inscribed ring or a narrow
//! costly gap must not fade into free space when the picture has fewer pixels than the map
//! has cells, since that is exactly what the planner avoids. Every shade is written as
//! rectangles merged along rows and then down columns, which keeps a 2000 × 2000 inflated map
//! to a few hundred kilobytes (a test measures it).

use super::format::num;
use super::layers::write_rects;
use super::style::BLOCKED;
use crate::grid::{Cell, CostLayer, Grid};
use std::fmt::Write as _;

/// Number of bands the graded costs 1..=252 are drawn in.
pub(super) const LEVELS: u8 = 5;
/// The bands' warm colour, and the opacity each band adds.
const COST: &str = "#e6550d";
const LEVEL_OPACITY: f64 = 0.14;
/// Inscribed cells: opaque, so they read the same over any band.
const INSCRIBED: &str = "#9e9ac8";
/// Unknown cells the grid leaves free.
const UNKNOWN: &str = "#bdbdbd";
const UNKNOWN_OPACITY: f64 = 0.6;

/// A drawn block's rank, from its costliest cell: 0 free, 1..=LEVELS the graded bands,
/// `INSCRIBED_RANK` inscribed or lethal. Lethal ranks with inscribed so that the bands and
/// the inscribed ring run on under the obstacle that covers them, one run per row.
const INSCRIBED_RANK: u8 = LEVELS + 1;
/// Flags beside the rank, in the same byte: the block holds a cell of that cost which the
/// grid leaves free.
const RANK_MASK: u8 = 0b0111;
const UNKNOWN_FREE: u8 = 0b1000;
const LETHAL_FREE: u8 = 0b1_0000;
const INSCRIBED_FREE: u8 = 0b10_0000;

/// The rank of one cost (see [`INSCRIBED_RANK`]); unknown ranks as free.
fn rank(cost: u8) -> u8 {
    match cost {
        CostLayer::FREE | CostLayer::UNKNOWN => 0,
        1..=CostLayer::MAX_GRADED => 1 + (cost - 1) / (CostLayer::MAX_GRADED / LEVELS + 1),
        _ => INSCRIBED_RANK,
    }
}

/// Paint of the cost swatch's `level`-th step (from 1): the opacity `level` stacked bands
/// give, so the legend matches the map.
pub(super) fn level_paint(level: u8) -> String {
    let opacity = 1.0 - (1.0 - LEVEL_OPACITY).powi(level as i32);
    format!(r#"fill="{COST}" fill-opacity="{}""#, num(opacity))
}

/// Paint of inscribed cells.
pub(super) fn inscribed_paint() -> String {
    format!(r#"fill="{INSCRIBED}""#)
}

/// Paint of unknown cells the grid leaves free.
pub(super) fn unknown_paint() -> String {
    format!(r#"fill="{UNKNOWN}" fill-opacity="{UNKNOWN_OPACITY}""#)
}

/// The cost layer reduced to the drawn blocks.
pub(super) struct CostShading {
    block: u32,
    /// Blocks per row.
    bw: usize,
    /// Per block, row-major: its rank, or-ed with the flags of its cells.
    blocks: Vec<u8>,
    /// The highest graded rank of any cell (0 when no cell is graded).
    graded: u8,
    /// The flags of all blocks, or-ed.
    flags: u8,
}

impl CostShading {
    /// The shading of `costs` over `grid` in `block × block` blocks; `None` when the layer is
    /// not the grid's size or shows nothing (all free, or costly only where the grid is
    /// blocked and the obstacles cover it). One pass over the costs; the grid is asked only
    /// about inscribed, lethal and unknown cells.
    pub(super) fn new(grid: &Grid, costs: &CostLayer, block: u32) -> Option<Self> {
        let (w, h) = (grid.width(), grid.height());
        if (costs.width(), costs.height()) != (w, h) || block == 0 || w == 0 {
            return None;
        }
        let bw = w.div_ceil(block) as usize;
        let mut blocks = vec![0u8; bw * h.div_ceil(block) as usize];
        let (mut graded, mut flags) = (0, 0);
        for (y, row) in (0..h).zip(costs.costs().chunks_exact(w as usize)) {
            let out = &mut blocks[(y / block) as usize * bw..][..bw];
            for (x, &cost) in (0..w).zip(row) {
                if cost == CostLayer::FREE {
                    continue;
                }
                let r = rank(cost);
                let flag = match cost {
                    1..=CostLayer::MAX_GRADED => {
                        graded = graded.max(r);
                        0
                    }
                    _ if !grid.is_free(Cell::new(x, y)) => 0,
                    CostLayer::INSCRIBED => INSCRIBED_FREE,
                    CostLayer::LETHAL => LETHAL_FREE,
                    _ => UNKNOWN_FREE,
                };
                let b = &mut out[(x / block) as usize];
                *b = (*b & RANK_MASK).max(r) | (*b & !RANK_MASK) | flag;
                flags |= flag;
            }
        }
        (graded > 0 || flags != 0).then_some(Self {
            block,
            bw,
            blocks,
            graded,
            flags,
        })
    }

    /// Whether graded bands are drawn (the legend's "cost").
    pub(super) fn shows_graded(&self) -> bool {
        self.graded > 0
    }

    /// Whether inscribed cells the grid leaves free are drawn (the legend's "inscribed").
    pub(super) fn shows_inscribed(&self) -> bool {
        self.flags & INSCRIBED_FREE != 0
    }

    /// Whether unknown cells the grid leaves free are drawn (the legend's "unknown").
    pub(super) fn shows_unknown(&self) -> bool {
        self.flags & UNKNOWN_FREE != 0
    }

    /// The shading as one group of paths, bottom to top: unknown cells, the bands (as many as
    /// the costliest graded cell needs), inscribed cells, and lethal cells the grid leaves
    /// free. `w` × `h` is the map's size in cells.
    pub(super) fn draw(&self, out: &mut String, w: u32, h: u32) {
        out.push_str("<g id=\"costs\" shape-rendering=\"crispEdges\">\n");
        let mut layer = |id: &str, paint: String, set: &dyn Fn(u8) -> bool| {
            let _ = write!(out, r#"<path id="{id}" {paint} d=""#);
            write_rects(out, w, h, self.block, |bx, by| {
                set(self.blocks[by as usize * self.bw + bx as usize])
            });
            out.push_str("\"/>\n");
        };
        if self.shows_unknown() {
            layer("unknown", unknown_paint(), &|b| b & UNKNOWN_FREE != 0);
        }
        for level in 1..=self.graded {
            layer(
                &format!("cost-{level}"),
                format!(r#"fill="{COST}" fill-opacity="{LEVEL_OPACITY}""#),
                &|b| b & RANK_MASK >= level,
            );
        }
        if self.shows_inscribed() {
            layer("inscribed", inscribed_paint(), &|b| {
                b & RANK_MASK == INSCRIBED_RANK
            });
        }
        if self.flags & LETHAL_FREE != 0 {
            layer("lethal", format!(r#"fill="{BLOCKED}""#), &|b| {
                b & LETHAL_FREE != 0
            });
        }
        out.push_str("</g>\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_split_the_graded_costs_evenly() {
        let ranks: Vec<u8> = [0, 1, 51, 52, 102, 103, 204, 205, 252, 253, 254, 255]
            .map(rank)
            .to_vec();
        assert_eq!(ranks, [0, 1, 1, 2, 2, 3, 4, 5, 5, 6, 6, 0]);
    }

    #[test]
    fn a_block_takes_its_costliest_cell() {
        // 4 × 2 cells in 2 × 2 blocks: the left block holds one graded cell of band 4 beside
        // free ones, the right one an inscribed cell.
        let grid = Grid::from_fn(4, 2, |_, _| true);
        let costs = CostLayer::from_costs(4, 2, vec![0, 0, 0, 253, 0, 160, 0, 0]).unwrap();
        let shading = CostShading::new(&grid, &costs, 2).unwrap();
        assert_eq!(shading.blocks, [4, INSCRIBED_RANK | INSCRIBED_FREE]);
        assert!(shading.shows_graded() && shading.shows_inscribed() && !shading.shows_unknown());
        // Unknown and lethal cells count only where the grid leaves them free.
        let blocked = Grid::from_fn(4, 2, |x, _| x < 2);
        let costs = CostLayer::from_costs(4, 2, vec![255, 0, 255, 254, 0, 0, 0, 0]).unwrap();
        let shading = CostShading::new(&blocked, &costs, 1).unwrap();
        assert!(shading.shows_unknown() && !shading.shows_graded());
        assert_eq!(shading.flags, UNKNOWN_FREE);
        let costs = CostLayer::from_costs(4, 2, vec![0, 0, 255, 254, 0, 0, 0, 0]).unwrap();
        assert!(CostShading::new(&blocked, &costs, 1).is_none());
    }
}
