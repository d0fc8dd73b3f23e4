//! Limits on the request head that we enforce ourselves, so that an oversized request target
//! or header block answers the standard JSON error instead of hyper's.
//!
//! hyper refuses a head by itself while parsing, before any service runs, when the request
//! target exceeds 65 534 bytes (414), there are more than 100 headers, or the head exceeds its
//! read buffer of about 400 KiB (431): it writes a bare status line with an empty body and closes
//! the connection, and nothing in axum can change that answer. Our limits are well below
//! hyper's, so every head between them gets `uri_too_long` / `headers_too_large` in JSON; past
//! hyper's own, the bare answer remains (the README's errors table says so).

use super::error::ApiError;
use axum::extract::Request;

/// Longest request target (path and query) accepted, in bytes. The API's own targets are a few
/// dozen bytes (`/maps/{16 hex digits}`, `/plan?format=svg`).
pub const MAX_URI_BYTES: usize = 8 * 1024;

/// Largest header block accepted: the names and values of every header, in bytes.
pub const MAX_HEADER_BYTES: usize = 32 * 1024;

/// `uri_too_long` or `headers_too_large` when the head of `request` is over our limits.
pub fn check_head(request: &Request) -> Result<(), ApiError> {
    let uri = request.uri();
    let target = uri.path_and_query().map_or(0, |p| p.as_str().len())
        + uri.authority().map_or(0, |a| a.as_str().len());
    if target > MAX_URI_BYTES {
        return Err(ApiError::UriTooLong(target));
    }
    // Each header costs its name, its value and `: ` plus CRLF on the wire.
    let headers: usize = request
        .headers()
        .iter()
        .map(|(name, value)| name.as_str().len() + value.len() + 4)
        .sum();
    if headers > MAX_HEADER_BYTES {
        return Err(ApiError::HeadersTooLarge(headers));
    }
    Ok(())
}
