//! Building a [`CostLayer`] from a map, with the rules of Nav2's costmap as a robotics team
//! configures it: the static layer, then the inflation layer, then the keep-out filter.
//!
//! 1. **Static layer** (`static_layer.cpp`, `interpretValue` with `lethal_threshold` 100 and
//!    `track_unknown_space`): an occupied cell is 254, an unknown one 255, a graded value v
//!    (1..99) is ⌊v / 100 · 254⌋ with `use_map_costs` (`trinary_costmap: false`), else free.
//! 2. **Inflation layer** (`inflation_layer.cpp`, `computeCost` and `updateCosts`): with d the
//!    exact Euclidean distance (cells) to the nearest lethal cell, r the resolution and R the
//!    inflation radius rounded up to cells, a cell with d ≤ R gets d = 0 → 254,
//!    d·r ≤ inscribed → 253, else ⌊252 · e^(−k (d·r − inscribed))⌋; an unknown cell takes that
//!    only when it is 253 or more, any other cell the larger of the two. Unknown space is not
//!    inflated (Nav2's `inflate_around_unknown: false`).
//! 3. **Keep-out filter** (`keepout_filter.cpp`), after the layers as Nav2's filters run after
//!    them, so the zone itself is not inflated: the mask's occupied cells become 254.
//!
//! The distance field of step 2 is computed in every case: it is the layer's clearance.
//!
//! Cost: one pass over the map per step, plus the distance transform; memory 5 bytes per cell
//! (the costs and the squared distances) and O(width) of scratch.

use super::{Cell, CostLayer, CostLayerError, CostSpec, DistanceField, Frame, Inflation, MapParts};

/// Rows between two polls of `should_stop`, as in [`inflate_until`](super::inflate_until).
const ROWS_PER_POLL: usize = 8;

/// How far a keep-out mask's frame may be from the map's (resolution and origin) and still be
/// the same frame: far below a cell, above the rounding of a frame read from text or ROS.
const FRAME_TOLERANCE: f64 = 1e-9;

/// Nav2's static-layer `lethal_cost_threshold` default: occupancy 100 is lethal, and graded
/// values scale against it.
const LETHAL_OCCUPANCY: f64 = 100.0;

/// The most squared distances the inflation cost table holds (a radius of 256 cells); costs of
/// larger radii are computed per cell, so a huge radius costs time, not memory.
const COST_TABLE_LIMIT: u64 = 1 << 16;

impl CostLayer {
    /// Builds the layer of `map` (a grid with its unknown and graded layers and frame, see
    /// [`MapParts`]) as Nav2's costmap would (see the module doc for the rules).
    ///
    /// - `spec`: inflation, whether graded values are costs, and a keep-out mask.
    /// - `should_stop`: asked every few rows of each pass; once it returns true the build gives
    ///   up with `Ok(None)`, so a large map can be held to a request's deadline.
    ///
    /// Errors: [`CostLayerError::MaskMismatch`] when the mask's size or frame is not the map's.
    ///
    /// Time O(cells): 40–50 ms for the 2000 × 2000 `100by100_10` with inflation, most of it
    /// the distance transform (`cargo test --release --test costmap -- --ignored`); memory
    /// 5 bytes per cell.
    pub fn build(
        map: MapParts<'_>,
        spec: &CostSpec<'_>,
        mut should_stop: impl FnMut() -> bool,
    ) -> Result<Option<CostLayer>, CostLayerError> {
        if let Some(mask) = &spec.keepout {
            check_mask(&map, mask)?;
        }
        let Some(mut costs) = static_costs(&map, spec.use_map_costs, &mut should_stop) else {
            return Ok(None);
        };
        let (w, h) = (map.grid.width(), map.grid.height());
        let is_lethal = |i: usize| costs[i] == CostLayer::LETHAL;
        let Some(distance) = DistanceField::compute_until(w, h, is_lethal, &mut should_stop) else {
            return Ok(None);
        };
        if let Some(inflation) = &spec.inflation {
            let resolution = map.frame.map_or(1.0, Frame::resolution);
            let done = inflate(
                &mut costs,
                &distance,
                inflation,
                resolution,
                &mut should_stop,
            );
            if done.is_none() {
                return Ok(None);
            }
        }
        if let Some(mask) = &spec.keepout {
            if keep_out(&mut costs, mask, &mut should_stop).is_none() {
                return Ok(None);
            }
        }
        Ok(Some(CostLayer::with_distance(costs, distance)))
    }
}

/// The static layer's costs of the map's cells, row-major; `None` when told to stop.
///
/// Free and blocked come from the grid 64 cells at a time; the unknown and graded layers, when
/// the map has them, then overwrite their own cells (unknown cells are blocked in the grid,
/// graded ones free, so the order does not matter).
fn static_costs(
    map: &MapParts<'_>,
    use_map_costs: bool,
    should_stop: &mut impl FnMut() -> bool,
) -> Option<Vec<u8>> {
    let grid = map.grid;
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    let mut costs = vec![CostLayer::FREE; w * h];
    for (y, row) in costs.chunks_exact_mut(w.max(1)).enumerate() {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        let first = grid.padded_index(Cell::new(0, y as u32));
        for (chunk, block) in row.chunks_mut(64).enumerate() {
            let free = grid.bits_from(first + chunk * 64);
            for (i, cost) in block.iter_mut().enumerate() {
                // 0 for a free cell, 254 for a blocked one, without a branch.
                *cost = CostLayer::LETHAL * (1 - (free >> i & 1) as u8);
            }
        }
    }
    if let Some(unknown) = map.unknown {
        for cell in unknown.iter().filter(|c| grid.contains(*c)) {
            let cost = &mut costs[cell.y as usize * w + cell.x as usize];
            if *cost == CostLayer::LETHAL {
                *cost = CostLayer::UNKNOWN;
            }
        }
    }
    if let Some(graded) = map.graded.filter(|_| use_map_costs) {
        for (cost, &v) in costs.iter_mut().zip(graded.bytes()) {
            if v > 0 && *cost == CostLayer::FREE {
                // Nav2: `double scale = value / lethal_threshold; return scale * 254;`,
                // truncated to an unsigned char.
                *cost = (f64::from(v) / LETHAL_OCCUPANCY * f64::from(CostLayer::LETHAL)) as u8;
            }
        }
    }
    Some(costs)
}

/// Nav2's `computeCost` of a cell `distance` cells from the nearest lethal cell.
///
/// The cast truncates as Nav2's `static_cast<unsigned char>` does; the clamp only matters for
/// parameters the service refuses anyway (a negative `k` would raise the cost above 252).
fn nav2_cost(distance: f64, resolution: f64, inflation: &Inflation) -> u8 {
    if distance == 0.0 {
        CostLayer::LETHAL
    } else if distance * resolution <= inflation.inscribed_radius {
        CostLayer::INSCRIBED
    } else {
        // Nav2 writes −1.0 · k; negation is exact, so −k is the same number.
        let factor = (-inflation.cost_scaling_factor
            * (distance * resolution - inflation.inscribed_radius))
            .exp();
        let max = f64::from(CostLayer::MAX_GRADED);
        (max * factor).min(max) as u8
    }
}

/// Adds the inflation potential to `costs` as Nav2's `updateCosts` does; `None` when told to
/// stop.
fn inflate(
    costs: &mut [u8],
    distance: &DistanceField,
    inflation: &Inflation,
    resolution: f64,
    should_stop: &mut impl FnMut() -> bool,
) -> Option<()> {
    // Nav2's `cellDistance`: max(0, ceil(radius / resolution)); a NaN radius gives 0 too.
    let cell_radius = (inflation.inflation_radius / resolution).ceil().max(0.0) as u64;
    if cell_radius == 0 {
        return Some(()); // Nav2's inflation layer does nothing at a radius of 0 cells
    }
    // Below u32::MAX, which marks "no lethal cell at all".
    let reach = cell_radius
        .saturating_mul(cell_radius)
        .min(u64::from(u32::MAX - 1));
    // d² is an integer, so the costs of all useful d² fit a table: no `exp` per cell.
    let w = u64::from(distance.width().saturating_sub(1));
    let h = u64::from(distance.height().saturating_sub(1));
    let table_len = reach.min(COST_TABLE_LIMIT).min(w * w + h * h) + 1;
    let table: Vec<u8> = (0..table_len)
        .map(|d2| nav2_cost((d2 as f64).sqrt(), resolution, inflation))
        .collect();
    // Past the inflation radius the cost is 0, which changes no cell. When the table reaches
    // the radius, one more entry says so and every cell reads the table without a branch.
    let beyond = table.len() as u64;
    let covers_radius = reach < beyond;
    let table: Vec<u8> = table.into_iter().chain([CostLayer::FREE]).collect();
    let cost_at = |d2: u32| {
        let d2 = u64::from(d2);
        if covers_radius {
            table[d2.min(beyond) as usize]
        } else if d2 > reach {
            CostLayer::FREE
        } else if d2 < beyond {
            table[d2 as usize]
        } else {
            nav2_cost((d2 as f64).sqrt(), resolution, inflation)
        }
    };
    let width = distance.width().max(1) as usize;
    let rows = costs
        .chunks_exact_mut(width)
        .zip(distance.squared_all().chunks_exact(width));
    for (y, (row, squared)) in rows.enumerate() {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        for (cost, &d2) in row.iter_mut().zip(squared) {
            let inflated = cost_at(d2);
            *cost = combine(*cost, inflated);
        }
    }
    Some(())
}

/// A cell's cost once the inflation layer has been over it, as Nav2's `updateCosts` combines
/// them: an unknown cell takes only an inscribed or lethal cost, any other the larger.
#[inline]
fn combine(old: u8, inflated: u8) -> u8 {
    if old == CostLayer::UNKNOWN {
        if inflated >= CostLayer::INSCRIBED {
            inflated
        } else {
            CostLayer::UNKNOWN
        }
    } else {
        old.max(inflated)
    }
}

/// Makes the mask's occupied cells (blocked and not unknown) lethal; `None` when told to stop.
fn keep_out(
    costs: &mut [u8],
    mask: &MapParts<'_>,
    should_stop: &mut impl FnMut() -> bool,
) -> Option<()> {
    let grid = mask.grid;
    let width = (grid.width() as usize).max(1);
    for (y, row) in costs.chunks_exact_mut(width).enumerate() {
        if y % ROWS_PER_POLL == 0 && should_stop() {
            return None;
        }
        let first = grid.padded_index(Cell::new(0, y as u32));
        for (x, cost) in row.iter_mut().enumerate() {
            if !grid.is_free_padded(first + x)
                && !mask
                    .unknown
                    .is_some_and(|u| u.contains(Cell::new(x as u32, y as u32)))
            {
                *cost = CostLayer::LETHAL;
            }
        }
    }
    Some(())
}

impl CostLayer {
    /// Whether `mask` can be the keep-out mask of `map` ([`CostLayerError::MaskMismatch`]
    /// when not): what [`build`](Self::build) checks first, for a caller that wants to refuse a
    /// request before it spends time on anything else.
    pub fn check_mask(map: MapParts<'_>, mask: MapParts<'_>) -> Result<(), CostLayerError> {
        check_mask(&map, &mask)
    }

    /// The same check for any mask that must lie on the map cell for cell (a speed mask too),
    /// its messages naming it `what`.
    pub fn check_aligned(
        map: MapParts<'_>,
        mask: MapParts<'_>,
        what: &str,
    ) -> Result<(), CostLayerError> {
        check_aligned(&map, &mask, what)
    }
}

/// Checks that the keep-out mask lies on the map cell for cell.
fn check_mask(map: &MapParts<'_>, mask: &MapParts<'_>) -> Result<(), CostLayerError> {
    check_aligned(map, mask, "keep-out mask")
}

/// Checks that the mask lies on the map cell for cell: the same size and the same frame.
fn check_aligned(
    map: &MapParts<'_>,
    mask: &MapParts<'_>,
    what: &str,
) -> Result<(), CostLayerError> {
    let size = |p: &MapParts<'_>| (p.grid.width(), p.grid.height());
    let ((w, h), (mw, mh)) = (size(map), size(mask));
    if (w, h) != (mw, mh) {
        return Err(CostLayerError::MaskMismatch(format!(
            "the {what} is {mw} x {mh} cells, the map {w} x {h}"
        )));
    }
    let same = match (map.frame, mask.frame) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            let (oa, ob) = (a.origin(), b.origin());
            [
                (a.resolution(), b.resolution()),
                (oa.x, ob.x),
                (oa.y, ob.y),
                (oa.yaw, ob.yaw),
            ]
            .iter()
            .all(|(p, q)| (p - q).abs() <= FRAME_TOLERANCE)
        }
        _ => false,
    };
    if same {
        return Ok(());
    }
    Err(CostLayerError::MaskMismatch(format!(
        "the {what}'s frame ({}) is not the map's ({})",
        describe(mask.frame),
        describe(map.frame)
    )))
}

/// A frame as a mismatch message shows it.
fn describe(frame: Option<&Frame>) -> String {
    match frame {
        None => "none: cells only".to_string(),
        Some(f) => {
            let o = f.origin();
            format!(
                "resolution {} m, origin [{}, {}, {}]",
                f.resolution(),
                o.x,
                o.y,
                o.yaw
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::MapData;

    fn build(map: &MapData, spec: &CostSpec<'_>) -> Vec<u8> {
        let layer = CostLayer::build(map.parts(), spec, || false)
            .unwrap()
            .unwrap();
        layer.costs().to_vec()
    }

    fn inflation(radius: f64, k: f64, inscribed: f64) -> CostSpec<'static> {
        CostSpec {
            inflation: Some(Inflation {
                inflation_radius: radius,
                cost_scaling_factor: k,
                inscribed_radius: inscribed,
            }),
            ..CostSpec::default()
        }
    }

    #[test]
    fn inflation_follows_nav2s_formula_along_a_row() {
        let map = MapData::from_occupancy(6, 1, &[100, 0, 0, 0, 0, 0]);
        // d = 1 is inscribed; ⌊252 e^(−1)⌋ = 92, ⌊252 e^(−2)⌋ = 34; R = 3 ends it.
        assert_eq!(
            build(&map, &inflation(2.5, 1.0, 1.0)),
            [254, 253, 92, 34, 0, 0]
        );
        assert_eq!(build(&map, &CostSpec::default()), [254, 0, 0, 0, 0, 0]);
        assert_eq!(build(&map, &inflation(0.0, 1.0, 1.0)), [254, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn unknown_cells_take_only_inscribed_and_lethal_costs() {
        let map = MapData::from_occupancy(4, 1, &[100, -1, -1, 0]);
        assert_eq!(build(&map, &inflation(3.0, 1.0, 1.0)), [254, 253, 255, 34]);
        let layer = CostLayer::build(map.parts(), &CostSpec::default(), || false);
        let layer = layer.unwrap().unwrap();
        assert_eq!(layer.clearance(Cell::new(3, 0)), Some(3.0));
        let open = MapData::from_occupancy(2, 1, &[-1, 0]);
        let layer = CostLayer::build(open.parts(), &inflation(3.0, 1.0, 1.0), || false);
        let layer = layer.unwrap().unwrap();
        assert_eq!(layer.costs(), [255, 0]);
        assert_eq!(layer.clearance(Cell::new(1, 0)), Some(f64::INFINITY));
    }

    #[test]
    fn graded_values_scale_to_254_only_when_asked() {
        let map = MapData::from_occupancy(5, 1, &[1, 50, 99, 100, -1]);
        let spec = CostSpec {
            use_map_costs: true,
            ..CostSpec::default()
        };
        assert_eq!(build(&map, &spec), [2, 127, 251, 254, 255]);
        assert_eq!(build(&map, &CostSpec::default()), [0, 0, 0, 254, 255]);
    }

    #[test]
    fn a_keepout_zone_is_lethal_but_not_inflated() {
        let map = MapData::from_occupancy(5, 1, &[0; 5]);
        let mask = MapData::from_occupancy(5, 1, &[0, 0, 100, -1, 50]);
        let spec = CostSpec {
            keepout: Some(mask.parts()),
            ..inflation(3.0, 1.0, 1.0)
        };
        assert_eq!(build(&map, &spec), [0, 0, 254, 0, 0]);
        let layer = CostLayer::build(map.parts(), &spec, || false)
            .unwrap()
            .unwrap();
        assert_eq!(layer.clearance(Cell::new(2, 0)), Some(f64::INFINITY));
    }
}
