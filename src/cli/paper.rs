//! `gridplan paper`: reruns the experiments of Wang et al. (Symmetry 2024, Section 5) on the
//! project's 20×20, 50×50 and 80×80 maps and prints the paper's tables with its own figures
//! beside ours (RECONSTRUCTION.md §6.2 has them cleanly).
//!
//! The paper's maps are not published, so ours are seeded random maps with its ~35% obstacle
//! density, start and goal in opposite corners as in its figures. Its times (milliseconds)
//! include live plotting in Python, ours (microseconds) are the search alone: compare the
//! relative change against each table's traditional A*, not absolute values.

use crate::draw::{svg, Picture};
use crate::grid::{Cell, Grid, SampleMap};
use crate::search::{
    plan, AdaptiveFormula, Change, CornerRule, Heuristic, Meeting, Neighborhood, OpenListKind,
    PaperMetrics, Plan, Preset, Query, Scratch, Stop, TurnPenalty, Weight,
};
use std::fmt::Write;
use std::path::Path;
use std::time::Duration;

/// One row of the paper's Tables 2–6: time (ms), path cost, traversal nodes, path nodes,
/// inflection nodes, per map size 20, 50, 80.
type PaperRow = [(f64, f64, u64, u64, u64); 3];

const TRADITIONAL: PaperRow = [
    (1707.36, 27.31, 46, 25, 10),
    (17158.24, 79.01, 93, 68, 20),
    (44311.58, 126.61, 118, 104, 49),
];

/// The experiments: name, the paper's table, its rows, and how to build our query.
struct Experiment {
    table: &'static str,
    name: &'static str,
    paper: PaperRow,
    configure: fn(Query) -> Query,
}

/// The paper's traditional A*: 8 neighbours with its corner rule, Manhattan heuristic, a
/// sorted-list open list (the heap is one of its optimisations), nothing else.
fn traditional(start: Cell, goal: Cell) -> Query {
    Query {
        neighborhood: Neighborhood::Eight,
        corner_rule: CornerRule::Paper,
        heuristic: Some(Heuristic::Manhattan),
        open_list: OpenListKind::List,
        ..Query::new(start, goal)
    }
}

const EXPERIMENTS: [Experiment; 6] = [
    Experiment {
        table: "2–6",
        name: "Traditional A*",
        paper: TRADITIONAL,
        configure: |q| q,
    },
    Experiment {
        table: "2",
        name: "Neighbourhood (16-8)",
        paper: [
            (942.0, 26.07, 23, 18, 11),
            (10470.0, 79.55, 95, 55, 24),
            (35905.0, 128.77, 124, 84, 52),
        ],
        configure: |q| Query {
            neighborhood: Neighborhood::SixteenEight,
            ..q
        },
    },
    Experiment {
        table: "3",
        name: "Min-heap open list",
        paper: [
            (1358.22, 26.14, 56, 23, 9),
            (10667.57, 78.43, 73, 67, 21),
            (36792.22, 123.68, 119, 99, 51),
        ],
        configure: |q| Query {
            open_list: OpenListKind::Heap,
            ..q
        },
    },
    Experiment {
        table: "4",
        name: "Bidirectional",
        paper: [
            (464.0, 26.14, 41, 22, 8),
            (1568.0, 86.63, 74, 65, 27),
            (9998.0, 154.14, 251, 113, 52),
        ],
        configure: |q| Query {
            bidirectional: Some(Meeting::FirstMeeting),
            ..q
        },
    },
    Experiment {
        table: "5",
        name: "Evaluation function",
        paper: [
            (699.0, 26.38, 22, 22, 11),
            (9573.0, 81.84, 76, 70, 31),
            (36822.0, 136.27, 142, 112, 59),
        ],
        configure: |q| Query {
            weight: Weight::Adaptive(AdaptiveFormula::ExpLMinusPPlusV),
            turn_penalty: Some(TurnPenalty::Bearing),
            ..q
        },
    },
    Experiment {
        table: "6",
        name: "Improved A* (all)",
        paper: [
            (14.0, 34.51, 17, 17, 12),
            (2192.0, 122.63, 67, 58, 31),
            (6849.0, 219.75, 135, 85, 60),
        ],
        configure: |q| Preset::Paper.query(q.start, q.goal),
    },
];

/// The paper's Table 1 (50×50): time (ms) and traversal nodes per distance function.
const TABLE_1: [(&str, Heuristic, f64, u64); 3] = [
    ("Manhattan", Heuristic::Manhattan, 270.0, 140),
    ("Euclidean", Heuristic::Euclidean, 8607.0, 223),
    ("Diagonal (octile)", Heuristic::Octile, 7685.0, 183),
];

/// Our measurement of one configuration: the plan, and the median search time.
struct Measured {
    plan: Plan,
    median: Duration,
}

fn measure(
    grid: &Grid,
    query: &Query,
    repetitions: usize,
    scratch: &mut Scratch,
) -> Result<Measured, String> {
    let mut times = Vec::with_capacity(repetitions);
    let mut last = None;
    for _ in 0..repetitions.max(1) {
        let p =
            plan(grid, query, scratch, &Stop::never()).map_err(|e| format!("{query:?}: {e}"))?;
        times.push(p.stats.search_time);
        last = Some(p);
    }
    times.sort();
    Ok(Measured {
        plan: last.unwrap(),
        median: times[times.len() / 2],
    })
}

/// A file-name form of an experiment name: "Improved A* (all)" becomes "improved-astar-all".
fn slug(name: &str) -> String {
    let words = name.to_lowercase().replace('*', "star");
    words
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join("-")
        .replace("a-star", "astar")
}

/// The paper's Δ: the relative change against the baseline ([`Change`], shared with
/// `POST /plan/compare`), or "–" against 0.
fn change(ours: f64, base: f64) -> String {
    shown(Change::of(ours, base))
}

/// A [`Change`] as the tables show it: a signed percentage, or "–" against 0.
fn shown(change: Change) -> String {
    match change.percent {
        Some(percent) => format!("{percent:+.1}%"),
        None => "–".into(),
    }
}

/// Runs every experiment and returns the markdown report; writes an SVG per run to `out`.
pub fn run_paper(out: Option<&Path>, repetitions: usize) -> Result<String, String> {
    let maps: Vec<SampleMap> = SampleMap::all()
        .into_iter()
        .filter(|m| m.name.starts_with("random-"))
        .collect();
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let mut scratch = Scratch::default();
    let mut report = String::new();
    let _ = writeln!(
        report,
        "## The paper's experiments (Wang et al. 2024, Section 5) on gridplan's maps\n"
    );
    let _ = writeln!(
        report,
        "Our times are median search microseconds over {repetitions} runs; the paper's are \
         milliseconds including its plotting. Δ columns are the change against traditional A* on \
         the same map (ours | paper).\n"
    );

    // Table 1: distance functions on 50 × 50.
    let fifty = &maps[1];
    let corner = |g: &Grid| (Cell::new(0, 0), Cell::new(g.width() - 1, g.height() - 1));
    let (s, g) = corner(&fifty.grid);
    let _ = writeln!(
        report,
        "### Table 1: distance functions (50×50, traditional A*)\n"
    );
    let _ = writeln!(report, "| distance | time µs (ours) | time ms (paper) | traversal nodes (ours) | traversal nodes (paper) | path cost (ours) |");
    let _ = writeln!(report, "|---|---|---|---|---|---|");
    for (name, heuristic, paper_time, paper_nodes) in TABLE_1 {
        let q = Query {
            heuristic: Some(heuristic),
            ..traditional(s, g)
        };
        let m = measure(&fifty.grid, &q, repetitions, &mut scratch)?;
        let _ = writeln!(
            report,
            "| {name} | {:.1} | {paper_time} | {} | {paper_nodes} | {:.2} |",
            m.median.as_secs_f64() * 1e6,
            m.plan.stats.counts.expanded,
            m.plan.cost
        );
    }

    for (size_index, map) in maps.iter().enumerate() {
        let (s, g) = corner(&map.grid);
        let _ = writeln!(
            report,
            "\n### Tables 2–6 on {} ({} × {}, {:.0}% obstacles)\n",
            map.name,
            map.grid.width(),
            map.grid.height(),
            map.grid.blocked_cells() as f64 * 100.0 / (map.grid.width() * map.grid.height()) as f64
        );
        let _ = writeln!(report, "| table | method | time µs | Δ time (ours \\| paper) | path cost (ours \\| paper) | Δ cost | traversal (ours \\| paper) | Δ traversal | path nodes (ours \\| paper) | inflections (ours \\| paper) | smoothed length |");
        let _ = writeln!(report, "|---|---|---|---|---|---|---|---|---|---|---|");
        let mut base: Option<PaperMetrics> = None;
        for e in &EXPERIMENTS {
            let q = Query {
                record_expanded: out.is_some(),
                ..(e.configure)(traditional(s, g))
            };
            let m = measure(&map.grid, &q, repetitions, &mut scratch)?;
            let (pt, pc, pn, pp, pi) = e.paper[size_index];
            let ours = PaperMetrics::of(&m.plan, m.median);
            let delta = ours.against(base.get_or_insert(ours));
            let (tt, tc, tn, _, _) = TRADITIONAL[size_index];
            let _ = writeln!(
                report,
                "| {} | {} | {:.1} | {} \\| {} | {:.2} \\| {pc} | {} \\| {} | {} \\| {pn} | {} \\| {} | {} \\| {pp} | {} \\| {pi} | {} |",
                e.table,
                if m.plan.fallback_used {
                    format!("{} (16-8 fell back to 16)", e.name)
                } else {
                    e.name.to_string()
                },
                ours.time_us,
                shown(delta.time_us),
                change(pt, tt),
                ours.path_cost,
                shown(delta.path_cost),
                change(pc, tc),
                m.plan.stats.counts.expanded,
                shown(delta.expanded_nodes),
                change(pn as f64, tn as f64),
                m.plan.path.len(),
                m.plan.inflection_nodes,
                m.plan
                    .smoothed
                    .as_deref()
                    .map_or("–".into(), |c| format!("{:.2}", crate::path::polyline_length(c))),
            );
            if let Some(dir) = out {
                let file = dir.join(format!("{}-{}.svg", map.name, slug(e.name)));
                let title = format!("{} on {}", e.name, map.name);
                let picture = svg(&Picture {
                    grid: &map.grid,
                    start: s,
                    goal: g,
                    path: &m.plan.path,
                    smoothed: m.plan.smoothed.as_deref(),
                    expanded_forward: &m.plan.expanded_cells[0],
                    expanded_backward: &m.plan.expanded_cells[1],
                    title: Some(&title),
                    costs: None,
                });
                std::fs::write(&file, picture).map_err(|e| format!("{}: {e}", file.display()))?;
            }
        }
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::slug;

    #[test]
    fn slugs_are_clean_file_names() {
        assert_eq!(slug("Improved A* (all)"), "improved-astar-all");
        assert_eq!(slug("Neighbourhood (16-8)"), "neighbourhood-16-8");
        assert_eq!(slug("Traditional A*"), "traditional-astar");
    }
}
