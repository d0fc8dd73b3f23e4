//! Running the service: logging, preloading maps, accepting and serving connections, shutting
//! down gracefully.
//!
//! # Layout
//! - `accept`: the accept loop, which never dies: at `--max-connections` it evicts, on
//!   EMFILE it evicts and backs off;
//! - `registry`: the open connections, and which of them wait for a request head (the ones
//!   that may be evicted), longest first;
//! - `connection`: one connection's task: hyper's HTTP/1 connection under our header, idle
//!   and shutdown timers;
//! - `exchange`: what each request passes on its connection: the socket that notes a head's
//!   first bytes, the body with its timeout, the answer that marks the request done;
//! - [`fd_limit`]: the open-file limit, raised at start-up, and the default connection cap.

mod accept;
mod connection;
mod exchange;
pub mod fd_limit;
mod registry;

use crate::config::{LogFormat, ServeConfig};
use crate::exec::run_blocking;
use crate::http::{router, AppState};
use crate::maps::{load_dir, reload, DataDir, PreloadError};
use connection::{Context, Timeouts};
use registry::Registry;
use std::future::Future;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::TcpListener;

/// Installs the global tracing subscriber: human-readable lines or JSON, filtered by `RUST_LOG`
/// (default `info`), on standard output. Keep the guard it returns until the process ends: its
/// drop writes out the lines still queued.
///
/// Text lines are coloured only on a terminal: in a file or a log collector the escape codes
/// are noise, and formatting them is a third of the cost of each request's span.
///
/// The lines go to standard output from a writer thread of their own (`tracing-appender`),
/// through a buffer that it flushes whenever its queue is empty: under load many lines share
/// one `write`, and a request never waits on one (each request logs its access line). The
/// queue is not lossy: when it is full (128 000 lines behind) a request waits rather than a
/// line being dropped.
pub fn init_tracing(format: LogFormat) -> tracing_appender::non_blocking::WorkerGuard {
    use std::io::IsTerminal;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let ansi = std::io::stdout().is_terminal();
    let (writer, guard) = tracing_appender::non_blocking::NonBlockingBuilder::default()
        .lossy(false)
        .thread_name("log-writer")
        .finish(std::io::BufWriter::new(std::io::stdout()));
    // `try_init` also forwards the `log` crate's records, as `fmt().try_init()` did.
    use tracing_subscriber::util::SubscriberInitExt;
    let _ = log_subscriber(format, filter, writer, ansi).try_init();
    guard
}

/// The subscriber [`init_tracing`] installs, writing to `writer`: tests read the very lines the
/// server writes. In JSON each event's fields are top-level keys (`flatten_event`), beside
/// `timestamp`, `level`, `target` and the spans, except on the access lines
/// ([`crate::http::access_log`]): they carry the request's id, method and route themselves, so
/// the request span is not repeated on them (in text it is left out because the access line is a
/// root event).
pub fn log_subscriber<W>(
    format: LogFormat,
    filter: tracing_subscriber::EnvFilter,
    writer: W,
    ansi: bool,
) -> Box<dyn tracing::Subscriber + Send + Sync>
where
    W: for<'w> tracing_subscriber::fmt::MakeWriter<'w> + Clone + Send + Sync + 'static,
{
    use tracing_subscriber::filter::filter_fn;
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::{fmt, Layer, Registry};
    match format {
        LogFormat::Text => Box::new(
            fmt()
                .with_env_filter(filter)
                .with_writer(writer)
                .with_ansi(ansi)
                .finish(),
        ),
        LogFormat::Json => {
            let access = |m: &tracing::Metadata<'_>| m.target() == crate::http::access_log::TARGET;
            let access_lines = fmt::layer()
                .json()
                .flatten_event(true)
                .with_current_span(false)
                .with_span_list(false)
                .with_writer(writer.clone())
                .with_filter(filter_fn(access));
            let other_lines = fmt::layer()
                .json()
                .flatten_event(true)
                .with_writer(writer)
                .with_filter(filter_fn(move |m| !access(m)));
            Box::new(
                Registry::default()
                    .with(filter)
                    .with(access_lines)
                    .with(other_lines),
            )
        }
    }
}

/// Serves `state` on `listener` until `shutdown` completes.
///
/// The maps of `--maps-dir` are loaded in the background after the socket is open, then (with
/// `--data-dir`) the durable uploads of earlier runs; `/readyz` answers 503 until both are in. A
/// bad map file in `--maps-dir`, or a data folder that cannot be created or listed, stops the
/// server with an error; a bad file in the data folder is only skipped and logged.
///
/// When `shutdown` completes the listener is closed; requests that arrive on connections still
/// open get 503 `shutting_down` with `Connection: close`, every answer from then on closes its
/// connection, and the call returns once every connection is closed — the requests in flight
/// (and their plans) finished — or, at the latest, when `--shutdown-grace-ms` is over, after
/// closing the connections left.
pub async fn run(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    // Attached before the first request, so that no upload is answered 201 without being saved.
    if let Some(dir) = &state.config.data_dir {
        state.store.attach_data_dir(DataDir::new(dir.clone()));
    }
    // The shared store's connection and delete subscriber (`--store`), before the first request.
    if let Some(shared) = &state.shared {
        shared
            .start(state.store.clone())
            .map_err(std::io::Error::other)?;
    }
    let (preload_failed_tx, preload_failed) = tokio::sync::oneshot::channel::<String>();
    let preload_state = state.clone();
    tokio::spawn(async move {
        let dir = preload_state.config.maps_dir.clone();
        let store = preload_state.store.clone();
        let limits = preload_state.limits();
        let folder = dir.clone();
        let loaded = run_blocking(move || {
            let ids = load_dir(&store, &folder, &limits)?;
            let durable = match store.data_dir() {
                Some(data) => {
                    Some(
                        reload(&store, &data, &limits).map_err(|source| PreloadError::Io {
                            path: data.path().to_path_buf(),
                            source,
                        })?,
                    )
                }
                None => None,
            };
            Ok::<_, PreloadError>((ids, durable))
        })
        .await;
        match loaded {
            Ok(Ok((ids, durable))) => {
                tracing::info!(count = ids.len(), dir = %dir.display(), "preloaded maps");
                if let Some(count) = durable {
                    tracing::info!(count, "reloaded durable maps from the data directory");
                }
                tracing::info!("ready");
                preload_state.set_ready();
            }
            Ok(Err(e)) => {
                let _ = preload_failed_tx.send(e.to_string());
            }
            Err(e) => {
                let _ = preload_failed_tx.send(format!("preloading {}: {e}", dir.display()));
            }
        }
    });

    let gate = state.clone();
    let (failed_tx, mut failed_rx) = tokio::sync::watch::channel(None::<String>);
    let stop = async move {
        tokio::select! {
            () = shutdown => {}
            Ok(message) = preload_failed => {
                tracing::error!(%message, "preloading maps failed; stopping");
                let _ = failed_tx.send(Some(message));
            }
        }
        tracing::info!(
            "shutting down: no new connections; refusing new requests, finishing those in flight"
        );
        gate.begin_shutdown();
    };
    serve_connections(listener, state, stop).await?;
    let failure = failed_rx.borrow_and_update().clone();
    match failure {
        Some(message) => Err(std::io::Error::other(message)),
        None => Ok(()),
    }
}

/// Accepts and serves connections on `listener` until `stop` completes, then waits for the
/// open ones to close, at most `--shutdown-grace-ms`, and closes those left.
async fn serve_connections(
    listener: TcpListener,
    state: AppState,
    stop: impl Future<Output = ()>,
) -> std::io::Result<()> {
    let config = &state.config;
    let max_connections = config
        .max_connections
        .unwrap_or_else(|| fd_limit::default_max_connections(fd_limit::current()));
    let timeouts = Timeouts::of(config);
    let grace = Duration::from_millis(config.shutdown_grace_ms);
    tracing::info!(
        addr = %listener.local_addr()?,
        workers = config.workers(),
        max_connections,
        header_timeout_ms = config.header_timeout_ms,
        body_timeout_ms = config.body_timeout_ms,
        idle_timeout_ms = config.idle_timeout_ms,
        "gridplan listening"
    );
    let registry = Registry::new(state.clone());
    let (end_grace, grace_over) = tokio::sync::watch::channel(false);
    let ctx = Arc::new(Context {
        app: router(state.clone()),
        state: state.clone(),
        timeouts,
        grace_over,
    });
    let max = usize::try_from(max_connections).unwrap_or(usize::MAX);
    tokio::select! {
        () = accept::accept_loop(listener, Arc::clone(&registry), max, ctx) => {}
        () = stop => {}
    }
    // The accept loop, and with it the listener, is dropped: no new connections.
    let open = registry.open();
    if open > 0 {
        tracing::info!(
            open,
            grace_ms = config.shutdown_grace_ms,
            "waiting for open connections"
        );
    }
    if tokio::time::timeout(grace, registry.wait_empty())
        .await
        .is_err()
    {
        tracing::warn!(
            open = registry.open(),
            "shutdown grace over; closing the connections left"
        );
        let _ = end_grace.send(true);
        // Each task drops its connection as soon as it is told; the 408 to a half-sent head
        // is bounded too.
        let _ = tokio::time::timeout(Duration::from_secs(2), registry.wait_empty()).await;
    }
    Ok(())
}

/// Completes on SIGINT (Ctrl-C) or SIGTERM.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {}
        () = terminate => {}
    }
}

/// Binds `config.addr` and serves until SIGINT/SIGTERM, with the open-file limit raised to
/// its hard limit first (each connection is a file).
pub async fn serve(config: ServeConfig) -> std::io::Result<()> {
    let fd_limit = fd_limit::raise();
    tracing::info!(fd_limit, "open-file limit");
    // A bad keys file stops the server before it listens.
    let state = AppState::try_new(config).map_err(std::io::Error::other)?;
    let listener = TcpListener::bind(state.config.addr).await?;
    run(listener, state, shutdown_signal()).await
}
