//! The connection counters of `/metrics`: kept by the server's accept loop and connection tasks
//! ([`crate::server`]), read here, so that an operator sees connections pile up, evictions and
//! timeouts before clients notice.

use std::fmt::Write;
use std::sync::atomic::{AtomicU64, Ordering};

/// Why the server closed a connection itself (clients closing theirs are not counted).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloseReason {
    /// Made room for a new connection at `--max-connections` (or when the process ran out of
    /// file descriptors): it had not sent a complete request head.
    Evicted,
    /// The request head did not arrive within `--header-timeout-ms`.
    HeaderTimeout,
    /// A kept-alive connection sent nothing for `--idle-timeout-ms`.
    IdleTimeout,
    /// The client took none of an answer for `--idle-timeout-ms`.
    SendTimeout,
    /// Still open when `--shutdown-grace-ms` ran out.
    ShutdownGrace,
}

impl CloseReason {
    const ALL: [CloseReason; 5] = [
        CloseReason::Evicted,
        CloseReason::HeaderTimeout,
        CloseReason::IdleTimeout,
        CloseReason::SendTimeout,
        CloseReason::ShutdownGrace,
    ];

    /// The `reason` label.
    pub fn label(self) -> &'static str {
        match self {
            CloseReason::Evicted => "evicted",
            CloseReason::HeaderTimeout => "header_timeout",
            CloseReason::IdleTimeout => "idle_timeout",
            CloseReason::SendTimeout => "send_timeout",
            CloseReason::ShutdownGrace => "shutdown_grace",
        }
    }
}

/// Lock-free counters: they are touched on every accept and close, from every connection task.
#[derive(Debug, Default)]
pub struct ConnectionMetrics {
    open: AtomicU64,
    waiting: AtomicU64,
    accepted: AtomicU64,
    accept_errors: AtomicU64,
    closed: [AtomicU64; CloseReason::ALL.len()],
}

impl ConnectionMetrics {
    /// A connection was accepted.
    pub fn opened(&self) {
        self.accepted.fetch_add(1, Ordering::Relaxed);
        self.open.fetch_add(1, Ordering::Relaxed);
    }

    /// A connection's last resources (its socket, its task) are gone.
    pub fn released(&self) {
        self.open.fetch_sub(1, Ordering::Relaxed);
    }

    /// `n` open connections wait for a request head now.
    pub fn set_waiting(&self, n: usize) {
        self.waiting.store(n as u64, Ordering::Relaxed);
    }

    /// The server closed a connection for `reason`.
    pub fn closed(&self, reason: CloseReason) {
        self.closed[reason as usize].fetch_add(1, Ordering::Relaxed);
    }

    /// `accept` failed for another reason than the peer's (e.g. out of file descriptors).
    pub fn accept_failed(&self) {
        self.accept_errors.fetch_add(1, Ordering::Relaxed);
    }

    /// Connections open now.
    pub fn open(&self) -> u64 {
        self.open.load(Ordering::Relaxed)
    }

    /// Appends the exposition text of the counters to `out`.
    pub fn render(&self, out: &mut String) {
        let _ = writeln!(out, "# HELP gridplan_connections_open Client connections open.\n# TYPE gridplan_connections_open gauge\ngridplan_connections_open {}", self.open());
        let _ = writeln!(out, "# HELP gridplan_connections_waiting Open connections waiting for a request head (kept alive, or a head still arriving): the first evicted at the connection limit.\n# TYPE gridplan_connections_waiting gauge\ngridplan_connections_waiting {}", self.waiting.load(Ordering::Relaxed));
        let _ = writeln!(out, "# HELP gridplan_connections_accepted_total Client connections accepted.\n# TYPE gridplan_connections_accepted_total counter\ngridplan_connections_accepted_total {}", self.accepted.load(Ordering::Relaxed));
        let _ = writeln!(out, "# HELP gridplan_connections_closed_total Connections the server closed itself, by reason.\n# TYPE gridplan_connections_closed_total counter");
        for reason in CloseReason::ALL {
            let n = self.closed[reason as usize].load(Ordering::Relaxed);
            let _ = writeln!(
                out,
                "gridplan_connections_closed_total{{reason=\"{}\"}} {n}",
                reason.label()
            );
        }
        let _ = writeln!(out, "# HELP gridplan_accept_errors_total Failed accepts other than the peer's doing, such as running out of file descriptors.\n# TYPE gridplan_accept_errors_total counter\ngridplan_accept_errors_total {}", self.accept_errors.load(Ordering::Relaxed));
    }
}
