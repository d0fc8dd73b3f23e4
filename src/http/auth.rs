//! API keys and roles (`--api-keys FILE`): who may call what.
//!
//! The file holds one key a line, `NAME ROLE KEY`, with `#` comments and blank lines. Roles are
//! cumulative: `admin` ⊇ `write` ⊇ `read`. A key is compared in constant time (so that timing
//! does not reveal how much of a guess matched) and never logged; its NAME is what the logs show.

use super::error::ApiError;
use axum::http::{header, HeaderMap, Method};
use std::path::Path;
use subtle::ConstantTimeEq;

/// What a key may do; ordered, so that a higher role includes the lower ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    /// Plan, list and read maps, read the OpenAPI document.
    Read,
    /// Also upload and delete maps.
    Write,
    /// Everything, including `/metrics` unless it is public.
    Admin,
}

impl Role {
    fn from_name(name: &str) -> Option<Role> {
        match name {
            "read" => Some(Role::Read),
            "write" => Some(Role::Write),
            "admin" => Some(Role::Admin),
            _ => None,
        }
    }
}

/// One configured key.
#[derive(Clone)]
pub struct ApiKey {
    /// The name the logs show; never the key itself.
    pub name: String,
    /// What the key may do.
    pub role: Role,
    secret: Vec<u8>,
}

impl std::fmt::Debug for ApiKey {
    // The secret never reaches a log, not even through `{:?}`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ApiKey")
            .field("name", &self.name)
            .field("role", &self.role)
            .finish_non_exhaustive()
    }
}

/// Why a keys file was refused; the server does not start.
#[derive(Debug, thiserror::Error)]
pub enum KeysError {
    /// The file could not be read.
    #[error("reading the API keys file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A line is not `NAME ROLE KEY` with a known role, or repeats a name or key.
    #[error("API keys file, line {line}: {reason}")]
    Line {
        /// 1-based line number.
        line: usize,
        /// What is wrong with it (never the key).
        reason: String,
    },
    /// The file holds no key at all, which would lock every client out.
    #[error("the API keys file has no key")]
    Empty,
}

/// The configured keys.
#[derive(Debug, Clone)]
pub struct Keys(Vec<ApiKey>);

impl Keys {
    /// Reads and parses `path`.
    pub fn load(path: &Path) -> Result<Keys, KeysError> {
        let text = std::fs::read_to_string(path).map_err(|source| KeysError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Keys::parse(&text)
    }

    /// Parses the text of a keys file.
    pub fn parse(text: &str) -> Result<Keys, KeysError> {
        let mut keys: Vec<ApiKey> = Vec::new();
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let content = raw.trim();
            if content.is_empty() || content.starts_with('#') {
                continue;
            }
            let bad = |reason: &str| KeysError::Line {
                line,
                reason: reason.to_string(),
            };
            let fields: Vec<&str> = content.split_whitespace().collect();
            let [name, role, secret] = fields[..] else {
                return Err(bad(&format!(
                    "expected `NAME ROLE KEY`, found {} fields",
                    fields.len()
                )));
            };
            let role = Role::from_name(role).ok_or_else(|| {
                bad(&format!(
                    "unknown role {:?}; use read, write or admin",
                    crate::grid::shorten(role)
                ))
            })?;
            if keys.iter().any(|k| k.name == name) {
                return Err(bad(&format!(
                    "the name {:?} is used twice",
                    crate::grid::shorten(name)
                )));
            }
            if keys.iter().any(|k| equal(&k.secret, secret.as_bytes())) {
                return Err(bad("this key is already given to another name"));
            }
            keys.push(ApiKey {
                name: name.to_string(),
                role,
                secret: secret.as_bytes().to_vec(),
            });
        }
        if keys.is_empty() {
            return Err(KeysError::Empty);
        }
        Ok(Keys(keys))
    }

    /// The key whose secret is `presented`, comparing against every key in constant time.
    fn find(&self, presented: &[u8]) -> Option<&ApiKey> {
        // Every key is compared, so the time does not tell which one (or none) matched.
        let mut found = None;
        for key in &self.0 {
            if equal(&key.secret, presented) {
                found = Some(key);
            }
        }
        found
    }
}

/// Constant-time equality: the time depends on the lengths only, never on where the bytes
/// differ.
pub fn equal(a: &[u8], b: &[u8]) -> bool {
    a.ct_eq(b).into()
}

/// What a route needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Need {
    /// Nothing: the probes (and `/metrics` with `--public-metrics`).
    Open,
    /// A key of at least this role.
    Role(Role),
}

/// The role `method route` needs; `route` is the matched route, `None` when none matched
/// (which then needs a read key, so that unknown paths do not answer differently without one).
pub fn need(method: &Method, route: Option<&str>, public_metrics: bool) -> Need {
    match route {
        Some("/healthz" | "/readyz") => Need::Open,
        Some("/metrics") if public_metrics => Need::Open,
        Some("/metrics") => Need::Role(Role::Admin),
        Some("/maps" | "/maps/{id}") if *method == Method::POST || *method == Method::DELETE => {
            Need::Role(Role::Write)
        }
        _ => Need::Role(Role::Read),
    }
}

/// Checks the `Authorization: Bearer KEY` header against `keys` for a route that needs `need`:
/// the key's name when it passes (`None` for an open route), else 401 `unauthorized` (no valid
/// key) or 403 `forbidden` (a valid key of too low a role).
pub fn check(keys: &Keys, need: Need, headers: &HeaderMap) -> Result<Option<String>, ApiError> {
    let Need::Role(required) = need else {
        return Ok(None);
    };
    let presented = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| bearer(v.as_bytes()))
        .ok_or(ApiError::Unauthorized)?;
    let key = keys.find(presented).ok_or(ApiError::Unauthorized)?;
    if key.role < required {
        return Err(ApiError::Forbidden {
            name: key.name.clone(),
            required,
        });
    }
    Ok(Some(key.name.clone()))
}

/// The token of a `Bearer TOKEN` header value (the scheme is case-insensitive).
fn bearer(value: &[u8]) -> Option<&[u8]> {
    let (scheme, rest) = value.split_at_checked(7)?;
    if !scheme.eq_ignore_ascii_case(b"bearer ") {
        return None;
    }
    let token = rest.trim_ascii();
    (!token.is_empty()).then_some(token)
}

impl Role {
    /// The name used in the keys file and in messages.
    pub fn name(self) -> &'static str {
        match self {
            Role::Read => "read",
            Role::Write => "write",
            Role::Admin => "admin",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_keys_comments_and_blank_lines() {
        let keys = Keys::parse("# fleet\n\nrobots read k1\n  ops  write k2 \ndev admin k3\n")
            .expect("valid file");
        assert_eq!(keys.find(b"k1").map(|k| k.role), Some(Role::Read));
        assert_eq!(keys.find(b"k2").map(|k| k.name.as_str()), Some("ops"));
        assert_eq!(keys.find(b"k3").map(|k| k.role), Some(Role::Admin));
        assert!(keys.find(b"k4").is_none());
        assert!(keys.find(b"k").is_none());
    }

    fn line_of(text: &str) -> (usize, String) {
        match Keys::parse(text) {
            Err(KeysError::Line { line, reason }) => (line, reason),
            other => panic!("expected a line error, got {other:?}"),
        }
    }

    #[test]
    fn refuses_malformed_lines_naming_the_line() {
        assert_eq!(line_of("a read k1\nb read\n").0, 2);
        assert_eq!(line_of("# x\na read k1 extra\n").0, 2);
        let (line, reason) = line_of("a read k1\n\nb owner k2\n");
        assert_eq!(line, 3);
        assert!(reason.contains("owner"), "{reason}");
        assert!(line_of("a read k1\na write k2\n").1.contains("twice"));
        let (line, reason) = line_of("a read secret\nb write secret\n");
        assert_eq!(line, 2);
        assert!(!reason.contains("secret"), "the key leaked: {reason}");
        assert!(matches!(Keys::parse("# only\n\n"), Err(KeysError::Empty)));
    }

    #[test]
    fn constant_time_equality() {
        assert!(equal(b"abc", b"abc"));
        assert!(!equal(b"abc", b"abd"));
        assert!(!equal(b"abc", b"abcd"));
        assert!(!equal(b"", b"a"));
        assert!(equal(b"", b""));
    }

    #[test]
    fn roles_are_cumulative_and_routes_need_them() {
        assert!(Role::Admin > Role::Write && Role::Write > Role::Read);
        let keys = Keys::parse("r read kr\nw write kw\na admin ka\n").unwrap();
        let auth = |k: &str| {
            let mut h = HeaderMap::new();
            h.insert(
                header::AUTHORIZATION,
                format!("Bearer {k}").parse().unwrap(),
            );
            h
        };
        let write = need(&Method::DELETE, Some("/maps/{id}"), false);
        assert_eq!(write, Need::Role(Role::Write));
        assert!(matches!(
            check(&keys, write, &auth("kr")),
            Err(ApiError::Forbidden { .. })
        ));
        assert_eq!(
            check(&keys, write, &auth("kw")).unwrap().as_deref(),
            Some("w")
        );
        assert_eq!(
            check(&keys, write, &auth("ka")).unwrap().as_deref(),
            Some("a")
        );
        assert!(matches!(
            check(&keys, write, &HeaderMap::new()),
            Err(ApiError::Unauthorized)
        ));
        assert_eq!(need(&Method::GET, Some("/healthz"), false), Need::Open);
        assert_eq!(need(&Method::GET, Some("/metrics"), true), Need::Open);
        assert_eq!(bearer(b"bearer  tok "), Some(&b"tok"[..]));
        assert_eq!(bearer(b"Basic tok"), None);
    }
}
