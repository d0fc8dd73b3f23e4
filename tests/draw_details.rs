//! Pictures as a careful user reads them (issue 13): the raw path stays distinct from the
//! smoothed curve it is drawn over, the title and legend keep their share of a wide picture,
//! and the start and goal discs stay inside the map's frame, in plan and comparison pictures.

use gridplan::draw::{compare_svg, svg, ComparedPath, Picture};
use gridplan::grid::{Cell, Grid};

/// The opening tag of the element with `id`.
fn element<'s>(svg: &'s str, id: &str) -> &'s str {
    let at = svg
        .find(&format!(r#" id="{id}""#))
        .unwrap_or_else(|| panic!("no element {id}"));
    let start = svg[..at].rfind('<').unwrap();
    &svg[start..at + svg[at..].find('>').unwrap() + 1]
}

/// The value of attribute `name` in `tag`, as a number.
fn number(tag: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let at = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    tag[at..at + tag[at..].find('"').unwrap()].parse().unwrap()
}

/// The viewBox width of the document.
fn view_width(svg: &str) -> f64 {
    let tag = &svg[..svg.find('>').unwrap()];
    let at = tag.find("viewBox=\"").unwrap() + 9;
    let parts: Vec<f64> = tag[at..]
        .split('"')
        .next()
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    parts[2]
}

fn picture(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    path: &[Cell],
    smoothed: Option<&[(f64, f64)]>,
) -> String {
    svg(&Picture {
        grid,
        start,
        goal,
        path,
        smoothed,
        expanded_forward: &[],
        expanded_backward: &[],
        title: Some("astar: cost 12.34, 56 expanded"),
        costs: None,
    })
}

fn diagonal(n: u32) -> Vec<Cell> {
    (0..n).map(|i| Cell::new(i, i)).collect()
}

#[test]
fn the_raw_path_is_dashed_on_top_of_the_smoothed_curve() {
    let grid = Grid::from_fn(30, 30, |_, _| true);
    let path = diagonal(30);
    let curve: Vec<(f64, f64)> = path.iter().map(|c| (c.x as f64, c.y as f64)).collect();
    let image = picture(&grid, path[0], path[29], &path, Some(&curve));
    let uses: Vec<&str> = image
        .lines()
        .filter(|l| {
            l.starts_with("<use href=\"#path\"") || l.starts_with("<use href=\"#smoothed\"")
        })
        .collect();
    assert_eq!(uses.len(), 2, "{uses:?}");
    assert!(
        uses[0].contains("#smoothed") && uses[1].contains("#path"),
        "the raw path on top: {uses:?}"
    );
    assert!(uses[1].contains("stroke-dasharray="), "{}", uses[1]);
    assert!(
        number(uses[1], "stroke-width") < number(uses[0], "stroke-width"),
        "thinner: {uses:?}"
    );
    // The legend's swatch is drawn the same way.
    let legend = &image[image.find(r#"<g id="legend""#).unwrap()..];
    assert!(legend.contains("stroke-dasharray="), "{legend}");

    // Without a curve the path is a plain line.
    let plain = picture(&grid, path[0], path[29], &path, None);
    assert!(!plain.contains("stroke-dasharray="));
}

#[test]
fn title_and_legend_keep_their_share_of_a_wide_picture() {
    let share = |n: u32| {
        let grid = Grid::from_fn(n, n, |_, _| true);
        let path = diagonal(n);
        let image = picture(&grid, path[0], path[n as usize - 1], &path, None);
        let font = number(element(&image, "caption"), "font-size");
        font / view_width(&image)
    };
    let (small, wide) = (share(20), share(400));
    assert!(
        wide / small > 0.8 && wide / small < 1.25,
        "the caption is {small:.4} of a small picture's width and {wide:.4} of a wide one's"
    );
}

#[test]
fn start_and_goal_discs_stay_inside_the_frame() {
    for n in [12, 200, 1000, 3000] {
        let grid = Grid::from_fn(n, n, |_, _| true);
        let (start, goal) = (Cell::new(0, 0), Cell::new(n - 1, n - 1));
        let image = picture(&grid, start, goal, &[start, goal], None);
        for id in ["start", "goal"] {
            let disc = element(&image, id);
            let (cx, cy, r) = (number(disc, "cx"), number(disc, "cy"), number(disc, "r"));
            for c in [cx, cy] {
                assert!(c - r >= -1e-9 && c + r <= n as f64 + 1e-9, "{n}²: {disc}");
            }
        }
    }
}

/// The comparison picture of two variants' paths from corner to corner of an open `n × n` map.
fn comparison(n: u32) -> String {
    let grid = Grid::from_fn(n, n, |_, _| true);
    let path = diagonal(n);
    let paths = [
        ComparedPath {
            name: "astar",
            path: &path,
        },
        ComparedPath {
            name: "jps",
            path: &path,
        },
    ];
    compare_svg(&grid, Some((path[0], path[n as usize - 1])), &paths)
}

#[test]
fn a_comparisons_title_and_legend_keep_their_share_of_a_wide_picture() {
    let share = |n: u32| {
        let image = comparison(n);
        let font = number(element(&image, "caption"), "font-size");
        let legend = number(element(&image, "legend"), "font-size");
        (font / view_width(&image), legend / view_width(&image))
    };
    let (small, wide) = (share(20), share(400));
    for (s, w) in [(small.0, wide.0), (small.1, wide.1)] {
        assert!(
            w / s > 0.8 && w / s < 1.25,
            "{s:.4} of a small comparison's width, {w:.4} of a wide one's"
        );
    }
}

#[test]
fn a_comparisons_start_and_goal_discs_stay_inside_the_frame() {
    for n in [12, 200, 1000, 3000] {
        let image = comparison(n);
        for id in ["start", "goal"] {
            let disc = element(&image, id);
            let (cx, cy, r) = (number(disc, "cx"), number(disc, "cy"), number(disc, "r"));
            for c in [cx, cy] {
                assert!(c - r >= -1e-9 && c + r <= n as f64 + 1e-9, "{n}²: {disc}");
            }
        }
    }
}
