//! The delete subscriber: every replica listens on [`DELETED_CHANNEL`] and drops the maps other
//! replicas deleted, within the time the message takes (milliseconds).
//!
//! The subscription reconnects by itself (every half second while Redis is away). A replica
//! that was disconnected may have missed deletes, so after each (re)subscription it checks every
//! upload it caches against the store and drops those no longer there.

use super::{SharedStore, DELETED_CHANNEL};
use crate::maps::MapStore;
use futures_util::StreamExt;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

/// The pause between two attempts to subscribe.
const RETRY: Duration = Duration::from_millis(500);

/// Runs for the life of the process.
pub(super) async fn run(store: Arc<SharedStore>, cache: Arc<MapStore>) {
    let mut logged_down = false;
    loop {
        match subscribe(&store).await {
            Ok(mut pubsub) => {
                store.subscribed.store(true, Ordering::Relaxed);
                tracing::info!(store = %store.shown, "listening for map deletes");
                logged_down = false;
                reconcile(&store, &cache).await;
                let mut messages = pubsub.on_message();
                while let Some(message) = messages.next().await {
                    match message.get_payload::<String>() {
                        Ok(id) => drop_local(&store, &cache, &id),
                        Err(e) => tracing::warn!(error = %e, "a delete message without an id"),
                    }
                }
                store.subscribed.store(false, Ordering::Relaxed);
                tracing::warn!(store = %store.shown, "lost the delete subscription; reconnecting");
            }
            Err(e) => {
                if !logged_down {
                    tracing::warn!(store = %store.shown, error = %e, "cannot subscribe to map deletes; retrying");
                    logged_down = true;
                }
            }
        }
        tokio::time::sleep(RETRY).await;
    }
}

async fn subscribe(store: &SharedStore) -> redis::RedisResult<redis::aio::PubSub> {
    let connect = store.client.get_async_pubsub();
    let mut pubsub = tokio::time::timeout(super::CONNECT_TIMEOUT * 2, connect)
        .await
        .map_err(|_| {
            redis::RedisError::from(std::io::Error::from(std::io::ErrorKind::TimedOut))
        })??;
    pubsub.subscribe(DELETED_CHANNEL).await?;
    Ok(pubsub)
}

/// Drops map `id` from this replica: the cache (a pinned map stays: it is this replica's own
/// file) and the data folder, if any, so that neither brings it back.
fn drop_local(store: &SharedStore, cache: &Arc<MapStore>, id: &str) {
    store.delete_generation.fetch_add(1, Ordering::SeqCst);
    store.counters.deletes_heard.fetch_add(1, Ordering::Relaxed);
    store.forget(id);
    if cache.get(id).is_some_and(|map| map.pinned) {
        return;
    }
    cache.remove(id);
    if let Some(dir) = cache.data_dir() {
        let id = id.to_string();
        tokio::task::spawn_blocking(move || {
            if let Err(e) = dir.remove(&id) {
                tracing::error!(map_id = %id, error = %e, "cannot remove a map deleted elsewhere from the data directory");
            }
        });
    }
}

/// Drops the cached maps that came from the store and that it no longer has (deleted while this
/// replica was not listening).
async fn reconcile(store: &SharedStore, cache: &Arc<MapStore>) {
    let ids: Vec<String> = store.ids().iter().cloned().collect();
    for id in ids {
        match store.contains(&id).await {
            Ok(true) => {}
            Ok(false) => {
                tracing::info!(map_id = %id, "dropping a map deleted while unsubscribed");
                drop_local(store, cache, &id);
            }
            Err(_) => return,
        }
    }
}
