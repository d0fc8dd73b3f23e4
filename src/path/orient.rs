//! The exact orientation predicate: on which side of the line through `p` and `q` a point `c`
//! lies, decided without rounding for any finite `f64` inputs. The collision check of smoothed
//! curves ([`segment_clear`](super::segment_clear)) rests on it.

use std::cmp::Ordering;

/// The sign of `(q.x − p.x)(c.y − p.y) − (q.y − p.y)(c.x − p.x)`, exactly: `Greater` when `c`
/// lies to the left of `p → q` (counter-clockwise in a y-up frame), `Less` to the right,
/// `Equal` on the line (or when `p == q`).
///
/// Why it is exact, in two stages:
///
/// 1. **Filter.** The expression is evaluated in `f64` as `det = l − r`. Under the standard
///    model of IEEE arithmetic with gradual underflow (each operation is exact times `1 + δ`,
///    `|δ| ≤ u = 2⁻⁵³`, plus for a product an absolute `|η| ≤ 2⁻¹⁰⁷⁵` when it lands among the
///    subnormals; a sum or difference that lands there is exact), the four differences, two
///    products and one subtraction give `|det − exact| ≤ 4.01·u·(|l| + |r|) + 2.01·2⁻¹⁰⁷⁵`.
///    The bound used, `(|l| + |r|)·2⁻⁵⁰ + 2⁻¹⁰⁷⁰`, is about twice that even after its own
///    rounding, so when `|det|` exceeds it `det` has the exact value's sign. Overflow can only
///    produce an infinity or NaN, for which both comparisons fail and the exact stage decides.
/// 2. **Exact stage.** Expanded, the expression is the sum of six products of two inputs,
///    `q.x·c.y − q.x·p.y − p.x·c.y − q.y·c.x + q.y·p.x + p.y·c.x` (the `p.x·p.y` terms cancel).
///    Every finite `f64` is `m·2ᵉ` with an integer `|m| < 2⁵³`, so every product is exactly
///    `m₁m₂·2^(e₁+e₂)` with `|m₁m₂| < 2¹⁰⁶`: an `i128` and an exponent, no rounding, whatever
///    the magnitudes (subnormals included). [`sign_of_sum`] then adds the six terms from the
///    largest exponent down in one `i128`, stopping as soon as the running sum outweighs
///    everything still to come; it never rounds either.
pub(super) fn orientation(p: (f64, f64), q: (f64, f64), c: (f64, f64)) -> Ordering {
    let l = (q.0 - p.0) * (c.1 - p.1);
    let r = (q.1 - p.1) * (c.0 - p.0);
    let det = l - r;
    let bound = (l.abs() + r.abs()) * FILTER_RELATIVE + FILTER_ABSOLUTE;
    if det > bound {
        return Ordering::Greater;
    }
    if -det > bound {
        return Ordering::Less;
    }
    let products = [
        (q.0, c.1, false),
        (q.0, p.1, true),
        (p.0, c.1, true),
        (q.1, c.0, true),
        (q.1, p.0, false),
        (p.1, c.0, false),
    ];
    sign_of_sum(products.map(|(a, b, negate)| {
        let ((ma, ea), (mb, eb)) = (split(a), split(b));
        let m = ma as i128 * mb as i128;
        (if negate { -m } else { m }, ea + eb)
    }))
}

/// 2⁻⁵⁰ = 8u: the filter's relative error bound, with room to spare (see [`orientation`]).
const FILTER_RELATIVE: f64 = 1.0 / (1u64 << 50) as f64;

/// 2⁻¹⁰⁷⁰: covers the absolute error two products can make among the subnormals.
const FILTER_ABSOLUTE: f64 = f64::from_bits(1 << 4); // 16 · 2⁻¹⁰⁷⁴

/// A finite `f64` as `(m, e)` with `v = m·2ᵉ` exactly and `|m| < 2⁵³`.
fn split(v: f64) -> (i64, i32) {
    debug_assert!(v.is_finite(), "orientation takes finite coordinates");
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = (bits & ((1 << 52) - 1)) as i64;
    let (m, e) = if biased == 0 {
        (fraction, -1074) // zero or subnormal: no hidden bit
    } else {
        (fraction | 1 << 52, biased - 1075)
    };
    (if bits >> 63 == 1 { -m } else { m }, e)
}

/// The sign of `Σ mᵢ·2^eᵢ` for terms with `|mᵢ| < 2¹⁰⁶`, exactly.
///
/// The terms are taken from the largest exponent down; the running sum `acc·2^exp` is kept in
/// one `i128`. Before moving to a term with a smaller exponent (a left shift of `acc` by
/// `shift` bits), the sum may already be decided: the terms still to come are at most six, each
/// below `2^(106 + e)` with `e` the next exponent, so together below `2^(109 + e)`, while
/// `|acc·2^exp| ≥ 2^(bits − 1 + shift + e)` for an `acc` of `bits` significant bits. So
/// `bits + shift ≥ 110` decides the sign as `acc`'s. Otherwise `|acc| < 2^(109 − shift)`, the
/// shift keeps it below 2¹⁰⁹, and adding a term keeps it below 2¹¹⁰: nothing overflows, and
/// every step is exact.
fn sign_of_sum(mut terms: [(i128, i32); 6]) -> Ordering {
    terms.sort_unstable_by_key(|&(_, e)| std::cmp::Reverse(e));
    let mut acc: i128 = 0;
    let mut exp = terms[0].1;
    for (m, e) in terms {
        if m == 0 {
            continue; // a zero input: its exponent must not drag the others down
        }
        if acc != 0 {
            let shift = (exp - e) as u32;
            let bits = 128 - acc.unsigned_abs().leading_zeros();
            if bits + shift >= 110 {
                return acc.cmp(&0);
            }
            acc <<= shift;
        }
        acc += m;
        exp = e;
    }
    acc.cmp(&0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cmp::Ordering::{Equal, Greater, Less};

    /// The same determinant in exact integers, for inputs that are multiples of 2⁻²⁰ below 2²⁰.
    fn reference(p: (f64, f64), q: (f64, f64), c: (f64, f64)) -> Ordering {
        let s = |v: f64| {
            let scaled = v * (1u64 << 20) as f64;
            assert_eq!(scaled.fract(), 0.0, "{v} is not a multiple of 2^-20");
            scaled as i128
        };
        let (px, py, qx, qy, cx, cy) = (s(p.0), s(p.1), s(q.0), s(q.1), s(c.0), s(c.1));
        ((qx - px) * (cy - py) - (qy - py) * (cx - px)).cmp(&0)
    }

    #[test]
    fn split_is_exact() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.5,
            0.1,
            1e300,
            -1e-300,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            f64::MAX,
        ] {
            let (m, e) = split(v);
            assert!(m.unsigned_abs() < 1 << 53);
            // m·2^e by two exact power-of-two scalings (each in range on its own).
            let half = e / 2;
            let back = m as f64 * 2f64.powi(half) * 2f64.powi(e - half);
            assert_eq!(back, v, "{v:e}");
        }
    }

    #[test]
    fn signs_of_simple_cases() {
        assert_eq!(orientation((0.0, 0.0), (1.0, 0.0), (0.5, 1.0)), Greater);
        assert_eq!(orientation((0.0, 0.0), (1.0, 0.0), (0.5, -1.0)), Less);
        assert_eq!(orientation((0.0, 0.0), (1.0, 1.0), (0.5, 0.5)), Equal);
        assert_eq!(orientation((2.0, 2.0), (2.0, 2.0), (0.5, 0.5)), Equal);
    }

    /// Points a hair off a line through a lattice corner, where the filter cannot decide and
    /// the exact stage must: off by one unit in the last place either way, then exactly on.
    #[test]
    fn hair_widths_from_a_corner() {
        let (p, q) = ((0.0, 2.0), (2.0, 0.0)); // the line x + y = 2, through (0.5, 1.5)
        let corner = (0.5, 1.5);
        assert_eq!(orientation(p, q, corner), Equal);
        let up = (0.5, f64::from_bits(1.5f64.to_bits() + 1));
        let down = (0.5, f64::from_bits(1.5f64.to_bits() - 1));
        assert_eq!(orientation(p, q, up), Greater);
        assert_eq!(orientation(p, q, down), Less);
        // A long segment across a 2²⁰-wide map and points on it or one unit in the last place
        // off it: the determinant (≈ 2⁻³²) is far below what the filter can resolve.
        let (p, q) = ((0.0, 0.0), (1048575.0, 524287.5));
        assert_eq!(orientation(p, q, (2.0, 1.0)), Equal);
        assert_eq!(
            orientation(p, q, (2.0, f64::from_bits(1f64.to_bits() + 1))),
            Greater
        );
        assert_eq!(
            orientation(p, q, (2.0, f64::from_bits(1f64.to_bits() - 1))),
            Less
        );
        assert_eq!(
            orientation(q, p, (2.0, f64::from_bits(1f64.to_bits() + 1))),
            Less
        );
    }

    /// Kettner et al.'s classroom example ("Classroom examples of robustness problems in
    /// geometric computations", 2008): base points a few units in the last place from
    /// (0.5, 0.5), against the line through (24, 24) and (12, 12). The exact sign is that of
    /// `px − py`; plain `f64` evaluation gets most of them wrong (zero or the wrong sign), so
    /// this needs the exact stage.
    #[test]
    fn classroom_example_near_a_line() {
        let ulp = f64::from_bits(0.5f64.to_bits() + 1) - 0.5;
        let (q, c) = ((24.0, 24.0), (12.0, 12.0));
        let mut naive_wrong_sign = 0;
        for i in 0..64 {
            for j in 0..64 {
                let p = (0.5 + i as f64 * ulp, 0.5 + j as f64 * ulp);
                let want = i.cmp(&j);
                assert_eq!(orientation(p, q, c), want, "{i} {j}");
                let naive = (q.0 - p.0) * (c.1 - p.1) - (q.1 - p.1) * (c.0 - p.0);
                naive_wrong_sign += usize::from(naive.partial_cmp(&0.0) == Some(want.reverse()));
            }
        }
        assert!(
            naive_wrong_sign > 100,
            "plain f64 should fail here: {naive_wrong_sign}"
        );
    }

    /// Terms with exponents a thousand bits apart: the small one decides when the large ones
    /// cancel exactly, and is outweighed when they do not.
    #[test]
    fn wide_exponent_ranges() {
        let tiny = f64::from_bits(1); // 2⁻¹⁰⁷⁴
                                      // p = (tiny, 0), q = (0, tiny), c = (0, 0): the determinant is tiny² > 0, which no
                                      // f64 evaluation can see.
        assert_eq!(orientation((tiny, 0.0), (0.0, tiny), (0.0, 0.0)), Greater);
        assert_eq!(orientation((0.0, tiny), (tiny, 0.0), (0.0, 0.0)), Less);
        let big = 1e300;
        assert_eq!(orientation((0.0, 0.0), (big, big), (big, big)), Equal);
        assert_eq!(
            orientation((0.0, 0.0), (big, big), (big, big + 1e284)),
            Greater
        );
        assert_eq!(orientation((0.0, 0.0), (1.0, 1.0), (tiny, 0.0)), Less);
        assert_eq!(orientation((0.0, 0.0), (1.0, 1.0), (0.0, tiny)), Greater);
    }

    /// Seeded random inputs on the 2⁻²⁰ lattice, many of them exactly collinear or within a
    /// lattice step of it, against the integer determinant.
    #[test]
    fn agrees_with_integer_arithmetic() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let coordinate = |next: &mut dyn FnMut() -> u64| {
            let v = (next() % (1 << 30)) as f64 / (1u64 << 20) as f64;
            if next() % 2 == 0 {
                v.floor() + 0.5
            } else {
                v
            }
        };
        let mut seen = [0usize; 3];
        for _ in 0..20_000 {
            let p = (coordinate(&mut next), coordinate(&mut next));
            let q = (coordinate(&mut next), coordinate(&mut next));
            // c on the line p + k/8·(q − p), nudged by at most one lattice step.
            let k = (next() % 17) as f64 / 8.0;
            let nudge = |n: u64| (n % 3) as f64 - 1.0;
            let step = 1.0 / (1u64 << 20) as f64;
            let c = (
                p.0 + k * (q.0 - p.0) + nudge(next()) * step * (next() % 2) as f64,
                p.1 + k * (q.1 - p.1) + nudge(next()) * step * (next() % 2) as f64,
            );
            let c = (
                (c.0 * (1u64 << 20) as f64).round() / (1u64 << 20) as f64,
                (c.1 * (1u64 << 20) as f64).round() / (1u64 << 20) as f64,
            );
            let want = reference(p, q, c);
            assert_eq!(orientation(p, q, c), want, "{p:?} {q:?} {c:?}");
            seen[(want as i8 + 1) as usize] += 1;
        }
        assert!(seen.iter().all(|&n| n > 1000), "{seen:?}");
    }
}
