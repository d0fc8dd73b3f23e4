//! The JSON a README shows under an example, with its elisions, and how an answer is held to it
//! (`tests/readme_examples.rs` states the convention).
//!
//! A shown answer is JSON in which `...` may stand for any number of object members or array
//! items (`{"id": "3b56", ...}`, `[{"x": 0}, ..., {"x": 19}]`, `[...]`, `{...}`) or for a whole
//! value. Numbers are compared to the digits shown: the answer's number must equal the shown one,
//! or round to it at the shown number of decimals (`34.485` stands for 34.48528137423857).
//! Timing members (names ending in `_time_us` or `_ms`, or holding `latency`) are ignored on
//! both sides: they may be shown or not, and their values are not compared.

use serde_json::Value;

/// A shown value.
#[derive(Debug, Clone)]
pub enum Shown {
    /// `...` in a value's place: anything.
    Any,
    Null,
    Bool(bool),
    /// The number as written, so that its digits can be compared.
    Number(String),
    String(String),
    /// Items, `None` for a `...` between them.
    Array(Vec<Option<Shown>>),
    /// Members in order, and whether a `...` allows members not shown.
    Object(Vec<(String, Shown)>, bool),
}

/// Whether an object member is a timing, which is never compared.
pub fn is_timing(key: &str) -> bool {
    key.ends_with("_time_us") || key.ends_with("_ms") || key.contains("latency")
}

/// Parses a shown answer; `Err` says where it is not shown JSON.
pub fn parse(text: &str) -> Result<Shown, String> {
    let mut parser = Parser {
        text: text.as_bytes(),
        at: 0,
    };
    let value = parser.value()?;
    parser.space();
    if parser.at != text.len() {
        return Err(format!(
            "unexpected text after the JSON at byte {}: {:?}",
            parser.at,
            &text[parser.at..]
        ));
    }
    Ok(value)
}

struct Parser<'a> {
    text: &'a [u8],
    at: usize,
}

impl Parser<'_> {
    fn space(&mut self) {
        while self.at < self.text.len() && self.text[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
    }

    fn eat(&mut self, token: &str) -> bool {
        self.space();
        if self.text[self.at..].starts_with(token.as_bytes()) {
            self.at += token.len();
            true
        } else {
            false
        }
    }

    fn fail<T>(&self, expected: &str) -> Result<T, String> {
        let rest = String::from_utf8_lossy(&self.text[self.at..]);
        Err(format!(
            "expected {expected} at byte {}: {:?}",
            self.at,
            rest.chars().take(40).collect::<String>()
        ))
    }

    fn value(&mut self) -> Result<Shown, String> {
        self.space();
        if self.eat("...") {
            return Ok(Shown::Any);
        }
        if self.eat("{") {
            return self.object();
        }
        if self.eat("[") {
            return self.array();
        }
        if self.eat("null") {
            return Ok(Shown::Null);
        }
        if self.eat("true") {
            return Ok(Shown::Bool(true));
        }
        if self.eat("false") {
            return Ok(Shown::Bool(false));
        }
        if self.text.get(self.at) == Some(&b'"') {
            return self.string().map(Shown::String);
        }
        let start = self.at;
        while self.at < self.text.len() && b"+-.0123456789eE".contains(&self.text[self.at]) {
            self.at += 1;
        }
        if self.at == start {
            return self.fail("a value");
        }
        let number = String::from_utf8_lossy(&self.text[start..self.at]).into_owned();
        match number.parse::<f64>() {
            Ok(_) => Ok(Shown::Number(number)),
            Err(_) => Err(format!("{number:?} is not a number")),
        }
    }

    fn string(&mut self) -> Result<String, String> {
        let start = self.at;
        self.at += 1;
        while self.at < self.text.len() && self.text[self.at] != b'"' {
            self.at += if self.text[self.at] == b'\\' { 2 } else { 1 };
        }
        if self.at >= self.text.len() {
            return self.fail("the end of a string");
        }
        self.at += 1;
        let raw = String::from_utf8_lossy(&self.text[start..self.at]);
        serde_json::from_str(&raw).map_err(|e| format!("string {raw}: {e}"))
    }

    fn object(&mut self) -> Result<Shown, String> {
        let (mut members, mut open) = (Vec::new(), false);
        if self.eat("}") {
            return Ok(Shown::Object(members, open));
        }
        loop {
            if self.eat("...") {
                open = true;
            } else {
                self.space();
                if self.text.get(self.at) != Some(&b'"') {
                    return self.fail("a member name or `...`");
                }
                let key = self.string()?;
                if !self.eat(":") {
                    return self.fail("`:`");
                }
                members.push((key, self.value()?));
            }
            if self.eat("}") {
                return Ok(Shown::Object(members, open));
            }
            if !self.eat(",") {
                return self.fail("`,` or `}`");
            }
        }
    }

    fn array(&mut self) -> Result<Shown, String> {
        let mut items = Vec::new();
        if self.eat("]") {
            return Ok(Shown::Array(items));
        }
        loop {
            items.push(match self.eat("...") {
                true => None,
                false => Some(self.value()?),
            });
            if self.eat("]") {
                return Ok(Shown::Array(items));
            }
            if !self.eat(",") {
                return self.fail("`,` or `]`");
            }
        }
    }
}

/// Whether `actual` is what `shown` shows; `Err` names the first difference by its path
/// (`stats.path_cost`, `items[2].plan`).
pub fn compare(shown: &Shown, actual: &Value, path: &str) -> Result<(), String> {
    let differ = |what: String| {
        Err(format!(
            "{}: {what}",
            if path.is_empty() { "$" } else { path }
        ))
    };
    match (shown, actual) {
        (Shown::Any, _) => Ok(()),
        (Shown::Null, Value::Null) => Ok(()),
        (Shown::Bool(a), Value::Bool(b)) if a == b => Ok(()),
        (Shown::String(a), Value::String(b)) if a == b => Ok(()),
        (Shown::Number(text), Value::Number(n)) => match n.as_f64() {
            Some(n) if number_matches(text, n) => Ok(()),
            _ => differ(format!("shown {text}, answered {n}")),
        },
        (Shown::Array(items), Value::Array(values)) => array(items, values, path),
        (Shown::Object(members, open), Value::Object(map)) => {
            for (key, value) in members {
                if is_timing(key) {
                    continue;
                }
                match map.get(key) {
                    None => return differ(format!("shown member {key:?} is not in the answer")),
                    Some(v) => compare(value, v, &format!("{path}.{key}"))?,
                }
            }
            if !open {
                let shown: Vec<&str> = members.iter().map(|(k, _)| k.as_str()).collect();
                if let Some(extra) = map
                    .keys()
                    .find(|k| !is_timing(k) && !shown.contains(&k.as_str()))
                {
                    return differ(format!(
                        "the answer has member {extra:?} = {}, which is not shown (and no `...`)",
                        map[extra]
                    ));
                }
            }
            Ok(())
        }
        (shown, actual) => differ(format!("shown {}, answered {actual}", describe(shown))),
    }
}

/// The shown number `text` against the answered `n`: equal, or equal at the shown decimals.
fn number_matches(text: &str, n: f64) -> bool {
    if text.parse::<f64>().ok() == Some(n) {
        return true;
    }
    match text.split_once('.') {
        Some((_, decimals)) if !text.contains(['e', 'E']) => {
            format!("{n:.*}", decimals.len()) == text
        }
        _ => false,
    }
}

/// Items against values: without `...`, one for one; with it, the shown runs in order, the first
/// at the start and the last at the end unless a `...` stands there.
fn array(items: &[Option<Shown>], values: &[Value], path: &str) -> Result<(), String> {
    let runs: Vec<Vec<&Shown>> = items
        .split(Option::is_none)
        .map(|run| run.iter().flatten().collect())
        .collect();
    if runs.len() == 1 {
        if runs[0].len() != values.len() {
            return Err(format!(
                "{path}: shown {} items, answered {}: {}",
                runs[0].len(),
                values.len(),
                Value::Array(values.to_vec())
            ));
        }
        for (i, (item, value)) in runs[0].iter().zip(values).enumerate() {
            compare(item, value, &format!("{path}[{i}]"))?;
        }
        return Ok(());
    }
    let at = |run: &[&Shown], start: usize| {
        run.iter().enumerate().try_for_each(|(k, item)| {
            compare(item, &values[start + k], &format!("{path}[{}]", start + k))
        })
    };
    let (first, last) = (&runs[0], &runs[runs.len() - 1]);
    if first.len() + last.len() > values.len() {
        return Err(format!(
            "{path}: the answer has only {} items",
            values.len()
        ));
    }
    at(first, 0)?;
    at(last, values.len() - last.len())?;
    let mut from = first.len();
    let end = values.len() - last.len();
    for run in &runs[1..runs.len() - 1] {
        let found = (from..=end.saturating_sub(run.len())).find(|&s| at(run, s).is_ok());
        match found {
            Some(s) => from = s + run.len(),
            None => return Err(format!("{path}: a shown run of items is not in the answer")),
        }
    }
    Ok(())
}

fn describe(shown: &Shown) -> String {
    match shown {
        Shown::Any => "...".into(),
        Shown::Null => "null".into(),
        Shown::Bool(b) => b.to_string(),
        Shown::Number(n) => n.clone(),
        Shown::String(s) => format!("{s:?}"),
        Shown::Array(_) => "an array".into(),
        Shown::Object(..) => "an object".into(),
    }
}
