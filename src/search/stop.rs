//! When a search must give up: a deadline and a cancel flag.
//!
//! A search runs on a blocking thread that nobody can interrupt, so it polls this every
//! [`Stop::CHECK_EVERY`] expansions — a few microseconds of work — and stops well within a
//! millisecond of either signal.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Why a search stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The deadline passed.
    Deadline,
    /// The cancel flag was set (the client went away).
    Cancelled,
}

/// A deadline and a cancel flag, both optional.
#[derive(Debug, Clone, Default)]
pub struct Stop {
    deadline: Option<Instant>,
    cancel: Option<Arc<AtomicBool>>,
}

impl Stop {
    /// How many expansions a search makes between two polls.
    pub const CHECK_EVERY: u64 = 1024;

    /// Never stops early.
    pub fn never() -> Self {
        Self::default()
    }

    /// Stops at `deadline` or when `cancel` becomes true, whichever comes first.
    pub fn new(deadline: Option<Instant>, cancel: Option<Arc<AtomicBool>>) -> Self {
        Self { deadline, cancel }
    }

    /// The same stop, with its deadline brought forward to `deadline` if that is sooner: for
    /// a bounded trial inside a longer job (the cost table's method probe).
    pub fn no_later_than(&self, deadline: Instant) -> Self {
        Self {
            deadline: Some(self.deadline.map_or(deadline, |d| d.min(deadline))),
            cancel: self.cancel.clone(),
        }
    }

    /// Whether to stop now, and why.
    #[inline]
    pub fn check(&self) -> Option<StopReason> {
        if let Some(flag) = &self.cancel {
            if flag.load(Ordering::Relaxed) {
                return Some(StopReason::Cancelled);
            }
        }
        match self.deadline {
            Some(deadline) if Instant::now() >= deadline => Some(StopReason::Deadline),
            _ => None,
        }
    }
}
