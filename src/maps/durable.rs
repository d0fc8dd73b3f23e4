//! Durable maps: the `--data-dir` folder that keeps uploads across restarts.
//!
//! The folder holds one record per upload, in a format any tool can read and that re-reads
//! exactly (the id is checked against the content at start-up):
//!
//! - `<id>.map`, Moving AI text, for a map of free and occupied cells without a frame (every
//!   upload before robot maps, whose files still load);
//! - `<id>.yaml` + `<id>.pgm`, a Nav2 bundle in `raw` mode (each pixel the occupancy value,
//!   unknown 255), for a map with a frame, unknown cells or graded values: Nav2's own
//!   map_server loads it, and every value survives. The image is written first and the YAML,
//!   the record, last; an image without its YAML is a crash's leftover and is skipped.
//!
//! Beside the record, optional sidecars: `<id>.name` holds the name given at upload (UTF-8),
//! `<id>.format` the upload's format when it is not the record's own (`movingai` for `.map`,
//! `nav2` for `.yaml`). A lost sidecar loses a label, never a map, which is why the records stay
//! plain files rather than gaining headers their readers would not accept.
//!
//! Every write goes to a temporary file in the same folder, is flushed (`sync_all`), renamed
//! into place and followed by an fsync of the folder, so a SIGKILL or a crash at any point leaves
//! either the old file or the new one, never half of one. A delete removes the files and fsyncs
//! the folder too. At start-up [`DataDir::load_all`] reads every map back, re-verifying each
//! id against its content; anything it cannot trust is skipped with a logged error.
//!
//! The disk is the record and the cache the cache: a durable map evicted from the cache stays on
//! disk, and a request for it reads it back ([`read_through`]), so an upload answered 201 stays
//! plannable whatever the cache evicts. Only a delete removes it from the folder.

use super::{load_nav2_file, Inserted, MapFormat, MapStore, StoreError, StoredMap};
use crate::grid::{export_image, export_yaml, parse_movingai, ExportMode, ImageKind};
use crate::grid::{load_nav2, parse_map_yaml};
use crate::grid::{MapData, MapLimits, MapParts};
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// The extension of a durable Moving AI map file.
const MAP_EXT: &str = "map";
/// The extension of a durable Nav2 bundle's YAML, the record of a robot map.
const YAML_EXT: &str = "yaml";
/// The extension of a durable Nav2 bundle's image.
const IMAGE_EXT: &str = "pgm";
/// The extension of a map's name sidecar.
const NAME_EXT: &str = "name";
/// The extension of a map's format sidecar.
const FORMAT_EXT: &str = "format";
/// The extension of a write in progress.
const TEMP_EXT: &str = "tmp";
/// Longest id accepted as a file stem; content ids are 16 hex digits.
const MAX_ID_LEN: usize = 64;

/// Tells this process's temporary files apart.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A write to or a delete from the data folder failed. The detail is logged where it happened;
/// the message sent to the client stays generic, as for every 5xx.
#[derive(Debug, thiserror::Error)]
#[error("the map could not be written to or removed from the data directory")]
pub struct StorageError(#[source] pub io::Error);

/// A map read back from the folder.
#[derive(Debug)]
pub struct Loaded {
    /// The map.
    pub map: MapData,
    /// Its content id, checked against the file name.
    pub id: String,
    /// The name given at upload, if any.
    pub name: Option<String>,
    /// The format it was uploaded in.
    pub format: MapFormat,
}

/// The `--data-dir` folder.
#[derive(Debug, Clone)]
pub struct DataDir {
    dir: PathBuf,
}

impl DataDir {
    /// The folder at `dir`; nothing is touched until the first save or load.
    pub fn new(dir: PathBuf) -> Self {
        Self { dir }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    fn file(&self, id: &str, ext: &str) -> PathBuf {
        self.dir.join(format!("{id}.{ext}"))
    }

    /// Whether map `id` is on disk.
    pub fn contains(&self, id: &str) -> bool {
        is_valid_id(id) && (self.file(id, MAP_EXT).is_file() || self.file(id, YAML_EXT).is_file())
    }

    /// Reads map `id` back, checking its id against its content: `None` when it is not on
    /// disk, `Some(Err(reason))` when its file cannot be trusted. Blocking.
    pub fn load(&self, id: &str, limits: &MapLimits) -> Option<Result<Loaded, String>> {
        if !is_valid_id(id) {
            return None;
        }
        let (path, ext) = [
            (self.file(id, YAML_EXT), YAML_EXT),
            (self.file(id, MAP_EXT), MAP_EXT),
        ]
        .into_iter()
        .find(|(path, _)| path.is_file())?;
        Some(self.load_one(&path, id, ext, limits))
    }

    /// Writes map `id` (and its name and format) atomically and durably. Blocking: call it off
    /// the async threads.
    pub fn save<'a>(
        &self,
        map: impl Into<MapParts<'a>>,
        id: &str,
        name: Option<&str>,
        format: MapFormat,
    ) -> io::Result<()> {
        let map = map.into();
        if !is_valid_id(id) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{id:?} is not a map id that can name a file"),
            ));
        }
        fs::create_dir_all(&self.dir)?;
        // The record first (an image before its YAML): a crash before a sidecar loses a label,
        // never the map. An absent sidecar is removed, so a stale one cannot outlive its upload.
        let files = record_files(map, id, name, format)?;
        for (ext, bytes) in &files {
            self.write_atomic(&self.file(id, ext), |f| f.write_all(bytes))?;
        }
        for ext in [NAME_EXT, FORMAT_EXT] {
            if !files.iter().any(|(e, _)| *e == ext) {
                remove_if_present(&self.file(id, ext))?;
            }
        }
        sync_dir(&self.dir)
    }

    /// Removes map `id` from disk; `Ok(false)` if it was not there. Blocking.
    pub fn remove(&self, id: &str) -> io::Result<bool> {
        if !is_valid_id(id) {
            return Ok(false);
        }
        // The records first, so that a crash midway leaves no record without its parts.
        let mut removed = remove_if_present(&self.file(id, MAP_EXT))?;
        removed |= remove_if_present(&self.file(id, YAML_EXT))?;
        for ext in [IMAGE_EXT, NAME_EXT, FORMAT_EXT] {
            remove_if_present(&self.file(id, ext))?;
        }
        if removed {
            sync_dir(&self.dir)?;
        }
        Ok(removed)
    }

    /// Lets `fill` write a temporary file beside `path`, flushes it and renames it over `path`.
    /// On failure the temporary file is removed and `path` is left as it was.
    fn write_atomic(
        &self,
        path: &Path,
        fill: impl FnOnce(&mut File) -> io::Result<()>,
    ) -> io::Result<()> {
        let file_name = path.file_name().unwrap_or_default().to_string_lossy();
        let temp = self.dir.join(format!(
            ".{file_name}.{}-{}.{TEMP_EXT}",
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let written = (|| {
            let mut file = File::options().write(true).create_new(true).open(&temp)?;
            fill(&mut file)?;
            file.sync_all()?;
            fs::rename(&temp, path)
        })();
        if written.is_err() {
            let _ = fs::remove_file(&temp);
        }
        written
    }

    /// Reads every map of the folder (creating it if missing). Files that cannot be trusted —
    /// unreadable, not a valid map, named after another id than their content's, of another
    /// extension — are skipped with a logged error; leftover temporary files of earlier runs are
    /// removed. `Err` only when the folder itself cannot be created or listed. Blocking.
    pub fn load_all(&self, limits: &MapLimits) -> io::Result<Vec<Loaded>> {
        fs::create_dir_all(&self.dir)?;
        let mut paths: Vec<PathBuf> = fs::read_dir(&self.dir)?
            .filter_map(|entry| entry.ok().map(|e| e.path()))
            .collect();
        paths.sort();
        let own_temp = format!(".{}-", std::process::id());
        let mut loaded = Vec::new();
        for path in paths {
            let shown = path.display();
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            if ext == TEMP_EXT {
                // Uploads may already be saving while the folder loads: keep this run's files.
                if !stem.contains(&own_temp) {
                    match fs::remove_file(&path) {
                        Ok(()) => {
                            tracing::warn!(file = %shown, "removed a leftover temporary file")
                        }
                        Err(e) => {
                            tracing::error!(file = %shown, error = %e, "cannot remove a leftover temporary file")
                        }
                    }
                }
                continue;
            }
            if ext == NAME_EXT || ext == FORMAT_EXT || ext == IMAGE_EXT {
                if !self.contains(stem) {
                    tracing::warn!(file = %shown, "skipped a file without its map");
                }
                continue;
            }
            if !(ext == MAP_EXT || ext == YAML_EXT) || !path.is_file() {
                tracing::error!(file = %shown, "skipped a file that is not a durable map");
                continue;
            }
            match self.load_one(&path, stem, ext, limits) {
                Ok(map) => loaded.push(map),
                Err(reason) => tracing::error!(file = %shown, %reason, "skipped a durable map"),
            }
        }
        Ok(loaded)
    }

    fn load_one(
        &self,
        path: &Path,
        stem: &str,
        ext: &str,
        limits: &MapLimits,
    ) -> Result<Loaded, String> {
        if !is_valid_id(stem) {
            return Err("the file name is not a map id".into());
        }
        let (map, own_format) = if ext == YAML_EXT {
            let map = load_nav2_file(path, limits).map_err(|e| e.to_string())?;
            (map, MapFormat::Nav2)
        } else {
            let text = fs::read_to_string(path).map_err(|e| e.to_string())?;
            let grid = parse_movingai(&text, limits).map_err(|e| e.to_string())?;
            (MapData::from_grid(grid), MapFormat::MovingAi)
        };
        let id = map.content_id();
        if id != stem {
            return Err(format!("the content's id is {id}, not the file's name"));
        }
        let format = match self.read_sidecar(&id, FORMAT_EXT) {
            None => own_format,
            Some(name) => MapFormat::from_name(&name).unwrap_or_else(|| {
                tracing::error!(map_id = %id, format = %crate::grid::shorten(&name), "unknown format in the map's format file");
                own_format
            }),
        };
        let name = self.read_sidecar(&id, NAME_EXT);
        Ok(Loaded {
            map,
            id,
            name,
            format,
        })
    }

    /// The text of sidecar `<id>.<ext>`, or `None` (logged unless simply absent).
    fn read_sidecar(&self, id: &str, ext: &str) -> Option<String> {
        match fs::read(self.file(id, ext)) {
            Ok(bytes) => match String::from_utf8(bytes) {
                Ok(text) => Some(text),
                Err(_) => {
                    tracing::error!(map_id = %id, ext, "the map's sidecar file is not UTF-8; ignored");
                    None
                }
            },
            Err(e) if e.kind() == io::ErrorKind::NotFound => None,
            Err(e) => {
                tracing::error!(map_id = %id, ext, error = %e, "cannot read the map's sidecar file; ignored");
                None
            }
        }
    }
}

/// The files of map `id`'s record as the folder holds them, in the order they are written:
/// `(extension, bytes)`, the record (`map`, or `pgm` then `yaml`) first, then the sidecars that
/// apply (`name`, `format`). The one encoding of a stored upload: the shared store
/// (`--store`, `src/store/`) keeps the same files, so both read back through
/// [`decode_record`]'s checks. CPU-bound, O(cells).
pub fn record_files(
    map: MapParts<'_>,
    id: &str,
    name: Option<&str>,
    format: MapFormat,
) -> io::Result<Vec<(&'static str, Vec<u8>)>> {
    let mut files = Vec::with_capacity(4);
    let own_format = if map.is_plain() {
        files.push((MAP_EXT, map.grid.to_movingai().into_bytes()));
        MapFormat::MovingAi
    } else {
        // Every map with layers came with a frame (Nav2 bundles and OccupancyGrids have
        // one; the text formats have no unknown cells); a bundle cannot be written without.
        let Some(frame) = map.frame else {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "a map with unknown or graded cells but no frame cannot be stored",
            ));
        };
        files.push((
            IMAGE_EXT,
            export_image(&map, ExportMode::Raw, ImageKind::Pgm),
        ));
        let image_name = format!("{id}.{IMAGE_EXT}");
        let yaml = export_yaml(frame, &image_name, ExportMode::Raw);
        files.push((YAML_EXT, yaml.into_bytes()));
        MapFormat::Nav2
    };
    if let Some(name) = name {
        files.push((NAME_EXT, name.as_bytes().to_vec()));
    }
    if format != own_format {
        files.push((FORMAT_EXT, format.name().as_bytes().to_vec()));
    }
    Ok(files)
}

/// Reads back a record that [`record_files`] wrote, its files given by extension through
/// `file`: the map re-parsed from its text or Nav2 bundle (the bundle's image is the `pgm` file,
/// whatever its YAML names), its id checked against its content, its sidecars applied (an
/// unknown format or a name that is not UTF-8 is logged and dropped, as on disk). CPU-bound.
pub fn decode_record(
    id: &str,
    mut file: impl FnMut(&str) -> Option<Vec<u8>>,
    limits: &MapLimits,
) -> Result<Loaded, String> {
    let utf8 = |bytes: Vec<u8>| String::from_utf8(bytes).map_err(|_| "not UTF-8".to_string());
    let (map, own_format) = if let Some(yaml) = file(YAML_EXT) {
        let yaml = parse_map_yaml(&utf8(yaml)?).map_err(|e| e.to_string())?;
        let image = file(IMAGE_EXT).ok_or("the record has a YAML but no image")?;
        let map = load_nav2(&yaml, &image, limits).map_err(|e| e.to_string())?;
        (map, MapFormat::Nav2)
    } else if let Some(text) = file(MAP_EXT) {
        let grid = parse_movingai(&utf8(text)?, limits).map_err(|e| e.to_string())?;
        (MapData::from_grid(grid), MapFormat::MovingAi)
    } else {
        return Err("the record holds no map".into());
    };
    let content_id = map.content_id();
    if content_id != id {
        return Err(format!("the content's id is {content_id}, not {id}"));
    }
    let format = match file(FORMAT_EXT).map(utf8) {
        None => own_format,
        Some(Ok(name)) => MapFormat::from_name(&name).unwrap_or_else(|| {
            tracing::error!(map_id = %id, format = %crate::grid::shorten(&name), "unknown format in the map's record");
            own_format
        }),
        Some(Err(_)) => own_format,
    };
    let name = match file(NAME_EXT).map(utf8) {
        Some(Ok(name)) => Some(name),
        Some(Err(_)) => {
            tracing::error!(map_id = %id, "the map's name in its record is not UTF-8; ignored");
            None
        }
        None => None,
    };
    Ok(Loaded {
        map,
        id: content_id,
        name,
        format,
    })
}

/// Whether `id` can safely name a file in the folder (no separators, no dots).
fn is_valid_id(id: &str) -> bool {
    !id.is_empty() && id.len() <= MAX_ID_LEN && id.bytes().all(|b| b.is_ascii_alphanumeric())
}

fn remove_if_present(path: &Path) -> io::Result<bool> {
    match fs::remove_file(path) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e),
    }
}

/// Makes a rename or a removal in `dir` durable.
fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// Makes an upload durable when the store has a data folder: saves it unless it is already on
/// disk. When the save fails, a map this upload created is taken out of the cache again, so the
/// client gets an error and never a 201 for a map a restart would lose. Blocking.
pub fn persist_upload(
    store: &MapStore,
    map: &StoredMap,
    inserted: Inserted,
) -> Result<(), StorageError> {
    let Some(dir) = store.data_dir() else {
        return Ok(());
    };
    if dir.contains(&map.id) {
        return Ok(());
    }
    dir.save(map.prepared.parts(), &map.id, map.name.as_deref(), map.format)
        .map_err(|e| {
            tracing::error!(map_id = %map.id, dir = %dir.path().display(), error = %e, "cannot save the map durably");
            if inserted == Inserted::Created {
                store.remove(&map.id);
            }
            StorageError(e)
        })
}

/// Removes map `id` from the data folder, off the async threads; `Ok(false)` when the store has
/// no folder or the map was not on disk.
pub async fn remove_durably(store: &MapStore, id: &str) -> Result<bool, StorageError> {
    let Some(dir) = store.data_dir() else {
        return Ok(false);
    };
    let owned = id.to_string();
    let removed = crate::exec::run_blocking(move || dir.remove(&owned))
        .await
        .map_err(|e| StorageError(io::Error::other(e.to_string())))
        .and_then(|r| r.map_err(StorageError));
    if let Err(StorageError(e)) = &removed {
        tracing::error!(map_id = %id, error = %e, "cannot remove the map from the data directory");
    }
    removed
}

/// Map `id` from the cache or, on a miss, from the data folder (cached again as an ordinary
/// upload): a durable map the cache evicted is served again, with [`Inserted::Created`] when
/// this call put it back. `Ok(None)` when neither has it, or the file cannot be trusted
/// (logged); [`StoreError::CacheFull`] when it is on disk but the cache cannot hold it now. A
/// large map comes back without its jump table, as an upload does (the caller that put it back
/// runs [`MapStore::complete_jump_table`]). Blocking: it may read a file.
pub fn read_through(
    store: &MapStore,
    id: &str,
    limits: &MapLimits,
) -> Result<Option<(Arc<StoredMap>, Inserted)>, StoreError> {
    // Another request may have read it back meanwhile.
    if let Some(map) = store.get(id) {
        return Ok(Some((map, Inserted::Existing)));
    }
    let Some(dir) = store.data_dir() else {
        return Ok(None);
    };
    let loaded = match dir.load(id, limits) {
        None => return Ok(None),
        Some(Ok(loaded)) => loaded,
        Some(Err(reason)) => {
            tracing::error!(map_id = %crate::grid::shorten(id), %reason, "cannot read back a durable map");
            return Ok(None);
        }
    };
    let Loaded {
        map,
        id,
        name,
        format,
    } = loaded;
    let (map, inserted) = store
        .insert_map(map, Some(id.clone()), name, false, format)
        .inspect_err(
            |e| tracing::error!(map_id = %id, error = %e, "durable map does not fit the cache"),
        )?;
    // A delete that removed the file while it was being read must win.
    if !dir.contains(&id) {
        store.remove(&id);
        return Ok(None);
    }
    tracing::info!(map_id = %id, "read a durable map back into the cache");
    Ok(Some((map, inserted)))
}

/// Loads the folder's maps into `store` as ordinary uploads (evictable, unpinned). A map that
/// does not fit the cache budget is logged and stays on disk. Returns how many were stored.
/// Blocking: it builds each map's jump table.
pub fn reload(store: &MapStore, dir: &DataDir, limits: &MapLimits) -> io::Result<usize> {
    let mut count = 0;
    for Loaded {
        map,
        id,
        name,
        format,
    } in dir.load_all(limits)?
    {
        match store.insert_map(map, Some(id.clone()), name, false, format) {
            Ok((map, _)) => {
                // Before the server is ready: a large map gets its table now, not later.
                store.complete_jump_table(&map);
                tracing::info!(map_id = %id, "reloaded durable map");
                count += 1;
            }
            Err(e @ StoreError::CacheFull { .. }) => {
                tracing::error!(map_id = %id, error = %e, "durable map does not fit the cache; left on disk");
            }
        }
    }
    Ok(count)
}

#[cfg(test)]
#[path = "durable_tests.rs"]
mod tests;
