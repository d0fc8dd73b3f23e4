//! `/maps`: upload, list, inspect and delete maps.

use super::error::{ApiError, ErrorBody};
use super::lookup::{build_table_later, stored_map};
use super::map_forms::{BundleParts, MapUploadJson};
use super::map_upload::read_upload;
use super::AppState;
use crate::exec::run_blocking;
use crate::grid::{shorten, Frame};
use crate::maps::{persist_upload, remove_durably, Inserted, Removal, StoredMap};
use crate::store::record;
use axum::extract::{FromRequestParts, Path, Request, State};
use axum::http::request::Parts;
use axum::http::StatusCode;
use axum::routing::get;
use axum::{Json, Router};
use serde::Serialize;
use utoipa::ToSchema;

/// The `/maps` routes.
pub fn router() -> Router<AppState> {
    Router::new()
        .route("/maps", get(list_maps).post(create_map))
        .route("/maps/{id}", get(get_map).delete(delete_map))
}

/// What the service reports about a stored map.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"id": "3f2a9c0e5b7d1a42", "name": "demo", "width": 5, "height": 3,
    "free_cells": 12, "blocked_cells": 2, "unknown_cells": 1, "pinned": false,
    "memory_bytes": 692, "jump_table_ms": 0.007, "format": "nav2",
    "frame": {"resolution": 0.05, "origin": {"x": 2.0, "y": 3.0, "yaw": 0.0}}}))]
pub struct MapInfo {
    /// The map id: derived from the content for uploads (the same grid gets the same id on
    /// every replica), the file stem for maps preloaded from `--maps-dir`.
    pub id: String,
    /// The name given at upload, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Number of columns.
    pub width: u32,
    /// Number of rows.
    pub height: u32,
    /// Number of free cells (cells with a graded occupancy value 1..99 included).
    pub free_cells: u64,
    /// Number of occupied cells (unknown ones not included).
    pub blocked_cells: u64,
    /// Number of unknown (never observed) cells: blocked for planning unless a plan asks for
    /// `allow_unknown`.
    pub unknown_cells: u64,
    /// Whether the map is preloaded and never evicted from the cache.
    pub pinned: bool,
    /// Bytes the map counts against the cache budget: the grid and its jump table.
    pub memory_bytes: u64,
    /// How long building the map's `jps` jump table took, in milliseconds. Absent for maps over
    /// 2048 × 2048 cells, which have none (`jps` then scans online), and while the table of a
    /// map over 1024 × 1024 cells is still being built: such an upload is answered first and
    /// its table swapped in when ready (`GET /maps/{id}` shows it then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jump_table_ms: Option<f64>,
    /// The format the map was uploaded (or preloaded) in: `movingai`, `json`, `nav2` or
    /// `occupancy_grid`. A map uploaded again in another format keeps its first.
    #[schema(example = "nav2")]
    pub format: &'static str,
    /// Where the map lies in the world, when it came with a resolution and an origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<FrameInfo>,
}

/// A map's frame on the wire.
#[derive(Debug, Serialize, ToSchema)]
pub struct FrameInfo {
    /// Metres per cell.
    #[schema(example = 0.05)]
    pub resolution: f64,
    /// The pose of the lower-left corner of the lower-left cell in the world frame.
    pub origin: OriginInfo,
}

/// A frame's origin on the wire: metres and radians.
#[derive(Debug, Serialize, ToSchema)]
pub struct OriginInfo {
    /// World x, metres.
    pub x: f64,
    /// World y, metres.
    pub y: f64,
    /// Counter-clockwise rotation of the map, radians.
    pub yaw: f64,
}

impl From<&Frame> for FrameInfo {
    fn from(frame: &Frame) -> Self {
        let origin = frame.origin();
        Self {
            resolution: frame.resolution(),
            origin: OriginInfo {
                x: origin.x,
                y: origin.y,
                yaw: origin.yaw,
            },
        }
    }
}

impl From<&StoredMap> for MapInfo {
    fn from(map: &StoredMap) -> Self {
        let grid = map.prepared.grid();
        let unknown_cells = map.prepared.unknown_cells();
        Self {
            id: map.id.clone(),
            name: map.name.clone(),
            width: grid.width(),
            height: grid.height(),
            free_cells: grid.free_cells(),
            blocked_cells: grid.blocked_cells() - unknown_cells,
            unknown_cells,
            pinned: map.pinned,
            memory_bytes: map.memory_bytes() as u64,
            jump_table_ms: map
                .prepared
                .jump_table_build_time()
                .map(|t| (t.as_secs_f64() * 1e6).round() / 1e3),
            format: map.format.name(),
            frame: map.prepared.frame().map(FrameInfo::from),
        }
    }
}

/// The list of stored maps.
#[derive(Debug, Serialize, ToSchema)]
pub struct MapList {
    /// Every map in the cache, sorted by id.
    pub maps: Vec<MapInfo>,
}

/// Upload a map.
///
/// - `text/plain`: a Moving AI `.map` file.
/// - `application/json`: a grid (`rows` or `cells`, optionally with `resolution` and `origin`),
///   a Nav2 bundle `{"yaml", "image_base64"}`, or a `nav_msgs/OccupancyGrid` (`info`, `data`
///   lower-left first; −1 unknown, at or above `lethal_threshold` (default 100) occupied, 1..99
///   kept as graded values), told apart by their keys.
/// - each JSON form alone, under its own media type: `application/vnd.gridplan.grid+json`,
///   `application/vnd.gridplan.nav2-bundle+json`, `application/vnd.gridplan.occupancy-grid+json`.
/// - `multipart/form-data`: a Nav2 bundle as the parts `yaml` (the map YAML) and `image` (PGM,
///   PNG or BMP; the YAML's `image:` name is then only informative), and optionally `name`.
///
/// Nav2 bundles are read exactly as `nav2_map_server` reads them (modes `trinary`, `scale`,
/// `raw`; `negate`; both thresholds; alpha below 255 = unknown; the image's top row is the
/// map's top). Without a content type (or with curl's default form type) the body is read as
/// JSON when it starts with `{`, else as `.map` text. The id is derived from the content —
/// cells, unknown cells, graded values and frame — so the same map uploaded again, in any form
/// or on another replica, answers 200 with the same id. A refused upload stores nothing. With
/// `--store` the map is written through to the shared store before the answer, so every replica
/// serves it.
#[utoipa::path(post, path = "/maps", tag = "maps",
    request_body(content(
        (MapUploadJson = "application/json"),
        (crate::http::types::MapJson = "application/vnd.gridplan.grid+json"),
        (crate::http::map_forms::BundleJson = "application/vnd.gridplan.nav2-bundle+json"),
        (crate::http::map_forms::OccupancyGridJson = "application/vnd.gridplan.occupancy-grid+json"),
        (BundleParts = "multipart/form-data"),
        (String = "text/plain", example = "type octile\nheight 2\nwidth 3\nmap\n..@\n...\n")
    )),
    responses(
        (status = 201, description = "Map stored", body = MapInfo),
        (status = 200, description = "The same map was already stored", body = MapInfo),
        (status = 400, description = "`invalid_request`: malformed JSON or multipart, a JSON body with the keys of no map form or of two", body = ErrorBody),
        (status = 413, description = "`map_too_large` (over `--max-map-cells`, decided from a header or an image header before the cells are read) or `payload_too_large` (over `--max-body-bytes`)", body = ErrorBody),
        (status = 415, description = "`unsupported_media_type`", body = ErrorBody),
        (status = 422, description = "`invalid_map`, naming what is wrong: the row and column of a bad cell; the YAML key (YAML that does not parse, a missing or invalid `resolution`, `origin`, `occupied_thresh`, `free_thresh` or `negate`, an unknown `mode`); an image that does not decode or is empty; a missing multipart part; OccupancyGrid `data` of the wrong length or with a value outside −1..100", body = ErrorBody),
        (status = 503, description = "`store_unavailable`: with `--store`, the shared map store cannot be reached, so the map could not be stored for every replica (nothing was stored); retry", body = ErrorBody),
        (status = 507, description = "`cache_full`: the map does not fit the cache budget; `storage_failed`: it could not be written to `--data-dir` (nothing was stored)", body = ErrorBody),
    ))]
pub async fn create_map(
    State(state): State<AppState>,
    request: Request,
) -> Result<(StatusCode, Json<MapInfo>), ApiError> {
    let limits = state.limits();
    let upload = read_upload(request, state.config.max_body_bytes).await?;
    // Parsing, decoding and building the jump table take O(cells): up to a few hundred
    // milliseconds for the largest maps, which must not stall an async worker thread. Nothing
    // is stored unless the whole map is valid.
    let store = state.store.clone();
    let write_through = state.shared.is_some();
    let (map, inserted, record) = run_blocking(move || -> Result<_, ApiError> {
        let (data, name, format) = upload.into_map(&limits)?;
        let (map, inserted) = store.insert_map(data, None, name, false, format)?;
        persist_upload(&store, &map, inserted)?;
        // The shared store's record, encoded here, off the async threads.
        let record = write_through
            .then(|| record::encode(&map.prepared, &map.id, map.name.as_deref(), map.format))
            .transpose()
            .map_err(|e| {
                if inserted == Inserted::Created {
                    store.remove(&map.id);
                }
                ApiError::Internal(format!("cannot encode map {} for the store: {e}", map.id))
            })?;
        Ok((map, inserted, record))
    })
    .await??;
    // With `--store`, written through before the answer: 201 only for a map every replica can
    // serve, and 200 when any replica had stored it already.
    let mut status = match inserted {
        Inserted::Created => StatusCode::CREATED,
        Inserted::Existing => StatusCode::OK,
    };
    if let (Some(shared), Some(record)) = (&state.shared, record) {
        match shared.put(&map.id, record).await {
            Ok(true) => {}
            Ok(false) => status = StatusCode::OK,
            Err(unavailable) => {
                if inserted == Inserted::Created {
                    state.store.remove(&map.id);
                    let _ = remove_durably(&state.store, &map.id).await;
                }
                return Err(unavailable.into());
            }
        }
        shared.remember(&map.id);
    }
    let grid = map.prepared.grid();
    if inserted == Inserted::Created {
        // A large map's jump table is built after this answer (`jps` scans online meanwhile).
        build_table_later(&state, &map);
    }
    tracing::info!(map_id = %map.id, width = grid.width(), height = grid.height(), format = map.format.name(), ?inserted, "map uploaded");
    Ok((status, Json(MapInfo::from(&*map))))
}

/// List stored maps.
#[utoipa::path(get, path = "/maps", tag = "maps",
    responses((status = 200, description = "Every stored map", body = MapList)))]
pub async fn list_maps(State(state): State<AppState>) -> Json<MapList> {
    let maps = state
        .store
        .list()
        .iter()
        .map(|m| MapInfo::from(&**m))
        .collect();
    Json(MapList { maps })
}

/// The `{id}` of a `/maps/{id}` route, or 400 `invalid_request` in the standard JSON body when
/// it does not decode (e.g. `%ff%fe`, not UTF-8): axum's own `Path` rejection answers
/// text/plain.
pub struct MapId(pub String);

impl<S: Send + Sync> FromRequestParts<S> for MapId {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, ApiError> {
        match Path::<String>::from_request_parts(parts, state).await {
            Ok(Path(id)) => Ok(MapId(id)),
            Err(rejection) => Err(ApiError::InvalidRequest(format!(
                "the map id in the path is not valid: {}",
                shorten(&rejection.body_text())
            ))),
        }
    }
}

/// A map's metadata.
#[utoipa::path(get, path = "/maps/{id}", tag = "maps",
    params(("id" = String, Path, description = "Map id")),
    responses(
        (status = 200, description = "The map", body = MapInfo),
        (status = 400, description = "`invalid_request`: the id is not valid percent-encoded UTF-8", body = ErrorBody),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 503, description = "`store_unavailable`: with `--store`, the map is not cached here and the shared map store cannot be asked", body = ErrorBody),
        (status = 507, description = "`cache_full`: with `--data-dir`, the map is on disk (evicted from the cache) but the cache cannot hold it now", body = ErrorBody),
    ))]
pub async fn get_map(
    State(state): State<AppState>,
    MapId(id): MapId,
) -> Result<Json<MapInfo>, ApiError> {
    let map = stored_map(&state, id).await?;
    Ok(Json(MapInfo::from(&*map)))
}

/// Remove an uploaded map. Plans already running on it finish normally. Maps preloaded from
/// `--maps-dir` (`pinned`) cannot be deleted. With `--store` the map is removed from the shared
/// store and every replica drops its copy within a second.
#[utoipa::path(delete, path = "/maps/{id}", tag = "maps",
    params(("id" = String, Path, description = "Map id")),
    responses(
        (status = 204, description = "Removed"),
        (status = 400, description = "`invalid_request`: the id is not valid percent-encoded UTF-8", body = ErrorBody),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 409, description = "`map_pinned`: the map is preloaded from `--maps-dir` and stays", body = ErrorBody),
        (status = 503, description = "`store_unavailable`: with `--store`, the shared map store cannot be reached; nothing was deleted anywhere", body = ErrorBody),
        (status = 507, description = "`storage_failed`: with `--data-dir`, the map's file could not be removed; the map stays served", body = ErrorBody),
    ))]
pub async fn delete_map(
    State(state): State<AppState>,
    MapId(id): MapId,
    key: Option<axum::Extension<super::KeyName>>,
) -> Result<StatusCode, ApiError> {
    // Pinned maps stay, whatever the disk holds.
    if state.store.get(&id).is_some_and(|map| map.pinned) {
        return Err(ApiError::MapPinned(id));
    }
    // From the shared store first (with `--store`): if Redis is down nothing changes anywhere
    // and the client may retry; once it succeeds, every replica hears of it.
    let in_store = match &state.shared {
        Some(shared) => {
            let removed = shared.delete(&id).await?;
            shared.forget(&id);
            removed
        }
        None => false,
    };
    // From the disk next: if that fails, the map stays served here and the client may retry.
    let on_disk = remove_durably(&state.store, &id).await?;
    match state.store.remove(&id) {
        Removal::Pinned => Err(ApiError::MapPinned(id)),
        Removal::NotFound if !on_disk && !in_store => Err(ApiError::MapNotFound(id)),
        Removal::Removed | Removal::NotFound => {
            // Who deleted it: the key's name with `--api-keys`, else "anonymous".
            let by = key.as_ref().map_or("anonymous", |k| k.0 .0.as_str());
            tracing::info!(map_id = %id, key = %by, "map deleted");
            Ok(StatusCode::NO_CONTENT)
        }
    }
}
