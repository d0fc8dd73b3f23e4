//! Reading a `POST /maps` body in any of its forms into a [`MapData`]: Moving AI text, the JSON
//! `rows`/`cells` map, a Nav2 bundle (multipart or JSON with base64) and an `OccupancyGrid`.
//!
//! The multipart body is split on the async side (it is only copying); everything that costs
//! O(cells) — decoding, parsing, building the grid — runs in [`Upload::into_map`] on the blocking
//! threads.

use super::body::{parse_json, read_body, timed_out, BodyTimeout};
use super::error::ApiError;
use super::map_forms::{BundleJson, OccupancyGridJson};
use super::types::MapJson;
use crate::grid::MapLimits;
use crate::grid::{load_nav2, parse_map_yaml, parse_movingai_map, shorten, MapData, MapError};
use crate::maps::MapFormat;
use axum::body::Bytes;
use axum::extract::multipart::MultipartError;
use axum::extract::{FromRequest, Multipart, Request};
use axum::http::{header, StatusCode};
use serde::de::IgnoredAny;
use std::collections::HashMap;

/// A body, told apart by its content type (and, for JSON, by its keys later).
pub enum Upload {
    /// Moving AI `.map` text.
    Text(Bytes),
    /// Some JSON map form, told apart by its keys.
    Json(Bytes),
    /// The JSON map form its media type names.
    JsonAs(JsonForm, Bytes),
    /// The parts of a multipart Nav2 bundle.
    Bundle {
        /// The map YAML.
        yaml: String,
        /// The image file.
        image: Bytes,
        /// The optional `name` part.
        name: Option<String>,
    },
}

/// The media type of the JSON grid (`rows` or `cells`) alone.
pub const GRID_MEDIA_TYPE: &str = "application/vnd.gridplan.grid+json";
/// The media type of the JSON Nav2 bundle (`yaml`, `image_base64`) alone.
pub const BUNDLE_MEDIA_TYPE: &str = "application/vnd.gridplan.nav2-bundle+json";
/// The media type of the JSON `OccupancyGrid` (`info`, `data`) alone.
pub const OCCUPANCY_GRID_MEDIA_TYPE: &str = "application/vnd.gridplan.occupancy-grid+json";

/// The media types `POST /maps` reads, for the 415 message.
const ACCEPTED: &str = "text/plain (a Moving AI .map), application/json (rows or cells, a Nav2 \
    bundle as {\"yaml\", \"image_base64\"}, or an OccupancyGrid; or each alone as \
    application/vnd.gridplan.grid+json, application/vnd.gridplan.nav2-bundle+json, \
    application/vnd.gridplan.occupancy-grid+json) or multipart/form-data (parts `yaml` and \
    `image`)";

/// Reads the request's body and tells its form from its content type; a multipart body is
/// split into its parts. Both readers keep to `--max-body-bytes` (413 `payload_too_large`): the
/// router's body limit travels with the request.
pub async fn read_upload(request: Request, limit: usize) -> Result<Upload, ApiError> {
    let content_type = request
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    let media_type = content_type
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    if media_type == "multipart/form-data" {
        return read_multipart(request, limit).await;
    }
    let body = read_body(Bytes::from_request(request, &()).await, limit)?;
    match media_type.as_str() {
        "application/json" => Ok(Upload::Json(body)),
        GRID_MEDIA_TYPE => Ok(Upload::JsonAs(JsonForm::Grid, body)),
        BUNDLE_MEDIA_TYPE => Ok(Upload::JsonAs(JsonForm::Bundle, body)),
        OCCUPANCY_GRID_MEDIA_TYPE => Ok(Upload::JsonAs(JsonForm::OccupancyGrid, body)),
        "text/plain" => Ok(Upload::Text(body)),
        // curl's default form type, or none at all: sniff, as before robot maps.
        "" | "application/x-www-form-urlencoded" | "application/octet-stream" => {
            let first = body.iter().find(|b| !b.is_ascii_whitespace());
            Ok(if first == Some(&b'{') {
                Upload::Json(body)
            } else {
                Upload::Text(body)
            })
        }
        other => Err(ApiError::UnsupportedMediaType(format!(
            "content type {:?} is not a map format; use {ACCEPTED}",
            shorten(other)
        ))),
    }
}

/// The `yaml`, `image` and optional `name` parts of a multipart body. A missing, repeated or
/// unknown part is `invalid_map`; a body that is not multipart at all is `invalid_request`.
async fn read_multipart(request: Request, limit: usize) -> Result<Upload, ApiError> {
    let mut multipart = Multipart::from_request(request, &())
        .await
        .map_err(|e| ApiError::InvalidRequest(shorten(&e.body_text()).into_owned()))?;
    let malformed = |e: MultipartError| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::PayloadTooLarge(limit)
        } else if let Some(BodyTimeout(ms)) = timed_out(&e) {
            ApiError::RequestTimeout { part: "body", ms }
        } else {
            ApiError::InvalidRequest(format!(
                "the multipart body is malformed: {}",
                shorten(&e.body_text())
            ))
        }
    };
    let (mut yaml, mut image, mut name) = (None, None, None);
    while let Some(field) = multipart.next_field().await.map_err(malformed)? {
        let part = field.name().unwrap_or("").to_string();
        let slot = match part.as_str() {
            "yaml" => &mut yaml,
            "image" => &mut image,
            "name" => &mut name,
            other => {
                return Err(MapError::invalid(format!(
                    "unexpected multipart part {:?}: a Nav2 bundle has the parts `yaml` and \
                     `image` (and an optional `name`)",
                    shorten(other)
                ))
                .into())
            }
        };
        if slot.is_some() {
            return Err(
                MapError::invalid(format!("the multipart part `{part}` is given twice")).into(),
            );
        }
        *slot = Some(field.bytes().await.map_err(malformed)?);
    }
    let text = |part: &str, bytes: Bytes| {
        String::from_utf8(bytes.to_vec())
            .map_err(|_| MapError::invalid(format!("the multipart part `{part}` is not UTF-8")))
    };
    let (Some(yaml), Some(image)) = (yaml, image) else {
        return Err(MapError::invalid(
            "a multipart Nav2 bundle needs the parts `yaml` (the map YAML) and `image` (the \
             image file)",
        )
        .into());
    };
    Ok(Upload::Bundle {
        yaml: text("yaml", yaml)?,
        image,
        name: name.map(|n| text("name", n)).transpose()?,
    })
}

/// Which JSON form a body's keys say it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JsonForm {
    /// `rows` or `cells`.
    Grid,
    /// `yaml` and `image_base64`.
    Bundle,
    /// `info` and `data`.
    OccupancyGrid,
}

impl JsonForm {
    /// The keys that mark each form.
    const MARKS: [(JsonForm, &'static [&'static str]); 3] = [
        (JsonForm::Grid, &["rows", "cells"]),
        (JsonForm::Bundle, &["yaml", "image_base64"]),
        (JsonForm::OccupancyGrid, &["info", "data"]),
    ];

    fn describe(self) -> &'static str {
        match self {
            JsonForm::Grid => "a grid (`rows` or `cells`)",
            JsonForm::Bundle => "a Nav2 bundle (`yaml`, `image_base64`)",
            JsonForm::OccupancyGrid => "an OccupancyGrid (`info`, `data`)",
        }
    }
}

/// The form of a JSON map, from its top-level keys alone (the values are skipped, not built).
fn json_form(body: &[u8]) -> Result<JsonForm, ApiError> {
    let keys: HashMap<String, IgnoredAny> = parse_json(body)?;
    let forms: Vec<JsonForm> = JsonForm::MARKS
        .iter()
        .filter(|(_, marks)| marks.iter().any(|k| keys.contains_key(*k)))
        .map(|(form, _)| *form)
        .collect();
    match forms.as_slice() {
        [form] => Ok(*form),
        [] => Err(ApiError::InvalidRequest(
            "the JSON body is not a map: give `rows` or `cells`, a Nav2 bundle's `yaml` and \
             `image_base64`, or an OccupancyGrid's `info` and `data`"
                .into(),
        )),
        [a, b, ..] => Err(ApiError::InvalidRequest(format!(
            "the JSON body mixes the keys of {} and {}; send one map form",
            a.describe(),
            b.describe()
        ))),
    }
}

impl Upload {
    /// Parses the map: O(cells), so call it off the async threads. Returns the map, its name
    /// and its format.
    pub fn into_map(
        self,
        limits: &MapLimits,
    ) -> Result<(MapData, Option<String>, MapFormat), ApiError> {
        match self {
            Upload::Text(body) => {
                let text = std::str::from_utf8(&body)
                    .map_err(|_| ApiError::InvalidRequest("the map text is not UTF-8".into()))?;
                Ok((parse_movingai_map(text, limits)?, None, MapFormat::MovingAi))
            }
            Upload::Bundle { yaml, image, name } => {
                let yaml = parse_map_yaml(&yaml)?;
                Ok((load_nav2(&yaml, &image, limits)?, name, MapFormat::Nav2))
            }
            Upload::JsonAs(form, body) => json_map(form, &body, limits),
            Upload::Json(body) => json_map(json_form(&body)?, &body, limits),
        }
    }
}

/// The JSON map of `form` in `body`, its name and its format.
fn json_map(
    form: JsonForm,
    body: &[u8],
    limits: &MapLimits,
) -> Result<(MapData, Option<String>, MapFormat), ApiError> {
    match form {
        JsonForm::Grid => {
            let (map, name) = parse_json::<MapJson>(body)?.into_map(limits)?;
            Ok((map, name, MapFormat::Json))
        }
        JsonForm::Bundle => {
            let (map, name) = parse_json::<BundleJson>(body)?.into_map(limits)?;
            Ok((map, name, MapFormat::Nav2))
        }
        JsonForm::OccupancyGrid => {
            let (map, name) = parse_json::<OccupancyGridJson>(body)?.into_map(limits)?;
            Ok((map, name, MapFormat::OccupancyGrid))
        }
    }
}
