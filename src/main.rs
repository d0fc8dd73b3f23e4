//! The `gridplan` binary: parses the command line and calls into the library.

use clap::Parser;
use gridplan::config::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => serve(cli.serve),
        Some(Command::Serve(config)) => serve(config),
        Some(Command::Scen(args)) => match gridplan::cli::run_scen(&args) {
            Ok(0) => ExitCode::SUCCESS,
            Ok(_) => ExitCode::from(1),
            Err(e) => fail(&e),
        },
        Some(Command::Plan(args)) => match gridplan::cli::run_plan(&args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => fail(&e),
        },
        Some(Command::Paper(args)) => {
            match gridplan::cli::run_paper(args.out.as_deref(), args.repetitions) {
                Ok(report) => {
                    gridplan::cli::print_line(report.trim_end_matches('\n'));
                    ExitCode::SUCCESS
                }
                Err(e) => fail(&e),
            }
        }
        Some(Command::Maps(args)) => match gridplan::cli::write_sample_maps(&args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => fail(&e),
        },
        Some(Command::Loadtest(args)) => match gridplan::cli::run_loadtest(&args) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::from(1),
            Err(e) => fail(&e),
        },
        Some(Command::Healthcheck(args)) => match gridplan::cli::run_healthcheck(&args) {
            Ok(_) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("gridplan healthcheck: {e}");
                ExitCode::from(1)
            }
        },
        Some(Command::Deploy(args)) => match gridplan::cli::deploy_text(&args) {
            Ok(text) => {
                gridplan::cli::print_line(text.trim_end_matches('\n'));
                ExitCode::SUCCESS
            }
            Err(e) => fail(&e),
        },
        Some(Command::Openapi) => {
            gridplan::cli::print_line(
                gridplan::http::openapi::document_json().trim_end_matches('\n'),
            );
            ExitCode::SUCCESS
        }
    }
}

fn serve(config: gridplan::config::ServeConfig) -> ExitCode {
    // Held to the end of `serve`: dropping it writes out the queued log lines.
    let _log = gridplan::server::init_tracing(config.log_format);
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(rt) => rt,
        Err(e) => return fail(&format!("cannot start the async runtime: {e}")),
    };
    let served = runtime.block_on(gridplan::server::serve(config));
    // Past the shutdown grace nothing is waited for: not a parse still running on a blocking
    // thread either.
    runtime.shutdown_timeout(std::time::Duration::from_millis(500));
    match served {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e.to_string()),
    }
}

fn fail(message: &str) -> ExitCode {
    eprintln!("gridplan: {message}");
    ExitCode::from(2)
}
