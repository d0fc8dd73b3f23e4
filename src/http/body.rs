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
use serde::de::value::MapAccessDeserializer;
use serde::de::{DeserializeOwned, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;
use std::marker::PhantomData;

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

/// Parses a JSON object, turning serde's message (which names the field and position) into
/// `invalid_request`. Every body is an object: serde would also read a struct from an array of
/// its fields in order (`[]` answered "expected struct … with 18 elements"), which no client
/// means and the OpenAPI document does not allow.
pub fn parse_json<T: DeserializeOwned>(body: &[u8]) -> Result<T, ApiError> {
    let mut json = serde_json::Deserializer::from_slice(body);
    object(&mut json)
        .and_then(|value| json.end().map(|()| value))
        .map_err(|e| ApiError::InvalidRequest(format!("invalid JSON body: {}", json_message(&e))))
}

/// Deserializes a `T` from a JSON object only, never from an array (for bodies and points:
/// `{"x": 1, "y": 2}`, not `[1, 2]`). Use it in a `Deserialize` impl or as
/// `#[serde(deserialize_with = "object")]`.
pub fn object<'de, D, T>(deserializer: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct ObjectVisitor<T>(PhantomData<T>);

    impl<'de, T: Deserialize<'de>> Visitor<'de> for ObjectVisitor<T> {
        type Value = T;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a JSON object")
        }

        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
            T::deserialize(MapAccessDeserializer::new(map))
        }
    }

    deserializer.deserialize_map(ObjectVisitor(PhantomData))
}

/// [`object`] for an optional field (`null` or absent is `None`), as
/// `#[serde(default, deserialize_with = "optional_object")]`: nested structs too are objects,
/// never arrays.
pub fn optional_object<'de, D, T>(deserializer: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct ObjectOnly<T>(T);

    impl<'de, T: Deserialize<'de>> Deserialize<'de> for ObjectOnly<T> {
        fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            object(deserializer).map(ObjectOnly)
        }
    }

    Ok(Option::<ObjectOnly<T>>::deserialize(deserializer)?.map(|o| o.0))
}

/// Longest serde message kept, in characters: its own words (the list of known fields is about
/// 300) plus shortened quotes.
const MAX_JSON_MESSAGE_CHARS: usize = 1000;

/// serde's message, bounded and in the wire's words: it quotes the strings and field names it
/// could not use (`unknown field `…``, `invalid type: string "…"`) whole, so each quoted part is
/// shortened; the whole is capped too, in case a quote held its own delimiter. The Rust type
/// names serde puts in (`expected struct Point`, `untagged enum NumberOrName`) are replaced
/// ([`without_type_names`]).
fn json_message(e: &serde_json::Error) -> String {
    let message = shorten_quotes(&without_type_names(&e.to_string()));
    shorten_to(&message, MAX_JSON_MESSAGE_CHARS).into_owned()
}

/// `message` with serde's Rust type names put as the wire sees them: `data did not match any
/// variant of untagged enum X` becomes `the value has none of the accepted forms`, `struct X`
/// `a JSON object`, `enum X` `one of the names`. Clients never see our type names: they are not
/// in the OpenAPI document and change with the code.
fn without_type_names(message: &str) -> String {
    const PHRASES: [(&str, &str); 4] = [
        (
            "data did not match any variant of untagged enum ",
            "the value has none of the accepted forms",
        ),
        ("expected struct ", "expected a JSON object"),
        ("expected enum ", "expected one of the names"),
        ("expected tuple struct ", "expected a value"),
    ];
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    'scan: while !rest.is_empty() {
        for (phrase, replacement) in PHRASES {
            if let Some(after) = rest.strip_prefix(phrase) {
                let name_end = after
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(after.len());
                out.push_str(replacement);
                rest = &after[name_end..];
                continue 'scan;
            }
        }
        let mut chars = rest.chars();
        if let Some(c) = chars.next() {
            out.push(c);
        }
        rest = chars.as_str();
    }
    out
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

    #[test]
    fn rust_type_names_never_reach_the_message() {
        for (message, expected) in [
            (
                "invalid type: sequence, expected struct CreatePlanRequest at line 1 column 1",
                "invalid type: sequence, expected a JSON object at line 1 column 1",
            ),
            (
                "invalid length 0, expected struct InflationJson with 3 elements",
                "invalid length 0, expected a JSON object with 3 elements",
            ),
            (
                "data did not match any variant of untagged enum NumberOrName at line 1",
                "the value has none of the accepted forms at line 1",
            ),
            (
                "unknown variant `x`, expected enum Mode",
                "unknown variant `x`, expected one of the names",
            ),
            ("missing field `start`", "missing field `start`"),
        ] {
            assert_eq!(without_type_names(message), expected);
        }
    }

    #[derive(Debug, Deserialize)]
    #[allow(dead_code)]
    struct Pair {
        a: u8,
        b: u8,
    }

    #[test]
    fn bodies_are_objects_never_arrays() {
        let pair: Pair = parse_json(br#" {"a": 1, "b": 2} "#).unwrap();
        assert_eq!((pair.a, pair.b), (1, 2));
        for body in [&b"[1, 2]"[..], b"[]", b"3", b"\"a\"", b"null"] {
            let Err(ApiError::InvalidRequest(message)) = parse_json::<Pair>(body) else {
                panic!("{:?} was accepted", String::from_utf8_lossy(body));
            };
            assert!(message.contains("expected a JSON object"), "{message}");
        }
        // Trailing content is still refused.
        assert!(parse_json::<Pair>(br#"{"a": 1, "b": 2} x"#).is_err());
    }
}
