//! The connection counters of `/metrics`: kept by the server's accept loop and connection tasks
//! ([`crate::server`]), read here, so that an operator sees connections pile up, evictions and
//! timeouts before clients notice.

use prometheus_client::collector::Collector;
use prometheus_client::encoding::{DescriptorEncoder, EncodeMetric};
use prometheus_client::metrics::counter::ConstCounter;
use prometheus_client::metrics::gauge::ConstGauge;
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
}

/// Read when `/metrics` is scraped.
impl Collector for ConnectionMetrics {
    fn encode(&self, mut encoder: DescriptorEncoder) -> Result<(), std::fmt::Error> {
        let gauges = [
            ("gridplan_connections_open", "Client connections open", self.open()),
            (
                "gridplan_connections_waiting",
                "Open connections waiting for a request head (kept alive, or a head still arriving): the first evicted at the connection limit",
                self.waiting.load(Ordering::Relaxed),
            ),
        ];
        for (name, help, value) in gauges {
            let gauge = ConstGauge::new(value as i64);
            gauge.encode(encoder.encode_descriptor(name, help, None, gauge.metric_type())?)?;
        }
        let counters = [
            (
                "gridplan_connections_accepted",
                "Client connections accepted",
                &self.accepted,
            ),
            (
                "gridplan_accept_errors",
                "Failed accepts other than the peer's doing, such as running out of file descriptors",
                &self.accept_errors,
            ),
        ];
        for (name, help, value) in counters {
            let counter = ConstCounter::new(value.load(Ordering::Relaxed));
            counter.encode(encoder.encode_descriptor(
                name,
                help,
                None,
                counter.metric_type(),
            )?)?;
        }
        let mut closed = encoder.encode_descriptor(
            "gridplan_connections_closed",
            "Connections the server closed itself, by reason",
            None,
            ConstCounter::new(0u64).metric_type(),
        )?;
        for reason in CloseReason::ALL {
            let n = self.closed[reason as usize].load(Ordering::Relaxed);
            let labels = [("reason", reason.label())];
            ConstCounter::new(n).encode(closed.encode_family(&labels)?)?;
        }
        Ok(())
    }
}
