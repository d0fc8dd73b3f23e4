//! The non-server subcommands: `scen`, `plan`, `paper`, `maps`, `loadtest` and `healthcheck`.

mod healthcheck;
// `gridplan deploy` (issue 14).
mod deploy;
mod deploy_compose;
mod deploy_kubernetes;
mod loadtest;
mod paper;
mod plan;
mod scen;

pub use deploy::{deploy_text, ComposeArgs, DeployArgs, DeployTarget, KubernetesArgs};
pub use healthcheck::run_healthcheck;
pub use loadtest::run_loadtest;
pub use paper::run_paper;
pub use plan::run_plan;
pub use scen::run_scen;

use crate::config::MapsArgs;
use crate::grid::SampleMap;
use std::io::Write;

/// Writes `text` and a newline to standard output. A reader that went away early
/// (`gridplan plan ... | head -c 100`) ends the command quietly with success, as Unix tools do,
/// where `println!` would panic on the broken pipe; any other write error is reported.
pub fn print_line(text: &str) {
    let mut out = std::io::stdout().lock();
    let written = out
        .write_all(text.as_bytes())
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush());
    match written {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => {
            eprintln!("gridplan: writing to standard output: {e}");
            std::process::exit(1);
        }
    }
}

/// `gridplan maps`: writes the generated sample maps to `args.out`.
pub fn write_sample_maps(args: &MapsArgs) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    for map in SampleMap::all() {
        let path = args.out.join(format!("{}.map", map.name));
        std::fs::write(&path, map.grid.to_movingai())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        print_line(&format!("wrote {}", path.display()));
    }
    Ok(())
}
