//! Loading the `*.map` files of a folder at start-up.

use super::MapStore;
use crate::grid::{parse_movingai, MapLimits};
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
}

/// Loads every `*.map` file of `dir` into `store`, pinned, under its file stem. Returns the ids.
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
        .filter(|p| p.extension().is_some_and(|e| e == "map"))
        .collect();
    files.sort();
    let mut ids = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        let grid = parse_movingai(&text, limits).map_err(|source| PreloadError::Map {
            path: path.clone(),
            source,
        })?;
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        // Pinned maps bypass the budget, so inserting one cannot fail.
        let (map, _) = store
            .insert(grid, Some(stem.clone()), None, true)
            .expect("pinned inserts always fit");
        let grid = map.prepared.grid();
        tracing::info!(map_id = %map.id, width = grid.width(), height = grid.height(), "preloaded map");
        ids.push(stem);
    }
    Ok(ids)
}
