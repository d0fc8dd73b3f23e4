//! Parsers for the three map formats the service accepts: Moving AI `.map` text, JSON rows of
//! characters, and the paper's 0/1 matrix.
//!
//! Every parser checks the size against [`MapLimits`] before it reads a single row, so an
//! oversized upload costs nothing beyond reading its header.

use super::{Frame, FrameError, Grid, MapData, Origin};
use std::borrow::Cow;

/// How many characters of a client's string an error message quotes back.
pub const QUOTED_CHARS: usize = 100;

/// `text` as an error message may quote it: unchanged up to [`QUOTED_CHARS`] characters, else
/// its first ones followed by `…(N bytes)`.
///
/// Messages echo what the client sent (an unknown name, a header line, a map id) so that the
/// mistake is visible; without a bound a 90 MB one-line map came back as a 90 MB error body.
/// Every message that quotes client input goes through here.
pub fn shorten(text: &str) -> Cow<'_, str> {
    shorten_to(text, QUOTED_CHARS)
}

/// [`shorten`] with another bound, for messages that are partly ours and partly quoted input.
pub fn shorten_to(text: &str, chars: usize) -> Cow<'_, str> {
    match text.char_indices().nth(chars) {
        None => Cow::Borrowed(text),
        Some((end, _)) => Cow::Owned(format!("{}…({} bytes)", &text[..end], text.len())),
    }
}

/// Why a map was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MapError {
    /// The text or matrix is malformed; `row` and `column` (0-based, in map coordinates: the row
    /// is `y`, the column is `x`) point at the first offending cell when there is one.
    #[error("{}", describe_invalid(*row, *column, reason))]
    Invalid {
        /// The map row (`y`) where the problem is, if it is in a row.
        row: Option<u32>,
        /// The column (`x`) where the problem is, if it is at a cell.
        column: Option<u32>,
        /// What is wrong, in words.
        reason: String,
    },
    /// The map has more cells than the configured limit.
    #[error("map of {width} x {height} = {cells} cells exceeds the limit of {max_cells} cells")]
    TooLarge {
        /// Declared width.
        width: u64,
        /// Declared height.
        height: u64,
        /// `width * height`.
        cells: u64,
        /// The configured limit.
        max_cells: u64,
    },
}

fn describe_invalid(row: Option<u32>, column: Option<u32>, reason: &str) -> String {
    match (row, column) {
        (Some(r), Some(c)) => format!("row {r}, column {c}: {reason}"),
        (Some(r), None) => format!("row {r}: {reason}"),
        _ => reason.to_string(),
    }
}

impl MapError {
    /// An invalid map whose fault is not at a cell: a key, a header, a byte of an image.
    pub fn invalid(reason: impl Into<String>) -> Self {
        Self::header(reason)
    }

    fn at(row: usize, column: Option<usize>, reason: impl Into<String>) -> Self {
        MapError::Invalid {
            row: Some(row as u32),
            column: column.map(|c| c as u32),
            reason: reason.into(),
        }
    }

    fn header(reason: impl Into<String>) -> Self {
        MapError::Invalid {
            row: None,
            column: None,
            reason: reason.into(),
        }
    }
}

/// Limits applied while parsing.
#[derive(Debug, Clone, Copy)]
pub struct MapLimits {
    /// Largest accepted `width * height`.
    pub max_cells: u64,
}

impl Default for MapLimits {
    /// 8192 × 8192 cells, the largest map the service is specified to plan on.
    fn default() -> Self {
        Self {
            max_cells: 8192 * 8192,
        }
    }
}

impl MapLimits {
    /// The size as `u32`s, or why it is refused: zero, or over the limit.
    pub(crate) fn check(&self, width: u64, height: u64) -> Result<(u32, u32), MapError> {
        if width == 0 || height == 0 {
            return Err(MapError::header(format!(
                "map has zero size ({width} x {height})"
            )));
        }
        let cells = width.saturating_mul(height);
        if cells > self.max_cells || width > u32::MAX as u64 / 4 || height > u32::MAX as u64 / 4 {
            return Err(MapError::TooLarge {
                width,
                height,
                cells,
                max_cells: self.max_cells,
            });
        }
        Ok((width as u32, height as u32))
    }
}

/// Whether a map character is free, blocked, or not a map character at all.
///
/// Moving AI: `.` `G` `S` are passable; `@` `O` `T` `W` are not (water cannot be entered from
/// land). `#` is also accepted as blocked, the common ASCII-art convention.
fn classify(ch: u8) -> Option<bool> {
    match ch {
        b'.' | b'G' | b'S' => Some(true),
        b'@' | b'O' | b'T' | b'W' | b'#' => Some(false),
        _ => None,
    }
}

fn unknown_char(row: usize, column: usize, ch: u8) -> MapError {
    let shown = if ch.is_ascii_graphic() || ch == b' ' {
        format!("'{}'", ch as char)
    } else {
        format!("byte 0x{ch:02x}")
    };
    MapError::at(
        row,
        Some(column),
        format!("unknown map character {shown} (free: . G S; blocked: @ O T W #)"),
    )
}

/// Fills one grid row from its characters, reporting the first bad one.
fn fill_row(grid: &mut Grid, y: usize, line: &[u8]) -> Result<(), MapError> {
    let width = grid.width() as usize;
    if line.len() != width {
        return Err(MapError::at(
            y,
            None,
            format!("has {} cells, expected {width}", line.len()),
        ));
    }
    for (x, &ch) in line.iter().enumerate() {
        match classify(ch) {
            Some(true) => grid.set_free(x as u32, y as u32, true),
            Some(false) => {}
            None => return Err(unknown_char(y, x, ch)),
        }
    }
    Ok(())
}

/// The one map type of Moving AI's grid benchmarks — every `.map` file of the benchmark sets
/// says `type octile` — and the one this service plans on: 8-connected, diagonals cost √2.
const MOVINGAI_TYPE: &str = "octile";

/// Parses a Moving AI `.map` file: `type octile`, `height H`, `width W`, `map`, then H rows of W
/// characters. LF and CRLF line endings are accepted; trailing blank lines are ignored.
///
/// Each header line may appear once (a repeated `height` has no right value to pick), and the
/// `type`, when given, must be `octile`. The optional frame lines of
/// [`parse_movingai_map`] are read and checked but not returned: scenario runs plan in cells.
pub fn parse_movingai(text: &str, limits: &MapLimits) -> Result<Grid, MapError> {
    parse_movingai_framed(text, limits).map(|(grid, _)| grid)
}

/// [`parse_movingai`] for an upload: the header may also place the map in the world with
/// `resolution R` (metres per cell) and `origin X Y YAW` (the pose of the lower-left corner, as
/// a Nav2 YAML's `origin`), both or neither — lines that Moving AI's own tools do not write.
pub fn parse_movingai_map(text: &str, limits: &MapLimits) -> Result<MapData, MapError> {
    let (grid, frame) = parse_movingai_framed(text, limits)?;
    Ok(MapData::from_grid(grid).with_frame(frame))
}

fn parse_movingai_framed(
    text: &str,
    limits: &MapLimits,
) -> Result<(Grid, Option<Frame>), MapError> {
    // One final line ending is a terminator, not an empty row.
    let text = text.strip_suffix('\n').unwrap_or(text);
    let mut lines = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l));
    let (mut kind, mut width, mut height) = (None, None, None);
    let (mut resolution, mut origin) = (None, None);
    loop {
        let Some(line) = lines.next() else {
            return Err(MapError::header("header ends before the `map` line"));
        };
        let words: Vec<&str> = line.split_whitespace().take(5).collect();
        match words.as_slice() {
            ["type", v] => {
                set_once(&mut kind, "type", *v)?;
                if *v != MOVINGAI_TYPE {
                    return Err(MapError::header(format!(
                        "map type {:?} is not supported (expected `type {MOVINGAI_TYPE}`)",
                        shorten(v)
                    )));
                }
            }
            ["height", v] => set_once(&mut height, "height", parse_dimension("height", v)?)?,
            ["width", v] => set_once(&mut width, "width", parse_dimension("width", v)?)?,
            ["resolution", v] => set_once(
                &mut resolution,
                "resolution",
                parse_number("resolution", v)?,
            )?,
            ["origin", x, y, yaw] => {
                let origin_value = Origin {
                    x: parse_number("origin", x)?,
                    y: parse_number("origin", y)?,
                    yaw: parse_number("origin", yaw)?,
                };
                set_once(&mut origin, "origin", origin_value)?
            }
            ["origin", ..] => {
                return Err(MapError::header(format!(
                    "`origin` takes three numbers, x y yaw; got {:?}",
                    shorten(line)
                )))
            }
            ["map"] => break,
            [] => {}
            _ => {
                return Err(MapError::header(format!(
                    "unexpected header line {:?} (expected `type`, `height`, `width`, \
                     `resolution`, `origin`, `map`)",
                    shorten(line)
                )))
            }
        }
    }
    let frame = match (resolution, origin) {
        (None, None) => None,
        (Some(resolution), Some(origin)) => Some(Frame::new(resolution, origin).map_err(|e| {
            MapError::header(match e {
                FrameError::Resolution(r) => format!(
                    "`resolution` must be a finite number of metres per cell above 0, got {r}"
                ),
                FrameError::Origin(..) => "`origin` must be three finite numbers".to_string(),
            })
        })?),
        _ => {
            return Err(MapError::header(
                "give both `resolution` and `origin`, or neither",
            ))
        }
    };
    let (Some(width), Some(height)) = (width, height) else {
        return Err(MapError::header("header lacks `height` or `width`"));
    };
    let (width, height) = limits.check(width, height)?;
    let mut grid = Grid::blocked(width, height);
    let mut rows = 0usize;
    for line in lines {
        if rows == height as usize {
            if line.trim().is_empty() {
                continue;
            }
            return Err(MapError::at(
                rows,
                None,
                format!("the header says {height} rows but there are more"),
            ));
        }
        fill_row(&mut grid, rows, line.as_bytes())?;
        rows += 1;
    }
    if rows < height as usize {
        return Err(MapError::at(
            rows,
            None,
            format!("the header says {height} rows but the map has {rows}"),
        ));
    }
    Ok((grid, frame))
}

fn parse_number(name: &str, value: &str) -> Result<f64, MapError> {
    value.parse::<f64>().map_err(|_| {
        MapError::header(format!(
            "`{name}` must be a number, got {:?}",
            shorten(value)
        ))
    })
}

/// Stores a header value, refusing a second line for the same key.
fn set_once<T>(slot: &mut Option<T>, name: &str, value: T) -> Result<(), MapError> {
    if slot.is_some() {
        return Err(MapError::header(format!(
            "the header gives `{name}` more than once"
        )));
    }
    *slot = Some(value);
    Ok(())
}

fn parse_dimension(name: &str, value: &str) -> Result<u64, MapError> {
    match value.parse::<u64>() {
        Ok(v) => Ok(v),
        // Too many digits for a u64 is still a size, and far over any limit.
        Err(_) if value.bytes().all(|b| b.is_ascii_digit()) => Ok(u64::MAX),
        Err(_) => Err(MapError::header(format!(
            "`{name}` is not a whole number: {:?}",
            shorten(value)
        ))),
    }
}

/// Parses rows of map characters, one string per row (the JSON `{"rows": [...]}` form).
pub fn parse_rows<S: AsRef<str>>(rows: &[S], limits: &MapLimits) -> Result<Grid, MapError> {
    let width = rows.first().map_or(0, |r| r.as_ref().len()) as u64;
    let (width, height) = limits.check(width, rows.len() as u64)?;
    let mut grid = Grid::blocked(width, height);
    for (y, row) in rows.iter().enumerate() {
        fill_row(&mut grid, y, row.as_ref().as_bytes())?;
    }
    Ok(grid)
}

/// Parses the paper's 0/1 matrix R (0 free, 1 obstacle), one inner array per row.
pub fn parse_cells<R: AsRef<[u8]>>(cells: &[R], limits: &MapLimits) -> Result<Grid, MapError> {
    let width = cells.first().map_or(0, |r| r.as_ref().len()) as u64;
    let (width, height) = limits.check(width, cells.len() as u64)?;
    let mut grid = Grid::blocked(width, height);
    for (y, row) in cells.iter().enumerate() {
        let row = row.as_ref();
        if row.len() != width as usize {
            return Err(MapError::at(
                y,
                None,
                format!("has {} cells, expected {width}", row.len()),
            ));
        }
        for (x, &value) in row.iter().enumerate() {
            match value {
                0 => grid.set_free(x as u32, y as u32, true),
                1 => {}
                other => {
                    return Err(MapError::at(
                        y,
                        Some(x),
                        format!("cell value {other} is neither 0 (free) nor 1 (obstacle)"),
                    ))
                }
            }
        }
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;

    const LIMITS: MapLimits = MapLimits { max_cells: 1000 };

    #[test]
    fn movingai_with_crlf_and_all_characters() {
        let text = "type octile\r\nheight 2\r\nwidth 4\r\nmap\r\n.GS@\r\nOTW.\r\n";
        let grid = parse_movingai(text, &LIMITS).unwrap();
        assert_eq!((grid.width(), grid.height()), (4, 2));
        assert_eq!(grid.free_cells(), 4);
        assert!(grid.is_free(Cell::new(2, 0)));
        assert!(!grid.is_free(Cell::new(3, 0)));
        assert!(grid.is_free(Cell::new(3, 1)));
    }

    #[test]
    fn movingai_errors_name_row_and_column() {
        let bad_char = "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n";
        assert_eq!(
            parse_movingai(bad_char, &LIMITS).unwrap_err(),
            MapError::Invalid {
                row: Some(1),
                column: Some(1),
                reason: "unknown map character 'x' (free: . G S; blocked: @ O T W #)".into()
            }
        );
        let ragged = "type octile\nheight 2\nwidth 3\nmap\n...\n..\n";
        assert!(matches!(
            parse_movingai(ragged, &LIMITS),
            Err(MapError::Invalid {
                row: Some(1),
                column: None,
                ..
            })
        ));
        let short = "type octile\nheight 3\nwidth 3\nmap\n...\n...\n";
        assert!(matches!(
            parse_movingai(short, &LIMITS),
            Err(MapError::Invalid { row: Some(2), .. })
        ));
        let long = "type octile\nheight 1\nwidth 3\nmap\n...\n...\n";
        assert!(matches!(
            parse_movingai(long, &LIMITS),
            Err(MapError::Invalid { row: Some(1), .. })
        ));
        let zero = "type octile\nheight 0\nwidth 3\nmap\n";
        assert!(matches!(
            parse_movingai(zero, &LIMITS),
            Err(MapError::Invalid { row: None, .. })
        ));
    }

    #[test]
    fn repeated_header_lines_are_refused() {
        for (text, name) in [
            (
                "type octile\nheight 2\nwidth 3\nheight 1\nmap\n...\n",
                "height",
            ),
            (
                "type octile\nwidth 3\nheight 1\nwidth 3\nmap\n...\n",
                "width",
            ),
            (
                "type octile\nheight 1\ntype octile\nwidth 3\nmap\n...\n",
                "type",
            ),
        ] {
            assert_eq!(
                parse_movingai(text, &LIMITS).unwrap_err(),
                MapError::Invalid {
                    row: None,
                    column: None,
                    reason: format!("the header gives `{name}` more than once"),
                },
                "{text:?}"
            );
        }
    }

    #[test]
    fn only_the_octile_type_is_accepted() {
        for kind in ["octagonal", "Octile", "tile", "octile-corner", "4"] {
            let text = format!("type {kind}\nheight 1\nwidth 3\nmap\n...\n");
            assert_eq!(
                parse_movingai(&text, &LIMITS).unwrap_err().to_string(),
                format!("map type \"{kind}\" is not supported (expected `type octile`)")
            );
        }
        // `type` without a value, or with two, is not a type line at all.
        for line in ["type", "type octile extra"] {
            let text = format!("{line}\nheight 1\nwidth 3\nmap\n...\n");
            let error = parse_movingai(&text, &LIMITS).unwrap_err().to_string();
            assert!(error.starts_with("unexpected header line"), "{error}");
        }
        // The type line stays optional, in any position before `map`.
        for text in [
            "height 1\nwidth 3\nmap\n...\n",
            "height 1\nwidth 3\ntype octile\nmap\n...\n",
        ] {
            assert_eq!(parse_movingai(text, &LIMITS).unwrap().free_cells(), 3);
        }
    }

    #[test]
    fn quoted_input_is_shortened() {
        assert_eq!(shorten("short"), "short");
        let exact = "é".repeat(QUOTED_CHARS);
        assert_eq!(shorten(&exact), exact);
        let long = format!("{exact}tail");
        assert_eq!(shorten(&long), format!("{exact}…({} bytes)", long.len()));
        let line = ".".repeat(1 << 20);
        let error = parse_movingai(&line, &LIMITS).unwrap_err().to_string();
        assert!(error.len() < 300, "{} bytes", error.len());
        assert!(error.contains("(1048576 bytes)"), "{error}");
    }

    #[test]
    fn absurd_header_sizes_are_too_large_not_malformed() {
        let text = "type octile\nheight 99999999999999999999\nwidth 3\nmap\n";
        assert!(matches!(
            parse_movingai(text, &LIMITS),
            Err(MapError::TooLarge { .. })
        ));
    }

    #[test]
    fn size_is_checked_from_the_header_alone() {
        let text = "type octile\nheight 100\nwidth 100\nmap\nthese rows are never read";
        assert!(matches!(
            parse_movingai(text, &LIMITS),
            Err(MapError::TooLarge { cells: 10_000, .. })
        ));
    }

    #[test]
    fn rows_and_cells_agree() {
        let a = parse_rows(&["..#", "@.."], &LIMITS).unwrap();
        let b = parse_cells(&[vec![0, 0, 1], vec![1, 0, 0]], &LIMITS).unwrap();
        assert_eq!(a, b);
        assert!(matches!(
            parse_cells(&[vec![0, 2]], &LIMITS),
            Err(MapError::Invalid {
                row: Some(0),
                column: Some(1),
                ..
            })
        ));
        assert!(matches!(
            parse_rows::<&str>(&[], &LIMITS),
            Err(MapError::Invalid { .. })
        ));
    }
}
