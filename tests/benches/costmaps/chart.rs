//! A log-log chart in plain text, to paste into the README beside the table it comes from: a
//! few series of (cells, milliseconds) points, one decade of time every four rows, and a dotted
//! guide of slope one (time proportional to cells) so that growth faster or slower than linear
//! shows at a glance.

/// One series: its points and the character that marks them.
pub struct Series {
    /// The mark; where two series meet, `*` is drawn.
    pub mark: char,
    /// What it shows, for the legend.
    pub label: &'static str,
    /// (cells, milliseconds), both positive.
    pub points: Vec<(f64, f64)>,
}

/// Rows per decade of time.
const ROWS_PER_DECADE: usize = 4;

/// The chart, `width` columns wide (plus labels); `guide` anchors the slope-one line at a
/// point, usually the first of the main series.
pub fn render(series: &[Series], width: usize, guide: Option<(f64, f64)>) -> String {
    let all = || series.iter().flat_map(|s| s.points.iter().copied());
    let (x_lo, x_hi) = bounds(all().map(|p| p.0.log10()));
    let (y_lo, y_hi) = bounds(all().map(|p| p.1.log10()));
    let (y_lo, y_hi) = (y_lo.floor(), y_hi.ceil().max(y_lo.floor() + 1.0));
    let height = (y_hi - y_lo) as usize * ROWS_PER_DECADE + 1;
    let span = (x_hi - x_lo).max(1e-9);
    let column = |x: f64| ((x.log10() - x_lo) / span * (width - 1) as f64).round() as isize;
    let row = |y: f64| ((y_hi - y.log10()) / (y_hi - y_lo) * (height - 1) as f64).round() as isize;
    let mut canvas = vec![vec![' '; width]; height];
    let mut put = |x: isize, y: isize, mark: char, over: bool| {
        if x < 0 || y < 0 || x >= width as isize || y >= height as isize {
            return;
        }
        let spot = &mut canvas[y as usize][x as usize];
        *spot = match *spot {
            ' ' | '.' => mark,
            _ if !over => *spot,
            old if old == mark => mark,
            _ => '*',
        };
    };
    if let Some((x0, y0)) = guide {
        for c in 0..width {
            let x = 10f64.powf(x_lo + span * c as f64 / (width - 1) as f64);
            put(c as isize, row(y0 * x / x0), '.', false);
        }
    }
    for s in series {
        for &(x, y) in &s.points {
            put(column(x), row(y), s.mark, true);
        }
    }
    let mut out = String::new();
    for (r, line) in canvas.iter().enumerate() {
        let label = if r % ROWS_PER_DECADE == 0 {
            time_label(y_hi as i32 - (r / ROWS_PER_DECADE) as i32)
        } else {
            String::new()
        };
        let body: String = line.iter().collect();
        out.push_str(&format!("{label:>7} |{}\n", body.trim_end()));
    }
    out.push_str(&format!("{:>7} +{}\n", "", "-".repeat(width)));
    let mut ticks = vec![' '; width + 16];
    let mut xs: Vec<f64> = all().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    for x in xs {
        let text = cells_label(x);
        let at = (column(x) as usize + 9).saturating_sub(text.len() / 2);
        if at + text.len() <= ticks.len() && ticks[at..at + text.len()].iter().all(|&c| c == ' ') {
            ticks[at..at + text.len()].copy_from_slice(&text.chars().collect::<Vec<_>>());
        }
    }
    out.push_str(ticks.iter().collect::<String>().trim_end());
    out.push_str("  cells\n");
    let legend: Vec<String> = series
        .iter()
        .map(|s| format!("{} {}", s.mark, s.label))
        .collect();
    out.push_str(&format!("{:>9}{}", "", legend.join("   ")));
    if guide.is_some() {
        out.push_str("   . time ∝ cells");
    }
    out.push('\n');
    out
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// 10^`decade` milliseconds, written as a person would.
fn time_label(decade: i32) -> String {
    match decade {
        3.. => format!("{} s", 10u64.pow(decade as u32 - 3)),
        0..=2 => format!("{} ms", 10u64.pow(decade as u32)),
        _ => format!("{:.*} ms", (-decade) as usize, 10f64.powi(decade)),
    }
}

fn cells_label(cells: f64) -> String {
    let m = cells / 1e6;
    if m >= 10.0 {
        format!("{m:.0}M")
    } else {
        format!("{m:.1}M")
    }
}
