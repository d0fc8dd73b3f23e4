//! `gridplan healthcheck`: one `GET` to a running server, for the container's `HEALTHCHECK`.
//!
//! A plain HTTP/1.1 request over a std `TcpStream`, so that the image needs neither `curl` nor
//! a shell, and the check costs a few milliseconds of CPU rather than an async runtime.

use crate::config::HealthcheckArgs;
use std::io::{Read, Write};
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, TcpStream};
use std::time::{Duration, Instant};

/// Most bytes of the answer read: the status line is all that counts.
const MAX_ANSWER_BYTES: u64 = 16 * 1024;

/// Asks the server at `args.addr` for `args.path`; `Ok` with the status line when it answers
/// 200, `Err` saying why not otherwise.
pub fn run_healthcheck(args: &HealthcheckArgs) -> Result<String, String> {
    let addr = reachable(args.addr);
    let timeout = Duration::from_millis(args.timeout_ms.max(1));
    let deadline = Instant::now() + timeout;
    let mut stream = TcpStream::connect_timeout(&addr, timeout)
        .map_err(|e| format!("cannot connect to {addr}: {e}"))?;
    let left = || {
        deadline
            .saturating_duration_since(Instant::now())
            .max(Duration::from_millis(1))
    };
    stream
        .set_write_timeout(Some(left()))
        .and_then(|()| stream.set_read_timeout(Some(left())))
        .map_err(|e| format!("{addr}: {e}"))?;
    let request = format!(
        "GET {} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nUser-Agent: gridplan-healthcheck\r\n\r\n",
        args.path
    );
    stream
        .write_all(request.as_bytes())
        .map_err(|e| format!("sending to {addr}: {e}"))?;
    let mut answer = Vec::new();
    let read = stream.take(MAX_ANSWER_BYTES).read_to_end(&mut answer);
    // A server that closes after the head is fine; what was read before an error counts too.
    if answer.is_empty() {
        return Err(match read {
            Err(e) => format!("no answer from {addr}: {e}"),
            Ok(_) => format!("{addr} closed the connection without an answer"),
        });
    }
    let text = String::from_utf8_lossy(&answer);
    let status_line = text.lines().next().unwrap_or("").trim().to_string();
    match status_line.split_whitespace().nth(1) {
        Some("200") => Ok(status_line),
        _ => Err(format!("{addr}{}: {status_line}", args.path)),
    }
}

/// The address to connect to for a listen address: the loopback of the same family for an
/// unspecified one.
fn reachable(addr: SocketAddr) -> SocketAddr {
    match addr.ip() {
        IpAddr::V4(ip) if ip.is_unspecified() => {
            SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), addr.port())
        }
        IpAddr::V6(ip) if ip.is_unspecified() => {
            SocketAddr::new(IpAddr::V6(Ipv6Addr::LOCALHOST), addr.port())
        }
        _ => addr,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unspecified_addresses_mean_loopback() {
        let any: SocketAddr = "0.0.0.0:8080".parse().unwrap();
        assert_eq!(reachable(any), "127.0.0.1:8080".parse().unwrap());
        let any6: SocketAddr = "[::]:9000".parse().unwrap();
        assert_eq!(reachable(any6), "[::1]:9000".parse().unwrap());
        let given: SocketAddr = "10.0.0.2:81".parse().unwrap();
        assert_eq!(reachable(given), given);
    }
}
