//! The HTTP test client on a real socket, for what `oneshot` cannot cover (a listener, a
//! client hanging up). The crate has no HTTP client, so this writes minimal HTTP/1.1 by hand
//! and answers with the same [`Reply`] as the in-process client.

use super::api::Reply;
use axum::body::Bytes;
use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode};
use serde_json::Value;
use std::io;
use std::net::SocketAddr;
use std::time::Duration;
use tokio::net::TcpStream;

/// How long any wait on a socket may last before it counts as a hang.
pub const PATIENCE: Duration = Duration::from_secs(20);

/// A server's address; each request goes on a fresh connection.
#[derive(Debug, Clone, Copy)]
pub struct Socket(pub SocketAddr);

impl Socket {
    /// Sends one request with `Connection: close` and reads the whole answer.
    pub async fn send(&self, method: &str, path: &str, body: Option<(&str, &[u8])>) -> Reply {
        let exchange = async {
            let stream = TcpStream::connect(self.0).await?;
            write_all(&stream, &request_bytes(method, path, body, true)).await?;
            read_to_end(&stream).await
        };
        let raw = tokio::time::timeout(PATIENCE, exchange)
            .await
            .unwrap_or_else(|_| panic!("{method} {path} did not answer within {PATIENCE:?}"))
            .unwrap_or_else(|e| panic!("{method} {path}: {e}"));
        parse_response(&raw)
    }

    /// Writes `raw` (a whole request, as the client wants it on the wire) and reads the answer
    /// until the server closes: for requests the typed helpers cannot spell, such as oversized
    /// heads that hyper refuses before the application sees them.
    pub async fn send_raw(&self, raw: &[u8]) -> Reply {
        let exchange = async {
            let stream = TcpStream::connect(self.0).await?;
            write_all(&stream, raw).await?;
            read_to_end(&stream).await
        };
        let raw = tokio::time::timeout(PATIENCE, exchange)
            .await
            .unwrap_or_else(|_| panic!("a raw request did not answer within {PATIENCE:?}"))
            .unwrap_or_else(|e| panic!("a raw request: {e}"));
        parse_response(&raw)
    }

    pub async fn get(&self, path: &str) -> Reply {
        self.send("GET", path, None).await
    }

    pub async fn post_json(&self, path: &str, body: &Value) -> Reply {
        let bytes = body.to_string().into_bytes();
        self.send("POST", path, Some(("application/json", &bytes)))
            .await
    }

    pub async fn plan(&self, body: &Value) -> Reply {
        self.post_json("/plan", body).await
    }

    pub async fn post_text(&self, path: &str, text: &str) -> Reply {
        self.send("POST", path, Some(("text/plain", text.as_bytes())))
            .await
    }

    /// Writes a request on a new kept-alive connection and leaves the answer unread: dropping
    /// the stream is a client hanging up.
    pub async fn open(&self, method: &str, path: &str, body: Option<(&str, &[u8])>) -> TcpStream {
        let stream = TcpStream::connect(self.0).await.expect("connect");
        write_all(&stream, &request_bytes(method, path, body, false))
            .await
            .expect("writing the request");
        stream
    }
}

/// The bytes of a request; `Connection: close` makes the server end the stream after answering.
fn request_bytes(method: &str, path: &str, body: Option<(&str, &[u8])>, close: bool) -> Vec<u8> {
    let mut head = format!("{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n");
    if close {
        head.push_str("Connection: close\r\n");
    }
    if let Some((content_type, bytes)) = body {
        head.push_str(&format!(
            "Content-Type: {content_type}\r\nContent-Length: {}\r\n",
            bytes.len()
        ));
    }
    head.push_str("\r\n");
    let mut out = head.into_bytes();
    if let Some((_, bytes)) = body {
        out.extend_from_slice(bytes);
    }
    out
}

async fn write_all(stream: &TcpStream, mut bytes: &[u8]) -> io::Result<()> {
    while !bytes.is_empty() {
        stream.writable().await?;
        match stream.try_write(bytes) {
            Ok(n) => bytes = &bytes[n..],
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

async fn read_to_end(stream: &TcpStream) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut buf = vec![0u8; 64 * 1024];
    loop {
        stream.readable().await?;
        match stream.try_read(&mut buf) {
            Ok(0) => return Ok(out),
            Ok(n) => out.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(e),
        }
    }
}

/// Parses a complete HTTP/1.1 response (status line, headers, a sized or chunked body).
pub fn parse_response(raw: &[u8]) -> Reply {
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no end of headers in {:?}", String::from_utf8_lossy(raw)));
    let head = std::str::from_utf8(&raw[..split]).expect("ASCII head");
    let rest = &raw[split + 4..];
    let mut lines = head.split("\r\n");
    let status_line = lines.next().expect("status line");
    let mut parts = status_line.splitn(3, ' ');
    assert_eq!(parts.next(), Some("HTTP/1.1"), "{status_line}");
    let status = parts
        .next()
        .and_then(|s| s.parse::<u16>().ok())
        .and_then(|s| StatusCode::from_u16(s).ok())
        .unwrap_or_else(|| panic!("bad status line {status_line:?}"));
    let mut headers = HeaderMap::new();
    for line in lines {
        let (name, value) = line.split_once(':').expect("header line");
        headers.append(
            HeaderName::from_bytes(name.trim().as_bytes()).expect("header name"),
            HeaderValue::from_str(value.trim()).expect("header value"),
        );
    }
    let chunked = headers
        .get("transfer-encoding")
        .is_some_and(|t| t.as_bytes().eq_ignore_ascii_case(b"chunked"));
    let body = if chunked {
        decode_chunked(rest)
    } else if let Some(length) = headers.get("content-length") {
        let length: usize = length
            .to_str()
            .ok()
            .and_then(|l| l.parse().ok())
            .expect("content-length");
        assert!(rest.len() >= length, "truncated body");
        rest[..length].to_vec()
    } else {
        rest.to_vec()
    };
    Reply {
        status,
        headers,
        body: Bytes::from(body),
    }
}

fn decode_chunked(mut rest: &[u8]) -> Vec<u8> {
    let mut body = Vec::new();
    loop {
        let end = rest
            .windows(2)
            .position(|w| w == b"\r\n")
            .expect("chunk size line");
        let size_line = std::str::from_utf8(&rest[..end]).expect("chunk size");
        let size = usize::from_str_radix(size_line.split(';').next().unwrap().trim(), 16)
            .expect("hex chunk size");
        rest = &rest[end + 2..];
        if size == 0 {
            return body;
        }
        body.extend_from_slice(&rest[..size]);
        rest = &rest[size + 2..];
    }
}
