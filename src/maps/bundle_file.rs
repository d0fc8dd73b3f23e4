//! Reading a Nav2 map bundle from disk: the YAML file and the image it names, found as Nav2
//! finds it (relative to the YAML's folder unless absolute).

use crate::grid::{load_nav2, parse_map_yaml, MapData, MapError, MapLimits};
use std::path::{Path, PathBuf};

/// Why a bundle on disk could not be read.
#[derive(Debug, thiserror::Error)]
pub enum BundleFileError {
    /// The YAML or the image file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The YAML or the image is not a valid map.
    #[error("{path}: {source}")]
    Map {
        /// The file at fault.
        path: PathBuf,
        /// What is wrong.
        source: MapError,
    },
}

/// Reads the bundle whose YAML is at `yaml_path`. Its `image` key is required here: it is how
/// the image is found.
pub fn load_nav2_file(yaml_path: &Path, limits: &MapLimits) -> Result<MapData, BundleFileError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| BundleFileError::Io { path, source }
    };
    let map_error = |path: &Path| {
        let path = path.to_path_buf();
        move |source| BundleFileError::Map { path, source }
    };
    let text = std::fs::read_to_string(yaml_path).map_err(io(yaml_path))?;
    let yaml = parse_map_yaml(&text).map_err(map_error(yaml_path))?;
    let Some(image) = yaml.image.as_deref() else {
        return Err(BundleFileError::Map {
            path: yaml_path.to_path_buf(),
            source: MapError::invalid("the map YAML lacks `image`"),
        });
    };
    let image_path = yaml_path.parent().unwrap_or(Path::new("")).join(image);
    let bytes = std::fs::read(&image_path).map_err(io(&image_path))?;
    load_nav2(&yaml, &bytes, limits).map_err(map_error(&image_path))
}
