//! `maps/` holds maps the project generates itself: they must be exactly what the generator
//! writes (regenerate with `cargo run --release -- maps --out maps`), and they must suit the
//! paper's experiments.

mod common;

use common::plan_on;
use gridplan::grid::{parse_movingai, Cell, MapLimits, SampleMap};
use gridplan::search::Query;

#[test]
fn committed_maps_match_the_generator() {
    for map in SampleMap::all() {
        let path = format!("{}/maps/{}.map", env!("CARGO_MANIFEST_DIR"), map.name);
        let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(
            committed == map.grid.to_movingai(),
            "{path} differs from the generator; regenerate with: cargo run --release -- maps --out maps"
        );
    }
}

#[test]
fn random_maps_have_the_papers_density_and_a_corner_to_corner_path() {
    for map in SampleMap::all()
        .into_iter()
        .filter(|m| m.name.starts_with("random"))
    {
        let grid = parse_movingai(&map.grid.to_movingai(), &MapLimits::default()).unwrap();
        let density = grid.blocked_cells() as f64 / (grid.width() * grid.height()) as f64;
        assert!(
            (0.30..0.40).contains(&density),
            "{}: density {density}",
            map.name
        );
        let goal = Cell::new(grid.width() - 1, grid.height() - 1);
        let query = Query::new(Cell::new(0, 0), goal);
        assert!(plan_on(&grid, &query).is_ok());
    }
}
