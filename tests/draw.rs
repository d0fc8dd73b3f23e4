//! The SVG pictures of `gridplan::draw`, read back as text: well-formed documents whose
//! elements, colours, sizes and legend match what the picture shows, from a 12 × 8 sample to
//! maps large enough to be scaled down and merged.

use gridplan::draw::{svg, Picture};
use gridplan::grid::{Cell, CostLayer, Grid};

// The palette the module documentation promises.
const START: &str = "#1a9641";
const GOAL: &str = "#2166ac";
const OUTLINE: &str = "#111";
const FORWARD: &str = "#a6d96a";
const BACKWARD: &str = "#92c5de";
const PATH: &str = "#d7191c";
const SMOOTHED: &str = "#006d2c";
const COST: &str = "#e6550d";
const INSCRIBED: &str = "#9e9ac8";
const BLOCKED: &str = "#333";
/// The longest run of curve samples the picture replaces by one chord.
const MAX_SPAN: usize = 256;

/// Checks that every tag is closed in order and returns the element names seen.
fn balanced_tags(svg: &str) -> Vec<String> {
    let mut stack: Vec<String> = Vec::new();
    let mut seen = Vec::new();
    let mut rest = svg;
    while let Some(open) = rest.find('<') {
        let close = rest[open..].find('>').expect("unterminated tag") + open;
        let tag = &rest[open + 1..close];
        assert!(!tag.contains('<'), "'<' inside a tag: {tag}");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name), "mismatched </{name}>");
        } else {
            let name: String = tag.chars().take_while(|c| c.is_alphanumeric()).collect();
            seen.push(name.clone());
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = &rest[close + 1..];
    }
    assert!(stack.is_empty(), "unclosed {stack:?}");
    seen
}

/// The opening tag of the element with `id`, if there is one.
fn element<'s>(svg: &'s str, id: &str) -> Option<&'s str> {
    let at = svg.find(&format!(r#" id="{id}""#))?;
    let start = svg[..at].rfind('<').unwrap();
    Some(&svg[start..at + svg[at..].find('>').unwrap() + 1])
}

/// The value of attribute `name` in the tag `tag`.
fn attr<'s>(tag: &'s str, name: &str) -> &'s str {
    let key = format!(" {name}=\"");
    let at = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    &tag[at..at + tag[at..].find('"').unwrap()]
}

fn numbers(text: &str) -> Vec<f64> {
    text.split(' ').map(|v| v.parse().unwrap()).collect()
}

/// The `points` of the polyline with `id`, as pairs.
fn polyline_points(svg: &str, id: &str) -> Vec<(f64, f64)> {
    let tag = element(svg, id).expect("no polyline");
    assert!(tag.starts_with("<polyline"), "{tag}");
    attr(tag, "points")
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// The `d` of the blocked-cell path.
fn blocked_runs(svg: &str) -> &str {
    let at = svg.find(r##"<path fill="#333""##).expect("no obstacles");
    attr(&svg[at..at + svg[at..].find('>').unwrap()], "d")
}

/// The legend's labels, in order.
fn legend_labels(svg: &str) -> Vec<&str> {
    let at = svg.find(r#"<g id="legend""#).expect("no legend");
    // The legend is drawn last, and holds groups of its own.
    let legend = &svg[at..svg.rfind("</g>").unwrap()];
    legend
        .split("<text ")
        .skip(1)
        .map(|t| &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()])
        .collect()
}

fn sample() -> (Grid, Vec<Cell>) {
    let grid = Grid::from_fn(12, 8, |x, y| !(x == 5 && y < 6));
    let path = [
        (0, 0),
        (1, 1),
        (2, 2),
        (3, 3),
        (4, 4),
        (4, 5),
        (4, 6),
        (5, 6),
    ]
    .into_iter()
    .chain((6..12).map(|x| (x, 6)))
    .map(|(x, y)| Cell::new(x, y))
    .collect();
    (grid, path)
}

fn bare(grid: &Grid) -> Picture<'_> {
    Picture {
        grid,
        start: Cell::new(0, 0),
        goal: Cell::new(grid.width() - 1, grid.height() - 1),
        path: &[],
        smoothed: None,
        expanded_forward: &[],
        expanded_backward: &[],
        title: None,
        costs: None,
    }
}

#[test]
fn a_full_picture_is_well_formed() {
    let (grid, path) = sample();
    let smoothed = [(0.0, 0.0), (2.5, 2.75), (11.0, 6.0)];
    let forward = [Cell::new(0, 0), Cell::new(1, 1), Cell::new(1, 1)];
    let backward = [Cell::new(11, 6), Cell::new(10, 6)];
    let svg = svg(&Picture {
        grid: &grid,
        start: path[0],
        goal: *path.last().unwrap(),
        path: &path,
        smoothed: Some(&smoothed),
        expanded_forward: &forward,
        expanded_backward: &backward,
        title: Some("A* & <friends>"),
        costs: None,
    });
    assert!(svg.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" "#));
    assert!(svg.trim_end().ends_with("</svg>"));
    let tags = balanced_tags(&svg);
    assert_eq!(tags.iter().filter(|t| *t == "svg").count(), 1);

    // A small map is scaled up to whole-pixel cells, at least 400 pixels in all.
    let root = &svg[..svg.find('>').unwrap()];
    let (width, height) = (
        attr(root, "width").parse::<f64>().unwrap(),
        attr(root, "height").parse::<f64>().unwrap(),
    );
    let view = numbers(attr(root, "viewBox"));
    assert!(width >= 400.0, "{width}");
    assert!((width / view[2] - 34.0).abs() < 0.01, "34 pixels per cell");
    assert!((height / view[3] - 34.0).abs() < 0.01);
    // The map's 12 × 8 cells sit inside, the title and legend band above them.
    assert!(view[0] < 0.0 && view[1] < 0.0);
    assert!(view[0] + view[2] >= 12.0 && view[1] + view[3] >= 8.0);
    // The white background covers all of it, band included.
    let background = element(&svg, "background").unwrap();
    let covered = ["x", "y", "width", "height"].map(|a| attr(background, a));
    assert_eq!(covered.join(" "), attr(root, "viewBox"));
    assert_eq!(attr(background, "fill"), "#fff");

    assert!(svg.contains("<title>A* &amp; &lt;friends&gt;</title>"));
    assert!(svg.contains(">A* &amp; &lt;friends&gt;</text>"));
    assert_eq!(svg.matches(r#"id="start""#).count(), 1);
    assert_eq!(svg.matches(r#"id="goal""#).count(), 1);
    // Row 0 on top: the goal (11, 6) sits in the seventh row from the top, a disc one
    // cell across with a dark outline.
    let goal = element(&svg, "goal").unwrap();
    assert!(goal.starts_with(r#"<circle id="goal" cx="11.5" cy="6.5" r="0.5""#));
    assert_eq!(attr(goal, "fill"), GOAL);
    assert_eq!(attr(element(&svg, "start").unwrap(), "fill"), START);
    assert_eq!(attr(goal, "stroke"), OUTLINE);

    // Markers: one per distinct cell, in their own light colours.
    let forward = element(&svg, "forward").unwrap();
    assert_eq!(attr(forward, "points"), "0,0 1,1", "repeats drawn once");
    assert_eq!(attr(forward, "marker-mid"), "url(#forward-marker)");
    assert_eq!(
        attr(element(&svg, "backward").unwrap(), "points"),
        "11,6 10,6"
    );
    let marker = |id: &str| {
        let at = svg.find(&format!(r#"<marker id="{id}""#)).unwrap();
        &svg[at..at + svg[at..].find("</marker>").unwrap()]
    };
    assert!(marker("forward-marker").contains(&format!(r#"<circle r="0.6" fill="{FORWARD}""#)));
    assert!(marker("backward-marker").contains(&format!(r#"fill="{BACKWARD}""#)));

    // The raw path through every cell centre, drawn with vertex dots on top of the
    // smoothed curve; both distinct from the start, goal and marker colours.
    let points = polyline_points(&svg, "path");
    let centres: Vec<_> = path
        .iter()
        .map(|c| (c.x as f64 + 0.5, c.y as f64 + 0.5))
        .collect();
    assert_eq!(points, centres);
    assert_eq!(polyline_points(&svg, "smoothed")[1], (3.0, 3.25));
    let curve_use = svg
        .find(r##"<use href="#smoothed" stroke="#006d2c""##)
        .unwrap();
    let path_use = svg.find(r##"<use href="#path" stroke="#d7191c""##).unwrap();
    assert!(curve_use < path_use, "raw path on top");
    // Dashed over the curve, so that the two do not blend into one brown line.
    assert!(svg[path_use..].starts_with(
        r##"<use href="#path" stroke="#d7191c" stroke-width="0.059" stroke-dasharray=""##
    ));
    assert!(svg[path_use..svg[path_use..].find('>').unwrap() + path_use]
        .contains(r#"marker-start="url(#vertex)""#));
    let colours = [START, GOAL, FORWARD, BACKWARD, PATH, SMOOTHED];
    let distinct: std::collections::HashSet<_> = colours.iter().collect();
    assert_eq!(distinct.len(), colours.len());

    // Column 5 is blocked in rows 0..6: one run per row, six in all.
    assert_eq!(
        blocked_runs(&svg),
        "M5 0h1v1h-1zM5 1h1v1h-1zM5 2h1v1h-1zM5 3h1v1h-1zM5 4h1v1h-1zM5 5h1v1h-1z"
    );
    // Light grid lines, under the obstacles.
    let grid_lines = svg.find(r#"<path id="grid""#).expect("grid lines");
    assert!(grid_lines < svg.find(r##"<path fill="#333""##).unwrap());
    assert_eq!(
        legend_labels(&svg),
        [
            "start",
            "goal",
            "forward expanded",
            "backward expanded",
            "raw path",
            "smoothed curve"
        ]
    );
}

#[test]
fn optional_parts_are_left_out() {
    let (grid, _) = sample();
    let svg = svg(&bare(&grid));
    balanced_tags(&svg);
    for absent in [
        "<polyline",
        "<title",
        "<use",
        "<defs",
        r#"id="caption""#,
        r#"id="forward""#,
        r#"id="backward""#,
    ] {
        assert!(!svg.contains(absent), "{absent}");
    }
    assert_eq!(svg.matches(r#"id="start""#).count(), 1);
    assert_eq!(svg.matches(r#"id="goal""#).count(), 1);
    assert_eq!(legend_labels(&svg), ["start", "goal"]);
}

#[test]
fn the_legend_names_only_what_is_drawn() {
    let (grid, path) = sample();
    let forward = [Cell::new(1, 1)];
    let picture = Picture {
        path: &path,
        expanded_forward: &forward,
        ..bare(&grid)
    };
    assert_eq!(
        legend_labels(&svg(&picture)),
        ["start", "goal", "forward expanded", "path"]
    );
    let backward = [Cell::new(2, 2)];
    let svg = svg(&Picture {
        path: &[],
        expanded_backward: &backward,
        smoothed: Some(&[(0.0, 0.0), (3.0, 1.0)]),
        ..picture
    });
    assert_eq!(
        legend_labels(&svg),
        [
            "start",
            "goal",
            "forward expanded",
            "backward expanded",
            "smoothed curve"
        ]
    );
    // An empty curve is no curve.
    let svg = gridplan::draw::svg(&Picture {
        smoothed: Some(&[]),
        ..bare(&grid)
    });
    assert_eq!(legend_labels(&svg), ["start", "goal"]);
    assert!(!svg.contains("<polyline"));
}

#[test]
fn titles_fit_the_picture() {
    let grid = Grid::from_fn(20, 20, |_, _| true);
    let short = svg(&Picture {
        title: Some("Neighbourhood (16-8) on random-20x20"),
        ..bare(&grid)
    });
    let root = &short[..short.find('>').unwrap()];
    assert_eq!(attr(root, "width"), "416", "20-pixel cells and margins");
    let caption = element(&short, "caption").unwrap();
    // The band is drawn 416 / 400 = 1.04 times larger than on the narrowest picture.
    assert_eq!(
        attr(caption, "font-size"),
        "0.728",
        "14 band px at 20 px per cell"
    );
    assert!(!caption.contains("textLength"));
    let long = "x".repeat(200);
    let squeezed = svg(&Picture {
        title: Some(&long),
        ..bare(&grid)
    });
    let caption = element(&squeezed, "caption").unwrap();
    assert_eq!(attr(caption, "font-size"), "0.416", "shrunk to 8 band px");
    assert_eq!(
        attr(caption, "textLength"),
        "19.968",
        "the picture less its margins (8 band px each)"
    );
}

#[test]
fn grid_lines_follow_the_cell_size() {
    // 150 cells at 10 px get lines; 300 cells at 5.3 px do not.
    for (side, lines) in [(150, true), (300, false)] {
        let grid = Grid::from_fn(side, side, |x, y| (x + y) % 7 != 0);
        assert_eq!(svg(&bare(&grid)).contains(r#"id="grid""#), lines, "{side}");
    }
}

#[test]
fn big_maps_are_scaled_and_merged() {
    // 4000 × 300, blocked in vertical stripes of 100: 20 blocked stripes.
    let grid = Grid::from_fn(4000, 300, |x, _| x / 100 % 2 == 0);
    let path: Vec<Cell> = (0..4000).map(|x| Cell::new(x, 150)).collect();
    let expanded = path.clone();
    let svg = svg(&Picture {
        grid: &grid,
        start: path[0],
        goal: path[3999],
        path: &path,
        smoothed: None,
        expanded_forward: &expanded,
        expanded_backward: &expanded,
        title: Some("big"),
        costs: None,
    });
    balanced_tags(&svg);
    // 0.4-pixel cells: the map is 1600 pixels wide, plus margins.
    assert!(svg.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" width="1616""#));
    assert!(!svg.contains(r#"id="grid""#), "no grid lines on a big map");
    // Blocks of 3 × 3 cells: 100 block rows, each with 20 merged runs (one per stripe).
    assert_eq!(blocked_runs(&svg).matches("h-").count(), 100 * 20);
    // Expanded cells shaded as one run per side, on block row 50.
    for id in ["forward", "backward"] {
        assert_eq!(
            attr(element(&svg, id).unwrap(), "d"),
            "M0 150h4000v3h-4000z"
        );
    }
    assert_eq!(polyline_points(&svg, "path").len(), 4000);
    assert!(svg.len() < 200_000, "{} bytes", svg.len());
}

#[test]
fn a_512_map_with_60k_expanded_cells_stays_small() {
    // Scattered blobs of obstacles, two search fronts of about 30 000 cells each along
    // the diagonal, a staircase path and a densely sampled straight curve.
    let grid = Grid::from_fn(512, 512, |x, y| (x / 8 * 7 + y / 8 * 13) % 11 != 0);
    let band = |x: u32, y: u32| grid.is_free(Cell::new(x, y)) && x.abs_diff(y) < 70;
    let cells = |rows: std::ops::Range<u32>| -> Vec<Cell> {
        rows.flat_map(|y| (0..512).map(move |x| Cell::new(x, y)))
            .filter(|c| band(c.x, c.y))
            .collect()
    };
    let (forward, backward) = (cells(0..256), cells(256..512));
    assert!(forward.len() + backward.len() > 55_000);
    let path: Vec<Cell> = (0..511)
        .flat_map(|i| [Cell::new(i, i), Cell::new(i + 1, i)])
        .collect();
    let smoothed: Vec<(f64, f64)> = (0..=7000)
        .map(|i| {
            let t = i as f64 / 7000.0 * 511.0;
            (t, t)
        })
        .collect();
    let svg = svg(&Picture {
        grid: &grid,
        start: Cell::new(0, 0),
        goal: Cell::new(511, 511),
        path: &path,
        smoothed: Some(&smoothed),
        expanded_forward: &forward,
        expanded_backward: &backward,
        title: Some("Improved A* on a 512 × 512 map"),
        costs: None,
    });
    balanced_tags(&svg);
    assert!(svg.len() < 250_000, "{} bytes", svg.len());
    // Shaded runs, not one marker per cell.
    assert!(!svg.contains("<marker id=\"forward-marker\""));
    let forward = element(&svg, "forward").unwrap();
    assert_eq!(attr(forward, "fill"), FORWARD);
    assert!(attr(forward, "d").matches('M').count() < 2_000);
    // The straight curve is drawn as a few segments, at most MAX_SPAN samples each.
    let curve = polyline_points(&svg, "smoothed");
    assert!(curve.len() <= 7000 / MAX_SPAN + 2, "{}", curve.len());
    assert!(curve.iter().all(|&(x, y)| x == y));
    assert_eq!(curve[curve.len() - 1], (511.5, 511.5));
    // 3.125-pixel cells: a 3-pixel path (0.96 cells) on a 6-pixel white halo (1.92 cells),
    // 12-pixel endpoints (radius 1.92 cells).
    assert!(svg.contains(r##"<use href="#path" stroke="#fff" stroke-width="1.92"/>"##));
    assert!(svg.contains(
        r##"<use href="#path" stroke="#d7191c" stroke-width="0.96" stroke-dasharray="1.92 1.28"/>"##
    ));
    let start = element(&svg, "start").unwrap();
    assert_eq!(attr(start, "r"), "1.92");
}

/// FNV-1a over the document: a stable fingerprint to pin today's pictures byte for byte.
fn fingerprint(svg: &str) -> u64 {
    svg.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Pictures drawn before the cost layer existed, by name: the sample with every part, the
/// bare sample, a big striped map with shaded runs, and a smoothed plan with its cells.
fn pictures_without_costs() -> Vec<(&'static str, String)> {
    use gridplan::search::{plan, Query, Scratch, Smoothing, Stop};
    let (grid, path) = sample();
    let smoothed = [(0.0, 0.0), (2.5, 2.75), (11.0, 6.0)];
    let forward = [Cell::new(0, 0), Cell::new(1, 1)];
    let backward = [Cell::new(11, 6), Cell::new(10, 6)];
    let full = svg(&Picture {
        path: &path,
        smoothed: Some(&smoothed),
        expanded_forward: &forward,
        expanded_backward: &backward,
        title: Some("full"),
        ..bare(&grid)
    });
    let striped = Grid::from_fn(4000, 300, |x, _| x / 100 % 2 == 0);
    let row: Vec<Cell> = (0..4000).map(|x| Cell::new(x, 150)).collect();
    let big = svg(&Picture {
        path: &row,
        expanded_forward: &row,
        ..bare(&striped)
    });
    let city = Grid::from_fn(64, 48, |x, y| (x / 4 * 7 + y / 4 * 13) % 11 != 5);
    let query = Query {
        smoothing: Smoothing::Bezier,
        record_expanded: true,
        ..Query::new(Cell::new(1, 1), Cell::new(62, 46))
    };
    let found = plan(&city, &query, &mut Scratch::default(), &Stop::never()).unwrap();
    let planned = gridplan::draw::plan_svg(&city, &query, &found);
    assert!(planned.contains(r#"id="smoothed""#) && planned.contains(r#"id="forward""#));
    let with_costs = |costs| gridplan::draw::plan_svg_with_costs(&city, costs, &query, &found);
    assert_eq!(with_costs(None), planned);
    let graded = CostLayer::from_costs(64, 48, vec![100; 64 * 48]).unwrap();
    assert!(legend_labels(&with_costs(Some(&graded))).contains(&"cost"));
    vec![
        ("full", full),
        ("bare", svg(&bare(&grid))),
        ("big", big),
        ("planned", planned),
    ]
}

#[test]
fn pictures_without_costs_are_unchanged() {
    // Recorded from the drawing at d01b27c, before pictures knew about costs; re-recorded for
    // issue 13's changes to every picture (the raw path dashed over a curve, the band scaled
    // with the picture's width, the endpoint discs kept inside the frame), which
    // `tests/draw_details.rs` checks one by one.
    let pinned = [
        ("full", 17_594_228_503_828_471_730),
        ("bare", 17_033_012_777_550_291_742),
        ("big", 11_156_186_784_718_712_149),
        ("planned", 8_870_490_229_613_415_820),
    ];
    let drawn: Vec<_> = pictures_without_costs()
        .into_iter()
        .map(|(name, svg)| (name, fingerprint(&svg)))
        .collect();
    assert_eq!(drawn, pinned);
}

#[test]
fn no_cost_layer_and_a_free_one_draw_the_same() {
    let (grid, path) = sample();
    let plain = Picture {
        path: &path,
        ..bare(&grid)
    };
    let free = CostLayer::from_costs(12, 8, vec![0; 96]).unwrap();
    let other_size = CostLayer::from_costs(8, 12, vec![200; 96]).unwrap();
    // Graded costs under blocked cells only: the obstacles cover the inscribed ring's rank.
    let under_walls = CostLayer::from_costs(
        12,
        8,
        (0..96)
            .map(|i| if i % 12 == 5 && i < 72 { 254 } else { 0 })
            .collect(),
    )
    .unwrap();
    for costs in [&free, &other_size, &under_walls] {
        assert_eq!(
            svg(&Picture {
                costs: Some(costs),
                ..plain
            }),
            svg(&plain)
        );
    }
}

/// The sample's costs: 254 on its wall (column 5, rows 0..6), falling off with the distance
/// to it on those rows — inscribed next to it, then 200, 120, 40 — and free below; and one
/// unknown cell, (11, 7), which the grid leaves free as `allow_unknown` would.
fn sample_costs() -> CostLayer {
    let cost = |x: u32, y: u32| match (y < 6, x.abs_diff(5)) {
        _ if (x, y) == (11, 7) => 255,
        (false, _) => 0,
        (true, 0) => 254,
        (true, 1) => 253,
        (true, 2) => 200,
        (true, 3) => 120,
        (true, 4) => 40,
        _ => 0,
    };
    let costs = (0..8).flat_map(|y| (0..12).map(move |x| cost(x, y)));
    CostLayer::from_costs(12, 8, costs.collect()).unwrap()
}

#[test]
fn the_cost_layer_is_shaded_under_the_path() {
    let (grid, path) = sample();
    let costs = sample_costs();
    let forward = [Cell::new(0, 0)];
    let svg = svg(&Picture {
        path: &path,
        expanded_forward: &forward,
        costs: Some(&costs),
        ..bare(&grid)
    });
    balanced_tags(&svg);
    // Above the grid lines, under the obstacles, the markers and the path.
    let at = |needle: &str| svg.find(needle).unwrap_or_else(|| panic!("no {needle}"));
    let shading = at(r#"<g id="costs""#);
    assert!(at(r#"<path id="grid""#) < shading);
    for above in [
        r##"<path fill="#333""##,
        r#"id="forward""#,
        r##"<use href="#path""##,
    ] {
        assert!(shading < at(above), "{above}");
    }
    // Nested bands, one translucent warm path each up to the costliest graded band (200 is
    // in band 4 of 5): each covers the cells in its band or costlier, the wall included, as
    // one rectangle over the six wall rows.
    let d = |id: &str| attr(element(&svg, id).unwrap(), "d");
    assert_eq!(d("cost-1"), "M1 0h9v6h-9z");
    assert_eq!(d("cost-3"), "M2 0h7v6h-7z");
    assert_eq!(d("cost-4"), "M3 0h5v6h-5z");
    assert!(element(&svg, "cost-5").is_none());
    let band = element(&svg, "cost-2").unwrap();
    assert_eq!(
        (attr(band, "fill"), attr(band, "fill-opacity")),
        (COST, "0.14")
    );
    // The inscribed cells in a stronger, distinct tint, run on under the wall; the unknown
    // cell light grey.
    assert_eq!(d("inscribed"), "M4 0h3v6h-3z");
    assert_eq!(attr(element(&svg, "inscribed").unwrap(), "fill"), INSCRIBED);
    assert_eq!(d("unknown"), "M11 7h1v1h-1z");
    assert_eq!(attr(element(&svg, "unknown").unwrap(), "fill"), "#bdbdbd");
    assert!(
        element(&svg, "lethal").is_none(),
        "the grid blocks the lethal cells"
    );
    assert_eq!(
        legend_labels(&svg),
        [
            "start",
            "goal",
            "forward expanded",
            "path",
            "cost",
            "inscribed",
            "unknown"
        ]
    );
    // The cost swatch steps from light to dark, one step per band.
    let legend = &svg[at(r#"<g id="legend""#)..];
    let steps: Vec<f64> = legend
        .split(&format!(r#"fill="{COST}" fill-opacity=""#))
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].parse().unwrap())
        .collect();
    assert_eq!(steps.len(), 5);
    assert!(steps.windows(2).all(|p| p[0] < p[1]), "{steps:?}");
    // The legend names only what shows: graded costs alone give just "cost".
    let graded = CostLayer::from_costs(12, 8, vec![30; 96]).unwrap();
    let svg = gridplan::draw::svg(&Picture {
        costs: Some(&graded),
        ..bare(&grid)
    });
    assert_eq!(legend_labels(&svg), ["start", "goal", "cost"]);
    assert_eq!(
        attr(element(&svg, "cost-1").unwrap(), "d"),
        "M0 0h12v8h-12z"
    );
}

#[test]
fn lethal_cells_the_grid_leaves_free_are_drawn_as_obstacles() {
    // A keep-out zone in the costs only: cells (1..3, 2) lethal on a free grid.
    let grid = Grid::from_fn(12, 8, |_, _| true);
    let costs = (0..96)
        .map(|i| if (25..28).contains(&i) { 254 } else { 0 })
        .collect();
    let costs = CostLayer::from_costs(12, 8, costs).unwrap();
    let svg = svg(&Picture {
        costs: Some(&costs),
        ..bare(&grid)
    });
    let lethal = element(&svg, "lethal").unwrap();
    assert_eq!(
        (attr(lethal, "fill"), attr(lethal, "d")),
        (BLOCKED, "M1 2h3v1h-3z")
    );
    assert_eq!(legend_labels(&svg), ["start", "goal"]);
}

/// Nav2's inflation cost on a map with `resolution` metres per cell: 254 on obstacles, 253
/// within `inscribed` metres, then ⌊252 · e^(−k (d − inscribed))⌋ out to `radius` metres. The
/// distance d is a two-pass 3-4 chamfer, close enough to Euclidean for a picture.
fn inflated(grid: &Grid, resolution: f64, inscribed: f64, radius: f64, k: f64) -> CostLayer {
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    let mut dist: Vec<u32> = (0..w * h)
        .map(|i| {
            let free = grid.is_free(Cell::new((i % w) as u32, (i / w) as u32));
            if free {
                u32::MAX / 2
            } else {
                0
            }
        })
        .collect();
    let steps = [(-1, -1, 4), (0, -1, 3), (1, -1, 4), (-1, 0, 3)];
    for pass in 0..2 {
        for j in 0..w * h {
            let i = if pass == 0 { j } else { w * h - 1 - j };
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            for &(dx, dy, step) in &steps {
                let (dx, dy) = if pass == 0 { (dx, dy) } else { (-dx, -dy) };
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
                    let n = dist[ny as usize * w + nx as usize] + step;
                    dist[i] = dist[i].min(n);
                }
            }
        }
    }
    let costs = dist
        .iter()
        .map(|&d| {
            let metres = d as f64 / 3.0 * resolution;
            match d {
                0 => 254,
                _ if metres <= inscribed => 253,
                _ if metres <= radius => (252.0 * (-k * (metres - inscribed)).exp()) as u8,
                _ => 0,
            }
        })
        .collect();
    CostLayer::from_costs(w as u32, h as u32, costs).unwrap()
}

#[test]
fn an_inflated_2000_map_stays_small() {
    // Nav2's planner benchmark map (2000 × 2000 cells at 5 cm), inflated as Nav2's defaults
    // and the Smac README's advice would: inscribed 0.22 m, radius 0.55 m, k = 3.
    let map = gridplan::maps::load_nav2_file(
        std::path::Path::new("../shared/robot-maps/100by100_10.yaml"),
        &gridplan::grid::MapLimits::default(),
    )
    .unwrap();
    let grid = map.grid();
    let costs = inflated(grid, 0.05, 0.22, 0.55, 3.0);
    let path: Vec<Cell> = (100..1900).map(|i| Cell::new(i, i)).collect();
    let plain = Picture {
        path: &path,
        ..bare(grid)
    };
    let without = svg(&plain).len();
    let svg = svg(&Picture {
        costs: Some(&costs),
        ..plain
    });
    balanced_tags(&svg);
    let shading = svg.len() - without;
    eprintln!("2000 × 2000: {without} bytes without costs, {shading} more with them");
    for id in [
        "cost-1",
        "cost-2",
        "cost-3",
        "cost-4",
        "cost-5",
        "inscribed",
    ] {
        let d = attr(element(&svg, id).unwrap(), "d");
        let rects = d.matches('z').count();
        eprintln!("{id}: {rects} rectangles, {} bytes", d.len());
        // Merged runs: a few per obstacle and block row, where cells number hundreds of
        // thousands per band.
        assert!(rects < 5_000, "{id}: {rects}");
    }
    assert!(legend_labels(&svg).ends_with(&["cost", "inscribed"]));
    assert!(shading < 400_000, "{shading} bytes of shading");
}
