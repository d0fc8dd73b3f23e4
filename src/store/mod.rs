//! The shared map store (`--store redis://…`): what makes several replicas behind a load
//! balancer one service.
//!
//! Redis holds every upload (its [`record`], keyed by content id); each replica keeps its own
//! cache in front of it. An upload is written through before it is answered 201; a cache miss
//! reads through and caches the map locally; local eviction never touches Redis; a delete
//! removes the record and publishes the id on [`DELETED_CHANNEL`], and every replica's
//! [`subscriber`] drops its copy. Jump tables, inflated and cost layers are derived and stay
//! local. Because ids are derived from content, two replicas storing the same map write the
//! same record, and the first write wins harmlessly.
//!
//! When Redis cannot be reached, operations fail fast (connection and response timeouts of
//! about a second) with [`StoreUnavailable`], which the HTTP edge answers 503
//! `store_unavailable`; plans on maps this replica already caches go on working. The connection
//! (the client's `ConnectionManager`) and the subscription reconnect by themselves.
//!
//! The counters are plain atomics, listed by [`SharedStore::counters`] for `/metrics`.

pub mod record;
mod subscriber;

use crate::maps::MapStore;
use redis::aio::{ConnectionManager, ConnectionManagerConfig};
use redis::AsyncCommands;
use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

/// The pub/sub channel on which deleted map ids are announced.
pub const DELETED_CHANNEL: &str = "gridplan:deleted";

/// How long connecting to Redis may take before the operation fails.
const CONNECT_TIMEOUT: Duration = Duration::from_millis(500);
/// How long a command may wait for its answer (a large record's transfer included).
const RESPONSE_TIMEOUT: Duration = Duration::from_secs(2);

/// Stores a record unless one is there: concurrent uploads of the same map from several replicas
/// write it once. Returns 1 when it wrote, 0 when the map was already stored.
const PUT_SCRIPT: &str = "if redis.call('EXISTS', KEYS[1]) == 1 then return 0 end \
    redis.call('HSET', KEYS[1], unpack(ARGV)) return 1";

/// Redis could not be reached or failed; the detail is logged where it happened.
#[derive(Debug, Clone, thiserror::Error)]
#[error("the shared map store is unavailable; retry shortly")]
pub struct StoreUnavailable;

/// Why `--store` was refused at start-up.
#[derive(Debug, thiserror::Error)]
#[error("--store: {0}")]
pub struct StoreUrlError(String);

/// The store's counters.
#[derive(Debug, Default)]
struct Counters {
    hits: AtomicU64,
    misses: AtomicU64,
    errors: AtomicU64,
    writes: AtomicU64,
    deletes_heard: AtomicU64,
}

/// The connection to the shared store, one per replica.
pub struct SharedStore {
    client: redis::Client,
    /// Created by [`Self::start`], inside the runtime; `None` before.
    manager: OnceLock<ConnectionManager>,
    /// Whether the last command (or ping) succeeded.
    up: AtomicBool,
    /// Whether the delete subscription is live.
    subscribed: AtomicBool,
    /// Counts the deletes heard, so that a read-through can tell one raced it.
    delete_generation: AtomicU64,
    counters: Counters,
    /// The maps this replica wrote to or read from the store: after a reconnection, those the
    /// store no longer has were deleted meanwhile. (Maps only in `--data-dir` or `--maps-dir`
    /// are this replica's own and are left alone.)
    shared_ids: Mutex<HashSet<String>>,
    /// Host and port, for logs (never the password).
    shown: String,
}

impl std::fmt::Debug for SharedStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SharedStore")
            .field("at", &self.shown)
            .finish()
    }
}

impl SharedStore {
    /// The store at `url` (`redis://HOST:PORT/DB` or `rediss://…`), with `password` when the URL
    /// carries none. Nothing is connected until [`Self::start`].
    pub fn open(url: &str, password: Option<&str>) -> Result<Self, StoreUrlError> {
        use redis::IntoConnectionInfo;
        let mut info = url
            .into_connection_info()
            .map_err(|e| StoreUrlError(format!("not a Redis URL: {e}")))?;
        if let Some(password) = password.filter(|p| !p.is_empty()) {
            if info.redis_settings().password().is_none() {
                let settings = info.redis_settings().clone().set_password(password);
                info = info.set_redis_settings(settings);
            }
        }
        let shown = info.addr().to_string();
        let client = redis::Client::open(info).map_err(|e| StoreUrlError(e.to_string()))?;
        Ok(Self {
            client,
            manager: OnceLock::new(),
            up: AtomicBool::new(false),
            subscribed: AtomicBool::new(false),
            delete_generation: AtomicU64::new(0),
            counters: Counters::default(),
            shared_ids: Mutex::new(HashSet::new()),
            shown,
        })
    }

    /// Starts the connection (lazily: the first command connects) and the delete subscriber,
    /// which keeps `cache` free of maps deleted on other replicas. Call once, inside the runtime,
    /// before serving.
    pub fn start(self: &Arc<Self>, cache: Arc<MapStore>) -> Result<(), StoreUrlError> {
        let config = ConnectionManagerConfig::new()
            .set_connection_timeout(Some(CONNECT_TIMEOUT))
            .set_response_timeout(Some(RESPONSE_TIMEOUT))
            .set_number_of_retries(1)
            .set_min_delay(Duration::from_millis(50))
            .set_max_delay(Duration::from_millis(500));
        let manager = ConnectionManager::new_lazy_with_config(self.client.clone(), config)
            .map_err(|e| StoreUrlError(e.to_string()))?;
        let _ = self.manager.set(manager);
        tokio::spawn(subscriber::run(self.clone(), cache));
        tracing::info!(store = %self.shown, "using the shared map store");
        Ok(())
    }

    /// Notes that this replica's copy of map `id` came from or went to the store.
    pub fn remember(&self, id: &str) {
        self.ids().insert(id.to_string());
    }

    /// Forgets map `id` (deleted).
    pub fn forget(&self, id: &str) {
        self.ids().remove(id);
    }

    fn ids(&self) -> std::sync::MutexGuard<'_, HashSet<String>> {
        // A panic while holding this lock leaves a plain set of ids, still consistent.
        self.shared_ids
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Where the store is (host and port), for logs and `/readyz`.
    pub fn address(&self) -> &str {
        &self.shown
    }

    fn connection(&self) -> Result<ConnectionManager, StoreUnavailable> {
        self.manager.get().cloned().ok_or(StoreUnavailable)
    }

    /// Runs `op` on the connection, once more when the first attempt found the connection
    /// broken: the connection manager reports a lost connection (or its last failed
    /// reconnection) to the first command after it, and reconnects for the next, so without the
    /// second attempt the first request after Redis comes back would fail too.
    async fn call<T, F, Fut>(&self, what: &str, op: F) -> Result<T, StoreUnavailable>
    where
        F: Fn(ConnectionManager) -> Fut,
        Fut: std::future::Future<Output = redis::RedisResult<T>>,
    {
        let conn = self.connection()?;
        let mut result = op(conn.clone()).await;
        if result.as_ref().is_err_and(|e| {
            e.is_io_error() || e.is_connection_dropped() || e.is_connection_refusal()
        }) {
            result = op(conn).await;
        }
        self.outcome(what, result)
    }

    /// Records the outcome of a command: the up state, the error counter and a log line.
    fn outcome<T>(&self, what: &str, result: redis::RedisResult<T>) -> Result<T, StoreUnavailable> {
        match result {
            Ok(value) => {
                if !self.up.swap(true, Ordering::Relaxed) {
                    tracing::info!(store = %self.shown, "the shared map store is reachable");
                }
                Ok(value)
            }
            Err(e) => {
                self.counters.errors.fetch_add(1, Ordering::Relaxed);
                self.up.store(false, Ordering::Relaxed);
                tracing::error!(store = %self.shown, error = %e, "shared map store: {what} failed");
                Err(StoreUnavailable)
            }
        }
    }

    /// Stores map `id`'s record (hash fields from [`record::encode`]) unless it is there:
    /// `Ok(true)` when this call wrote it, `Ok(false)` when the store already had the map.
    pub async fn put(
        &self,
        id: &str,
        fields: Vec<(&'static str, Vec<u8>)>,
    ) -> Result<bool, StoreUnavailable> {
        let script = redis::Script::new(PUT_SCRIPT);
        let mut invocation = script.key(record::key(id));
        for (field, value) in &fields {
            invocation.arg(*field).arg(value.as_slice());
        }
        let invocation = &invocation;
        let wrote: i64 = self
            .call("write", |mut conn| async move {
                invocation.invoke_async(&mut conn).await
            })
            .await?;
        if wrote == 1 {
            self.counters.writes.fetch_add(1, Ordering::Relaxed);
        }
        Ok(wrote == 1)
    }

    /// Map `id`'s record fields, `Ok(None)` when the store has no such map. Counts a hit or a
    /// miss.
    pub async fn get(
        &self,
        id: &str,
    ) -> Result<Option<HashMap<String, Vec<u8>>>, StoreUnavailable> {
        let key = &record::key(id);
        let fields: HashMap<String, Vec<u8>> = self
            .call("read", |mut conn| async move { conn.hgetall(key).await })
            .await?;
        if fields.is_empty() {
            self.counters.misses.fetch_add(1, Ordering::Relaxed);
            Ok(None)
        } else {
            self.counters.hits.fetch_add(1, Ordering::Relaxed);
            Ok(Some(fields))
        }
    }

    /// Whether the store holds map `id`.
    pub async fn contains(&self, id: &str) -> Result<bool, StoreUnavailable> {
        let key = &record::key(id);
        self.call("lookup", |mut conn| async move { conn.exists(key).await })
            .await
    }

    /// Removes map `id` and announces it to every replica, in one transaction: `Ok(true)` when
    /// the store had it.
    pub async fn delete(&self, id: &str) -> Result<bool, StoreUnavailable> {
        let mut pipe = redis::pipe();
        pipe.atomic()
            .del(record::key(id))
            .publish(DELETED_CHANNEL, id);
        let pipe = &pipe;
        let (removed, _listeners): (i64, i64) = self
            .call("delete", |mut conn| async move {
                pipe.query_async(&mut conn).await
            })
            .await?;
        Ok(removed > 0)
    }

    /// Asks the store whether it answers (for `/readyz`), updating the up state.
    pub async fn ping(&self) -> bool {
        let ping = redis::cmd("PING");
        let ping = &ping;
        self.call("ping", |mut conn| async move {
            ping.query_async::<String>(&mut conn).await
        })
        .await
        .is_ok()
    }

    /// Whether the delete subscription is live: without it, this replica would keep serving
    /// maps deleted elsewhere.
    pub fn is_subscribed(&self) -> bool {
        self.subscribed.load(Ordering::Relaxed)
    }

    /// How many deletes this replica has heard; a read-through compares it before and after.
    pub fn delete_generation(&self) -> u64 {
        self.delete_generation.load(Ordering::SeqCst)
    }

    /// The store's counters as `(name, help, value)`, for the metrics exposition.
    pub fn counters(&self) -> Vec<(&'static str, &'static str, u64)> {
        let c = &self.counters;
        let n = |a: &AtomicU64| a.load(Ordering::Relaxed);
        vec![
            (
                "gridplan_store_hits_total",
                "Cache misses the shared store answered with the map.",
                n(&c.hits),
            ),
            (
                "gridplan_store_misses_total",
                "Cache misses the shared store did not have either.",
                n(&c.misses),
            ),
            (
                "gridplan_store_errors_total",
                "Shared store commands that failed (unreachable, timed out, refused).",
                n(&c.errors),
            ),
            (
                "gridplan_store_writes_total",
                "Uploads written through to the shared store.",
                n(&c.writes),
            ),
            (
                "gridplan_store_deletes_heard_total",
                "Deletes announced by any replica and applied to this one's cache.",
                n(&c.deletes_heard),
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn password(store: &SharedStore) -> Option<String> {
        let info = store.client.get_connection_info();
        info.redis_settings().password().map(str::to_string)
    }

    #[test]
    fn the_password_comes_from_the_url_or_else_from_the_setting_and_is_never_shown() {
        let from_setting = SharedStore::open("redis://127.0.0.1:6379/2", Some("s3cret")).unwrap();
        assert_eq!(password(&from_setting).as_deref(), Some("s3cret"));
        let from_url = SharedStore::open("redis://:inurl@127.0.0.1:6379/0", Some("other")).unwrap();
        assert_eq!(password(&from_url).as_deref(), Some("inurl"));
        for store in [&from_setting, &from_url] {
            assert!(!store.address().contains("s3cret") && !store.address().contains("inurl"));
            assert!(!format!("{store:?}").contains("s3cret"));
        }
        let none = SharedStore::open("redis://127.0.0.1:6379/0", Some("")).unwrap();
        assert_eq!(password(&none), None);
    }

    #[test]
    fn tls_urls_are_accepted_and_other_schemes_refused() {
        assert!(SharedStore::open("rediss://redis.example:6380/0", None).is_ok());
        let refused = SharedStore::open("http://127.0.0.1:6379", None).unwrap_err();
        assert!(refused.to_string().starts_with("--store: "), "{refused}");
    }

    #[tokio::test]
    async fn before_start_every_operation_is_unavailable_not_a_hang() {
        let store = SharedStore::open("redis://127.0.0.1:1/0", None).unwrap();
        assert!(store.get("abc").await.is_err());
        assert!(store.delete("abc").await.is_err());
        assert!(!store.ping().await);
    }
}
