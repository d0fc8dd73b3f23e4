//! Work off the async runtime: the planning pool, a fixed set of worker threads that run
//! searches (and first build the inflated map a search needs, under its deadline), and
//! [`run_blocking`] for the other CPU-heavy jobs (parsing uploads, building jump tables, the
//! start-up preload).
//!
//! Each worker owns one [`Scratch`], so after warm-up a query allocates no per-cell memory, and
//! memory is bounded by the number of workers rather than by how many blocking threads tokio
//! happens to start. Jobs wait in a bounded queue; when it is full, [`PlanPool::run`] refuses
//! at once and the caller answers `503 overloaded` instead of letting latency grow without bound.
//!
//! A blocking search cannot be aborted from outside, so each job carries a [`Stop`] (deadline
//! and cancel flag) that the search itself polls.
//!
//! A job is a [`Task`]: one plan, or a route of several searches (via points, snapping), which
//! runs on one worker with one scratch under the one deadline and cancel flag of its request.
//!
//! Batches (`POST /plan/batch`, `/plan/compare`) share the one FIFO queue with single plans,
//! but each of their items enters it only holding a slot of the pool's [`BatchLane`], which
//! has twice as many slots as there are workers, whatever the number of batches: a single
//! plan arriving during a 1000-item batch waits behind at most that many batch jobs (one
//! "chunk"), never behind the batch. Twice the workers, not once, so that a worker finishing
//! a batch job finds the next one queued while the async side turns the answer into the next
//! submission.
//!
//! The hand-off is a `VecDeque` behind a `Mutex` with a `Condvar`, and a count of sleeping
//! workers so that a push wakes a worker only when one is asleep. It replaced a `sync_channel`
//! whose receiver the workers shared behind a `Mutex`: there, the worker waiting for the lock
//! was woken by every job only to go back to sleep on the channel. Under load the condvar queue
//! gave 2–5% more plans/s and a fifth fewer context switches per plan at low concurrency;
//! spinning before sleeping (as channels do) was tried and did not pay on two cores, where the
//! spin takes the CPU the async threads need.

use crate::route::{plan_route, Route, RouteError, RoutePlan};
use crate::search::{
    plan, Plan, PlanError, PreparedMap, Query, Scratch, SearchStats, Stop, StopReason,
};
use std::any::Any;
use std::collections::VecDeque;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};
use tokio::sync::oneshot;
use tracing::Span;

/// The map a plan runs on: ready, or still to be built by the worker, inside the plan's
/// deadline (an inflated variant takes seconds on a large map).
pub enum MapSource {
    /// Ready to plan on.
    Ready(Arc<PreparedMap>),
    /// Builds the map, polling its argument (true: stop now) every so often and giving up
    /// with `None` when told to.
    Build(BuildMap),
}

/// A map build for [`MapSource::Build`]: given "should I stop now?", the map or `None`.
pub type BuildMap = Box<dyn FnOnce(&mut dyn FnMut() -> bool) -> Option<Arc<PreparedMap>> + Send>;

/// What a worker answers: the map it planned on (when it got that far) and the plan.
pub type Planned = (Option<Arc<PreparedMap>>, Result<Plan, PlanError>);

/// What a worker answers for a route: the map it planned on (when it got that far) and the
/// route.
pub type RoutePlanned = (Option<Arc<PreparedMap>>, Result<RoutePlan, RouteError>);

/// The work of one job.
#[derive(Debug)]
enum Task {
    /// One search: the plain plan, as fast as it ever was (nothing boxed).
    Plan(Query),
    /// Several searches under one deadline.
    Route(Box<Route>),
    /// Any other work on the map with the worker's scratch ([`PlanPool::run_work`]).
    Work(WorkTask),
}

/// Work for [`PlanPool::run_work`]: run once, on the map, with the worker's scratch and stop.
pub type Work = Box<dyn FnOnce(&PreparedMap, &mut Scratch, &Stop) -> Box<dyn Any + Send> + Send>;

/// A [`Work`] with a name for the panic log; taken out when it runs.
struct WorkTask {
    name: &'static str,
    work: std::sync::Mutex<Option<Work>>,
}

impl std::fmt::Debug for WorkTask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Work({})", self.name)
    }
}

/// A [`Task`]'s result.
// The plain plan stays unboxed like its task (no allocation for it); an answer is moved once,
// through the reply channel, so its size costs a copy of a few hundred bytes at most.
#[allow(clippy::large_enum_variant)]
enum Answer {
    Plan(Result<Plan, PlanError>),
    Route(Box<Result<RoutePlan, RouteError>>),
    /// A [`Task::Work`]'s value, or the error of a map build that was stopped.
    Work(Result<Box<dyn Any + Send>, PlanError>),
}

impl Task {
    fn run(&self, map: &PreparedMap, scratch: &mut Scratch, stop: &Stop) -> Answer {
        match self {
            Task::Plan(query) => Answer::Plan(plan(map, query, scratch, stop)),
            Task::Route(route) => Answer::Route(Box::new(plan_route(map, route, scratch, stop))),
            Task::Work(task) => {
                let work = task.work.lock().unwrap_or_else(|e| e.into_inner()).take();
                match work {
                    Some(work) => Answer::Work(Ok(work(map, scratch, stop))),
                    None => Answer::Work(Err(PlanError::Cancelled(SearchStats::default()))),
                }
            }
        }
    }

    /// The answer when the map build was stopped before any search.
    fn stopped(&self, stop: &Stop) -> Answer {
        let error = stopped(stop);
        match self {
            Task::Plan(_) => Answer::Plan(Err(error)),
            Task::Route(_) => Answer::Route(Box::new(Err(RouteError {
                error,
                leg: 0,
                at_via: false,
                tolerance: None,
            }))),
            Task::Work(_) => Answer::Work(Err(error)),
        }
    }
}

struct Job {
    map: MapSource,
    task: Task,
    /// How long the search may run, counted from when a worker starts it.
    budget: Duration,
    /// Set when the requester went away.
    cancel: Arc<AtomicBool>,
    /// [`WAITING`], then [`STARTED`] (by the worker) or [`ABANDONED`] (by the requester, whose
    /// queue wait ran out): whoever moves it first decides whether the job runs.
    phase: Arc<AtomicU8>,
    span: Span,
    reply: oneshot::Sender<(Option<Arc<PreparedMap>>, Answer)>,
}

/// [`Job::phase`]: in the queue.
const WAITING: u8 = 0;
/// [`Job::phase`]: a worker took it and runs it.
const STARTED: u8 = 1;
/// [`Job::phase`]: the requester stopped waiting; the worker skips it.
const ABANDONED: u8 = 2;

/// Why a plan did not run to an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ExecError {
    /// Every worker is busy and the queue is full, or the job waited in the queue past the
    /// queue timeout.
    #[error("all planning workers are busy and the queue is full or too slow")]
    Overloaded,
    /// The search (or a [`run_blocking`] job) panicked; the worker recovered, the request
    /// cannot.
    #[error("the worker running the job failed")]
    WorkerFailed,
}

/// The jobs waiting for a worker.
struct Queue {
    state: Mutex<QueueState>,
    /// Signalled when a job is pushed while a worker sleeps, and when the pool closes.
    job_ready: Condvar,
    /// Most jobs that may wait.
    capacity: usize,
}

struct QueueState {
    jobs: VecDeque<Job>,
    /// Workers blocked in `job_ready.wait`; a push signals only when this is non-zero, so a
    /// busy pool takes jobs without a system call.
    sleeping: usize,
    /// Set when the last pool handle is dropped: the workers finish the queue and exit.
    closed: bool,
}

impl Queue {
    fn lock(&self) -> MutexGuard<'_, QueueState> {
        // A worker never panics while holding the lock (the search runs outside it).
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Queues `job`; `false` (and the job dropped) when the queue is full.
    fn try_push(&self, job: Job) -> bool {
        let mut state = self.lock();
        if state.jobs.len() >= self.capacity {
            return false;
        }
        state.jobs.push_back(job);
        let wake = state.sleeping > 0;
        drop(state);
        if wake {
            self.job_ready.notify_one();
        }
        true
    }

    /// The next job, sleeping while there is none; `None` once the pool is closed and drained.
    fn pop(&self) -> Option<Job> {
        let mut state = self.lock();
        loop {
            if let Some(job) = state.jobs.pop_front() {
                return Some(job);
            }
            if state.closed {
                return None;
            }
            state.sleeping += 1;
            state = self
                .job_ready
                .wait(state)
                .unwrap_or_else(|e| e.into_inner());
            state.sleeping -= 1;
        }
    }
}

/// Closes the queue when the last [`PlanPool`] handle is dropped, so the workers exit.
struct CloseOnDrop(Arc<Queue>);

impl Drop for CloseOnDrop {
    fn drop(&mut self) {
        self.0.lock().closed = true;
        self.0.job_ready.notify_all();
    }
}

/// Handle to the planning workers. Cheap to clone.
#[derive(Clone)]
pub struct PlanPool {
    queue: Arc<CloseOnDrop>,
    in_flight: Arc<AtomicUsize>,
    /// Search memory held by all the workers between jobs, for the metrics.
    scratch_bytes: Arc<AtomicUsize>,
    /// Most search memory one worker keeps after a job; shared so that
    /// [`PlanPool::with_max_scratch_bytes`] can set it after the threads started.
    max_scratch_bytes: Arc<AtomicUsize>,
    /// Longest a job waits for a worker before [`ExecError::Overloaded`].
    queue_timeout: Duration,
    workers: usize,
    /// The slots batch items take before they are queued.
    batch_lane: BatchLane,
    /// Jobs refused, for the metrics: `[queue full, queue wait over]`.
    rejected: Arc<[AtomicUsize; 2]>,
}

/// Jobs a [`PlanPool`] refused with [`ExecError::Overloaded`] since it started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rejected {
    /// Refused at once: every worker busy and the queue full.
    pub queue_full: usize,
    /// Queued, but not started within the queue timeout (and never run).
    pub queue_timeout: usize,
}

/// The slots that bound how many batch jobs are queued or running at once (see the module
/// documentation). Cheap to clone.
#[derive(Clone)]
pub struct BatchLane(Arc<tokio::sync::Semaphore>);

/// A slot of the [`BatchLane`]: held while one batch item is queued and planned.
pub type BatchSlot = tokio::sync::OwnedSemaphorePermit;

impl BatchLane {
    /// Waits for a free slot; slots are handed out first come, first served, so concurrent
    /// batches take turns item by item.
    pub async fn slot(&self) -> Result<BatchSlot, ExecError> {
        // The lane is never closed, so this cannot fail; were it closed, refusing is right.
        self.0
            .clone()
            .acquire_owned()
            .await
            .map_err(|_| ExecError::Overloaded)
    }
}

impl PlanPool {
    /// Starts `workers` planning threads behind a queue of `queue` waiting jobs.
    pub fn new(workers: usize, queue: usize) -> Self {
        let shared = Arc::new(Queue {
            state: Mutex::new(QueueState {
                jobs: VecDeque::with_capacity(queue.max(1)),
                sleeping: 0,
                closed: false,
            }),
            job_ready: Condvar::new(),
            capacity: queue.max(1),
        });
        let in_flight = Arc::new(AtomicUsize::new(0));
        let scratch_bytes = Arc::new(AtomicUsize::new(0));
        let max_scratch_bytes = Arc::new(AtomicUsize::new(usize::MAX));
        for i in 0..workers.max(1) {
            let memory = WorkerMemory {
                in_flight: in_flight.clone(),
                scratch_bytes: scratch_bytes.clone(),
                max_scratch_bytes: max_scratch_bytes.clone(),
            };
            let shared = shared.clone();
            std::thread::Builder::new()
                .name(format!("planner-{i}"))
                .spawn(move || worker(&shared, &memory))
                .expect("spawning a planning thread");
        }
        Self {
            queue: Arc::new(CloseOnDrop(shared)),
            in_flight,
            scratch_bytes,
            max_scratch_bytes,
            queue_timeout: Duration::MAX,
            workers: workers.max(1),
            batch_lane: BatchLane(Arc::new(tokio::sync::Semaphore::new(2 * workers.max(1)))),
            rejected: Arc::default(),
        }
    }

    /// Jobs waiting for a worker right now (the queue depth; [`Self::in_flight`] adds the
    /// running ones). Takes the queue's lock: for the metrics, not for every job.
    pub fn queued(&self) -> usize {
        self.queue.0.lock().jobs.len()
    }

    /// Jobs refused so far, by reason.
    pub fn rejected(&self) -> Rejected {
        Rejected {
            queue_full: self.rejected[0].load(Ordering::Relaxed),
            queue_timeout: self.rejected[1].load(Ordering::Relaxed),
        }
    }

    /// Bounds the time a job waits in the queue (default: unbounded): one not started by then
    /// is answered [`ExecError::Overloaded`] and never runs.
    pub fn with_queue_timeout(mut self, wait: Duration) -> Self {
        self.queue_timeout = wait;
        self
    }

    /// Caps the search memory a worker keeps between jobs (default: no cap): after a job, a
    /// worker holding more frees all of it, so a few plans on huge maps do not leave gigabytes
    /// resident. Applies from each worker's next job.
    pub fn with_max_scratch_bytes(self, bytes: usize) -> Self {
        self.max_scratch_bytes.store(bytes, Ordering::Relaxed);
        self
    }

    /// Search memory the workers hold between jobs, in bytes.
    pub fn scratch_bytes(&self) -> usize {
        self.scratch_bytes.load(Ordering::Relaxed)
    }

    /// Number of worker threads.
    pub fn workers(&self) -> usize {
        self.workers
    }

    /// The lane batch items are queued through.
    pub fn batch_lane(&self) -> &BatchLane {
        &self.batch_lane
    }

    /// Plans running or queued right now.
    pub fn in_flight(&self) -> usize {
        self.in_flight.load(Ordering::Relaxed)
    }

    /// Runs a plan on a worker, inside the caller's tracing span; the worker first builds the
    /// map when `map` says so, within the same budget (a build stopped by it answers
    /// [`PlanError::Timeout`], or [`PlanError::Cancelled`], with empty stats).
    ///
    /// The search may run for `budget` from when a worker starts it, so time in the queue does
    /// not eat into it; the queue wait itself is bounded by the queue timeout, past which the
    /// job is answered [`ExecError::Overloaded`] and skipped by the worker. Dropping the
    /// returned future before it completes (the client went away) sets the cancel flag, so the
    /// worker skips the job or frees up within a millisecond.
    pub async fn run(
        &self,
        map: MapSource,
        query: Query,
        budget: Duration,
    ) -> Result<Planned, ExecError> {
        match self.submit(map, Task::Plan(query), budget).await? {
            (map, Answer::Plan(result)) => Ok((map, result)),
            (_, _) => Err(ExecError::WorkerFailed),
        }
    }

    /// [`run`](Self::run) for a route: all its searches on one worker, one after the other,
    /// under the one `budget` and cancel flag.
    pub async fn run_route(
        &self,
        map: MapSource,
        route: Route,
        budget: Duration,
    ) -> Result<RoutePlanned, ExecError> {
        match self
            .submit(map, Task::Route(Box::new(route)), budget)
            .await?
        {
            (map, Answer::Route(result)) => Ok((map, *result)),
            (_, _) => Err(ExecError::WorkerFailed),
        }
    }

    /// [`run`](Self::run) for other work on a map (`name` for the logs): `work` runs once on a
    /// worker with its scratch and the job's [`Stop`], which it must poll as a search does.
    /// The map comes back with the value when the worker got that far; a stopped map build
    /// answers `Err` ([`PlanError::Timeout`] or [`PlanError::Cancelled`]).
    pub async fn run_work<T: Send + 'static>(
        &self,
        map: MapSource,
        name: &'static str,
        work: impl FnOnce(&PreparedMap, &mut Scratch, &Stop) -> T + Send + 'static,
        budget: Duration,
    ) -> Result<(Option<Arc<PreparedMap>>, Result<T, PlanError>), ExecError> {
        let work: Work = Box::new(move |map, scratch, stop| Box::new(work(map, scratch, stop)));
        let task = Task::Work(WorkTask {
            name,
            work: std::sync::Mutex::new(Some(work)),
        });
        match self.submit(map, task, budget).await? {
            (map, Answer::Work(Ok(value))) => match value.downcast::<T>() {
                Ok(value) => Ok((map, Ok(*value))),
                Err(_) => Err(ExecError::WorkerFailed),
            },
            (map, Answer::Work(Err(error))) => Ok((map, Err(error))),
            (_, _) => Err(ExecError::WorkerFailed),
        }
    }

    async fn submit(
        &self,
        map: MapSource,
        task: Task,
        budget: Duration,
    ) -> Result<(Option<Arc<PreparedMap>>, Answer), ExecError> {
        let cancel = Arc::new(AtomicBool::new(false));
        let phase = Arc::new(AtomicU8::new(WAITING));
        let (reply, mut answer) = oneshot::channel();
        let job = Job {
            map,
            task,
            budget,
            cancel: cancel.clone(),
            phase: phase.clone(),
            span: Span::current(),
            reply,
        };
        self.in_flight.fetch_add(1, Ordering::Relaxed);
        if !self.queue.0.try_push(job) {
            self.in_flight.fetch_sub(1, Ordering::Relaxed);
            self.rejected[0].fetch_add(1, Ordering::Relaxed);
            return Err(ExecError::Overloaded);
        }
        let _cancel_on_drop = CancelOnDrop(cancel);
        // The worker replies to every job it runs; only a panicking search drops the reply.
        let waited = match tokio::time::timeout(self.queue_timeout, &mut answer).await {
            Ok(answer) => return answer.map_err(|_| ExecError::WorkerFailed),
            Err(_) => {
                phase.compare_exchange(WAITING, ABANDONED, Ordering::AcqRel, Ordering::Acquire)
            }
        };
        match waited {
            Ok(_) => {
                // Never started, and now never will.
                self.rejected[1].fetch_add(1, Ordering::Relaxed);
                Err(ExecError::Overloaded)
            }
            Err(_) => answer.await.map_err(|_| ExecError::WorkerFailed), // started in time
        }
    }
}

/// Runs blocking work on tokio's blocking threads, inside the caller's tracing span.
///
/// For CPU-heavy jobs other than searches — parsing an upload or an inline map, building a
/// jump table, the start-up preload — which would stall an async worker
/// thread for as long as they run. A panic in `work` comes back as
/// [`ExecError::WorkerFailed`].
pub async fn run_blocking<T: Send + 'static>(
    work: impl FnOnce() -> T + Send + 'static,
) -> Result<T, ExecError> {
    let span = Span::current();
    tokio::task::spawn_blocking(move || span.in_scope(work))
        .await
        .map_err(|_| ExecError::WorkerFailed)
}

/// Sets the cancel flag when dropped: on completion that is harmless, on an abandoned request
/// it stops the search.
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// The pool's counters a worker updates.
struct WorkerMemory {
    in_flight: Arc<AtomicUsize>,
    scratch_bytes: Arc<AtomicUsize>,
    max_scratch_bytes: Arc<AtomicUsize>,
}

impl WorkerMemory {
    /// Frees `scratch` if it holds more than the cap, then records what it holds, replacing
    /// `held` (the worker's last report) in the pool's total.
    fn settle(&self, scratch: &mut Scratch, held: &mut usize) {
        scratch.release_if_over(self.max_scratch_bytes.load(Ordering::Relaxed));
        let now = scratch.held_bytes();
        self.scratch_bytes.fetch_add(now, Ordering::Relaxed);
        self.scratch_bytes.fetch_sub(*held, Ordering::Relaxed);
        *held = now;
    }
}

/// The error for a map build that `stop` ended.
fn stopped(stop: &Stop) -> PlanError {
    match stop.check() {
        Some(StopReason::Cancelled) => PlanError::Cancelled(SearchStats::default()),
        _ => PlanError::Timeout(SearchStats::default()),
    }
}

fn worker(queue: &Queue, memory: &WorkerMemory) {
    let in_flight = &*memory.in_flight;
    let mut scratch = Scratch::default();
    let mut held = 0;
    while let Some(job) = queue.pop() {
        let Job {
            map,
            task,
            budget,
            cancel,
            phase,
            span,
            reply,
        } = job;
        let started = phase.compare_exchange(WAITING, STARTED, Ordering::AcqRel, Ordering::Acquire);
        if started.is_err() || cancel.load(Ordering::Relaxed) {
            // The requester stopped waiting or went away: nobody wants the answer.
            in_flight.fetch_sub(1, Ordering::Relaxed);
            continue;
        }
        let stop = Stop::new(Instant::now().checked_add(budget), Some(cancel));
        let result = span.in_scope(|| {
            std::panic::catch_unwind(AssertUnwindSafe(|| {
                let map = match map {
                    MapSource::Ready(map) => map,
                    MapSource::Build(build) => match build(&mut || stop.check().is_some()) {
                        Some(map) => map,
                        None => return (None, task.stopped(&stop)),
                    },
                };
                let answer = task.run(&map, &mut scratch, &stop);
                (Some(map), answer)
            }))
        });
        in_flight.fetch_sub(1, Ordering::Relaxed);
        if result.is_err() {
            // The scratch may be half-written.
            span.in_scope(|| tracing::error!(?task, "planning worker panicked"));
            scratch = Scratch::default();
        }
        // Before replying, so that the memory a requester sees reported is what stays held.
        memory.settle(&mut scratch, &mut held);
        match result {
            Ok(result) => {
                let _ = reply.send(result); // the requester may have gone away
            }
            Err(_) => drop(reply), // tells the requester
        }
    }
}
