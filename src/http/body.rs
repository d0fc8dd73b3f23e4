//! Reading request bodies into our error type, so that even a rejected body answers with the
//! standard `{"code", "message"}` JSON.
//!
//! The server ([`crate::server`]) bounds the time a body may take to arrive: past
//! `--body-timeout-ms` the body it hands to axum yields a [`BodyTimeout`] error, which
//! [`read_body`] answers with 408 `request_timeout`.

use super::error::ApiError;
use crate::grid::{shorten, shorten_to};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::http::StatusCode;
use serde::de::DeserializeOwned;

/// The error of a request body that did not arrive within `--body-timeout-ms` (the
/// milliseconds given).
#[derive(Debug, Clone, Copy, thiserror::Error)]
#[error("the request body did not arrive within {0} ms")]
pub struct BodyTimeout(pub u64);

/// The body, or `payload_too_large` / `request_timeout` / `invalid_request`.
pub fn read_body(body: Result<Bytes, BytesRejection>, limit: usize) -> Result<Bytes, ApiError> {
    body.map_err(|rejection| {
        if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::PayloadTooLarge(limit)
        } else if let Some(BodyTimeout(ms)) = timed_out(&rejection) {
            ApiError::RequestTimeout { part: "body", ms }
        } else {
            ApiError::InvalidRequest(shorten(&rejection.body_text()).into_owned())
        }
    })
}

/// The [`BodyTimeout`] behind `error`, if that is why the body could not be read: axum (and
/// multer, for multipart bodies) wrap the body's error once or twice on its way to the
/// extractor, so the whole chain of sources is searched.
pub fn timed_out(error: &(dyn std::error::Error + 'static)) -> Option<BodyTimeout> {
    let mut cause = Some(error);
    while let Some(error) = cause {
        if let Some(timeout) = error.downcast_ref::<BodyTimeout>() {
            return Some(*timeout);
        }
        cause = error.source();
    }
    None
}

/// Parses JSON, turning serde's message (which names the field and position) into
/// `invalid_request`.
pub fn parse_json<T: DeserializeOwned>(body: &[u8]) -> Result<T, ApiError> {
    serde_json::from_slice(body)
        .map_err(|e| ApiError::InvalidRequest(format!("invalid JSON body: {}", json_message(&e))))
}

/// Longest serde message kept, in characters: its own words (the list of known fields is about
/// 300) plus shortened quotes.
const MAX_JSON_MESSAGE_CHARS: usize = 1000;

/// serde's message, bounded: it quotes the strings and field names it could not use (`unknown
/// field `…``, `invalid type: string "…"`) whole, so each quoted part is shortened; the whole
/// is capped too, in case a quote held its own delimiter.
fn json_message(e: &serde_json::Error) -> String {
    let message = shorten_quotes(&e.to_string());
    shorten_to(&message, MAX_JSON_MESSAGE_CHARS).into_owned()
}

/// `message` with every `` `…` `` and `"…"` part [`shorten`]ed (inside `"…"`, `\"` is an
/// escaped quote, as serde's `{:?}` writes it).
fn shorten_quotes(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(2 * MAX_JSON_MESSAGE_CHARS));
    let mut rest = message;
    while let Some(open) = rest.find(['`', '"']) {
        let delimiter = rest.as_bytes()[open];
        out.push_str(&rest[..=open]);
        let inner = &rest[open + 1..];
        let close = closing(inner.as_bytes(), delimiter);
        out.push_str(&shorten(&inner[..close]));
        rest = &inner[close..];
        if let Some(after) = rest.strip_prefix(delimiter as char) {
            out.push(delimiter as char);
            rest = after;
        }
    }
    out.push_str(rest);
    out
}

/// The index of the `delimiter` that closes a quote starting at `inner`, or its length.
fn closing(inner: &[u8], delimiter: u8) -> usize {
    let mut i = 0;
    while i < inner.len() {
        match inner[i] {
            b'\\' if delimiter == b'"' => i += 2,
            b if b == delimiter => return i,
            _ => i += 1,
        }
    }
    inner.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_in_serde_messages_are_shortened_and_the_rest_kept() {
        let long = "x".repeat(500);
        let message = format!("unknown field `{long}`, expected `a` or \"b\\\"{long}\" at line 1");
        let short = shorten_quotes(&message);
        assert!(short.len() < 400, "{short}");
        assert!(short.starts_with("unknown field `xxx"), "{short}");
        assert!(
            short.contains("…(500 bytes)`, expected `a` or \"b"),
            "{short}"
        );
        assert!(short.ends_with("bytes)\" at line 1"), "{short}");
        let plain = "missing field `start` at line 1 column 2";
        assert_eq!(shorten_quotes(plain), plain);
        // An unclosed quote is shortened to its end.
        assert!(shorten_quotes(&format!("`{long}")).len() < 200);
    }
}
