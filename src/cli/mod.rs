//! The non-server subcommands: `scen`, `plan`, `paper`, `maps` and `loadtest`.

mod loadtest;
mod paper;
mod plan;
mod scen;

pub use loadtest::run_loadtest;
pub use paper::run_paper;
pub use plan::run_plan;
pub use scen::run_scen;

use crate::config::MapsArgs;
use crate::grid::SampleMap;

/// `gridplan maps`: writes the generated sample maps to `args.out`.
pub fn write_sample_maps(args: &MapsArgs) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    for map in SampleMap::all() {
        let path = args.out.join(format!("{}.map", map.name));
        std::fs::write(&path, map.grid.to_movingai())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
