//! A map's record in Redis: one hash per map, `gridplan:map:<id>`, whose fields are the files
//! `--data-dir` writes for it (`map`, or `yaml` and `pgm`; `name`, `format`), produced and read
//! back by the same code ([`record_files`], [`decode_record`]) so that there is one encoding of
//! a stored upload, not two.
//!
//! The map's own bytes (`map` text or `pgm` image) are LZ4-compressed with their length in
//! front: grids are long runs of the same byte, which LZ4 shrinks many times over at several
//! hundred MB/s, so a write-through or a read-through costs a few milliseconds more than the
//! text itself, not a search's worth. Before decompressing, the stated length is checked against
//! what `--max-map-cells` allows, so a corrupt or hostile record cannot make a replica allocate
//! gigabytes.

use crate::grid::MapLimits;
use crate::maps::{decode_record, record_files, Loaded, MapFormat};
use crate::search::PreparedMap;
use std::collections::HashMap;

/// The fields that hold a map's cells, compressed.
const COMPRESSED: [&str; 2] = ["map", "pgm"];

/// Bytes of a record's headers beyond one byte a cell (and a newline a row): the Moving AI
/// header or the PGM header, generously.
const HEADER_ALLOWANCE: u64 = 64 * 1024;

/// The Redis key of map `id`.
pub fn key(id: &str) -> String {
    format!("gridplan:map:{id}")
}

/// The hash fields of map `id`: `(field, value)`, the cells compressed. CPU-bound, O(cells).
pub fn encode(
    map: &PreparedMap,
    id: &str,
    name: Option<&str>,
    format: MapFormat,
) -> std::io::Result<Vec<(&'static str, Vec<u8>)>> {
    let mut files = record_files(map.parts(), id, name, format)?;
    for (field, bytes) in &mut files {
        if COMPRESSED.contains(field) {
            *bytes = lz4_flex::compress_prepend_size(bytes);
        }
    }
    Ok(files)
}

/// The map in the hash `fields` read for `id`, checked as a durable file is (its id against
/// its content). CPU-bound.
pub fn decode(
    id: &str,
    mut fields: HashMap<String, Vec<u8>>,
    limits: &MapLimits,
) -> Result<Loaded, String> {
    // A row's newline or the image's header on top of a byte a cell.
    let max_len = limits
        .max_cells
        .saturating_mul(2)
        .saturating_add(HEADER_ALLOWANCE);
    let mut failure = None;
    let loaded = decode_record(
        id,
        |ext| {
            let bytes = fields.remove(ext)?;
            if !COMPRESSED.contains(&ext) {
                return Some(bytes);
            }
            match decompress(&bytes, max_len) {
                Ok(plain) => Some(plain),
                Err(reason) => {
                    failure = Some(format!("field {ext}: {reason}"));
                    None
                }
            }
        },
        limits,
    );
    match (failure, loaded) {
        (Some(reason), _) => Err(reason),
        (None, loaded) => loaded,
    }
}

fn decompress(bytes: &[u8], max_len: u64) -> Result<Vec<u8>, String> {
    let Some(stated) = bytes.get(..4) else {
        return Err("shorter than its length".into());
    };
    let stated = u32::from_le_bytes([stated[0], stated[1], stated[2], stated[3]]);
    if u64::from(stated) > max_len {
        return Err(format!(
            "states {stated} bytes, more than --max-map-cells allows"
        ));
    }
    lz4_flex::decompress_size_prepended(bytes).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{parse_movingai, MapData};

    fn limits() -> MapLimits {
        MapLimits { max_cells: 1 << 20 }
    }

    #[test]
    fn a_record_reads_back_as_the_same_map_with_its_labels() {
        let text = "type octile\nheight 2\nwidth 3\nmap\n..@\n...\n";
        let data = MapData::from_grid(parse_movingai(text, &limits()).unwrap());
        let id = data.content_id();
        let prepared = PreparedMap::from_data(data);
        let fields = encode(&prepared, &id, Some("demo"), MapFormat::Json).unwrap();
        let map_field = &fields.iter().find(|(f, _)| *f == "map").unwrap().1;
        assert_ne!(
            map_field.as_slice(),
            prepared.grid().to_movingai().as_bytes()
        );
        let hash = fields
            .into_iter()
            .map(|(f, v)| (f.to_string(), v))
            .collect();
        let loaded = decode(&id, hash, &limits()).unwrap();
        assert_eq!(loaded.id, id);
        assert_eq!(loaded.name.as_deref(), Some("demo"));
        assert_eq!(loaded.format, MapFormat::Json);
        assert_eq!(
            loaded.map.grid().to_movingai(),
            prepared.grid().to_movingai()
        );
    }

    #[test]
    fn a_record_under_another_id_or_stating_a_huge_length_is_refused() {
        let text = "type octile\nheight 1\nwidth 2\nmap\n..\n";
        let grid = parse_movingai(text, &limits()).unwrap();
        let data = MapData::from_grid(grid);
        let id = data.content_id();
        let fields: HashMap<String, Vec<u8>> = encode(
            &PreparedMap::from_data(data),
            &id,
            None,
            MapFormat::MovingAi,
        )
        .unwrap()
        .into_iter()
        .map(|(f, v)| (f.to_string(), v))
        .collect();
        assert!(decode("0000000000000000", fields.clone(), &limits()).is_err());
        let mut huge = fields;
        huge.insert("map".into(), vec![0xff, 0xff, 0xff, 0x7f, 0]);
        let refused = decode(&id, huge, &limits()).unwrap_err();
        assert!(refused.contains("more than"), "{refused}");
    }

    #[test]
    fn a_robot_map_keeps_its_unknown_cells_graded_values_and_frame() {
        use crate::grid::{Frame, Origin};
        let values = [0, -1, 100, 37, 0, 0];
        let origin = Origin {
            x: 2.0,
            y: -1.5,
            yaw: 0.25,
        };
        let data = MapData::from_occupancy(3, 2, &values)
            .with_frame(Some(Frame::new(0.05, origin).unwrap()));
        let id = data.content_id();
        let prepared = PreparedMap::from_data(data);
        let fields = encode(&prepared, &id, None, MapFormat::OccupancyGrid).unwrap();
        let names: Vec<&str> = fields.iter().map(|(f, _)| *f).collect();
        assert_eq!(names, ["pgm", "yaml", "format"]);
        let hash = fields
            .into_iter()
            .map(|(f, v)| (f.to_string(), v))
            .collect();
        let loaded = decode(&id, hash, &limits()).unwrap();
        assert_eq!(loaded.id, id, "the same content, hence the same id");
        assert_eq!(loaded.format, MapFormat::OccupancyGrid);
    }
}
