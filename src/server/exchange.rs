//! What one connection's requests pass through on their way to the router, and what the
//! connection's task learns from them: when a head has started to arrive, when a request is in
//! flight, when it is answered.
//!
//! - [`Watched`]: the socket, noting the first bytes of each request head, and when the client
//!   stops taking an answer (writes blocked);
//! - [`ConnService`]: hyper's service, one per connection: marks the request in flight, hands
//!   the router a body bounded by `--body-timeout-ms` ([`TimedBody`]) and the peer address,
//!   and closes the connection after answers given during shutdown or after a timed-out body;
//! - [`AnswerBody`]: the answer's body, which marks the request done when hyper has written it.

use super::registry::Slot;
use crate::http::{AppService, AppState, BodyTimeout};
use axum::extract::ConnectInfo;
use axum::http::{header, HeaderValue, Request, Response};
use hyper::body::{Body, Bytes, Frame, Incoming, SizeHint};
use std::convert::Infallible;
use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::TcpStream;
use tower::util::Oneshot;
use tower::ServiceExt;

type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Where a connection is between two requests, as its timers see it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Accepted, no head complete yet; `head_started` once a byte has come.
    Fresh {
        /// Whether part of a head has arrived.
        head_started: bool,
    },
    /// Kept alive after an answer, nothing of the next request yet.
    Idle,
    /// Kept alive, and part of the next head has arrived.
    Head,
    /// A head is in and its answer not yet written.
    Busy,
    /// An answer is being written and the client is not reading it: the socket's send buffer
    /// is full.
    Stalled,
}

/// The state a connection's task shares with its socket and its service. Every change is
/// made while hyper's connection is polled, inside the task, so the task reads it after each
/// poll; `events` tells it that something changed.
pub struct Shared {
    /// The connection's place among the open ones.
    pub slot: Slot,
    state: AppState,
    heads: AtomicU64,
    in_flight: AtomicUsize,
    head_started: AtomicBool,
    write_blocked: AtomicBool,
    body_timed_out: AtomicBool,
    events: AtomicU64,
}

impl Shared {
    /// The state of a just-accepted connection.
    pub fn new(slot: Slot, state: AppState) -> Arc<Self> {
        Arc::new(Self {
            slot,
            state,
            heads: AtomicU64::new(0),
            in_flight: AtomicUsize::new(0),
            head_started: AtomicBool::new(false),
            write_blocked: AtomicBool::new(false),
            body_timed_out: AtomicBool::new(false),
            events: AtomicU64::new(0),
        })
    }

    /// How many changes there have been; a new number means [`Self::phase`] may differ.
    pub fn events(&self) -> u64 {
        self.events.load(Ordering::Relaxed)
    }

    /// Where the connection is now.
    pub fn phase(&self) -> Phase {
        let head_started = self.head_started.load(Ordering::Relaxed);
        if self.write_blocked.load(Ordering::Relaxed) {
            Phase::Stalled
        } else if self.in_flight.load(Ordering::Relaxed) > 0 {
            Phase::Busy
        } else if self.heads.load(Ordering::Relaxed) == 0 {
            Phase::Fresh { head_started }
        } else if head_started {
            Phase::Head
        } else {
            Phase::Idle
        }
    }

    fn changed(&self) {
        self.events.fetch_add(1, Ordering::Relaxed);
    }

    /// Keeps the registry's view in step: a connection may be evicted only while no request is
    /// in flight and no answer's tail is stuck in hyper's buffer.
    fn refresh_slot(&self) {
        if self.in_flight.load(Ordering::Relaxed) == 0
            && !self.write_blocked.load(Ordering::Relaxed)
        {
            self.slot.waiting();
        } else {
            self.slot.busy();
        }
    }

    /// A write to the socket was refused for now (`blocked`) or went through.
    fn wrote(&self, blocked: bool) {
        if self.write_blocked.load(Ordering::Relaxed) != blocked {
            self.write_blocked.store(blocked, Ordering::Relaxed);
            self.refresh_slot();
            self.changed();
        }
    }

    /// Bytes came in: between requests, they are the start of the next head.
    fn bytes_arrived(&self) {
        if self.in_flight.load(Ordering::Relaxed) == 0 && !self.head_started.load(Ordering::Relaxed)
        {
            self.head_started.store(true, Ordering::Relaxed);
            self.changed();
        }
    }
}

/// The client socket, telling [`Shared`] when bytes arrive.
pub struct Watched {
    /// The socket.
    pub stream: TcpStream,
    /// The connection's state.
    pub shared: Arc<Shared>,
}

impl AsyncRead for Watched {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        let before = buf.filled().len();
        let poll = Pin::new(&mut this.stream).poll_read(cx, buf);
        if buf.filled().len() > before {
            this.shared.bytes_arrived();
        }
        poll
    }
}

impl AsyncWrite for Watched {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        let poll = Pin::new(&mut this.stream).poll_write(cx, buf);
        this.shared.wrote(poll.is_pending());
        poll
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        let poll = Pin::new(&mut this.stream).poll_write_vectored(cx, bufs);
        this.shared.wrote(poll.is_pending());
        poll
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().stream).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().stream).poll_shutdown(cx)
    }
}

/// hyper's service for one connection: the router, with the connection's bookkeeping around
/// each request.
pub struct ConnService {
    /// The application.
    pub app: AppService,
    /// The connection's state.
    pub shared: Arc<Shared>,
    /// The client's address, given to the router as axum's `ConnectInfo`.
    pub peer: SocketAddr,
    /// `--body-timeout-ms`.
    pub body_timeout: Duration,
}

impl hyper::service::Service<Request<Incoming>> for ConnService {
    type Response = Response<AnswerBody>;
    type Error = Infallible;
    type Future = Answer;

    fn call(&self, request: Request<Incoming>) -> Answer {
        let guard = InFlight::begin(Arc::clone(&self.shared));
        let (shared, timeout) = (Arc::clone(&self.shared), self.body_timeout);
        let mut request =
            request.map(|body| axum::body::Body::new(TimedBody::new(body, timeout, shared)));
        request.extensions_mut().insert(ConnectInfo(self.peer));
        Answer {
            answer: self.app.clone().oneshot(request),
            guard: Some(guard),
        }
    }
}

/// The router's answer to one request, on its way to hyper.
pub struct Answer {
    answer: Oneshot<AppService, Request<axum::body::Body>>,
    /// Moves into the answer's body when the answer is ready.
    guard: Option<InFlight>,
}

impl Future for Answer {
    type Output = Result<Response<AnswerBody>, Infallible>;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let this = self.get_mut();
        let mut response = match std::task::ready!(Pin::new(&mut this.answer).poll(cx)) {
            Ok(response) => response,
            Err(never) => match never {},
        };
        let Some(guard) = this.guard.take() else {
            // Polled again after it completed: hyper never does.
            return Poll::Pending;
        };
        // An answer during shutdown is the connection's last, and so is one to a body that
        // did not arrive (its rest would be read as the next request).
        let shared = &guard.shared;
        if shared.state.shutting_down.load(Ordering::Relaxed)
            || shared.body_timed_out.load(Ordering::Relaxed)
        {
            response
                .headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
        }
        Poll::Ready(Ok(response.map(|body| AnswerBody {
            body,
            _guard: guard,
        })))
    }
}

/// A request in flight on its connection: from the service call until hyper drops the answer's
/// body (written, or abandoned with the connection).
struct InFlight {
    shared: Arc<Shared>,
}

impl InFlight {
    fn begin(shared: Arc<Shared>) -> Self {
        shared.heads.fetch_add(1, Ordering::Relaxed);
        shared.in_flight.fetch_add(1, Ordering::Relaxed);
        shared.head_started.store(false, Ordering::Relaxed);
        shared.body_timed_out.store(false, Ordering::Relaxed);
        shared.refresh_slot();
        shared.changed();
        Self { shared }
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        self.shared.in_flight.fetch_sub(1, Ordering::Relaxed);
        self.shared.refresh_slot();
        self.shared.changed();
    }
}

/// The answer's body, holding its request in flight until hyper is done with it.
pub struct AnswerBody {
    body: axum::body::Body,
    _guard: InFlight,
}

impl Body for AnswerBody {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        Pin::new(&mut self.get_mut().body).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.body.is_end_stream()
    }

    fn size_hint(&self) -> SizeHint {
        self.body.size_hint()
    }
}

/// A request body that fails with [`BodyTimeout`] once `--body-timeout-ms` has passed since
/// its head arrived.
struct TimedBody {
    body: Incoming,
    /// `None` for a body that is already complete (most GETs), which needs no timer.
    deadline: Option<Pin<Box<tokio::time::Sleep>>>,
    timeout: Duration,
    shared: Arc<Shared>,
}

impl TimedBody {
    fn new(body: Incoming, timeout: Duration, shared: Arc<Shared>) -> Self {
        let deadline = (!body.is_end_stream()).then(|| Box::pin(tokio::time::sleep(timeout)));
        Self {
            body,
            deadline,
            timeout,
            shared,
        }
    }
}

impl Body for TimedBody {
    type Data = Bytes;
    type Error = BoxError;

    fn poll_frame(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, BoxError>>> {
        let this = self.get_mut();
        if this.shared.body_timed_out.load(Ordering::Relaxed) {
            return Poll::Ready(Some(Err(this.timeout_error())));
        }
        if let Poll::Ready(frame) = Pin::new(&mut this.body).poll_frame(cx) {
            if frame.is_none() {
                this.deadline = None;
            }
            return Poll::Ready(frame.map(|frame| frame.map_err(BoxError::from)));
        }
        let expired = match &mut this.deadline {
            Some(deadline) => deadline.as_mut().poll(cx).is_ready(),
            None => false,
        };
        if expired {
            this.shared.body_timed_out.store(true, Ordering::Relaxed);
            return Poll::Ready(Some(Err(this.timeout_error())));
        }
        Poll::Pending
    }

    fn is_end_stream(&self) -> bool {
        self.body.is_end_stream()
    }

    fn size_hint(&self) -> SizeHint {
        self.body.size_hint()
    }
}

impl TimedBody {
    fn timeout_error(&self) -> BoxError {
        let ms = u64::try_from(self.timeout.as_millis()).unwrap_or(u64::MAX);
        Box::new(BodyTimeout(ms))
    }
}
