//! The planning pool: a fixed set of worker threads that run searches off the async runtime.
//!
//! Each worker owns one [`Scratch`], so after warm-up a query allocates no per-cell memory, and
//! memory is bounded by the number of workers rather than by how many blocking threads tokio
//! happens to start. Jobs wait in a bounded queue; when it is full, [`PlanPool::run`] refuses
//! at once and the caller answers `503 overloaded` instead of letting latency grow without bound.
//!
//! A blocking search cannot be aborted from outside, so each job carries a [`Stop`] (deadline
//! and cancel flag) that the search itself polls.

use crate::grid::Grid;
use crate::search::{plan, Plan, PlanError, Query, Scratch, Stop};
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use tokio::sync::oneshot;
use tracing::Span;

struct Job {
    grid: Arc<Grid>,
    query: Query,
    stop: Stop,
    span: Span,
    reply: oneshot::Sender<Result<Plan, PlanError>>,
}

/// Why a plan did not run to an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ExecError {
    /// Every worker is busy and the queue is full.
    #[error("all planning workers are busy and the queue is full")]
    Overloaded,
    /// The search panicked; the worker recovered, the request cannot.
    #[error("the planning worker failed")]
    WorkerFailed,
}

/// Handle to the planning workers. Cheap to clone.
#[derive(Clone)]
pub struct PlanPool {
    sender: SyncSender<Job>,
    in_flight: Arc<AtomicUsize>,
    workers: usize,
}

impl PlanPool {
    /// Starts `workers` planning threads behind a queue of `queue` waiting jobs.
    pub fn new(workers: usize, queue: usize) -> Self {
        let (sender, receiver) = sync_channel::<Job>(queue.max(1));
        let receiver = Arc::new(Mutex::new(receiver));
        let in_flight = Arc::new(AtomicUsize::new(0));
        for i in 0..workers.max(1) {
            let receiver = receiver.clone();
            let in_flight = in_flight.clone();
            std::thread::Builder::new()
                .name(format!("planner-{i}"))
                .spawn(move || worker(&receiver, &in_flight))
                .expect("spawning a planning thread");
        }
        Self {
            sender,
            in_flight,
            workers: workers.max(1),
        }
    }

    /// Number of worker threads.
    pub fn workers(&self) -> usize {
        self.workers
    }

    /// Plans running or queued right now.
    pub fn in_flight(&self) -> usize {
        self.in_flight.load(Ordering::Relaxed)
    }

    /// Runs a plan on a worker, inside the caller's tracing span.
    ///
    /// The search stops at `deadline`; dropping the returned future before it completes (the
    /// client went away) sets the cancel flag, so the worker frees up within a millisecond.
    pub async fn run(
        &self,
        grid: Arc<Grid>,
        query: Query,
        deadline: Instant,
    ) -> Result<Result<Plan, PlanError>, ExecError> {
        let cancel = Arc::new(AtomicBool::new(false));
        let (reply, answer) = oneshot::channel();
        let job = Job {
            grid,
            query,
            stop: Stop::new(Some(deadline), Some(cancel.clone())),
            span: Span::current(),
            reply,
        };
        self.in_flight.fetch_add(1, Ordering::Relaxed);
        if let Err(e) = self.sender.try_send(job) {
            self.in_flight.fetch_sub(1, Ordering::Relaxed);
            return match e {
                TrySendError::Full(_) | TrySendError::Disconnected(_) => Err(ExecError::Overloaded),
            };
        }
        let _cancel_on_drop = CancelOnDrop(cancel);
        // The worker replies to every job; only a panicking search drops the reply.
        answer.await.map_err(|_| ExecError::WorkerFailed)
    }
}

/// Sets the cancel flag when dropped: on completion that is harmless, on an abandoned request
/// it stops the search.
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

fn worker(receiver: &Mutex<Receiver<Job>>, in_flight: &AtomicUsize) {
    let mut scratch = Scratch::default();
    loop {
        // Holding the lock while waiting is fine: only one worker can take a job at a time.
        let job = match receiver.lock().unwrap_or_else(|e| e.into_inner()).recv() {
            Ok(job) => job,
            Err(_) => return, // the pool was dropped
        };
        let Job {
            grid,
            query,
            stop,
            span,
            reply,
        } = job;
        let result = span.in_scope(|| {
            std::panic::catch_unwind(AssertUnwindSafe(|| {
                plan(&grid, &query, &mut scratch, &stop)
            }))
        });
        in_flight.fetch_sub(1, Ordering::Relaxed);
        match result {
            Ok(result) => {
                let _ = reply.send(result); // the requester may have gone away
            }
            Err(_) => {
                // Dropping `reply` tells the requester; the scratch may be half-written.
                span.in_scope(|| tracing::error!(?query, "planning worker panicked"));
                scratch = Scratch::default();
            }
        }
    }
}
