//! The time to drive one straight piece from rest to rest: a trapezoidal speed profile, or with
//! speed caps along the piece the forward/backward pass over its parts.

/// A part of a piece with one speed cap: its length and the most speed allowed on it (the
/// robot's top speed, or less where a mask caps it). Both finite; the speed above 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Stretch {
    /// Length, units.
    pub length: f64,
    /// Speed cap, units/s.
    pub speed: f64,
}

/// Seconds to drive `stretches` in order, from rest to rest.
///
/// Without an acceleration limit the robot drives each stretch at its cap. With one (`a`), the
/// speed `b[k]` at the boundary before stretch `k` is the largest that
/// - the caps on both sides allow (`b[k] ≤ min(v[k−1], v[k])`, `b[0] = b[n] = 0`),
/// - accelerating from the start allows: `b[k]² ≤ b[k−1]² + 2a·d[k−1]` (forward pass),
/// - braking to the end allows: `b[k]² ≤ b[k+1]² + 2a·d[k]` (backward pass).
///
/// Each stretch is then driven as fast as its cap and its two boundary speeds allow: up at `a`,
/// level at the cap if it gets there, down at `a` — a trapezoid, or a triangle peaking at
/// √((2a·d + u² + w²) / 2). The passes make both ends reachable from each other, so the peak is
/// never below either. O(n).
pub(super) fn piece_time(stretches: &[Stretch], acceleration: Option<f64>) -> f64 {
    let Some(a) = acceleration else {
        return stretches
            .iter()
            .map(|s| s.length / s.speed)
            .fold(0.0, |t, dt| t + dt);
    };
    let n = stretches.len();
    // b[k] is the speed entering stretch k; b[n] the speed at the end.
    let mut b = vec![0.0; n + 1];
    for k in 1..n {
        let cap = stretches[k - 1].speed.min(stretches[k].speed);
        let reachable = (b[k - 1] * b[k - 1] + 2.0 * a * stretches[k - 1].length).sqrt();
        b[k] = cap.min(reachable);
    }
    for k in (1..n).rev() {
        let stoppable = (b[k + 1] * b[k + 1] + 2.0 * a * stretches[k].length).sqrt();
        b[k] = b[k].min(stoppable);
    }
    stretches
        .iter()
        .enumerate()
        .map(|(k, s)| stretch_time(s, b[k], b[k + 1], a))
        .fold(0.0, |t, dt| t + dt)
}

/// Seconds to drive one stretch entering at `u` and leaving at `w` (each reachable from the
/// other within its length at `a`, neither above its cap).
fn stretch_time(s: &Stretch, u: f64, w: f64, a: f64) -> f64 {
    let peak = ((2.0 * a * s.length + u * u + w * w) / 2.0).sqrt();
    if peak <= s.speed {
        // A triangle: up to the peak, straight down again. `max` guards rounding at the ends.
        return ((peak - u).max(0.0) + (peak - w).max(0.0)) / a;
    }
    let v = s.speed;
    let up = (v * v - u * u) / (2.0 * a);
    let down = (v * v - w * w) / (2.0 * a);
    (v - u) / a + (v - w) / a + (s.length - up - down).max(0.0) / v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs().max(1.0)
    }

    #[test]
    fn a_long_piece_is_a_trapezoid_and_a_short_one_a_triangle() {
        let one = |length| [Stretch { length, speed: 2.0 }];
        // 2 m/s at 1 m/s²: 2 s and 2 m up, 2 s and 2 m down, 6 m level in 3 s.
        assert!(close(piece_time(&one(10.0), Some(1.0)), 7.0));
        // 2 m: a triangle peaking at √2 m/s after 1 m, 2·√2 s in all.
        assert!(close(piece_time(&one(2.0), Some(1.0)), 2.0 * 2f64.sqrt()));
        assert!(close(piece_time(&one(10.0), None), 5.0));
    }

    #[test]
    fn a_slow_stretch_is_braked_for_and_left_at_once() {
        // 8 m at up to 2 m/s, then 4 m at 1 m/s, from rest to rest at 1 m/s².
        let stretches = [
            Stretch {
                length: 8.0,
                speed: 2.0,
            },
            Stretch {
                length: 4.0,
                speed: 1.0,
            },
        ];
        // First: up to 2 (2 s, 2 m), down to 1 (1 s, 1.5 m), 4.5 m level (2.25 s).
        // Second: level at 1 for 3.5 m (3.5 s), down to 0 (1 s, 0.5 m).
        let expected = 2.0 + 1.0 + 2.25 + 3.5 + 1.0;
        assert!(close(piece_time(&stretches, Some(1.0)), expected));
        // Split in two equal halves the piece takes as long as whole.
        let half = Stretch {
            length: 4.0,
            speed: 2.0,
        };
        let whole = Stretch {
            length: 8.0,
            speed: 2.0,
        };
        assert!(close(
            piece_time(&[half, half], Some(1.0)),
            piece_time(&[whole], Some(1.0))
        ));
    }
}
