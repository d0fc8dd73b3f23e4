//! Warehouse-like sites of any size at 5 cm a cell, for measuring how planning cost grows with
//! the map: an outer wall, an open loading dock with pillars along one side, and blocks of
//! double shelving racks with pick aisles between them, cross aisles between the blocks and a
//! perimeter aisle — dimensions in metres, as a real site is laid out, so a 6000 × 4000 map is
//! a 300 m × 200 m hall whose aisles fit a robot inflated by Nav2's 0.55 m.

use gridplan::grid::{Cell, Grid};

/// Metres a cell.
pub const RESOLUTION: f64 = 0.05;

/// Cells in `decimetres`.
const fn cells(decimetres: u32) -> u32 {
    // 5 cm a cell: 2 cells a decimetre.
    decimetres * 2
}

const WALL: u32 = cells(3);
const PERIMETER_AISLE: u32 = cells(40);
const DOCK: u32 = cells(120);
const PILLAR: u32 = cells(6);
const PILLAR_EVERY: u32 = cells(100);
const RACK_DEPTH: u32 = cells(12);
const PICK_AISLE: u32 = cells(30);
const RACK_LENGTH: u32 = cells(240);
const CROSS_AISLE: u32 = cells(45);

/// A `width` × `height` site.
pub fn site(width: u32, height: u32) -> Grid {
    Grid::from_fn(width, height, |x, y| is_free(x, y, width, height))
}

fn is_free(x: u32, y: u32, width: u32, height: u32) -> bool {
    let inside = x >= WALL && y >= WALL && x < width - WALL && y < height - WALL;
    if !inside {
        // Two doors: top left and right middle.
        let top_door = y < WALL && (cells(40)..cells(80)).contains(&x);
        let side_door = x >= width - WALL && (height / 2..height / 2 + cells(40)).contains(&y);
        return top_door || side_door;
    }
    let (x, y) = (x - WALL, y - WALL);
    let (w, h) = (width - 2 * WALL, height - 2 * WALL);
    if y < DOCK {
        // The dock: open floor with square pillars on a grid.
        let px = x % PILLAR_EVERY;
        let py = y % PILLAR_EVERY;
        return !(px >= PILLAR_EVERY - PILLAR && py >= PILLAR_EVERY - PILLAR);
    }
    let y = y - DOCK;
    let h = h - DOCK;
    let perimeter = x < PERIMETER_AISLE
        || x >= w.saturating_sub(PERIMETER_AISLE)
        || y >= h.saturating_sub(PERIMETER_AISLE);
    if perimeter {
        return true;
    }
    // Racks run along x in segments separated by cross aisles.
    let along = (x - PERIMETER_AISLE) % (RACK_LENGTH + CROSS_AISLE);
    if along >= RACK_LENGTH {
        return true;
    }
    // Across: a pick aisle, then a double rack (two racks back to back).
    let across = y % (PICK_AISLE + 2 * RACK_DEPTH);
    across < PICK_AISLE
}

/// Corner-to-corner endpoints: the dock's far top-left corner and the bottom-right of the
/// perimeter aisle, both in the open.
pub fn corners(width: u32, height: u32) -> (Cell, Cell) {
    let margin = WALL + cells(10);
    (
        Cell::new(margin, margin),
        Cell::new(width - margin - 1, height - margin - 1),
    )
}
