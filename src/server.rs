//! Running the service: logging, preloading maps, serving with graceful shutdown.

use crate::config::{LogFormat, ServeConfig};
use crate::exec::run_blocking;
use crate::http::{router, AppState};
use crate::maps::{load_dir, reload, DataDir, PreloadError};
use std::future::Future;
use tokio::net::TcpListener;

/// Installs the global tracing subscriber: human-readable lines or JSON, filtered by `RUST_LOG`
/// (default `info`).
///
/// Text lines are coloured only on a terminal: in a file or a log collector the escape codes
/// are noise, and formatting them is a third of the cost of each request's span.
pub fn init_tracing(format: LogFormat) {
    use std::io::IsTerminal;
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stdout().is_terminal());
    let _ = match format {
        LogFormat::Text => builder.try_init(),
        LogFormat::Json => builder.json().flatten_event(true).try_init(),
    };
}

/// Serves `state` on `listener` until `shutdown` completes.
///
/// The maps of `--maps-dir` are loaded in the background after the socket is open, then (with
/// `--data-dir`) the durable uploads of earlier runs; `/readyz` answers 503 until both are in. A
/// bad map file in `--maps-dir`, or a data folder that cannot be created or listed, stops the
/// server with an error; a bad file in the data folder is only skipped and logged. When `shutdown`
/// completes, new requests get 503 `shutting_down`, and the call returns once the requests in
/// flight (and their plans) have finished.
pub async fn run(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    // Attached before the first request, so that no upload is answered 201 without being saved.
    if let Some(dir) = &state.config.data_dir {
        state.store.attach_data_dir(DataDir::new(dir.clone()));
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
        tracing::info!("shutting down: refusing new requests, finishing those in flight");
        gate.begin_shutdown();
    };
    // With the peer address, so that rate limits without keys can be per client IP.
    let app = axum::ServiceExt::<axum::extract::Request>::into_make_service_with_connect_info::<
        std::net::SocketAddr,
    >(router(state));
    axum::serve(listener, app)
        .with_graceful_shutdown(stop)
        .await?;
    let failure = failed_rx.borrow_and_update().clone();
    match failure {
        Some(message) => Err(std::io::Error::other(message)),
        None => Ok(()),
    }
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

/// Binds `config.addr` and serves until SIGINT/SIGTERM.
pub async fn serve(config: ServeConfig) -> std::io::Result<()> {
    // A bad keys file stops the server before it listens.
    let state = AppState::try_new(config).map_err(std::io::Error::other)?;
    let listener = TcpListener::bind(state.config.addr).await?;
    tracing::info!(addr = %listener.local_addr()?, workers = state.config.workers(), "gridplan listening");
    run(listener, state, shutdown_signal()).await
}
