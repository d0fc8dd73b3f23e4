//! The accept loop: it never ends by itself and never spins.
//!
//! At `--max-connections` it makes room by evicting the connection that has waited longest for
//! a request head ([`Registry::evict_oldest`]); only when every connection is busy with a
//! request does it stop accepting, until one ends (new clients wait in the listen backlog
//! meanwhile). An `accept` that fails for the server's own reasons — most often EMFILE or
//! ENFILE, out of file descriptors — evicts one waiting connection too, since that gives a
//! descriptor back, logs (at most every few seconds) and backs off briefly before trying again.

use super::connection::{self, Context};
use super::registry::Registry;
use std::io;
use std::sync::Arc;
use std::time::Duration;
use std::time::Instant;
use tokio::net::TcpListener;

/// Shortest and longest pause after a failed accept; it doubles on each failure in a row.
const BACKOFF: (Duration, Duration) = (Duration::from_millis(5), Duration::from_millis(500));

/// Least time between two log lines about the same trouble.
const LOG_EVERY: Duration = Duration::from_secs(5);

/// Accepts connections on `listener` and serves each in its own task, keeping at most `max`
/// open. Runs until dropped.
pub async fn accept_loop(
    listener: TcpListener,
    registry: Arc<Registry>,
    max: usize,
    ctx: Arc<Context>,
) {
    let mut pause = BACKOFF.0;
    let mut full = Throttle::default();
    let mut failing = Throttle::default();
    loop {
        while registry.open() >= max {
            if !registry.evict_oldest() {
                if let Some(suppressed) = full.ready() {
                    tracing::warn!(
                        max_connections = max,
                        suppressed,
                        "every connection is busy with a request; new clients wait for one to end"
                    );
                }
            }
            registry.wait_release().await;
        }
        match listener.accept().await {
            Ok((stream, peer)) => {
                pause = BACKOFF.0;
                let slot = registry.admit();
                tokio::spawn(connection::serve(stream, peer, slot, Arc::clone(&ctx)));
            }
            // The peer gave up before we took its connection: nothing is wrong here.
            Err(error) if is_peer_error(&error) => {}
            Err(error) => {
                ctx.state.metrics.connections.accept_failed();
                let evicted = registry.evict_oldest();
                if let Some(suppressed) = failing.ready() {
                    tracing::error!(
                        %error,
                        suppressed,
                        evicted,
                        open = registry.open(),
                        pause_ms = pause.as_millis() as u64,
                        "accept failed; backing off"
                    );
                }
                tokio::time::sleep(pause).await;
                pause = (pause * 2).min(BACKOFF.1);
            }
        }
    }
}

/// Errors of one connection that the client caused, not the listener's.
fn is_peer_error(error: &io::Error) -> bool {
    matches!(
        error.kind(),
        io::ErrorKind::ConnectionAborted
            | io::ErrorKind::ConnectionReset
            | io::ErrorKind::ConnectionRefused
            | io::ErrorKind::Interrupted
            | io::ErrorKind::WouldBlock
    )
}

/// Lets a log line through at most every [`LOG_EVERY`], counting those held back.
#[derive(Debug, Default)]
struct Throttle {
    last: Option<Instant>,
    suppressed: u64,
}

impl Throttle {
    /// `Some(lines held back since the last one)` when a line may be logged now.
    fn ready(&mut self) -> Option<u64> {
        let now = Instant::now();
        if self.last.is_some_and(|last| now - last < LOG_EVERY) {
            self.suppressed += 1;
            return None;
        }
        self.last = Some(now);
        Some(std::mem::take(&mut self.suppressed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_peers_errors_are_ignored_without_backing_off() {
        assert!(is_peer_error(&io::Error::from(
            io::ErrorKind::ConnectionAborted
        )));
        // EMFILE, as the OS reports it.
        assert!(!is_peer_error(&io::Error::from_raw_os_error(24)));
        assert!(!is_peer_error(&io::Error::other("anything else")));
    }

    #[test]
    fn the_throttle_holds_back_lines_within_its_interval() {
        let mut throttle = Throttle::default();
        assert_eq!(throttle.ready(), Some(0));
        assert_eq!(throttle.ready(), None);
        assert_eq!(throttle.ready(), None);
        throttle.last = throttle.last.map(|t| t - LOG_EVERY);
        assert_eq!(throttle.ready(), Some(2));
    }
}
