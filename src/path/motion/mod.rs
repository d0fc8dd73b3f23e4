//! Timed itineraries: when a robot that drives a waypoint polyline reaches each waypoint.
//!
//! The model is the simple differential-drive one fleet managers such as Open-RMF schedule
//! with: the robot drives each straight piece between two waypoints with a trapezoidal speed
//! profile (from rest, up to its top speed at its acceleration, down to rest at the next
//! waypoint), then turns in place there by the heading change at its yaw rate, and drives on.
//! It does not turn at the start (its heading there is not known) nor at the goal.
//!
//! A speed mask (Nav2's speed filter, [`SpeedMask`]) caps the speed cell by cell. A piece is
//! then split where the cap changes — at the cell boundaries it crosses — and timed with the
//! standard forward/backward pass: the speed at each split is the most that the acceleration
//! allows from the piece's start (forward) and toward its end (backward), and no more than the
//! caps on either side; each part is then a trapezoid (or triangle) between its two ends.
//!
//! Units are the caller's: lengths in cells times `cell_size` (metres per cell in the world
//! frame, 1 in the cell frame), speeds in those units per second, the yaw rate in rad/s.

mod profile;
mod speed_mask;

pub use speed_mask::{FilterType, SpeedFilter, SpeedLimit, SpeedMask};

use crate::grid::Cell;
use profile::{piece_time, Stretch};
use speed_mask::InForce;

/// A robot's limits, in the itinerary's units. Build it with [`MotionLimits::new`], which
/// checks every value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    max_speed: f64,
    max_acceleration: Option<f64>,
    max_yaw_rate: Option<f64>,
}

/// Why no itinerary was computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// A limit is zero, negative or not finite.
    #[error("{name} must be a finite number above 0, got {value}")]
    InvalidLimit {
        /// The limit's name (`max_speed`, `max_acceleration`, `max_yaw_rate`).
        name: &'static str,
        /// What was given.
        value: f64,
    },
    /// A time came out infinite or undefined: speeds (or a mask's caps) so small, or limits
    /// so large, that the arithmetic overflows.
    #[error("the itinerary's times overflow: the speeds or speed caps are too small or the limits too large")]
    Overflow,
}

impl MotionLimits {
    /// The limits: `max_speed` (units/s), `max_acceleration` (units/s², `None`: the robot
    /// reaches and sheds its speed at once), `max_yaw_rate` (rad/s, `None`: turning takes no
    /// time). Each given value must be finite and above 0.
    pub fn new(
        max_speed: f64,
        max_acceleration: Option<f64>,
        max_yaw_rate: Option<f64>,
    ) -> Result<Self, MotionError> {
        positive("max_speed", max_speed)?;
        if let Some(a) = max_acceleration {
            positive("max_acceleration", a)?;
        }
        if let Some(w) = max_yaw_rate {
            positive("max_yaw_rate", w)?;
        }
        Ok(Self {
            max_speed,
            max_acceleration,
            max_yaw_rate,
        })
    }

    /// The top speed, units/s.
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }

    /// Whether turning in place takes time.
    pub fn turns_take_time(&self) -> bool {
        self.max_yaw_rate.is_some()
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), MotionError> {
    match value.is_finite() && value > 0.0 {
        true => Ok(()),
        false => Err(MotionError::InvalidLimit { name, value }),
    }
}

/// When the robot is at one waypoint, in seconds from the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timed {
    /// When it arrives (0 at the start).
    pub arrive: f64,
    /// When it leaves, after turning in place toward the next waypoint (`arrive` at the goal,
    /// and wherever turning takes no time).
    pub depart: f64,
}

/// The times at each of `waypoints` for a robot with `limits`, capped by `mask` if given.
///
/// - `waypoints`: the polyline's corners in cell coordinates (a cell's centre is its
///   coordinates), as co-linear removal ([`crate::path::remove_collinear`]) leaves them;
///   repeated consecutive waypoints take no time.
/// - `cell_size`: the length of a cell in the units of the speeds (the map's resolution for
///   m/s, 1 for cells/s); finite and above 0.
/// - `mask`: a speed mask lying on the map cell for cell.
///
/// Returns one [`Timed`] per waypoint; the last one's `arrive` is the duration. Times strictly
/// increase along distinct waypoints, and the duration is at least the length over the top
/// speed. O(n) for n waypoints without a mask, O(cells crossed) with one.
///
/// ```
/// use gridplan::grid::Cell;
/// use gridplan::path::{itinerary, MotionLimits};
/// // 10 cells of 0.05 m at 0.5 m/s, reached at once: 1 s.
/// let limits = MotionLimits::new(0.5, None, None).unwrap();
/// let times = itinerary(&[Cell::new(0, 0), Cell::new(10, 0)], 0.05, &limits, None).unwrap();
/// assert!((times[1].arrive - 1.0).abs() < 1e-12);
/// ```
pub fn itinerary(
    waypoints: &[Cell],
    cell_size: f64,
    limits: &MotionLimits,
    mask: Option<&SpeedMask<'_>>,
) -> Result<Vec<Timed>, MotionError> {
    if !(cell_size.is_finite() && cell_size > 0.0) {
        return Err(MotionError::InvalidLimit {
            name: "cell_size",
            value: cell_size,
        });
    }
    let mut times = Vec::with_capacity(waypoints.len());
    let mut clock = 0.0;
    // Nav2 keeps the last limit where the mask is unknown, across turns too.
    let mut in_force = InForce::default();
    let mut stretches: Vec<Stretch> = Vec::new();
    for (i, &here) in waypoints.iter().enumerate() {
        let arrive = clock;
        let turn = match (i.checked_sub(1), waypoints.get(i + 1), limits.max_yaw_rate) {
            (Some(before), Some(&next), Some(rate)) => {
                heading_change(waypoints[before], here, next) / rate
            }
            _ => 0.0,
        };
        let depart = arrive + turn;
        times.push(Timed { arrive, depart });
        clock = depart;
        if let Some(&next) = waypoints.get(i + 1) {
            stretches.clear();
            match mask {
                None => stretches.push(Stretch {
                    length: distance(here, next) * cell_size,
                    speed: limits.max_speed,
                }),
                Some(mask) => {
                    mask.stretches(here, next, cell_size, limits, &mut in_force, &mut stretches)
                }
            }
            clock += piece_time(&stretches, limits.max_acceleration);
        }
        if !clock.is_finite() {
            return Err(MotionError::Overflow);
        }
    }
    Ok(times)
}

/// Euclidean distance between two cells' centres, in cells.
fn distance(a: Cell, b: Cell) -> f64 {
    let (dx, dy) = delta(a, b);
    dx.hypot(dy)
}

fn delta(a: Cell, b: Cell) -> (f64, f64) {
    (
        f64::from(b.x) - f64::from(a.x),
        f64::from(b.y) - f64::from(a.y),
    )
}

/// The angle between the directions `before → here` and `here → next`, in [0, π]: how far
/// the robot turns in place at `here`. Mirroring the rows (the world frame's y is up) and
/// rotating by the map's yaw change no angle's size, so cells give the world's answer.
fn heading_change(before: Cell, here: Cell, next: Cell) -> f64 {
    let (ax, ay) = delta(before, here);
    let (bx, by) = delta(here, next);
    (ax * by - ay * bx).atan2(ax * bx + ay * by).abs()
}
