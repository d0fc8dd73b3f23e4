//! Finding a stored map for a request: the cache first, then (with `--data-dir`) the disk, so
//! that a durable map the cache evicted is served again rather than answered 404, then (with
//! `--store`) the shared store, so that a map uploaded to another replica is served here.

use super::error::ApiError;
use super::AppState;
use crate::exec::run_blocking;
use crate::grid::shorten;
use crate::maps::{read_through, Inserted, StoredMap};
use crate::search::PreparedMap;
use crate::store::{record, SharedStore};
use std::sync::Arc;

/// Map `id`, or 404 `map_not_found`. A cache hit answers at once; a miss reads the data folder
/// on the blocking threads, when there is one (507 `cache_full` when the map is there but does
/// not fit the cache).
pub(super) async fn stored_map(state: &AppState, id: String) -> Result<Arc<StoredMap>, ApiError> {
    if let Some(map) = state.store.get(&id) {
        return Ok(map);
    }
    if state.store.data_dir().is_some() {
        let store = state.store.clone();
        let limits = state.limits();
        let key = id.clone();
        // On disk but too large for the cache as it is now: 507 `cache_full`, as for an upload.
        if let Some((map, inserted)) =
            run_blocking(move || read_through(&store, &key, &limits)).await??
        {
            // Only the request that put it back builds its table: one build, not one a reader.
            if inserted == Inserted::Created {
                build_table_later(state, &map);
            }
            return Ok(map);
        }
    }
    match &state.shared {
        Some(shared) => from_shared_store(state, shared, id).await,
        None => Err(ApiError::MapNotFound(id)),
    }
}

/// Map `id` read through from the shared store (`--store`) and cached here: 404 when the store
/// does not have it either, 503 `store_unavailable` when it cannot be asked — a miss then
/// cannot tell "deleted" from "elsewhere".
async fn from_shared_store(
    state: &AppState,
    shared: &SharedStore,
    id: String,
) -> Result<Arc<StoredMap>, ApiError> {
    let generation = shared.delete_generation();
    let Some(fields) = shared.get(&id).await? else {
        return Err(ApiError::MapNotFound(id));
    };
    let store = state.store.clone();
    let limits = state.limits();
    let key = id.clone();
    let (map, inserted) = run_blocking(move || -> Result<_, ApiError> {
        let loaded = record::decode(&key, fields, &limits).map_err(|reason| {
            ApiError::Internal(format!(
                "the shared store's record of map {} cannot be read: {reason}",
                shorten(&key)
            ))
        })?;
        Ok(store.insert_map(
            loaded.map,
            Some(loaded.id),
            loaded.name,
            false,
            loaded.format,
        )?)
    })
    .await??;
    shared.remember(&map.id);
    // A delete heard while the record was read must win over the copy just cached.
    if shared.delete_generation() != generation && !shared.contains(&id).await.unwrap_or(false) {
        state.store.remove(&id);
        shared.forget(&id);
        return Err(ApiError::MapNotFound(id));
    }
    if inserted == Inserted::Created {
        tracing::info!(map_id = %map.id, "read a map through from the shared store");
        build_table_later(state, &map);
    }
    Ok(map)
}

/// Starts building the jump table of a large map stored without one (see
/// [`PreparedMap::DEFERRED_TABLE_CELLS`]) on the blocking threads, after the answer.
pub(super) fn build_table_later(state: &AppState, map: &Arc<StoredMap>) {
    if map.prepared.jump_table().is_some() || !PreparedMap::defers_table(map.prepared.grid()) {
        return;
    }
    let store = state.store.clone();
    let map = map.clone();
    tokio::spawn(run_blocking(move || store.complete_jump_table(&map)));
}
