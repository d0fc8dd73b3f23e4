//! The table of open connections: how many there are, and which of them wait for a request
//! head, longest first, so that at `--max-connections` the accept loop can close one of those to
//! make room for a new client (nginx's "reusable connections") instead of leaving it unserved.
//!
//! A connection *waits* from its accept until its first request head is complete, and again
//! from the end of each answer until the next head is complete: idle kept-alive connections and
//! slowloris clients dribbling a head both wait, and both can be evicted. A connection whose
//! head is in is *busy* until its answer is written, and is never evicted: its request is real
//! work, bounded by the body timeout and the plan deadlines.

use crate::http::connection_metrics::CloseReason;
use crate::http::AppState;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use tokio::sync::futures::Notified;
use tokio::sync::Notify;

/// The open connections. Each change takes one short lock: a few per request, far from
/// contended next to a request's own work.
pub struct Registry {
    inner: Mutex<Inner>,
    /// Woken (one waiter, or the next to wait) when a connection is released: the accept
    /// loop waits on it at the limit.
    released: Notify,
    /// Woken (every waiter) when the last connection is released: shutdown waits on it.
    emptied: Notify,
    state: AppState,
}

struct Inner {
    open: usize,
    /// The waiting connections by the ticket they drew when they started waiting: the first
    /// has waited longest.
    waiting: BTreeMap<u64, Arc<Entry>>,
    next_ticket: u64,
}

/// One connection's place in the table.
struct Entry {
    /// Its key in `waiting`, 0 while it is busy; changed only under the table's lock.
    ticket: AtomicU64,
    evicted: AtomicBool,
    evict: Notify,
}

impl Registry {
    /// An empty table whose counts go to `state`'s metrics.
    pub fn new(state: AppState) -> Arc<Self> {
        Arc::new(Self {
            inner: Mutex::new(Inner {
                open: 0,
                waiting: BTreeMap::new(),
                next_ticket: 1,
            }),
            released: Notify::new(),
            emptied: Notify::new(),
            state,
        })
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Applies `change` under the lock and updates the waiting gauge.
    fn change<T>(&self, change: impl FnOnce(&mut Inner) -> T) -> T {
        let mut inner = self.lock();
        let result = change(&mut inner);
        self.state
            .metrics
            .connections
            .set_waiting(inner.waiting.len());
        result
    }

    /// Connections open: admitted and not yet released.
    pub fn open(&self) -> usize {
        self.lock().open
    }

    /// Counts a new connection in, waiting for its first head.
    pub fn admit(self: &Arc<Self>) -> Slot {
        let entry = Arc::new(Entry {
            ticket: AtomicU64::new(0),
            evicted: AtomicBool::new(false),
            evict: Notify::new(),
        });
        self.change(|inner| {
            inner.open += 1;
            inner.enqueue(&entry);
        });
        self.state.metrics.connections.opened();
        Slot {
            registry: Arc::clone(self),
            entry,
        }
    }

    /// Tells the connection that has waited longest for a head to close; false when no
    /// connection is waiting (every one is busy). The connection is released once its task has
    /// dropped it, which [`Self::wait_release`] waits for.
    pub fn evict_oldest(&self) -> bool {
        let popped = self.change(|inner| {
            let (_, entry) = inner.waiting.pop_first()?;
            // Under the lock, so that the connection cannot start waiting again.
            entry.ticket.store(0, Ordering::Relaxed);
            entry.evicted.store(true, Ordering::Relaxed);
            Some(entry)
        });
        let Some(entry) = popped else {
            return false;
        };
        entry.evict.notify_one();
        self.state.metrics.connections.closed(CloseReason::Evicted);
        true
    }

    /// Completes once a connection has been released since the last call (at once if one
    /// was released in between).
    pub async fn wait_release(&self) {
        self.released.notified().await;
    }

    /// Completes when no connection is open.
    pub async fn wait_empty(&self) {
        loop {
            let emptied = self.emptied.notified();
            tokio::pin!(emptied);
            emptied.as_mut().enable();
            if self.open() == 0 {
                return;
            }
            emptied.await;
        }
    }
}

impl Inner {
    fn enqueue(&mut self, entry: &Arc<Entry>) {
        if entry.ticket.load(Ordering::Relaxed) != 0 || entry.evicted.load(Ordering::Relaxed) {
            return;
        }
        let ticket = self.next_ticket;
        self.next_ticket += 1;
        entry.ticket.store(ticket, Ordering::Relaxed);
        self.waiting.insert(ticket, Arc::clone(entry));
    }

    fn dequeue(&mut self, entry: &Entry) {
        let ticket = entry.ticket.swap(0, Ordering::Relaxed);
        if ticket != 0 {
            self.waiting.remove(&ticket);
        }
    }
}

/// A connection's membership of the [`Registry`]; dropping it releases the connection.
pub struct Slot {
    registry: Arc<Registry>,
    entry: Arc<Entry>,
}

impl Slot {
    /// The connection's request head is in: it may no longer be evicted.
    pub fn busy(&self) {
        self.registry.change(|inner| inner.dequeue(&self.entry));
    }

    /// The connection waits for a head again, behind every connection already waiting.
    pub fn waiting(&self) {
        self.registry.change(|inner| inner.enqueue(&self.entry));
    }

    /// Completes when the registry evicts this connection (at once if it already has).
    pub fn evicted(&self) -> Notified<'_> {
        self.entry.evict.notified()
    }

    /// Whether the registry has evicted this connection.
    pub fn is_evicted(&self) -> bool {
        self.entry.evicted.load(Ordering::Relaxed)
    }
}

impl Drop for Slot {
    fn drop(&mut self) {
        let empty = self.registry.change(|inner| {
            inner.dequeue(&self.entry);
            inner.open -= 1;
            inner.open == 0
        });
        self.registry.state.metrics.connections.released();
        self.registry.released.notify_one();
        if empty {
            self.registry.emptied.notify_waiters();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ServeConfig;

    fn registry() -> Arc<Registry> {
        Registry::new(AppState::new(ServeConfig::default()))
    }

    #[test]
    fn the_connection_waiting_longest_is_evicted_first_and_busy_ones_never() {
        let registry = registry();
        let first = registry.admit();
        let second = registry.admit();
        let third = registry.admit();
        assert_eq!(registry.open(), 3);
        // The first gets its head in and answers: it waits again, behind the other two.
        first.busy();
        first.waiting();
        third.busy();
        assert!(registry.evict_oldest());
        assert!(second.is_evicted());
        assert!(registry.evict_oldest());
        assert!(first.is_evicted());
        // Only the busy one is left: nothing to evict.
        assert!(!registry.evict_oldest());
        assert!(!third.is_evicted());
        // An evicted connection does not wait again.
        second.waiting();
        assert!(!registry.evict_oldest());
        drop((first, second));
        assert_eq!(registry.open(), 1);
        drop(third);
        assert_eq!(registry.open(), 0);
        assert_eq!(registry.state.metrics.connections.open(), 0);
    }

    #[tokio::test]
    async fn eviction_is_signalled_and_release_and_emptiness_are_awaitable() {
        let registry = registry();
        let slot = registry.admit();
        assert!(registry.evict_oldest());
        // The signal was sent before anyone listened; it is kept.
        slot.evicted().await;
        let waiter = {
            let registry = Arc::clone(&registry);
            tokio::spawn(async move { registry.wait_empty().await })
        };
        drop(slot);
        registry.wait_release().await;
        waiter.await.unwrap();
        assert_eq!(registry.open(), 0);
    }
}
