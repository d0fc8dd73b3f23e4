//! `POST /table`: the cost from every source to every destination (OSRM's `table`).
//!
//! The handler reads and checks the request, resolves the map variant as `/plan` would
//! ([`super::map_variant`]), then runs the core's [`TableJob`] on the planning pool in two
//! steps: one job chooses the method ([`choose_table_method`]; it also builds a variant that is
//! not cached yet), then one job per worker fills rows, each taking the next row from a shared
//! counter, so the rows spread over every worker and a worker that is busy elsewhere simply
//! takes fewer. All of them run under the request's one deadline and cancel flag.

use super::body::{parse_json, read_body};
use super::cost_request::{CostRequest, InflationJson};
use super::error::{ApiError, ErrorBody};
use super::lookup::stored_map;
use super::map_variant::{geometry, VariantRequest};
use super::motion_request::{MotionJson, MotionRequest, SpeedMaskJson, Timing};
use super::plan_request::NumberOrName;
use super::types::micros;
use super::world::{Endpoint, Geometry, ParsedPoint, RequestFrame, RequestPoint};
use super::AppState;
use crate::exec::MapSource;
use crate::grid::Cell;
use crate::search::{
    choose_table_method, table_row_major, CostTable, MethodChoice, Neighborhood, PlanError, Row,
    SearchStats, Stop, StopReason, TableError, TableJob, TableQuery,
    DEFAULT_COST_TRAVEL_MULTIPLIER, MAX_COST_TRAVEL_MULTIPLIER,
};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::routing::post;
use axum::{Json, Router};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tracing::Instrument;
use utoipa::ToSchema;

/// The `/table` route.
pub fn router() -> Router<AppState> {
    Router::new().route("/table", post(create_table))
}

/// A cost table request: a stored map, points, and the settings of the map variant.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"map_id": "warehouse", "sources": [{"x": 1, "y": 1}, {"x": 8, "y": 2}],
    "destinations": [{"x": 18, "y": 1}, {"x": 2, "y": 8}, {"x": 10, "y": 8}],
    "options": {"motion": {"max_speed": 0.5}}}))]
pub struct CreateTableRequest {
    /// Id of a stored map.
    pub map_id: String,
    /// `cell` (default) or `world`: the points' frame, as in `/plan`. In the world frame the
    /// `lengths` are metres.
    #[schema(example = "cell")]
    pub frame: Option<String>,
    /// The rows: at least one point. A blocked one (also after inflation) has a row of
    /// `null`s, as OSRM answers; one off the map is 422 `start_out_of_bounds`.
    pub sources: Vec<RequestPoint>,
    /// The columns (default: the sources), at least one point; blocked ones have `null`
    /// columns, off the map is 422 `goal_out_of_bounds`. At most `--max-table-cells`
    /// (default 10 000) entries in all: 413 `table_too_large`.
    pub destinations: Option<Vec<RequestPoint>>,
    /// How the table is computed and on which map variant.
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub options: Option<TableOptions>,
}

/// The settings of a table: `/plan`'s map-variant options, the moves, and the method.
#[derive(Debug, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"method": "auto", "robot_radius": 0.2, "timeout_ms": 2000,
    "motion": {"max_speed": 0.5, "max_acceleration": 0.25, "max_yaw_rate": 1.0}}))]
pub struct TableOptions {
    /// `auto` (default: the cheaper of the two, measured on the first row), `dijkstra` (one
    /// search per source, or per destination when there are fewer) or `jps` (one Jump Point
    /// Search per pair; uniform maps with 8 neighbours only). The answer says which ran. The
    /// costs do not depend on it.
    #[schema(example = "auto")]
    pub method: Option<String>,
    /// `8` (default) or `4`; diagonals never cut corners, as `/plan`'s `astar`.
    #[schema(inline, example = 8)]
    pub neighborhood: Option<NumberOrName>,
    /// As in `/plan`: whether unknown cells may be crossed. Default `false`.
    pub allow_unknown: Option<bool>,
    /// As in `/plan`: the robot radius in metres (the map needs a frame).
    #[schema(example = 0.2)]
    pub robot_radius: Option<f64>,
    /// As in `/plan`: the robot radius in cells, at most 64.
    pub inflate: Option<u32>,
    /// As in `/plan`: plan on a cost layer with Nav2's inflation (`costs` are then the
    /// weighted objective `/plan` reports as `path_cost`, `lengths` the lengths).
    #[serde(default, deserialize_with = "super::body::optional_object")]
    pub inflation: Option<InflationJson>,
    /// As in `/plan`: the map's grey levels as costs.
    pub use_map_costs: Option<bool>,
    /// As in `/plan`: the id of a keep-out mask.
    pub keepout_mask: Option<String>,
    /// As in `/plan`: on a cost layer, the cost from which a cell is blocked (1..=254).
    pub lethal_cost: Option<i64>,
    /// As in `/plan`: on a cost layer, Smac 2D's multiplier (default 2.0), 0..=1000.
    pub cost_travel_multiplier: Option<f64>,
    /// Deadline for the whole table in milliseconds, from when its first job starts, capped by
    /// `--plan-timeout-ms` (also the default). Past it: 422 `plan_timeout`.
    #[schema(example = 2000)]
    pub timeout_ms: Option<i64>,
    /// As in `/plan`: a robot's limits. The answer adds `durations`, each entry's timed
    /// itinerary's `duration_s`; Dijkstra then always runs from the sources.
    pub motion: Option<MotionJson>,
    /// As in `/plan`: a Nav2 speed-filter mask capping the speed cell by cell (needs `motion`).
    pub speed_mask: Option<SpeedMaskJson>,
}

/// A cost table.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"costs": [[17.0, 7.0710678118654755, null], [10.0, null, 6.0]],
    "lengths": [[17.0, 7.0710678118654755, null], [10.0, null, 6.0]],
    "durations": [[34.0, 14.142135623730951, null], [20.0, null, 12.0]],
    "method": "jps_per_pair",
    "stats": {"sources": 2, "destinations": 3, "expanded_nodes": 61, "total_time_us": 142.0}}))]
pub struct TableResponse {
    /// `costs[i][j]`: the least cost from `sources[i]` to `destinations[j]`, in cells — what
    /// `/plan` reports as `path_cost` for `astar` between the same cells with the same
    /// settings (the same straight and diagonal steps; on a cost layer the weighted objective).
    /// `null` when either point is blocked or the destination cannot be reached.
    #[schema(value_type = Vec<Vec<Option<f64>>>)]
    pub costs: Vec<Vec<Option<f64>>>,
    /// The lengths of those paths: cells, or metres in the world frame (`/plan`'s
    /// `stats.length_m`). Equal to `costs` on a uniform map in the cell frame.
    #[schema(value_type = Vec<Vec<Option<f64>>>)]
    pub lengths: Vec<Vec<Option<f64>>>,
    /// With `motion`: seconds from `sources[i]` to `destinations[j]`, the `stats.duration_s`
    /// of the timed itinerary along that entry's path (its waypoints after co-linear removal,
    /// timed as `/plan` times them); `null` where `costs` is. The path is the one `/plan` with
    /// `algorithm` `jps` (method `jps_per_pair`) or `dijkstra` (`dijkstra_per_source`) finds
    /// between the same cells; other optimal paths have the same cost but may turn elsewhere.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<Vec<Option<f64>>>>)]
    pub durations: Option<Vec<Vec<Option<f64>>>>,
    /// Which method ran: `dijkstra_per_source`, `dijkstra_per_destination` or `jps_per_pair`.
    #[schema(example = "dijkstra_per_source")]
    pub method: &'static str,
    /// The work done.
    pub stats: TableStats,
}

/// What a table cost.
#[derive(Debug, Serialize, ToSchema)]
pub struct TableStats {
    /// Rows.
    pub sources: usize,
    /// Columns.
    pub destinations: usize,
    /// Cells expanded by all searches together.
    pub expanded_nodes: u64,
    /// From the request's arrival to the answer, in microseconds.
    pub total_time_us: f64,
}

/// Compute a cost table.
///
/// The least cost from each source to each destination on a stored map, for assigning tasks
/// to robots; with `motion`, also how long each trip takes. The searches run on the planning pool, spread over its workers, under one
/// deadline; they stop when the client disconnects.
#[utoipa::path(post, path = "/table", tag = "plan",
    request_body = CreateTableRequest,
    responses(
        (status = 200, description = "The table", body = TableResponse),
        (status = 400, description = "`invalid_request`: malformed JSON, unknown fields, empty `sources` or `destinations`, a point that is not a whole cell (cell frame) or finite metres (world frame), an unknown `method`, `jps` on a cost layer or with 4 neighbours, a neighborhood other than 4 or 8, an invalid map-variant option (as in `/plan`), a negative `timeout_ms`; `motion` or `speed_mask` as `/plan` refuses them (a speed that is not a finite number above 0, a `speed_mask` without `motion`, ...), or a duration that overflows", body = ErrorBody,
            example = json!({"code": "invalid_request", "message": "sources must hold at least one point"})),
        (status = 404, description = "`map_not_found`: no such map (or keep-out or speed mask)", body = ErrorBody,
            example = json!({"code": "map_not_found", "message": "no map with id warehouse2"})),
        (status = 413, description = "`table_too_large`: more than `--max-table-cells` entries; `payload_too_large` for a body over `--max-body-bytes`", body = ErrorBody,
            example = json!({"code": "table_too_large", "message": "the table has 10201 entries (101 sources x 101 destinations); the limit is 10000"})),
        (status = 422, description = "`radius_too_large` (a radius in metres that is too many cells at the map's resolution), `start_out_of_bounds` (a source off the map), `goal_out_of_bounds` (a destination), `no_frame` (metres, or `motion` in the world frame, on a map without a frame), `mask_mismatch` (a keep-out or speed mask of another size or frame), or `plan_timeout` (the deadline passed before the table was complete)", body = ErrorBody,
            example = json!({"code": "start_out_of_bounds", "message": "sources[1] (40, 2) is outside the 20 x 10 map"})),
        (status = 503, description = "`overloaded` (with `Retry-After`): no worker could take the table; or `shutting_down`", body = ErrorBody,
            example = json!({"code": "overloaded", "message": "all planners are busy; retry shortly"})),
    ))]
pub async fn create_table(
    State(state): State<AppState>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<TableResponse>, ApiError> {
    let received = Instant::now();
    let body = read_body(body, state.config.max_body_bytes)?;
    let request: CreateTableRequest = parse_json(&body)?;
    let settings = Settings::read(&request, &state)?;
    let map = stored_map(&state, request.map_id.clone()).await?;
    let geometry = geometry(&map);
    let query = settings.query(&geometry)?;
    let frame = settings.variant.frame;
    let motion = settings.motion.clone();
    let timing = MotionRequest::on_map(motion, &state, map.prepared.parts(), &geometry, frame)
        .await?
        .map(Arc::new);
    let source = settings.variant.source(&state, &map).await?;
    let (table, durations) = Run::new(&state, settings.timeout)
        .table(source, query, timing)
        .await?;
    let unit = match frame {
        RequestFrame::World => geometry.frame.map(|f| f.resolution()),
        RequestFrame::Cell => None,
    };
    Ok(Json(response(&table, durations, unit, received)))
}

/// The request, checked before its map is looked at.
struct Settings {
    sources: Vec<ParsedPoint>,
    destinations: Vec<ParsedPoint>,
    neighborhood: Neighborhood,
    method: MethodChoice,
    multiplier: f64,
    variant: VariantRequest,
    timeout: Duration,
    /// With `motion`: the limits and speed mask, checked as `/plan` checks them.
    motion: Option<MotionRequest>,
}

impl Settings {
    fn read(r: &CreateTableRequest, state: &AppState) -> Result<Self, ApiError> {
        let frame = RequestFrame::parse(r.frame.as_deref())?;
        let o = match &r.options {
            Some(options) => options,
            None => &TableOptions::default(),
        };
        let destinations = r.destinations.as_ref().unwrap_or(&r.sources);
        for (name, points) in [("sources", &r.sources), ("destinations", destinations)] {
            if points.is_empty() {
                return Err(ApiError::InvalidRequest(format!(
                    "{name} must hold at least one point"
                )));
            }
        }
        let entries = r.sources.len().saturating_mul(destinations.len());
        if entries > state.config.max_table_cells {
            return Err(ApiError::TableTooLarge {
                sources: r.sources.len(),
                destinations: destinations.len(),
                entries,
                max: state.config.max_table_cells,
            });
        }
        let read = |points: &[RequestPoint], side: &str| -> Result<Vec<ParsedPoint>, ApiError> {
            let name = |i: usize| format!("{side}[{i}]");
            let read = |(i, p)| ParsedPoint::read(p, &name(i), frame);
            points.iter().enumerate().map(read).collect()
        };
        let costs = CostRequest::read(
            o.inflation,
            o.use_map_costs,
            o.keepout_mask.clone(),
            o.lethal_cost,
            o.cost_travel_multiplier,
        )?;
        Ok(Self {
            sources: read(&r.sources, "sources")?,
            destinations: read(destinations, "destinations")?,
            neighborhood: neighborhood(o.neighborhood.as_ref())?,
            method: method(o.method.as_deref())?,
            multiplier: multiplier(o.cost_travel_multiplier)?,
            variant: VariantRequest::read(
                frame,
                o.allow_unknown,
                o.robot_radius,
                o.inflate,
                costs,
            )?,
            timeout: timeout(o.timeout_ms, state.config.plan_timeout_ms)?,
            motion: MotionRequest::read(o.motion.as_ref(), o.speed_mask.as_ref())?,
        })
    }

    /// The core's query: the points as cells on the map of `geometry`.
    fn query(&self, geometry: &Geometry) -> Result<TableQuery, ApiError> {
        let cells = |points: &[ParsedPoint], side: &str, which: Endpoint| {
            let locate = |(i, &p): (usize, &ParsedPoint)| match geometry.locate(p, which) {
                Ok(point) => Ok(point.cell),
                Err(ApiError::OffMap { which, .. }) => Err(ApiError::OffMap {
                    which,
                    message: off_map(side, i, p, geometry),
                }),
                Err(e) => Err(e),
            };
            points
                .iter()
                .enumerate()
                .map(locate)
                .collect::<Result<Vec<Cell>, _>>()
        };
        Ok(TableQuery {
            sources: cells(&self.sources, "sources", Endpoint::Start)?,
            destinations: cells(&self.destinations, "destinations", Endpoint::Goal)?,
            neighborhood: self.neighborhood,
            cost_travel_multiplier: self.multiplier,
            method: self.method,
            // Durations are of `/plan`'s paths: a tree's from its source.
            forward_only: self.motion.is_some(),
        })
    }
}

/// The message for a point in metres off the map.
fn off_map(side: &str, i: usize, point: ParsedPoint, geometry: &Geometry) -> String {
    let (x, y) = match point {
        ParsedPoint::World(x, y) => (x, y),
        ParsedPoint::Cell(c) => (f64::from(c.x), f64::from(c.y)),
    };
    format!(
        "{side}[{i}] ({x}, {y}) m is outside the map, which covers {} x {} cells",
        geometry.width, geometry.height
    )
}

fn neighborhood(n: Option<&NumberOrName>) -> Result<Neighborhood, ApiError> {
    let parsed = match n {
        None => return Ok(Neighborhood::Eight),
        Some(NumberOrName::Number(v)) => v.to_string().parse(),
        Some(NumberOrName::Name(name)) => name.parse(),
    };
    match parsed? {
        n @ (Neighborhood::Four | Neighborhood::Eight) => Ok(n),
        _ => Err(ApiError::InvalidRequest(
            "a table takes neighborhood 4 or 8".into(),
        )),
    }
}

fn method(name: Option<&str>) -> Result<MethodChoice, ApiError> {
    match name {
        None | Some("auto") => Ok(MethodChoice::Auto),
        Some("dijkstra") => Ok(MethodChoice::Dijkstra),
        Some("jps") => Ok(MethodChoice::Jps),
        Some(other) => Err(ApiError::InvalidRequest(format!(
            "method must be \"auto\", \"dijkstra\" or \"jps\", got {:?}",
            crate::grid::shorten(other)
        ))),
    }
}

fn multiplier(m: Option<f64>) -> Result<f64, ApiError> {
    match m {
        None => Ok(DEFAULT_COST_TRAVEL_MULTIPLIER),
        Some(m) if m.is_finite() && (0.0..=MAX_COST_TRAVEL_MULTIPLIER).contains(&m) => Ok(m),
        Some(m) => Err(ApiError::InvalidRequest(format!(
            "cost_travel_multiplier must be a finite number from 0 to \
             {MAX_COST_TRAVEL_MULTIPLIER}, got {m}"
        ))),
    }
}

fn timeout(ms: Option<i64>, cap_ms: u64) -> Result<Duration, ApiError> {
    let cap = Duration::from_millis(cap_ms);
    match ms {
        None => Ok(cap),
        Some(ms) if ms < 0 => Err(ApiError::InvalidRequest(format!(
            "timeout_ms must not be negative, got {ms}"
        ))),
        Some(ms) => Ok(Duration::from_millis(ms as u64).min(cap)),
    }
}

/// One table's run on the pool: its deadline and its cancel flag, set when the request is
/// dropped (the client went away), which stops every job of the table.
struct Run<'a> {
    state: &'a AppState,
    timeout: Duration,
    cancel: Arc<AtomicBool>,
}

impl Drop for Run<'_> {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

/// A row a job filled: its number, its entries and, with `motion`, their durations (else empty).
struct FilledRow {
    row: usize,
    entries: Row,
    durations: Vec<Option<Result<f64, ApiError>>>,
}

/// What a row job gives back: its rows and the cells expanded.
type Rows = Result<(Vec<FilledRow>, u64), TableError>;

/// With `motion`: the durations, row-major.
type Durations = Option<Vec<Option<f64>>>;

impl<'a> Run<'a> {
    fn new(state: &'a AppState, timeout: Duration) -> Self {
        Self {
            state,
            timeout,
            cancel: Arc::new(AtomicBool::new(false)),
        }
    }

    async fn table(
        &self,
        source: MapSource,
        query: TableQuery,
        timing: Option<Arc<Timing>>,
    ) -> Result<(CostTable, Durations), ApiError> {
        let pool = &self.state.pool;
        let query = Arc::new(query);
        // First job: the method (and the variant, if it must be built). The deadline starts
        // when it starts, as a plan's does.
        let (timeout, cancel, q) = (self.timeout, self.cancel.clone(), query.clone());
        let choose = move |map: &crate::search::PreparedMap, scratch: &mut _, _: &Stop| {
            let deadline = Instant::now().checked_add(timeout);
            let stop = Stop::new(deadline, Some(cancel));
            choose_table_method(map, &q, scratch, &stop).map(|m| (m, deadline))
        };
        let (map, chosen) = pool.run_work(source, "table", choose, self.timeout).await?;
        let (method, deadline) = chosen.map_err(ApiError::Plan)?.map_err(table_error)?;
        let map = map.ok_or_else(|| ApiError::Internal("a table without its map".into()))?;
        // Then the rows, one job per worker, all pulling from one counter.
        let rows = TableJob::new(&*map, &query, method)
            .map_err(table_error)?
            .rows();
        let next = Arc::new(AtomicUsize::new(0));
        let mut jobs = tokio::task::JoinSet::new();
        for _ in 0..pool.workers().min(rows) {
            let (pool, map, query, next) = (pool.clone(), map.clone(), query.clone(), next.clone());
            let timing = timing.clone();
            let stop = Stop::new(deadline, Some(self.cancel.clone()));
            let budget = deadline.map_or(self.timeout, |d| {
                d.saturating_duration_since(Instant::now())
            });
            let work = move |map: &crate::search::PreparedMap, scratch: &mut _, _: &Stop| -> Rows {
                let job = TableJob::new(map, &query, method)?;
                fill_rows(&job, &next, scratch, &stop, timing.as_deref())
                    .map_err(TableError::Stopped)
            };
            let job = async move {
                pool.run_work(MapSource::Ready(map), "table rows", work, budget)
                    .await
            };
            jobs.spawn(job.instrument(tracing::Span::current()));
        }
        let (mut filled, mut expanded, mut overloaded) = (Vec::with_capacity(rows), 0, false);
        while let Some(joined) = jobs.join_next().await {
            let answer = joined.map_err(|_| ApiError::Internal("a table job failed".into()))?;
            match answer {
                // A refused job leaves its rows to the others.
                Err(crate::exec::ExecError::Overloaded) => overloaded = true,
                Err(e) => return Err(e.into()),
                Ok((_, result)) => {
                    let (mut done, work) = result.map_err(ApiError::Plan)?.map_err(table_error)?;
                    filled.append(&mut done);
                    expanded += work;
                }
            }
        }
        if filled.len() < rows {
            return Err(match overloaded {
                true => ApiError::Overloaded,
                false => ApiError::Internal("a table row was not filled".into()),
            });
        }
        let mut durations = Vec::with_capacity(timing.as_ref().map_or(0, |_| rows));
        let mut entries = Vec::with_capacity(rows);
        for row in filled {
            entries.push((row.row, row.entries));
            if timing.is_some() {
                durations.push((row.row, row.durations));
            }
        }
        let durations = match timing {
            None => None,
            Some(_) => Some(
                table_row_major(&query, method, durations)
                    .into_iter()
                    .map(Option::transpose)
                    .collect::<Result<_, _>>()?,
            ),
        };
        let table = CostTable::from_rows(&query, method, entries, expanded);
        Ok((table, durations))
    }
}

/// A job's rows, and with `timing` each entry's duration, read from its path while the row's
/// search is in the scratch; without it, no path is walked.
fn fill_rows(
    job: &TableJob<'_>,
    next: &AtomicUsize,
    scratch: &mut crate::search::Scratch,
    stop: &Stop,
    timing: Option<&Timing>,
) -> Result<(Vec<FilledRow>, u64), StopReason> {
    let filled = |(row, entries)| FilledRow {
        row,
        entries,
        durations: Vec::new(),
    };
    let Some(timing) = timing else {
        let (rows, expanded) = job.run_rows(next, scratch, stop)?;
        return Ok((rows.into_iter().map(filled).collect(), expanded));
    };
    let (rows, expanded) = job.run_rows_measured(next, scratch, stop, &|p| timing.duration(p))?;
    let rows = rows.into_iter().map(|(row, entries, durations)| FilledRow {
        row,
        entries,
        durations,
    });
    Ok((rows.collect(), expanded))
}

/// A core table error on the wire.
fn table_error(e: TableError) -> ApiError {
    match e {
        TableError::OutOfBounds { side, .. } => ApiError::OffMap {
            which: match side {
                "sources" => Endpoint::Start,
                _ => Endpoint::Goal,
            },
            message: e.to_string(),
        },
        TableError::JpsUnavailable => ApiError::InvalidRequest(e.to_string()),
        TableError::Stopped(StopReason::Deadline) => {
            ApiError::Plan(PlanError::Timeout(SearchStats::default()))
        }
        TableError::Stopped(StopReason::Cancelled) => {
            ApiError::Plan(PlanError::Cancelled(SearchStats::default()))
        }
    }
}

/// The answer; `resolution` converts lengths to metres in the world frame.
fn response(
    table: &CostTable,
    durations: Durations,
    resolution: Option<f64>,
    received: Instant,
) -> TableResponse {
    let rows = |value: &dyn Fn(usize, usize) -> Option<f64>| {
        (0..table.sources)
            .map(|i| (0..table.destinations).map(|j| value(i, j)).collect())
            .collect()
    };
    TableResponse {
        costs: rows(&|i, j| table.get(i, j).map(|e| e.cost)),
        lengths: rows(&|i, j| {
            table
                .get(i, j)
                .map(|e| e.length * resolution.unwrap_or(1.0))
        }),
        durations: durations.map(|d| {
            d.chunks(table.destinations.max(1))
                .map(<[_]>::to_vec)
                .collect()
        }),
        method: table.method.name(),
        stats: TableStats {
            sources: table.sources,
            destinations: table.destinations,
            expanded_nodes: table.expanded,
            total_time_us: micros(received.elapsed()),
        },
    }
}
