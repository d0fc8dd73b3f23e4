//! `GET /maps/{id}/image` and `GET /maps/{id}/yaml`: a stored map as the Nav2 bundle
//! `nav2_map_saver` would write, ready for a robot's map_server or to be uploaded again.

use super::error::{ApiError, ErrorBody};
use super::lookup::stored_map;
use super::maps::MapId;
use super::AppState;
use crate::exec::run_blocking;
use crate::grid::{export_image, export_yaml, ExportMode, ImageKind};
use axum::extract::rejection::QueryRejection;
use axum::extract::{Query, State};
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use serde::Deserialize;
use utoipa::IntoParams;

/// The export routes.
pub fn router() -> Router<AppState> {
    Router::new()
        .route("/maps/{id}/image", get(get_map_image))
        .route("/maps/{id}/yaml", get(get_map_yaml))
}

/// How to export.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ExportQuery {
    /// The image format: `pgm` (default, map_saver's) or `png`. For the YAML, the image file
    /// it names (`<id>.pgm` or `<id>.png`).
    #[param(value_type = Option<String>, example = "pgm")]
    pub format: Option<ImageFormatName>,
    /// `trinary` (default, map_saver's: occupied 0, free 254, unknown 205; graded values are
    /// written as free) or `raw` (each pixel the occupancy value 0..100, unknown 255: graded
    /// values survive).
    #[param(value_type = Option<String>, example = "trinary")]
    pub mode: Option<ModeName>,
}

/// `format=` values.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ImageFormatName {
    /// Binary PGM.
    Pgm,
    /// PNG.
    Png,
}

/// `mode=` values.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeName {
    /// Three levels.
    Trinary,
    /// The values themselves.
    Raw,
}

impl ExportQuery {
    fn read(
        query: Result<Query<ExportQuery>, QueryRejection>,
    ) -> Result<(ImageKind, ExportMode), ApiError> {
        let Query(query) = query.map_err(|e| {
            ApiError::InvalidRequest(crate::grid::shorten(&e.body_text()).into_owned())
        })?;
        let kind = match query.format.unwrap_or(ImageFormatName::Pgm) {
            ImageFormatName::Pgm => ImageKind::Pgm,
            ImageFormatName::Png => ImageKind::Png,
        };
        let mode = match query.mode.unwrap_or(ModeName::Trinary) {
            ModeName::Trinary => ExportMode::Trinary,
            ModeName::Raw => ExportMode::Raw,
        };
        Ok((kind, mode))
    }
}

/// The file name an export is offered under: the id, with anything that cannot be in a file
/// name replaced (a preloaded map's id is a file stem, an upload's 16 hex digits).
fn file_stem(id: &str) -> String {
    id.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn attachment(file: &str) -> HeaderValue {
    HeaderValue::from_str(&format!("attachment; filename=\"{file}\""))
        .unwrap_or_else(|_| HeaderValue::from_static("attachment"))
}

/// A map's image, as Nav2's map_saver writes it (top row = the map's top).
#[utoipa::path(get, path = "/maps/{id}/image", tag = "maps",
    params(("id" = String, Path, description = "Map id"), ExportQuery),
    responses(
        (status = 200, description = "The image file (`image/x-portable-graymap` or `image/png`), offered as `<id>.pgm` / `<id>.png`",
            content(("image/x-portable-graymap"), ("image/png"))),
        (status = 400, description = "`invalid_request`: an unknown `format` or `mode`", body = ErrorBody),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 507, description = "`cache_full`: with `--data-dir`, the map is on disk (evicted from the cache) but the cache cannot hold it now", body = ErrorBody),
    ))]
pub async fn get_map_image(
    State(state): State<AppState>,
    MapId(id): MapId,
    query: Result<Query<ExportQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let (kind, mode) = ExportQuery::read(query)?;
    let map = stored_map(&state, id.clone()).await?;
    // Encoding a large map takes tens of milliseconds.
    let image = run_blocking(move || export_image(&map.prepared.parts(), mode, kind)).await?;
    let file = format!("{}.{}", file_stem(&id), kind.extension());
    Ok((
        [
            (
                header::CONTENT_TYPE,
                HeaderValue::from_static(kind.media_type()),
            ),
            (header::CONTENT_DISPOSITION, attachment(&file)),
        ],
        image,
    )
        .into_response())
}

/// A map's YAML, as Nav2's map_saver writes it, naming the image `GET /maps/{id}/image` gives
/// with the same query (`<id>.pgm` by default). Saved side by side, the two files load in
/// Nav2's map_server, and uploading them again gives the same id (with `mode=raw` also for
/// maps with graded values, which a trinary export writes as free).
#[utoipa::path(get, path = "/maps/{id}/yaml", tag = "maps",
    params(("id" = String, Path, description = "Map id"), ExportQuery),
    responses(
        (status = 200, description = "The map YAML (`application/yaml`), offered as `<id>.yaml`", body = String, content_type = "application/yaml",
            example = "image: 5d2a7b0c9e4f1a36.pgm\nmode: trinary\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"),
        (status = 400, description = "`invalid_request`: an unknown `format` or `mode`", body = ErrorBody),
        (status = 404, description = "`map_not_found`", body = ErrorBody),
        (status = 422, description = "`no_frame`: the map has no resolution and origin, which a Nav2 YAML needs", body = ErrorBody),
        (status = 507, description = "`cache_full`: with `--data-dir`, the map is on disk (evicted from the cache) but the cache cannot hold it now", body = ErrorBody),
    ))]
pub async fn get_map_yaml(
    State(state): State<AppState>,
    MapId(id): MapId,
    query: Result<Query<ExportQuery>, QueryRejection>,
) -> Result<Response, ApiError> {
    let (kind, mode) = ExportQuery::read(query)?;
    let map = stored_map(&state, id.clone()).await?;
    let Some(frame) = map.prepared.frame() else {
        return Err(ApiError::NoFrame(format!(
            "map {} has no frame (resolution and origin), which a Nav2 map YAML needs; \
             upload it with `resolution` and `origin`",
            crate::grid::shorten(&id)
        )));
    };
    let stem = file_stem(&id);
    let yaml = export_yaml(frame, &format!("{stem}.{}", kind.extension()), mode);
    Ok((
        [
            (
                header::CONTENT_TYPE,
                HeaderValue::from_static("application/yaml"),
            ),
            (
                header::CONTENT_DISPOSITION,
                attachment(&format!("{stem}.yaml")),
            ),
        ],
        yaml,
    )
        .into_response())
}
