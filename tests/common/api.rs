//! The HTTP test client: `router(state)` driven in process through
//! `tower::ServiceExt::oneshot`, and the [`Reply`] every HTTP test reads (the socket client in
//! [`super::socket`] returns one too).

use super::maps::map_text;
use super::wire::assert_error_shape;
use axum::body::{Body, Bytes};
use axum::http::{header, HeaderMap, Method, Request, StatusCode};
use gridplan::config::ServeConfig;
use gridplan::http::{router, AppService, AppState};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use tower::ServiceExt;

/// One answer, fully read.
#[derive(Debug)]
pub struct Reply {
    pub status: StatusCode,
    pub headers: HeaderMap,
    pub body: Bytes,
}

impl Reply {
    /// The body as JSON; panics, showing the body, when it is not.
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "body is not JSON ({e}): {}",
                String::from_utf8_lossy(&self.body)
            )
        })
    }

    pub fn text(&self) -> String {
        String::from_utf8(self.body.to_vec()).expect("UTF-8 body")
    }

    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.get(name).and_then(|v| v.to_str().ok())
    }

    /// Asserts the status (a success, usually) and returns the JSON body.
    pub fn ok(&self, status: u16) -> Value {
        assert_eq!(
            self.status.as_u16(),
            status,
            "unexpected status; body: {}",
            String::from_utf8_lossy(&self.body)
        );
        self.json()
    }

    /// Asserts the status and returns the body as text.
    pub fn ok_text(&self, status: u16) -> String {
        assert_eq!(
            self.status.as_u16(),
            status,
            "unexpected status; body: {}",
            String::from_utf8_lossy(&self.body)
        );
        self.text()
    }

    /// Asserts an error answer: status, JSON content type and the standard body shape.
    pub fn error(&self, status: u16, code: &str) -> Value {
        assert_eq!(
            self.status.as_u16(),
            status,
            "expected {status} {code}; body: {}",
            String::from_utf8_lossy(&self.body)
        );
        assert!(
            self.header("content-type")
                .is_some_and(|t| t.starts_with("application/json")),
            "error content type: {:?}",
            self.header("content-type")
        );
        let body = self.json();
        assert_error_shape(&body, code);
        body
    }
}

/// A router on fresh state; cheap to clone (both halves are handles), so a test can send from
/// several tasks at once.
#[derive(Clone)]
pub struct Api {
    pub state: AppState,
    pub app: AppService,
}

impl Api {
    pub fn new(config: ServeConfig) -> Self {
        let state = AppState::new(config);
        let app = router(state.clone());
        Self { state, app }
    }

    pub fn default_config() -> Self {
        Self::new(ServeConfig::default())
    }

    pub async fn send(&self, request: Request<Body>) -> Reply {
        let response = self.app.clone().oneshot(request).await.expect("infallible");
        let (parts, body) = response.into_parts();
        let body = body.collect().await.expect("body").to_bytes();
        Reply {
            status: parts.status,
            headers: parts.headers,
            body,
        }
    }

    pub async fn get(&self, uri: &str) -> Reply {
        self.send(request(Method::GET, uri, None, Body::empty()))
            .await
    }

    pub async fn delete(&self, uri: &str) -> Reply {
        self.send(request(Method::DELETE, uri, None, Body::empty()))
            .await
    }

    /// A GET carrying the `x-request-id` header.
    pub async fn get_with_request_id(&self, uri: &str, id: &str) -> Reply {
        let mut request = request(Method::GET, uri, None, Body::empty());
        let id = id.parse().expect("a header value");
        request.headers_mut().insert("x-request-id", id);
        self.send(request).await
    }

    /// A POST of `body` with `content_type`; `None` sends none, leaving the service to sniff.
    pub async fn post(
        &self,
        uri: &str,
        content_type: Option<&str>,
        body: impl Into<Body>,
    ) -> Reply {
        self.send(request(Method::POST, uri, content_type, body.into()))
            .await
    }

    pub async fn post_json(&self, uri: &str, body: &Value) -> Reply {
        self.post(uri, Some("application/json"), body.to_string())
            .await
    }

    pub async fn post_text(&self, uri: &str, text: impl Into<Body>) -> Reply {
        self.post(uri, Some("text/plain"), text).await
    }

    pub async fn plan(&self, body: &Value) -> Reply {
        self.post_json("/plan", body).await
    }

    /// Uploads `rows` as `.map` text and returns the id.
    pub async fn upload(&self, rows: &[String]) -> String {
        let reply = self.post_text("/maps", map_text(rows, "\n")).await;
        assert!(
            reply.status == StatusCode::CREATED || reply.status == StatusCode::OK,
            "upload failed: {} {}",
            reply.status,
            reply.text()
        );
        reply.json()["id"].as_str().expect("id").to_string()
    }
}

/// A request with an optional content type.
pub fn request(method: Method, uri: &str, content_type: Option<&str>, body: Body) -> Request<Body> {
    let mut builder = Request::builder().method(method).uri(uri);
    if let Some(t) = content_type {
        builder = builder.header(header::CONTENT_TYPE, t);
    }
    builder.body(body).expect("request")
}

/// A wire point `{"x": .., "y": ..}`.
pub fn point((x, y): (i64, i64)) -> Value {
    json!({"x": x, "y": y})
}

/// `base` with `key` set to `value`.
pub fn with(base: &Value, key: &str, value: Value) -> Value {
    let mut v = base.clone();
    v[key] = value;
    v
}
