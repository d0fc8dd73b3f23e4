//! One client connection: hyper's HTTP/1 state machine, polled by a task that also keeps the
//! connection's timers and listens for eviction and for the end of the shutdown grace.
//!
//! The timers, by [`Phase`]:
//! - fresh (accepted, no complete head yet): `--header-timeout-ms` from the accept;
//! - idle (kept alive after an answer): `--idle-timeout-ms` from the end of the answer, until
//!   the first byte of the next request;
//! - head (a kept-alive connection's next head arriving): `--header-timeout-ms` from its first
//!   byte;
//! - busy: none here; the body has its own timeout ([`super::exchange`]), and the plan its
//!   deadlines;
//! - stalled (the client has stopped reading an answer, whose bytes fill the socket's send
//!   buffer): `--idle-timeout-ms` from the refused write, then the connection is closed, so that
//!   a client that never reads cannot hold a connection (nginx's `send_timeout`).
//!
//! A connection that sent nothing is closed silently when its time is up (a client reusing an
//! idle connection could otherwise read our answer as the answer to its next request); one
//! whose head was half-sent first gets a 408 `request_timeout`, written here since hyper
//! closes a timed-out head without a word.

use super::exchange::{ConnService, Phase, Shared, Watched};
use super::registry::Slot;
use crate::config::ServeConfig;
use crate::http::connection_metrics::CloseReason;
use crate::http::error::ApiError;
use crate::http::{AppService, AppState};
use axum::response::IntoResponse;
use hyper_util::rt::TokioIo;
use std::future::{poll_fn, Future};
use std::net::SocketAddr;
use std::pin::{pin, Pin};
use std::sync::Arc;
use std::task::Poll;
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::TcpStream;
use tokio::sync::watch;
use tokio::time::{sleep_until, Instant};

/// The connection timeouts of the configuration.
#[derive(Debug, Clone, Copy)]
pub struct Timeouts {
    /// `--header-timeout-ms`.
    pub header: Duration,
    /// `--body-timeout-ms`.
    pub body: Duration,
    /// `--idle-timeout-ms`.
    pub idle: Duration,
}

impl Timeouts {
    /// The timeouts `config` asks for.
    pub fn of(config: &ServeConfig) -> Self {
        Self {
            header: Duration::from_millis(config.header_timeout_ms),
            body: Duration::from_millis(config.body_timeout_ms),
            idle: Duration::from_millis(config.idle_timeout_ms),
        }
    }
}

/// What every connection task needs.
pub struct Context {
    /// The application.
    pub app: AppService,
    /// Its state: the shutdown flag, the metrics.
    pub state: AppState,
    /// The timeouts.
    pub timeouts: Timeouts,
    /// Turns true when the shutdown grace is over: every connection left closes at once.
    pub grace_over: watch::Receiver<bool>,
}

/// Longest the 408 answer to a half-sent head may take to write, and then to see the client
/// close: the connection still holds a descriptor meanwhile.
const LAST_WORDS: Duration = Duration::from_millis(500);

/// Why the task stopped polling hyper's connection.
enum End {
    /// hyper finished: the client closed, or an answer said `Connection: close`.
    Finished(Result<(), hyper::Error>),
    /// The timer of `phase` ran out.
    TimedOut(Phase),
    /// The registry chose this connection to make room.
    Evicted,
    /// The shutdown grace is over.
    GraceOver,
}

/// Serves `stream` until the client closes it, an answer closes it, a timer runs out, the
/// registry evicts it or the shutdown grace ends. The connection is released when this returns.
pub async fn serve(stream: TcpStream, peer: SocketAddr, slot: Slot, ctx: Arc<Context>) {
    let accepted = Instant::now();
    let shared = Shared::new(slot, ctx.state.clone());
    let service = ConnService {
        app: ctx.app.clone(),
        shared: Arc::clone(&shared),
        peer,
        body_timeout: ctx.timeouts.body,
    };
    let io = TokioIo::new(Watched {
        stream,
        shared: Arc::clone(&shared),
    });
    let mut conn = hyper::server::conn::http1::Builder::new().serve_connection(io, service);
    let end = watch_over(&mut conn, &shared, accepted, &ctx).await;
    let metrics = &ctx.state.metrics.connections;
    match end {
        End::Finished(Ok(())) | End::Evicted => {}
        End::Finished(Err(error)) => tracing::debug!(%error, %peer, "connection ended"),
        End::TimedOut(phase) => {
            let reason = match phase {
                Phase::Idle => CloseReason::IdleTimeout,
                Phase::Stalled => CloseReason::SendTimeout,
                _ => CloseReason::HeaderTimeout,
            };
            metrics.closed(reason);
            if matches!(phase, Phase::Fresh { head_started: true } | Phase::Head) {
                // No longer a candidate for eviction: it is going anyway.
                shared.slot.busy();
                let ms = u64::try_from(ctx.timeouts.header.as_millis()).unwrap_or(u64::MAX);
                let stream = conn.into_parts().io.into_inner().stream;
                answer_head_timeout(stream, ms).await;
            }
        }
        End::GraceOver => metrics.closed(CloseReason::ShutdownGrace),
    }
}

/// Polls `conn` and, after each poll, sets the timer for the connection's phase; completes
/// when one of the [`End`]s happens.
async fn watch_over<C>(conn: &mut C, shared: &Shared, accepted: Instant, ctx: &Context) -> End
where
    C: Future<Output = Result<(), hyper::Error>> + Unpin,
{
    let timeouts = ctx.timeouts;
    let mut grace_over = ctx.grace_over.clone();
    let mut grace_over = pin!(async move {
        // A dropped sender (the server is gone) ends the connection too.
        let _ = grace_over.wait_for(|over| *over).await;
    });
    let mut evicted = pin!(shared.slot.evicted());
    let mut timer = pin!(sleep_until(accepted + timeouts.header));
    let mut phase = shared.phase();
    let mut seen = shared.events();
    poll_fn(|cx| {
        if let Poll::Ready(result) = Pin::new(&mut *conn).poll(cx) {
            return Poll::Ready(End::Finished(result));
        }
        let events = shared.events();
        if events != seen {
            seen = events;
            let now = Instant::now();
            let next = shared.phase();
            // Each event is a step: an answer ended (now idle, or already in the next head), the
            // next head began, or a write was refused, so the phase's clock starts now. The accept's deadline
            // holds for the whole first head.
            match next {
                Phase::Fresh { .. } | Phase::Busy => {}
                Phase::Idle | Phase::Stalled => timer.as_mut().reset(now + timeouts.idle),
                Phase::Head => timer.as_mut().reset(now + timeouts.header),
            }
            phase = next;
        }
        if phase != Phase::Busy && timer.as_mut().poll(cx).is_ready() {
            return Poll::Ready(End::TimedOut(phase));
        }
        if evicted.as_mut().poll(cx).is_ready() || shared.slot.is_evicted() {
            return Poll::Ready(End::Evicted);
        }
        if grace_over.as_mut().poll(cx).is_ready() {
            return Poll::Ready(End::GraceOver);
        }
        Poll::Pending
    })
    .await
}

/// Writes the 408 `request_timeout` JSON answer to a half-sent head, then closes: our side
/// first, then, once the client has closed its own or [`LAST_WORDS`] is up, the socket (closing
/// it with unread bytes would send a reset, which can make the client drop the answer unread).
async fn answer_head_timeout(mut stream: TcpStream, ms: u64) {
    let response = ApiError::RequestTimeout { part: "head", ms }.into_response();
    let (parts, body) = response.into_parts();
    let Ok(body) = axum::body::to_bytes(body, 64 * 1024).await else {
        return;
    };
    let status = parts.status;
    let mut bytes = format!(
        "HTTP/1.1 {} {}\r\n",
        status.as_str(),
        status.canonical_reason().unwrap_or("")
    )
    .into_bytes();
    for (name, value) in &parts.headers {
        bytes.extend_from_slice(name.as_str().as_bytes());
        bytes.extend_from_slice(b": ");
        bytes.extend_from_slice(value.as_bytes());
        bytes.extend_from_slice(b"\r\n");
    }
    bytes.extend_from_slice(
        format!(
            "content-length: {}\r\nconnection: close\r\n\r\n",
            body.len()
        )
        .as_bytes(),
    );
    bytes.extend_from_slice(&body);
    // tokio's `io-util` helpers are not compiled in; the three steps are short enough by hand.
    let last_words = async {
        let mut rest = &bytes[..];
        while !rest.is_empty() {
            let n = poll_fn(|cx| Pin::new(&mut stream).poll_write(cx, rest)).await?;
            if n == 0 {
                return Ok(());
            }
            rest = &rest[n..];
        }
        poll_fn(|cx| Pin::new(&mut stream).poll_shutdown(cx)).await?;
        let mut sink = [0u8; 4096];
        let mut drained = 0;
        while drained < 64 * 1024 {
            let mut buf = ReadBuf::new(&mut sink);
            poll_fn(|cx| Pin::new(&mut stream).poll_read(cx, &mut buf)).await?;
            match buf.filled().len() {
                0 => break,
                n => drained += n,
            }
        }
        Ok::<_, std::io::Error>(())
    };
    let _ = tokio::time::timeout(LAST_WORDS, last_words).await;
}
