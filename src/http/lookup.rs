//! Finding a stored map for a request: the cache first, then (with `--data-dir`) the disk, so
//! that a durable map the cache evicted is served again rather than answered 404.

use super::error::ApiError;
use super::AppState;
use crate::exec::run_blocking;
use crate::maps::{read_through, Inserted, StoredMap};
use crate::search::PreparedMap;
use std::sync::Arc;

/// Map `id`, or 404 `map_not_found`. A cache hit answers at once; a miss reads the data folder
/// on the blocking threads, when there is one (507 `cache_full` when the map is there but does
/// not fit the cache).
pub(super) async fn stored_map(state: &AppState, id: String) -> Result<Arc<StoredMap>, ApiError> {
    if let Some(map) = state.store.get(&id) {
        return Ok(map);
    }
    if state.store.data_dir().is_none() {
        return Err(ApiError::MapNotFound(id));
    }
    let store = state.store.clone();
    let limits = state.limits();
    let key = id.clone();
    // On disk but too large for the cache as it is now: 507 `cache_full`, as for an upload.
    match run_blocking(move || read_through(&store, &key, &limits)).await?? {
        Some((map, inserted)) => {
            // Only the request that put it back builds its table: one build, not one a reader.
            if inserted == Inserted::Created {
                build_table_later(state, &map);
            }
            Ok(map)
        }
        None => Err(ApiError::MapNotFound(id)),
    }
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
