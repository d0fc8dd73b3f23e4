//! The map YAML of a Nav2 map bundle, read as `nav2_map_server`'s `loadMapYaml` reads it.
//!
//! Required: `resolution`, `origin` (three numbers), `occupied_thresh`, `free_thresh`, `negate`
//! (an integer, non-zero meaning true, or a boolean — yaml-cpp's words `yes`/`no`/`on`/`off`
//! included). Optional: `mode` (`trinary` when absent, else `trinary`, `scale` or `raw`, any
//! case) and `image` (the image file's name; required only where the image is looked up by it).
//! Numbers may be quoted, as yaml-cpp converts any scalar. Every other key is ignored.
//!
//! Nav2 itself checks neither the resolution nor the thresholds; a map that plans must have a
//! positive resolution and thresholds in 0..1 with `free_thresh < occupied_thresh`, so those are
//! refused here, naming the key.

use super::{Frame, MapError, Origin};
use saphyr::{LoadableYamlNode, Scalar, Yaml};

/// How grey levels become occupancy values (Nav2's `MapMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nav2Mode {
    /// Occupied, free or unknown by the two thresholds (the default).
    Trinary,
    /// As trinary, but grey levels between the thresholds become graded values 1..99.
    Scale,
    /// The grey level is the occupancy value itself; values outside 0..100 are unknown.
    Raw,
}

impl Nav2Mode {
    /// The YAML spelling.
    pub fn name(self) -> &'static str {
        match self {
            Nav2Mode::Trinary => "trinary",
            Nav2Mode::Scale => "scale",
            Nav2Mode::Raw => "raw",
        }
    }
}

/// A parsed map YAML.
#[derive(Debug, Clone, PartialEq)]
pub struct MapYaml {
    /// The `image` key, when given: the image's file name, relative to the YAML's folder unless
    /// absolute.
    pub image: Option<String>,
    /// Resolution and origin.
    pub frame: Frame,
    /// Whether white means occupied.
    pub negate: bool,
    /// Grey fraction at or above which a cell is occupied.
    pub occupied_thresh: f64,
    /// Grey fraction at or below which a cell is free.
    pub free_thresh: f64,
    /// How grey levels are read.
    pub mode: Nav2Mode,
}

fn invalid(reason: impl Into<String>) -> MapError {
    MapError::invalid(reason)
}

/// A YAML node as an error message may show it.
fn shown(node: &Yaml<'_>) -> String {
    let text = match untagged(node) {
        Yaml::Value(Scalar::Null) => "null".to_string(),
        Yaml::Value(Scalar::Boolean(b)) => b.to_string(),
        Yaml::Value(Scalar::Integer(i)) => i.to_string(),
        Yaml::Value(Scalar::FloatingPoint(f)) => f.into_inner().to_string(),
        Yaml::Value(Scalar::String(s)) => format!("{s:?}"),
        Yaml::Sequence(items) => format!("a list of {}", items.len()),
        Yaml::Mapping(_) => "a mapping".to_string(),
        _ => "a value that is not a plain scalar".to_string(),
    };
    super::shorten(&text).into_owned()
}

/// The node under a tag (`!!float 1`, `!custom 3`), which yaml-cpp would read the same.
fn untagged<'a, 'i>(node: &'a Yaml<'i>) -> &'a Yaml<'i> {
    match node {
        Yaml::Tagged(_, inner) => untagged(inner),
        other => other,
    }
}

/// A number, as yaml-cpp's `as<double>` converts a scalar (a quoted number included).
fn number(node: &Yaml<'_>) -> Option<f64> {
    match untagged(node) {
        Yaml::Value(Scalar::Integer(i)) => Some(*i as f64),
        Yaml::Value(Scalar::FloatingPoint(f)) => Some(f.into_inner()),
        Yaml::Value(Scalar::String(s)) => s.trim().parse().ok(),
        _ => None,
    }
}

/// `negate` as Nav2 reads it: `as<int>` (non-zero = true), else `as<bool>` with yaml-cpp's words.
fn flag(node: &Yaml<'_>) -> Option<bool> {
    match untagged(node) {
        Yaml::Value(Scalar::Integer(i)) => Some(*i != 0),
        Yaml::Value(Scalar::Boolean(b)) => Some(*b),
        Yaml::Value(Scalar::String(s)) => {
            if let Ok(i) = s.trim().parse::<i64>() {
                return Some(i != 0);
            }
            match s.as_ref() {
                "y" | "Y" | "yes" | "Yes" | "YES" | "true" | "True" | "TRUE" | "on" | "On"
                | "ON" => Some(true),
                "n" | "N" | "no" | "No" | "NO" | "false" | "False" | "FALSE" | "off" | "Off"
                | "OFF" => Some(false),
                _ => None,
            }
        }
        _ => None,
    }
}

/// A scalar as text (yaml-cpp's `as<std::string>`), for `mode` and `image`.
fn text(node: &Yaml<'_>) -> Option<String> {
    match untagged(node) {
        Yaml::Value(Scalar::String(s)) => Some(s.to_string()),
        Yaml::Value(Scalar::Integer(i)) => Some(i.to_string()),
        Yaml::Value(Scalar::FloatingPoint(f)) => Some(f.into_inner().to_string()),
        Yaml::Value(Scalar::Boolean(b)) => Some(b.to_string()),
        _ => None,
    }
}

/// Parses a map YAML; errors are `invalid_map` naming the key at fault (or the line and column
/// where the YAML stops parsing).
pub fn parse_map_yaml(source: &str) -> Result<MapYaml, MapError> {
    let documents = Yaml::load_from_str(source)
        .map_err(|e| invalid(format!("the map YAML does not parse: {e}")))?;
    // yaml-cpp's LoadFile reads the first document.
    let Some(document) = documents.first() else {
        return Err(invalid("the map YAML is empty"));
    };
    let document = untagged(document);
    if !matches!(document, Yaml::Mapping(_)) {
        return Err(invalid(format!(
            "the map YAML must be a mapping of keys (resolution, origin, ...), got {}",
            shown(document)
        )));
    }
    let get = |key: &str| document.as_mapping_get(key).map(untagged);
    let required =
        |key: &str| get(key).ok_or_else(|| invalid(format!("the map YAML lacks `{key}`")));

    let node = required("resolution")?;
    let resolution = number(node)
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| {
            invalid(format!(
                "`resolution` must be a finite number of metres per cell above 0, got {}",
                shown(node)
            ))
        })?;

    let node = required("origin")?;
    let origin: Option<Vec<f64>> = match node {
        Yaml::Sequence(items) if items.len() == 3 => items.iter().map(number).collect(),
        _ => None,
    };
    let Some([x, y, yaw]) = origin.map(|o| [o[0], o[1], o[2]]) else {
        return Err(invalid(format!(
            "`origin` must be three numbers [x, y, yaw], got {}",
            shown(node)
        )));
    };
    let frame = Frame::new(resolution, Origin { x, y, yaw }).map_err(|_| {
        invalid(format!(
            "`origin` must be three finite numbers [x, y, yaw], got [{x}, {y}, {yaw}]"
        ))
    })?;

    let threshold = |key: &str| -> Result<f64, MapError> {
        let node = required(key)?;
        number(node)
            .filter(|t| (0.0..=1.0).contains(t))
            .ok_or_else(|| {
                invalid(format!(
                    "`{key}` must be a number from 0 to 1, got {}",
                    shown(node)
                ))
            })
    };
    let occupied_thresh = threshold("occupied_thresh")?;
    let free_thresh = threshold("free_thresh")?;
    if free_thresh >= occupied_thresh {
        return Err(invalid(format!(
            "`free_thresh` ({free_thresh}) must be below `occupied_thresh` ({occupied_thresh})"
        )));
    }

    let node = required("negate")?;
    let negate = flag(node).ok_or_else(|| {
        invalid(format!(
            "`negate` must be 0, 1 or a boolean, got {}",
            shown(node)
        ))
    })?;

    let mode = match get("mode") {
        None => Nav2Mode::Trinary,
        Some(node) => match text(node).map(|m| m.to_lowercase()).as_deref() {
            Some("trinary") => Nav2Mode::Trinary,
            Some("scale") => Nav2Mode::Scale,
            Some("raw") => Nav2Mode::Raw,
            _ => {
                return Err(invalid(format!(
                    "unknown `mode` {} (expected trinary, scale or raw)",
                    shown(node)
                )))
            }
        },
    };

    let image = match get("image") {
        None => None,
        Some(node) => match text(node) {
            Some(name) if !name.is_empty() => Some(name),
            _ => {
                return Err(invalid(format!(
                    "`image` must name the image file, got {}",
                    shown(node)
                )))
            }
        },
    };

    Ok(MapYaml {
        image,
        frame,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TESTMAP: &str = "image: testmap.png\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\n\
        negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    fn message(yaml: &str) -> String {
        parse_map_yaml(yaml).unwrap_err().to_string()
    }

    #[test]
    fn nav2s_test_yaml_parses() {
        let yaml = parse_map_yaml(TESTMAP).unwrap();
        assert_eq!(yaml.image.as_deref(), Some("testmap.png"));
        assert_eq!(yaml.frame.resolution(), 0.1);
        assert_eq!(yaml.frame.origin().yaw, 1.0);
        assert!(!yaml.negate);
        assert_eq!((yaml.occupied_thresh, yaml.free_thresh), (0.65, 0.196));
        assert_eq!(yaml.mode, Nav2Mode::Trinary);
    }

    #[test]
    fn negate_and_mode_take_every_spelling_nav2_takes() {
        for (value, negate) in [
            ("1", true),
            ("0", false),
            ("true", true),
            ("yes", true),
            ("Off", false),
            ("'1'", true),
            ("2", true),
        ] {
            let yaml = TESTMAP.replace("negate: 0", &format!("negate: {value}"));
            assert_eq!(parse_map_yaml(&yaml).unwrap().negate, negate, "{value}");
        }
        for (value, mode) in [
            ("scale", Nav2Mode::Scale),
            ("Raw", Nav2Mode::Raw),
            ("TRINARY", Nav2Mode::Trinary),
        ] {
            let yaml = format!("{TESTMAP}mode: {value}\n");
            assert_eq!(parse_map_yaml(&yaml).unwrap().mode, mode);
        }
        // Quoted numbers and integers are numbers, as yaml-cpp converts them; other keys are
        // ignored.
        let yaml = TESTMAP
            .replace("resolution: 0.1", "resolution: '0.1'")
            .replace("[2.0, 3.0, 1.0]", "[2, 3, 1]")
            + "unknown_key: whatever\n";
        let parsed = parse_map_yaml(&yaml).unwrap();
        assert_eq!(parsed.frame.resolution(), 0.1);
        assert_eq!(parsed.frame.origin().x, 2.0);
    }

    #[test]
    fn every_fault_names_its_key() {
        assert!(message("image: [").starts_with("the map YAML does not parse"));
        assert!(message("").starts_with("the map YAML is empty"));
        assert!(message("- 1\n- 2\n").starts_with("the map YAML must be a mapping"));
        for key in [
            "resolution",
            "origin",
            "occupied_thresh",
            "free_thresh",
            "negate",
        ] {
            let yaml: String = TESTMAP
                .lines()
                .filter(|l| !l.starts_with(key))
                .map(|l| format!("{l}\n"))
                .collect();
            assert_eq!(message(&yaml), format!("the map YAML lacks `{key}`"));
        }
        for (from, to, start) in [
            ("0.1", "0", "`resolution` must be"),
            ("0.1", "-0.1", "`resolution` must be"),
            ("0.1", ".inf", "`resolution` must be"),
            ("0.1", "abc", "`resolution` must be"),
            (
                "[2.0, 3.0, 1.0]",
                "[2.0, 3.0]",
                "`origin` must be three numbers",
            ),
            (
                "[2.0, 3.0, 1.0]",
                "[2.0, x, 1.0]",
                "`origin` must be three numbers",
            ),
            ("[2.0, 3.0, 1.0]", "2.0", "`origin` must be three numbers"),
            (
                "[2.0, 3.0, 1.0]",
                "[2.0, .nan, 1.0]",
                "`origin` must be three finite",
            ),
            (
                "0.65",
                "1.5",
                "`occupied_thresh` must be a number from 0 to 1",
            ),
            (
                "0.196",
                "-0.1",
                "`free_thresh` must be a number from 0 to 1",
            ),
            ("0.196", "0.65", "`free_thresh` (0.65) must be below"),
            (
                "negate: 0",
                "negate: maybe",
                "`negate` must be 0, 1 or a boolean",
            ),
            (
                "image: testmap.png",
                "image: ''",
                "`image` must name the image file",
            ),
        ] {
            let yaml = TESTMAP.replacen(from, to, 1);
            let got = message(&yaml);
            assert!(got.starts_with(start), "{to}: {got}");
        }
        assert!(message(&format!("{TESTMAP}mode: fancy\n")).starts_with("unknown `mode` \"fancy\""));
        assert!(message(&format!("{TESTMAP}mode:\n")).starts_with("unknown `mode` null"));
    }
}
