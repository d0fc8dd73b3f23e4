//! The band above the map: the title, and the legend with its entries laid out in rows.

use super::costs::{inscribed_paint, level_paint, unknown_paint, LEVELS};
use super::format::{escape, num};
use super::layout::{
    text_px, ENDPOINT_PX, LEGEND_FONT_PX, LEGEND_ROW_PX, MARGIN_PX, MIN_TITLE_FONT_PX, SWATCH_PX,
    TITLE_FONT_PX,
};
use super::style::{
    backward_shape, endpoint_paint, forward_shape, Style, BACKWARD, FORWARD, GOAL, PATH, START,
    TEXT,
};
use std::fmt::Write as _;

/// The legend's entries, in drawing order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Item {
    Start,
    Goal,
    Forward,
    Backward,
    Path,
    Smoothed,
    /// The graded cost bands, a stepped swatch from cheap to costly.
    Cost,
    Inscribed,
    Unknown,
}

impl Item {
    /// The entry's name; the path is the "raw path" when a smoothed curve is shown too.
    fn label(self, with_curve: bool) -> &'static str {
        match self {
            Item::Path if with_curve => "raw path",
            Item::Start => "start",
            Item::Goal => "goal",
            Item::Forward => "forward expanded",
            Item::Backward => "backward expanded",
            Item::Path => "path",
            Item::Smoothed => "smoothed curve",
            Item::Cost => "cost",
            Item::Inscribed => "inscribed",
            Item::Unknown => "unknown",
        }
    }
}

/// Legend entries placed left to right, wrapping to a new row when the picture is too
/// narrow: each entry's left edge in pixels and its row, and the number of rows.
pub(super) fn legend_layout(items: &[Item], width_px: f64) -> (Vec<(Item, f64, usize)>, usize) {
    let gap = 14.0;
    let (mut x, mut row) = (MARGIN_PX, 0);
    let mut placed = Vec::with_capacity(items.len());
    let with_curve = items.contains(&Item::Smoothed);
    for &item in items {
        let item_w = SWATCH_PX + 5.0 + text_px(item.label(with_curve), LEGEND_FONT_PX);
        if x > MARGIN_PX && x + item_w > width_px - MARGIN_PX {
            (x, row) = (MARGIN_PX, row + 1);
        }
        placed.push((item, x, row));
        x += item_w + gap;
    }
    let rows = if placed.is_empty() { 0 } else { row + 1 };
    (placed, rows)
}

/// The title in the top row of the band, shrunk (down to 8 px, then squeezed) to fit.
pub(super) fn draw_title(
    out: &mut String,
    title: &str,
    width_px: f64,
    y_px: f64,
    origin: (f64, f64),
    px: f64,
) {
    let avail = width_px - 2.0 * MARGIN_PX;
    let natural = text_px(title, TITLE_FONT_PX);
    let font = if natural <= avail {
        TITLE_FONT_PX
    } else {
        (TITLE_FONT_PX * avail / natural).max(MIN_TITLE_FONT_PX)
    };
    let squeeze = if text_px(title, font) > avail {
        format!(
            r#" textLength="{}" lengthAdjust="spacingAndGlyphs""#,
            num(avail * px)
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        out,
        r#"<text id="caption" x="{}" y="{}" font-family="sans-serif" font-size="{}" fill="{TEXT}"{squeeze}>{}</text>"#,
        num(origin.0 + MARGIN_PX * px),
        num(origin.1 + (y_px + 16.0) * px),
        num(font * px),
        escape(title),
    );
}

/// The legend rows starting `y0_px` band pixels below the picture's top-left corner `origin`,
/// `px` cell units a band pixel: a swatch drawn like the item on the map (its line widths in
/// band pixels), then its name.
pub(super) fn draw_legend(
    out: &mut String,
    placed: &[(Item, f64, usize)],
    style: &Style,
    y0_px: f64,
    origin: (f64, f64),
    px: f64,
) {
    // The map's line widths are in cell units; the swatches draw them in band pixels.
    let band = style.scaled_to(px);
    let style = &band;
    let with_curve = placed.iter().any(|&(item, ..)| item == Item::Smoothed);
    let x = |x_px: f64| num(origin.0 + x_px * px);
    let y = |y_px: f64| num(origin.1 + y_px * px);
    let _ = writeln!(
        out,
        r#"<g id="legend" font-family="sans-serif" font-size="{}">"#,
        num(LEGEND_FONT_PX * px)
    );
    for &(item, left, row) in placed {
        let cy = y0_px + (row as f64 + 0.5) * LEGEND_ROW_PX;
        let cx = left + SWATCH_PX / 2.0;
        let square = |paint: String| {
            format!(
                r#"<rect x="{}" y="{}" width="{}" height="{}" {paint}/>"#,
                x(cx - 6.0),
                y(cy - 6.0),
                num(12.0 * px),
                num(12.0 * px)
            )
        };
        let line = format!("M{} {}h{}", x(left), y(cy), num(SWATCH_PX * px));
        let swatch = match item {
            Item::Start | Item::Goal => format!(
                r#"<circle cx="{}" cy="{}" r="{}" {}/>"#,
                x(cx),
                y(cy),
                num(ENDPOINT_PX / 2.0 * px),
                endpoint_paint(if item == Item::Start { START } else { GOAL }, px),
            ),
            Item::Forward | Item::Backward if style.markers => {
                let shape = if item == Item::Forward {
                    forward_shape(FORWARD)
                } else {
                    backward_shape(BACKWARD)
                };
                // The map's marker shape, 14 px per unit box.
                format!(
                    r#"<g transform="translate({} {}) scale({})">{shape}</g>"#,
                    x(cx),
                    y(cy),
                    num(7.0 * px)
                )
            }
            Item::Forward => square(Style::run_paint(FORWARD)),
            Item::Backward => square(Style::run_paint(BACKWARD)),
            Item::Path => {
                let mut s = format!(
                    r#"<path d="{line}" fill="none" stroke="{PATH}" stroke-width="{}"{}/>"#,
                    num(style.path_w),
                    style.path_dashes()
                );
                if style.vertex_dots {
                    let _ = write!(
                        s,
                        r#"<circle cx="{}" cy="{}" r="{}" fill="{PATH}"/>"#,
                        x(cx),
                        y(cy),
                        num(2.25 * px)
                    );
                }
                s
            }
            Item::Smoothed => format!(r#"<path d="{line}" fill="none" {}/>"#, style.curve_paint()),
            Item::Cost => {
                // One step per band across the swatch, each as dark as that band on the map.
                let step = SWATCH_PX / LEVELS as f64;
                (1..=LEVELS)
                    .map(|level| {
                        format!(
                            r#"<rect x="{}" y="{}" width="{}" height="{}" {}/>"#,
                            x(left + (level - 1) as f64 * step),
                            y(cy - 6.0),
                            num(step * px),
                            num(12.0 * px),
                            level_paint(level)
                        )
                    })
                    .collect()
            }
            Item::Inscribed => square(inscribed_paint()),
            Item::Unknown => square(unknown_paint()),
        };
        let _ = writeln!(
            out,
            r#"{swatch}<text x="{}" y="{}" fill="{TEXT}">{}</text>"#,
            x(left + SWATCH_PX + 5.0),
            y(cy + 4.0),
            item.label(with_curve)
        );
    }
    out.push_str("</g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::layout::MIN_WIDTH_PX;

    #[test]
    fn the_legend_wraps_inside_the_picture() {
        let items = [
            Item::Start,
            Item::Goal,
            Item::Forward,
            Item::Backward,
            Item::Path,
            Item::Smoothed,
        ];
        let (placed, rows) = legend_layout(&items, MIN_WIDTH_PX);
        assert!(rows > 1);
        assert_eq!(placed.len(), items.len());
        for &(item, left, row) in &placed {
            assert!(row < rows);
            let right = left + SWATCH_PX + 5.0 + text_px(item.label(true), LEGEND_FONT_PX);
            assert!(
                left >= MARGIN_PX && right <= MIN_WIDTH_PX - MARGIN_PX,
                "{item:?}"
            );
        }
        assert_eq!(legend_layout(&items, 2000.0).1, 1);
    }
}
