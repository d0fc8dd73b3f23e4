//! Co-linear node removal (the paper's Eq. 14): the first half of its path smoothing, and all
//! of `smoothing: "collinear"`. Its tests live with the Bezier tests in `smooth.rs`, which
//! share their random legal paths.

use crate::grid::Cell;

/// Removes the middle node of every collinear triple (Eq. 14), keeping the first and last node.
///
/// Eq. 14 tests `(y₃ − y₁)(x₂ − x₁) − (y₂ − y₁)(x₃ − x₁) = 0` for parent, current and child.
/// One sweep with an anchor is enough: the result is built on a stack, and a new node first
/// pops every top node that is collinear with the node below it and the new one. Afterwards no
/// three consecutive nodes are collinear — also for knight-move runs such as (2, 1) steps,
/// repeated nodes and reversals — because each push restores that invariant at the top.
///
/// Removing a node never adds territory: the segment that replaces two collinear segments lies
/// on them, so a polyline that was collision-free stays so.
///
/// - `path`: the cells of a path in order; any length.
///
/// Returns the kept nodes in their original order. O(n) time: every node is pushed and popped
/// at most once. The arithmetic is exact (`i128`), so it cannot overflow for any `u32` cells.
///
/// ```
/// use gridplan::grid::Cell;
/// use gridplan::path::remove_collinear;
/// let path = [(0, 0), (1, 0), (2, 0), (3, 1), (4, 2)].map(|(x, y)| Cell::new(x, y));
/// assert_eq!(remove_collinear(&path), [path[0], path[2], path[4]]);
/// ```
pub fn remove_collinear(path: &[Cell]) -> Vec<Cell> {
    let mut kept: Vec<Cell> = Vec::with_capacity(path.len());
    for &cell in path {
        while kept.len() >= 2 && cross(kept[kept.len() - 2], kept[kept.len() - 1], cell) == 0 {
            kept.pop();
        }
        kept.push(cell);
    }
    kept
}

/// Eq. 14's left-hand side for parent `a`, current `b` and child `c`.
pub(super) fn cross(a: Cell, b: Cell, c: Cell) -> i128 {
    let d = |p: Cell, q: Cell| (q.x as i128 - p.x as i128, q.y as i128 - p.y as i128);
    let ((abx, aby), (acx, acy)) = (d(a, b), d(a, c));
    acy * abx - aby * acx
}
