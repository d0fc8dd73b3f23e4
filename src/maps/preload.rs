//! Loading the `*.map` files and `*.yaml` Nav2 bundles of a folder at start-up.

use super::{load_nav2_file, BundleFileError, MapFormat, MapStore};
use crate::grid::{parse_movingai_map, MapLimits};
use std::path::{Path, PathBuf};

/// Why the preload failed; the server refuses to start rather than serve a partial set.
#[derive(Debug, thiserror::Error)]
pub enum PreloadError {
    /// The folder or a file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A file is not a valid map.
    #[error("{path}: {source}")]
    Map {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: crate::grid::MapError,
    },
    /// A Nav2 bundle (its YAML or its image) cannot be read or is not a valid map.
    #[error(transparent)]
    Bundle(#[from] BundleFileError),
    /// Two files would serve the same id (`depot.map` and `depot.yaml`).
    #[error("{first} and {second} would both be served as map {id:?}")]
    DuplicateId {
        /// The id.
        id: String,
        /// The file loaded first.
        first: PathBuf,
        /// The other file.
        second: PathBuf,
    },
}

/// Loads every `*.map` file and every `*.yaml` Nav2 bundle of `dir` into `store`, pinned,
/// under its file stem (a bundle's image is found relative to its YAML, as Nav2 finds it).
/// Returns the ids. Any file that is not a valid map fails the whole load, so that the server
/// refuses to start rather than serve a partial set.
///
/// A missing folder loads nothing (the service can run on uploads alone).
pub fn load_dir(
    store: &MapStore,
    dir: &Path,
    limits: &MapLimits,
) -> Result<Vec<String>, PreloadError> {
    if !dir.exists() {
        tracing::warn!(dir = %dir.display(), "maps folder does not exist; no maps preloaded");
        return Ok(Vec::new());
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PreloadError::Io { path, source }
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io(dir))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "map" || e == "yaml"))
        .collect();
    files.sort();
    let mut seen: std::collections::HashMap<String, PathBuf> = Default::default();
    let mut ids = Vec::new();
    for path in files {
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        if let Some(first) = seen.get(&stem) {
            return Err(PreloadError::DuplicateId {
                id: stem,
                first: first.clone(),
                second: path,
            });
        }
        seen.insert(stem.clone(), path.clone());
        let (data, format) = if path.extension().is_some_and(|e| e == "yaml") {
            (load_nav2_file(&path, limits)?, MapFormat::Nav2)
        } else {
            let text = std::fs::read_to_string(&path).map_err(io(&path))?;
            let data = parse_movingai_map(&text, limits).map_err(|source| PreloadError::Map {
                path: path.clone(),
                source,
            })?;
            (data, MapFormat::MovingAi)
        };
        // Pinned maps bypass the budget, so inserting one cannot fail.
        let (map, _) = store
            .insert_map(data, Some(stem.clone()), None, true, format)
            .expect("pinned inserts always fit");
        let grid = map.prepared.grid();
        tracing::info!(map_id = %map.id, width = grid.width(), height = grid.height(), format = format.name(), "preloaded map");
        ids.push(stem);
    }
    Ok(ids)
}
