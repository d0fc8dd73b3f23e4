//! Thinning the smoothed curve before it is drawn: samples on a straight line between their
//! neighbours add bytes but nothing visible.

/// Samples of the smoothed curve within this many cells of the chord between their kept
/// neighbours are left out: half the precision coordinates are written with, so the drawn
/// curve is the sampled one to within rounding and clears the obstacles just as well.
pub(super) const SIMPLIFY_TOLERANCE: f64 = 0.0005;
/// The longest stretch of samples [`simplify`] replaces by one chord.
const MAX_SPAN: usize = 256;

/// `points` without the samples that lie within `tol` of the chord between their kept
/// neighbours: straight stretches shrink to their ends, curves keep enough samples to stay
/// within `tol` of the original polyline. Greedy, looking back at most [`MAX_SPAN`] samples,
/// so O(n · MAX_SPAN) time; the first and last points are always kept.
pub(super) fn simplify(points: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    let Some(&last) = points.last() else {
        return Vec::new();
    };
    let mut kept = vec![points[0]];
    let mut anchor = 0;
    for i in 2..points.len() {
        let (a, b) = (points[anchor], points[i]);
        let fits = i - anchor <= MAX_SPAN
            && points[anchor + 1..i]
                .iter()
                .all(|&p| segment_distance(p, a, b) <= tol);
        if !fits {
            anchor = i - 1;
            kept.push(points[anchor]);
        }
    }
    if points.len() > 1 {
        kept.push(last);
    }
    kept
}

/// Distance from `p` to the segment `a`–`b`.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simplify_drops_only_collinear_samples() {
        assert!(simplify(&[], 0.01).is_empty());
        assert_eq!(simplify(&[(1.0, 2.0)], 0.01), [(1.0, 2.0)]);
        // A straight line sampled densely, with a repeat: its two ends.
        let mut line: Vec<(f64, f64)> = (0..=100)
            .map(|i| (i as f64 * 0.1, i as f64 * 0.05))
            .collect();
        line.insert(50, line[50]);
        assert_eq!(simplify(&line, 1e-6), [(0.0, 0.0), (10.0, 5.0)]);
        // An L: the corner stays.
        let l: Vec<(f64, f64)> = (0..=10)
            .map(|i| (i as f64, 0.0))
            .chain((1..=10).map(|i| (10.0, i as f64)))
            .collect();
        assert_eq!(simplify(&l, 1e-6), [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)]);
        // A quarter circle keeps its shape: every sample within the tolerance of the result,
        // with fewer points.
        let arc: Vec<(f64, f64)> = (0..=1000)
            .map(|i| {
                let a = i as f64 / 1000.0 * std::f64::consts::FRAC_PI_2;
                (10.0 * a.cos(), 10.0 * a.sin())
            })
            .collect();
        let kept = simplify(&arc, 0.01);
        assert!(kept.len() < arc.len() / 4, "{}", kept.len());
        assert_eq!((kept[0], kept[kept.len() - 1]), (arc[0], arc[1000]));
        for &p in &arc {
            let d = kept
                .windows(2)
                .map(|w| segment_distance(p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 0.01 + 1e-12, "{p:?} {d}");
        }
        // A long straight stretch is cut every MAX_SPAN samples at most.
        let long: Vec<(f64, f64)> = (0..=1000).map(|i| (i as f64, 0.0)).collect();
        assert!(simplify(&long, 1e-6).len() <= 1000 / MAX_SPAN + 2);
    }
}
