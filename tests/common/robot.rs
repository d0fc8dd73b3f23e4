//! Robot-map uploads for the HTTP tests: the files of `../shared/robot-maps/`, multipart bodies
//! and the JSON forms of a Nav2 bundle.

use super::api::{Api, Reply};
use base64::Engine;
use serde_json::{json, Value};

/// The folder of the robot maps, relative to the repository root.
pub const ROBOT_MAPS: &str = "../shared/robot-maps";

/// A file of the robot-maps folder.
pub fn robot_file(name: &str) -> Vec<u8> {
    std::fs::read(format!("{ROBOT_MAPS}/{name}")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A file of the robot-maps folder as text.
pub fn robot_text(name: &str) -> String {
    String::from_utf8(robot_file(name)).expect("UTF-8")
}

/// A `multipart/form-data` body of `parts` (name, file name, bytes) and its content type.
pub fn multipart(parts: &[(&str, Option<&str>, &[u8])]) -> (String, Vec<u8>) {
    let boundary = "gridplan-test-boundary-7MA4YWxkTrZu0gW";
    let mut body = Vec::new();
    for (name, file, bytes) in parts {
        body.extend_from_slice(format!("--{boundary}\r\n").as_bytes());
        let disposition = match file {
            Some(file) => format!("form-data; name=\"{name}\"; filename=\"{file}\""),
            None => format!("form-data; name=\"{name}\""),
        };
        body.extend_from_slice(format!("Content-Disposition: {disposition}\r\n\r\n").as_bytes());
        body.extend_from_slice(bytes);
        body.extend_from_slice(b"\r\n");
    }
    body.extend_from_slice(format!("--{boundary}--\r\n").as_bytes());
    (format!("multipart/form-data; boundary={boundary}"), body)
}

/// The JSON form of a bundle.
pub fn bundle_json(yaml: &str, image: &[u8]) -> Value {
    json!({
        "yaml": yaml,
        "image_base64": base64::engine::general_purpose::STANDARD.encode(image),
    })
}

impl Api {
    /// Uploads a bundle as multipart.
    pub async fn post_bundle(&self, yaml: &str, image: &[u8]) -> Reply {
        let (content_type, body) = multipart(&[
            ("yaml", Some("map.yaml"), yaml.as_bytes()),
            ("image", Some("map.img"), image),
        ]);
        self.post("/maps", Some(&content_type), body).await
    }

    /// Uploads the robot map whose YAML is `yaml` (its image found by the YAML's `image` key).
    pub async fn post_robot_map(&self, yaml: &str) -> Reply {
        let text = robot_text(yaml);
        let image_name = text
            .lines()
            .find_map(|l| l.strip_prefix("image:"))
            .expect("an image key")
            .trim()
            .trim_matches('"');
        let folder = yaml.rsplit_once('/').map_or("", |(dir, _)| dir);
        let image = robot_file(&format!(
            "{folder}{}{image_name}",
            if folder.is_empty() { "" } else { "/" }
        ));
        self.post_bundle(&text, &image).await
    }
}

/// Nav2's `g_valid_image_content` (nav2_map_server/test/test_constants.cpp), lower-left first.
#[rustfmt::skip]
pub const NAV2_TESTMAP: [i8; 100] = [
      0,  0,  0,  0,  0,  0,  0,  0,  0,  0,
    100,100,100,100,  0,  0,100,100,100,  0,
    100,100,100,100,  0,  0,100,100,100,  0,
    100,  0,  0,  0,  0,  0,  0,  0,  0,  0,
    100,  0,  0,  0,  0,  0,  0,  0,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,100,100,  0,  0,
    100,  0,  0,  0,  0,  0,  0,  0,  0,  0,
];
