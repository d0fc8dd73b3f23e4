//! The load generator's HTTP/1.1 client: one keep-alive connection, one request at a time.
//!
//! Written by hand rather than taken from a crate because the generator shares the machine with
//! the server it measures: every microsecond the client spends is one the server does not get.
//! So it writes pre-serialised request bytes, reads the status line and `Content-Length`, and
//! leaves the body as bytes; it understands exactly what our server sends (sized bodies) and
//! refuses anything else as an error rather than guessing.

use std::io;
use std::net::SocketAddr;
use tokio::net::TcpStream;

/// Largest response head we accept; ours are a few hundred bytes.
const MAX_HEAD: usize = 16 * 1024;

/// One answer: the status and the body bytes (valid until the next request).
pub struct Reply<'a> {
    /// HTTP status code.
    pub status: u16,
    /// The body.
    pub body: &'a [u8],
}

/// A keep-alive connection to the server.
pub struct Connection {
    stream: TcpStream,
    /// Read buffer; `buf[..filled]` holds bytes received, the previous reply at the front.
    buf: Vec<u8>,
    filled: usize,
    /// Length of the previous reply (head and body) at the front of `buf`.
    consumed: usize,
}

impl Connection {
    /// Connects with Nagle's algorithm off, as any latency-minded HTTP client does.
    pub async fn open(addr: SocketAddr) -> io::Result<Self> {
        let stream = TcpStream::connect(addr).await?;
        stream.set_nodelay(true)?;
        Ok(Self {
            stream,
            buf: vec![0; 16 * 1024],
            filled: 0,
            consumed: 0,
        })
    }

    /// Sends `request` (a complete HTTP/1.1 request) and reads its reply.
    pub async fn exchange(&mut self, request: &[u8]) -> io::Result<Reply<'_>> {
        self.buf.copy_within(self.consumed..self.filled, 0);
        self.filled -= self.consumed;
        self.consumed = 0;
        self.write_all(request).await?;
        let (status, head_len, body_len) = loop {
            if let Some(parsed) = parse_head(&self.buf[..self.filled])? {
                break parsed;
            }
            if self.filled > MAX_HEAD {
                return Err(invalid("response head too long"));
            }
            self.read_more().await?;
        };
        let total = head_len + body_len;
        while self.filled < total {
            self.read_more().await?;
        }
        self.consumed = total;
        Ok(Reply {
            status,
            body: &self.buf[head_len..total],
        })
    }

    async fn write_all(&self, mut bytes: &[u8]) -> io::Result<()> {
        while !bytes.is_empty() {
            match self.stream.try_write(bytes) {
                Ok(n) => bytes = &bytes[n..],
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => self.stream.writable().await?,
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    /// Reads what has arrived (at least one byte), growing the buffer for large bodies.
    async fn read_more(&mut self) -> io::Result<()> {
        if self.filled == self.buf.len() {
            self.buf.resize(self.buf.len() * 2, 0);
        }
        loop {
            match self.stream.try_read(&mut self.buf[self.filled..]) {
                Ok(0) => return Err(io::ErrorKind::UnexpectedEof.into()),
                Ok(n) => {
                    self.filled += n;
                    return Ok(());
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => self.stream.readable().await?,
                Err(e) => return Err(e),
            }
        }
    }
}

fn invalid(message: &str) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, message.to_string())
}

/// `(status, head length, body length)` once the whole head is in `buf`.
fn parse_head(buf: &[u8]) -> io::Result<Option<(u16, usize, usize)>> {
    let Some(end) = buf.windows(4).position(|w| w == b"\r\n\r\n") else {
        return Ok(None);
    };
    let head = std::str::from_utf8(&buf[..end]).map_err(|_| invalid("non-ASCII head"))?;
    let mut lines = head.split("\r\n");
    let status = lines
        .next()
        .and_then(|line| line.strip_prefix("HTTP/1.1 "))
        .and_then(|rest| rest.get(..3))
        .and_then(|code| code.parse().ok())
        .ok_or_else(|| invalid("bad status line"))?;
    let mut length = None;
    for line in lines {
        let (name, value) = line.split_once(':').ok_or_else(|| invalid("bad header"))?;
        if name.eq_ignore_ascii_case("content-length") {
            length = Some(
                value
                    .trim()
                    .parse()
                    .map_err(|_| invalid("bad content-length"))?,
            );
        } else if name.eq_ignore_ascii_case("transfer-encoding") {
            return Err(invalid("chunked responses are not expected"));
        }
    }
    let length = length.ok_or_else(|| invalid("response without content-length"))?;
    Ok(Some((status, end + 4, length)))
}

/// The bytes of one request with a body.
pub fn request_bytes(
    method: &str,
    path: &str,
    host: SocketAddr,
    content_type: &str,
    body: &[u8],
) -> Vec<u8> {
    let mut out = format!(
        "{method} {path} HTTP/1.1\r\nHost: {host}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\r\n",
        body.len()
    )
    .into_bytes();
    out.extend_from_slice(body);
    out
}

/// The bytes of a `GET`.
pub fn get_bytes(path: &str, host: SocketAddr) -> Vec<u8> {
    format!("GET {path} HTTP/1.1\r\nHost: {host}\r\n\r\n").into_bytes()
}

/// The number after `"key":` in a JSON body, found without parsing the whole body. Our bodies
/// put each stats key once, so a byte search is exact here and costs a fraction of a parse.
pub fn json_number(body: &[u8], key: &str) -> Option<f64> {
    let pattern = format!("\"{key}\":");
    let at = body
        .windows(pattern.len())
        .position(|w| w == pattern.as_bytes())?;
    let rest = &body[at + pattern.len()..];
    let end = rest
        .iter()
        .position(|b| !matches!(b, b'0'..=b'9' | b'.' | b'-' | b'+' | b'e' | b'E'))
        .unwrap_or(rest.len());
    std::str::from_utf8(&rest[..end]).ok()?.parse().ok()
}

/// The `code` of an error body, or `"-"` when the body has none.
pub fn error_code(body: &[u8]) -> String {
    serde_json::from_slice::<serde_json::Value>(body)
        .ok()
        .and_then(|v| v.get("code")?.as_str().map(str::to_string))
        .unwrap_or_else(|| "-".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_sized_head() {
        let raw =
            b"HTTP/1.1 200 OK\r\ncontent-type: application/json\r\nContent-Length: 2\r\n\r\n{}";
        assert_eq!(parse_head(raw).unwrap(), Some((200, raw.len() - 2, 2)));
        assert_eq!(parse_head(&raw[..20]).unwrap(), None);
        assert!(parse_head(b"HTTP/1.1 200 OK\r\ntransfer-encoding: chunked\r\n\r\n").is_err());
    }

    #[test]
    fn finds_numbers_in_stats() {
        let body = br#"{"stats":{"search_time_us":12.5,"total_time_us":3e1}}"#;
        assert_eq!(json_number(body, "search_time_us"), Some(12.5));
        assert_eq!(json_number(body, "total_time_us"), Some(30.0));
        assert_eq!(json_number(body, "nope"), None);
        assert_eq!(
            error_code(br#"{"code":"overloaded","message":"x"}"#),
            "overloaded"
        );
    }
}
