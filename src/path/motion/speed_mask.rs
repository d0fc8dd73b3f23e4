//! Nav2's speed filter as a per-cell speed cap, and the walk along a piece through the cells it
//! crosses.
//!
//! Nav2 (`nav2_costmap_2d/plugins/costmap_filters/speed_filter.cpp`,
//! `SpeedFilter::getSpeedLimitAtPose`) reads the mask's `OccupancyGrid` value v of the robot's
//! cell and, with the filter info's `base` and `multiplier`:
//! - v = 0: no limit (`SPEED_MASK_NO_LIMIT`);
//! - v = −1 (unknown): an error is logged and nothing is published, so the limit in force
//!   stays;
//! - otherwise the limit is `v · multiplier + base`: percent of the robot's top speed
//!   (`type` 1), no limit when outside 0..100; or m/s (`type` 2), no limit when below 0.
//!
//! The limit published is 0.0 for "no limit" (`NO_SPEED_LIMIT`), so a computed limit of exactly
//! 0 also lifts the limit in the controllers (`setSpeedLimit` compares with `NO_SPEED_LIMIT`).
//! The controllers combine it with their top speed: a percentage scales it
//! (`max_speed · limit / 100`, DWB's `KinematicsHandler::setSpeedLimit` and Regulated Pure
//! Pursuit alike); an absolute limit replaces it when it is lower (DWB; we never go above the
//! top speed).

use super::profile::Stretch;
use super::MotionLimits;
use crate::grid::{Cell, MapParts};

/// How a speed filter reads its mask values (Nav2's `CostmapFilterInfo.type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilterType {
    /// `SPEED_FILTER_PERCENT` (1): the limit is a percentage of the top speed.
    Percent,
    /// `SPEED_FILTER_ABSOLUTE` (2): the limit is a speed, in the itinerary's units/s.
    Absolute,
}

/// A speed filter's info: how a mask value becomes a limit (`limit = value · multiplier +
/// base`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedFilter {
    /// Percent or absolute.
    pub kind: FilterType,
    /// Added to the scaled value (Nav2's default 0).
    pub base: f64,
    /// The value's scale (Nav2's default 1).
    pub multiplier: f64,
}

/// The limit a mask value sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedLimit {
    /// No limit: the robot's top speed.
    None,
    /// The limit in force stays (an unknown mask cell).
    Unchanged,
    /// A share of the top speed, in percent, in (0, 100].
    Percent(f64),
    /// A speed, above 0.
    Absolute(f64),
}

impl SpeedFilter {
    /// The limit Nav2 sets for the mask value `value` (−1 unknown, 0 none, 1..100).
    pub fn limit(&self, value: i8) -> SpeedLimit {
        match value {
            0 => SpeedLimit::None,
            v if v < 0 => SpeedLimit::Unchanged,
            v => {
                let limit = f64::from(v) * self.multiplier + self.base;
                match self.kind {
                    _ if limit == 0.0 => SpeedLimit::None,
                    FilterType::Percent if (0.0..=100.0).contains(&limit) => {
                        SpeedLimit::Percent(limit)
                    }
                    FilterType::Absolute if limit > 0.0 => SpeedLimit::Absolute(limit),
                    _ => SpeedLimit::None,
                }
            }
        }
    }
}

impl SpeedLimit {
    /// The speed allowed under this limit for a robot whose top speed is `max_speed`.
    fn cap(self, max_speed: f64) -> f64 {
        match self {
            SpeedLimit::None | SpeedLimit::Unchanged => max_speed,
            SpeedLimit::Percent(p) => max_speed * p / 100.0,
            SpeedLimit::Absolute(v) => v.min(max_speed),
        }
    }
}

/// The limit in force as the robot goes: what an unknown cell keeps.
#[derive(Debug, Clone, Copy)]
pub(super) struct InForce(SpeedLimit);

impl Default for InForce {
    fn default() -> Self {
        Self(SpeedLimit::None)
    }
}

/// A speed mask on a map: a map of Nav2 occupancy values lying on it cell for cell (same size
/// and frame; the caller checks), read through a filter.
#[derive(Debug, Clone, Copy)]
pub struct SpeedMask<'a> {
    /// The mask's cells: its occupancy values are what the filter reads — 100 for occupied,
    /// 1..99 for graded (`scale` mode) cells, 0 free, −1 unknown.
    pub map: MapParts<'a>,
    /// How values become limits.
    pub filter: SpeedFilter,
}

impl SpeedMask<'_> {
    /// Appends to `out` the stretches of the straight piece from `from` to `to` (cell
    /// centres): one per run of crossed cells with the same cap, in order. A cell off the mask
    /// keeps the limit in force, as Nav2 does for a pose it cannot place on the mask.
    pub(super) fn stretches(
        &self,
        from: Cell,
        to: Cell,
        cell_size: f64,
        limits: &MotionLimits,
        in_force: &mut InForce,
        out: &mut Vec<Stretch>,
    ) {
        let length = super::distance(from, to) * cell_size;
        let mut push = |cell: Cell, share: f64| {
            let value = match self.map.grid.contains(cell) {
                true => self.map.occupancy(cell),
                false => -1,
            };
            match self.filter.limit(value) {
                SpeedLimit::Unchanged => {}
                limit => in_force.0 = limit,
            }
            let stretch = Stretch {
                length: share * length,
                speed: in_force.0.cap(limits.max_speed),
            };
            match out.last_mut() {
                Some(last) if last.speed == stretch.speed => last.length += stretch.length,
                _ => out.push(stretch),
            }
        };
        walk(from, to, &mut push);
    }
}

/// Calls `visit(cell, share)` for every cell the segment between the centres of `from` and
/// `to` passes through, in order, `share` being the fraction of the segment inside it (the
/// shares add up to 1). A segment through a cell corner goes straight to the diagonal
/// neighbour: the cells it only touches are not visited.
///
/// The crossings are ordered exactly: the k-th vertical boundary (from 0) lies at the
/// fraction (2k + 1) / (2|dx|) of the segment, the j-th horizontal one at (2j + 1) / (2|dy|),
/// and two are compared by cross-multiplying in `i128`. O(|dx| + |dy|).
fn walk(from: Cell, to: Cell, visit: &mut impl FnMut(Cell, f64)) {
    let dx = i64::from(to.x) - i64::from(from.x);
    let dy = i64::from(to.y) - i64::from(from.y);
    let (nx, ny) = (dx.unsigned_abs() as i128, dy.unsigned_abs() as i128);
    let (sx, sy) = (dx.signum(), dy.signum());
    let (mut x, mut y) = (i64::from(from.x), i64::from(from.y));
    let (mut k, mut j) = (0i128, 0i128);
    let mut at = 0.0;
    let fraction = |i: i128, n: i128| (2 * i + 1) as f64 / (2 * n) as f64;
    while k < nx || j < ny {
        // Which boundary comes next: vertical k at (2k+1)/(2nx), horizontal j at (2j+1)/(2ny).
        let order = match (k < nx, j < ny) {
            (true, true) => ((2 * k + 1) * ny).cmp(&((2 * j + 1) * nx)),
            (true, false) => std::cmp::Ordering::Less,
            _ => std::cmp::Ordering::Greater,
        };
        let next = match order {
            std::cmp::Ordering::Greater => fraction(j, ny),
            _ => fraction(k, nx),
        };
        visit(cell(x, y), next - at);
        at = next;
        if order != std::cmp::Ordering::Greater {
            x += sx;
            k += 1;
        }
        if order != std::cmp::Ordering::Less {
            y += sy;
            j += 1;
        }
    }
    visit(cell(x, y), 1.0 - at);
}

/// A cell the walk reached: between two cells of the map, so its coordinates fit.
fn cell(x: i64, y: i64) -> Cell {
    Cell::new(x as u32, y as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(from: (u32, u32), to: (u32, u32)) -> Vec<((u32, u32), f64)> {
        let mut out = Vec::new();
        walk(
            Cell::new(from.0, from.1),
            Cell::new(to.0, to.1),
            &mut |c, s| out.push(((c.x, c.y), s)),
        );
        out
    }

    #[test]
    fn a_walk_visits_the_crossed_cells_with_their_shares() {
        let straight = cells((3, 1), (0, 1));
        let expected = [
            ((3, 1), 1.0 / 6.0),
            ((2, 1), 1.0 / 3.0),
            ((1, 1), 1.0 / 3.0),
        ];
        assert_eq!(straight.len(), 4);
        for (got, want) in straight.iter().zip(&expected) {
            assert_eq!(got.0, want.0);
            assert!((got.1 - want.1).abs() < 1e-12);
        }
        assert_eq!(straight[3].0, (0, 1));
        // A diagonal goes corner to corner, never into the side cells.
        let diagonal: Vec<_> = cells((0, 0), (2, 2)).into_iter().map(|c| c.0).collect();
        assert_eq!(diagonal, [(0, 0), (1, 1), (2, 2)]);
        // A knight's move (2, 1) crosses four cells: 1/4, 1/4, 1/4, 1/4 of it.
        let knight = cells((0, 0), (2, 1));
        let visited: Vec<_> = knight.iter().map(|c| c.0).collect();
        assert_eq!(visited, [(0, 0), (1, 0), (1, 1), (2, 1)]);
        assert!(knight.iter().all(|c| (c.1 - 0.25).abs() < 1e-12));
        assert_eq!(cells((5, 5), (5, 5)), [((5, 5), 1.0)]);
    }

    #[test]
    fn filter_values_follow_nav2() {
        // Nav2's bringup speed filter: percent, base 100, multiplier −1.
        let bringup = SpeedFilter {
            kind: FilterType::Percent,
            base: 100.0,
            multiplier: -1.0,
        };
        assert_eq!(bringup.limit(0), SpeedLimit::None);
        assert_eq!(bringup.limit(-1), SpeedLimit::Unchanged);
        assert_eq!(bringup.limit(50), SpeedLimit::Percent(50.0));
        assert_eq!(
            bringup.limit(100),
            SpeedLimit::None,
            "0 % is NO_SPEED_LIMIT"
        );
        let over = SpeedFilter {
            base: 150.0,
            ..bringup
        };
        assert_eq!(over.limit(20), SpeedLimit::None, "130 % is out of bounds");
        let absolute = SpeedFilter {
            kind: FilterType::Absolute,
            base: -10.0,
            multiplier: 0.5,
        };
        assert_eq!(absolute.limit(10), SpeedLimit::None, "below 0 m/s");
        assert_eq!(absolute.limit(75), SpeedLimit::Absolute(27.5));
        assert_eq!(SpeedLimit::Absolute(3.0).cap(2.0), 2.0);
        assert_eq!(SpeedLimit::Percent(25.0).cap(2.0), 0.5);
    }
}
