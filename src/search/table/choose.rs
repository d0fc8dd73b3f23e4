//! Which method fills a table: [`MethodChoice`]'s rule, and for `Auto` a measurement of both
//! contenders on a sample of the table.

use super::{
    check_bounds, jps_applies, MethodChoice, Row, TableError, TableJob, TableMethod, TableQuery,
};
use crate::grid::Cell;
use crate::search::{MapView, Plan, Scratch, Stop};
use std::time::{Duration, Instant};

/// Pairs timed by [`choose`]; a table of no more pairs runs per-pair JPS outright.
pub const PROBE_PAIRS: usize = 16;

/// The method for `query` on `map`, as [`MethodChoice`] asks.
///
/// `Auto` on a uniform 8-neighbour grid measures: up to [`PROBE_PAIRS`] JPS plans of pairs
/// spread over the table, and one Dijkstra from the first free point of the smaller side (the
/// sources' with [`TableQuery::forward_only`])
/// (stopped at its targets, as the table's would be), each scaled to the whole table (pairs ×
/// the mean JPS time against rows × the Dijkstra's time); the cheaper wins. The Dijkstra is
/// stopped as soon as it has run longer than a row may for JPS to stay cheaper, so the probe
/// costs at most about one row of the cheaper method, a percent of a 100 × 100 table. The choice can vary between runs where the two are
/// close; the table cannot (see the module doc).
pub fn choose<'a>(
    map: impl Into<MapView<'a>>,
    query: &TableQuery,
    scratch: &mut Scratch,
    stop: &Stop,
) -> Result<TableMethod, TableError> {
    let map = map.into();
    check_bounds(map.grid(), query)?;
    let dijkstra = if query.destinations.len() < query.sources.len() && !query.forward_only {
        TableMethod::DijkstraPerDestination
    } else {
        TableMethod::DijkstraPerSource
    };
    let jps = jps_applies(map, query);
    match query.method {
        MethodChoice::Dijkstra => return Ok(dijkstra),
        MethodChoice::Jps if jps => return Ok(TableMethod::JpsPerPair),
        MethodChoice::Jps => return Err(TableError::JpsUnavailable),
        MethodChoice::Auto if !jps => return Ok(dijkstra),
        MethodChoice::Auto => {}
    }
    let pairs = query.sources.len() * query.destinations.len();
    if pairs <= PROBE_PAIRS {
        return Ok(TableMethod::JpsPerPair);
    }
    let grid = map.grid();
    let first_free = |points: &[Cell]| points.iter().position(|&c| grid.is_free(c));
    let job = TableJob::new(map, query, dijkstra)?;
    let Some(root) = first_free(job.roots()) else {
        return Ok(dijkstra); // every row is empty: nothing to search either way
    };
    // JPS first, on pairs spread over the table, not one source's: path lengths vary across it.
    let (s, d) = (query.sources.len(), query.destinations.len());
    let sample = (0..PROBE_PAIRS)
        .map(|k| {
            let j = (k * d / PROBE_PAIRS + d / 2) % d;
            (query.sources[k * s / PROBE_PAIRS], query.destinations[j])
        })
        .filter(|&(a, b)| grid.is_free(a) && grid.is_free(b))
        .collect::<Vec<_>>();
    let Some(&first) = sample.first() else {
        return Ok(dijkstra);
    };
    let mut plan = Plan::default();
    // Untimed: the first search on a fresh scratch grows its arrays, which is no search's cost.
    job.jps_pair(first.0, first.1, scratch, stop, &mut plan)
        .map_err(TableError::Stopped)?;
    let timed = if sample.len() > 1 {
        &sample[1..]
    } else {
        &sample[..]
    };
    let started = Instant::now();
    for &(a, b) in timed {
        job.jps_pair(a, b, scratch, stop, &mut plan)
            .map_err(TableError::Stopped)?;
    }
    let per_pair = started.elapsed().as_secs_f64() / timed.len() as f64;
    let jps_total = per_pair * pairs as f64;
    // Then one Dijkstra row, given only the time at which the rows would cost more than JPS:
    // when JPS is far cheaper, as on open maps, the probe costs a hundredth of the table, not
    // a whole row.
    let budget = Duration::from_secs_f64(jps_total / job.rows() as f64);
    let started = Instant::now();
    let trial = stop.no_later_than(started + budget);
    match job.run_row(root, scratch, &trial, &mut Row::new()) {
        Ok(_) => {}
        Err(_) if stop.check().is_none() => return Ok(TableMethod::JpsPerPair),
        Err(reason) => return Err(TableError::Stopped(reason)),
    }
    let dijkstra_total = started.elapsed().as_secs_f64() * job.rows() as f64;
    Ok(if jps_total <= dijkstra_total {
        TableMethod::JpsPerPair
    } else {
        dijkstra
    })
}
