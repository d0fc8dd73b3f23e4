//! A client connection kept open across requests and held idle or half-written on purpose
//! ([`super::socket`] opens one connection per request and closes it).

use super::api::Reply;
use super::socket::{parse_response, PATIENCE};
use std::io;
use std::net::SocketAddr;
use std::time::Duration;
use tokio::net::TcpStream;

/// One client connection.
pub struct Conn {
    pub stream: TcpStream,
}

/// What a connection brought when the client waited on it.
#[derive(Debug, PartialEq, Eq)]
pub enum Heard {
    /// The server closed it (a FIN, or a reset), after these bytes.
    Closed(Vec<u8>),
    /// It is still open after the wait, with these bytes so far.
    Open(Vec<u8>),
}

impl Conn {
    pub async fn connect(addr: SocketAddr) -> io::Result<Self> {
        Ok(Self {
            stream: TcpStream::connect(addr).await?,
        })
    }

    /// Writes all of `bytes`.
    pub async fn write(&self, mut bytes: &[u8]) -> io::Result<()> {
        while !bytes.is_empty() {
            self.stream.writable().await?;
            match self.stream.try_write(bytes) {
                Ok(n) => bytes = &bytes[n..],
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    /// A kept-alive `GET path` and its answer.
    pub async fn get(&self, path: &str) -> Reply {
        let request = format!("GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
        self.write(request.as_bytes()).await.expect("writing a GET");
        self.read_reply().await
    }

    /// Reads one answer, sized by its `content-length`, leaving the connection open.
    pub async fn read_reply(&self) -> Reply {
        let mut raw = Vec::new();
        let read = async {
            loop {
                if let Some(end) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
                    let head = String::from_utf8_lossy(&raw[..end]).to_ascii_lowercase();
                    let length = head
                        .lines()
                        .find_map(|l| l.strip_prefix("content-length:"))
                        .and_then(|v| v.trim().parse::<usize>().ok())
                        .expect("a content-length");
                    if raw.len() >= end + 4 + length {
                        return;
                    }
                }
                let mut buf = [0u8; 16 * 1024];
                self.stream.readable().await.expect("readable");
                match self.stream.try_read(&mut buf) {
                    Ok(0) => panic!(
                        "closed before a whole answer: {:?}",
                        String::from_utf8_lossy(&raw)
                    ),
                    Ok(n) => raw.extend_from_slice(&buf[..n]),
                    Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
                    Err(e) => panic!("reading an answer: {e}"),
                }
            }
        };
        tokio::time::timeout(PATIENCE, read)
            .await
            .expect("an answer within the patience");
        parse_response(&raw)
    }

    /// Reads for up to `within`: whether the server closed the connection, and what came.
    pub async fn listen(&self, within: Duration) -> Heard {
        let mut raw = Vec::new();
        let read = async {
            loop {
                let mut buf = [0u8; 16 * 1024];
                if self.stream.readable().await.is_err() {
                    return;
                }
                match self.stream.try_read(&mut buf) {
                    Ok(0) => return,
                    Ok(n) => raw.extend_from_slice(&buf[..n]),
                    Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
                    Err(_) => return,
                }
            }
        };
        match tokio::time::timeout(within, read).await {
            Ok(()) => Heard::Closed(raw),
            Err(_) => Heard::Open(raw),
        }
    }
}
