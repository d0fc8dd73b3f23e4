//! Unit tests of the data folder: round trips, atomic writes, the skip rules.

use super::*;
use crate::grid::Grid;

/// A fresh folder under the system temp dir, removed when dropped.
struct Folder(PathBuf);

impl Folder {
    fn new(tag: &str) -> Self {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!(
            "gridplan-durable-unit-{tag}-{}-{n}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&path);
        Self(path)
    }

    fn files(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn grid(seed: u32) -> Grid {
    Grid::from_fn(12, 7, move |x, y| (x * 5 + y * 3 + seed) % 4 != 0)
}

fn limits() -> MapLimits {
    MapLimits { max_cells: 1 << 20 }
}

#[test]
fn saved_maps_load_back_with_their_names() {
    let folder = Folder::new("roundtrip");
    let dir = DataDir::new(folder.0.clone());
    let (a, b) = (grid(1), grid(2));
    dir.save(
        &a,
        &a.content_id(),
        Some("warehouse, level 2"),
        MapFormat::MovingAi,
    )
    .unwrap();
    dir.save(&b, &b.content_id(), None, MapFormat::MovingAi)
        .unwrap();
    assert!(dir.contains(&a.content_id()));
    let mut loaded = dir.load_all(&limits()).unwrap();
    loaded.sort_by(|x, y| x.name.cmp(&y.name));
    assert_eq!(loaded.len(), 2);
    assert_eq!(loaded[0].name, None);
    assert_eq!(loaded[0].map.grid(), &b);
    assert_eq!(loaded[0].id, b.content_id());
    assert_eq!(loaded[1].name.as_deref(), Some("warehouse, level 2"));
    assert_eq!(loaded[1].map.grid(), &a);
    // The map file is plain Moving AI text.
    let text = fs::read_to_string(folder.0.join(format!("{}.map", a.content_id()))).unwrap();
    assert_eq!(text, a.to_movingai());
}

#[test]
fn a_removed_map_does_not_come_back() {
    let folder = Folder::new("remove");
    let dir = DataDir::new(folder.0.clone());
    let a = grid(1);
    dir.save(&a, &a.content_id(), Some("gone"), MapFormat::MovingAi)
        .unwrap();
    assert!(dir.remove(&a.content_id()).unwrap());
    assert!(!dir.remove(&a.content_id()).unwrap(), "already gone");
    assert!(dir.load_all(&limits()).unwrap().is_empty());
    assert!(folder.files().is_empty(), "the name file goes too");
    // Ids that are not file names are never looked up on disk.
    assert!(!dir.remove("../etc").unwrap());
    assert!(dir
        .save(&a, "../escape", None, MapFormat::MovingAi)
        .is_err());
}

#[test]
fn a_failed_write_never_replaces_the_good_file() {
    let folder = Folder::new("atomic");
    let dir = DataDir::new(folder.0.clone());
    let a = grid(1);
    let id = a.content_id();
    dir.save(&a, &id, None, MapFormat::MovingAi).unwrap();
    let path = folder.0.join(format!("{id}.map"));
    let good = fs::read(&path).unwrap();
    // A write that dies halfway, as a full disk or a crash would leave it.
    let failed = dir.write_atomic(&path, |f| {
        f.write_all(b"type octile\nheight 7\n")?;
        Err(io::Error::other("disk full"))
    });
    assert!(failed.is_err());
    assert_eq!(fs::read(&path).unwrap(), good, "the good file is untouched");
    assert_eq!(
        folder.files(),
        vec![format!("{id}.map")],
        "no temp file is left"
    );
    // A rename that fails (the target is a folder) leaves no temp file either.
    let blocked = folder.0.join("0000000000000000.map");
    fs::create_dir_all(blocked.join("inside")).unwrap();
    assert!(dir
        .save(&a, "0000000000000000", None, MapFormat::MovingAi)
        .is_err());
    assert_eq!(folder.files().len(), 2, "{:?}", folder.files());
}

#[test]
fn untrusted_files_are_skipped_and_stale_temp_files_removed() {
    let folder = Folder::new("skip");
    let dir = DataDir::new(folder.0.clone());
    let good = grid(1);
    dir.save(&good, &good.content_id(), None, MapFormat::MovingAi)
        .unwrap();
    let other = grid(2);
    let write = |name: &str, text: &str| fs::write(folder.0.join(name), text).unwrap();
    write("0123456789abcdef.map", "not a map at all");
    write("fedcba9876543210.map", &other.to_movingai()); // another map's content
    write(".0123456789abcdef.map.1-0.tmp", "half a wri");
    write("notes.txt", "hello");
    write("ab.cd.map", &other.to_movingai()); // not an id
    let loaded = dir.load_all(&limits()).unwrap();
    assert_eq!(loaded.len(), 1);
    assert_eq!(loaded[0].id, good.content_id());
    let files = folder.files();
    assert!(!files.iter().any(|f| f.ends_with(".tmp")), "{files:?}");
    assert!(
        files.contains(&"notes.txt".to_string()),
        "foreign files are left alone"
    );
}

#[test]
fn a_missing_folder_is_created_and_empty() {
    let folder = Folder::new("missing");
    let dir = DataDir::new(folder.0.join("deeper"));
    assert!(dir.load_all(&limits()).unwrap().is_empty());
    assert!(folder.0.join("deeper").is_dir());
}

#[test]
fn a_failed_save_takes_a_new_upload_back_out_of_the_cache() {
    let folder = Folder::new("persist");
    // The data "folder" is a file, so every save fails.
    fs::write(&folder.0, "in the way").unwrap();
    let store = MapStore::new(1 << 20);
    store.attach_data_dir(DataDir::new(folder.0.clone()));
    let (map, inserted) = store.insert(grid(1), None, None, false).unwrap();
    assert!(persist_upload(&store, &map, inserted).is_err());
    assert!(
        store.get(&map.id).is_none(),
        "no map is served that a restart would lose"
    );
    fs::remove_file(&folder.0).unwrap();
    let (map, inserted) = store.insert(grid(1), None, None, false).unwrap();
    persist_upload(&store, &map, inserted).unwrap();
    let reloaded = MapStore::new(1 << 20);
    assert_eq!(
        reload(&reloaded, &DataDir::new(folder.0.clone()), &limits()).unwrap(),
        1
    );
    let back = reloaded.get(&map.id).expect("reloaded");
    assert!(!back.pinned, "reloaded maps are ordinary uploads");
}

fn robot_map() -> MapData {
    let frame = crate::grid::Frame::new(
        0.05,
        crate::grid::Origin {
            x: -10.0,
            y: 0.1 + 0.2,
            yaw: 1.0,
        },
    )
    .unwrap();
    MapData::from_occupancy(4, 3, &[0, 100, -1, 42, 1, 99, 0, 100, -1, -1, 0, 0])
        .with_frame(Some(frame))
}

#[test]
fn robot_maps_are_kept_as_raw_nav2_bundles_with_every_value() {
    let folder = Folder::new("robot");
    let dir = DataDir::new(folder.0.clone());
    let map = robot_map();
    let id = map.content_id();
    dir.save(map.parts(), &id, Some("lab"), MapFormat::OccupancyGrid)
        .unwrap();
    assert_eq!(
        folder.files(),
        [".format", ".name", ".pgm", ".yaml"].map(|ext| format!("{id}{ext}"))
    );
    let yaml = fs::read_to_string(folder.0.join(format!("{id}.yaml"))).unwrap();
    assert!(yaml.contains("mode: raw") && yaml.contains(&format!("image: {id}.pgm")));
    let loaded = dir.load_all(&limits()).unwrap();
    assert_eq!(loaded.len(), 1);
    assert_eq!(
        loaded[0].map, map,
        "cells, unknown cells, graded values and frame"
    );
    assert_eq!(loaded[0].id, id);
    assert_eq!(loaded[0].name.as_deref(), Some("lab"));
    assert_eq!(loaded[0].format, MapFormat::OccupancyGrid);
    // A plain map uploaded as JSON keeps its format in a sidecar; as Nav2, a bundle needs none.
    let plain = grid(3);
    dir.save(&plain, &plain.content_id(), None, MapFormat::Json)
        .unwrap();
    let nav2 = MapData::from_occupancy(2, 1, &[0, -1]).with_frame(map.frame().copied());
    dir.save(nav2.parts(), &nav2.content_id(), None, MapFormat::Nav2)
        .unwrap();
    assert!(!folder
        .0
        .join(format!("{}.format", nav2.content_id()))
        .exists());
    let formats: Vec<_> = dir
        .load_all(&limits())
        .unwrap()
        .into_iter()
        .map(|l| (l.id, l.format))
        .collect();
    assert!(formats.contains(&(plain.content_id(), MapFormat::Json)));
    assert!(formats.contains(&(nav2.content_id(), MapFormat::Nav2)));
    // Removing takes every file; an image left without its YAML (a crash between the two
    // writes) is skipped.
    assert!(dir.remove(&id).unwrap());
    assert!(!folder.files().iter().any(|f| f.starts_with(&id)));
    fs::write(folder.0.join(format!("{id}.pgm")), b"P5\n1 1\n255\n\0").unwrap();
    assert_eq!(dir.load_all(&limits()).unwrap().len(), 2);
}
