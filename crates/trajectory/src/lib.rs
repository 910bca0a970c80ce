//! Target paths for the tracking task, in the table frame (origin at robot axis A, x to the
//! subject's right, y away from the subject; metres, seconds, radians).
//!
//! - [`EllipseSpec`]: the paper's ellipse (eccentricity 0.94), traversed at constant speed
//!   along the arc (arc-length parameterised, not constant parametric angle).
//! - [`CircleSpec`]: a circle at constant speed.
//! - [`LineSpec`]: a straight out-and-back line with a smooth (sinusoidal) speed profile, so
//!   that velocity and acceleration stay continuous at the turnarounds.
//!
//! A spec is checked and turned into a [`Path`] once (for the ellipse that precomputes a table
//! of the arc-length inverse); [`Path::sample`] is then cheap and allocation-free.
mod ellipse;
pub mod placement;

pub use ellipse::Ellipse;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use std::fmt;

/// Default centre of every path (m, table frame): the task placement's ellipse centre
/// ([`placement::ELLIPSE_CENTRE`]).
pub const DEFAULT_CENTRE: [f64; 2] = placement::ELLIPSE_CENTRE;
/// The paper's eccentricity ("an elliptical trajectory with eccentricity of 0.94").
pub const PAPER_ECCENTRICITY: f64 = 0.94;
/// Semi-major axis of the feasibility study's ellipse (m).
pub const DEFAULT_SEMI_MAJOR: f64 = 0.11;
/// Period of one lap (s), from the feasibility study.
pub const DEFAULT_PERIOD: f64 = 5.0;
/// Largest accepted eccentricity: beyond it the ellipse degenerates towards a doubled line.
pub const MAX_ECCENTRICITY: f64 = 0.999;

/// An invalid path parameter: names the parameter and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError(pub String);

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for SpecError {}

/// The target at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Position (m).
    pub pos: [f64; 2],
    /// Velocity (m/s).
    pub vel: [f64; 2],
    /// Acceleration (m/s^2).
    pub acc: [f64; 2],
    /// Fraction of the current lap, in [0, 1).
    pub phase: f64,
    /// Number of completed laps (a whole number, as f64) since phase 0 of lap 0.
    pub lap: f64,
}

/// An ellipse traversed at constant speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EllipseSpec {
    /// Centre (m, table frame).
    pub centre: [f64; 2],
    /// Semi-major axis a (m), > 0.
    pub semi_major: f64,
    /// Eccentricity e in [0, 0.999]; the semi-minor axis is a sqrt(1 - e^2).
    pub eccentricity: f64,
    /// Angle of the major axis from the table x axis (rad); pi/2 puts it along y.
    pub orientation: f64,
    /// Time of one lap (s), > 0.
    pub period: f64,
    /// Phase at t = 0, in [0, 1); phase 0 is the end of the major axis in the `orientation`
    /// direction.
    pub start_phase: f64,
    /// Direction of travel seen from above (x right, y away): counterclockwise by default.
    pub clockwise: bool,
}

impl Default for EllipseSpec {
    fn default() -> Self {
        EllipseSpec {
            centre: DEFAULT_CENTRE,
            semi_major: DEFAULT_SEMI_MAJOR,
            eccentricity: PAPER_ECCENTRICITY,
            orientation: PI / 2.0,
            period: DEFAULT_PERIOD,
            start_phase: 0.0,
            clockwise: false,
        }
    }
}

/// A circle traversed at constant speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CircleSpec {
    /// Centre (m, table frame).
    pub centre: [f64; 2],
    /// Radius (m), > 0.
    pub radius: f64,
    /// Angle from the table x axis of the point at phase 0 (rad).
    pub orientation: f64,
    /// Time of one lap (s), > 0.
    pub period: f64,
    /// Phase at t = 0, in [0, 1).
    pub start_phase: f64,
    /// Direction of travel seen from above: counterclockwise by default.
    pub clockwise: bool,
}

impl Default for CircleSpec {
    fn default() -> Self {
        CircleSpec {
            centre: DEFAULT_CENTRE,
            radius: 0.08,
            orientation: PI / 2.0,
            period: DEFAULT_PERIOD,
            start_phase: 0.0,
            clockwise: false,
        }
    }
}

/// A straight segment traversed out and back once per period. The distance from the start end
/// is `length/2 (1 - cos(2 pi phase))`: zero speed and finite acceleration at both ends, peak
/// speed `pi length / period` in the middle. (A constant-speed out-and-back would need an
/// infinite acceleration at each turnaround, which no arm or robot can follow.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineSpec {
    /// Midpoint of the segment (m, table frame).
    pub centre: [f64; 2],
    /// End-to-end length (m), > 0.
    pub length: f64,
    /// Direction from the start end to the far end, from the table x axis (rad).
    pub orientation: f64,
    /// Time of one out-and-back (s), > 0.
    pub period: f64,
    /// Phase at t = 0, in [0, 1); phase 0 is the start end, 0.5 the far end.
    pub start_phase: f64,
}

impl Default for LineSpec {
    fn default() -> Self {
        LineSpec {
            centre: DEFAULT_CENTRE,
            length: 0.2,
            orientation: PI / 2.0,
            period: DEFAULT_PERIOD,
            start_phase: 0.0,
        }
    }
}

/// Any of the paths.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PathSpec {
    Ellipse(EllipseSpec),
    Circle(CircleSpec),
    Line(LineSpec),
}

impl Default for PathSpec {
    fn default() -> Self {
        PathSpec::Ellipse(EllipseSpec::default())
    }
}

fn check_finite(name: &str, v: f64) -> Result<(), SpecError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SpecError(format!(
            "{name} must be a finite number, got {v}"
        )))
    }
}
fn check_positive(name: &str, v: f64, unit: &str) -> Result<(), SpecError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(SpecError(format!("{name} must be > 0 {unit}, got {v}")))
    }
}
fn check_phase(v: f64) -> Result<(), SpecError> {
    if (0.0..1.0).contains(&v) {
        Ok(())
    } else {
        Err(SpecError(format!("start_phase must be in [0, 1), got {v}")))
    }
}
fn check_centre(c: [f64; 2]) -> Result<(), SpecError> {
    check_finite("centre_x", c[0])?;
    check_finite("centre_y", c[1])
}

impl PathSpec {
    /// Check the parameters (cheap; no table is built).
    pub fn check(&self) -> Result<(), SpecError> {
        match *self {
            PathSpec::Ellipse(s) => {
                check_centre(s.centre)?;
                check_positive("semi_major", s.semi_major, "m")?;
                if !(0.0..=MAX_ECCENTRICITY).contains(&s.eccentricity) {
                    return Err(SpecError(format!(
                        "eccentricity must be in [0, {MAX_ECCENTRICITY}], got {}",
                        s.eccentricity
                    )));
                }
                check_finite("orientation", s.orientation)?;
                check_positive("period", s.period, "s")?;
                check_phase(s.start_phase)
            }
            PathSpec::Circle(s) => {
                check_centre(s.centre)?;
                check_positive("radius", s.radius, "m")?;
                check_finite("orientation", s.orientation)?;
                check_positive("period", s.period, "s")?;
                check_phase(s.start_phase)
            }
            PathSpec::Line(s) => {
                check_centre(s.centre)?;
                check_positive("length", s.length, "m")?;
                check_finite("orientation", s.orientation)?;
                check_positive("period", s.period, "s")?;
                check_phase(s.start_phase)
            }
        }
    }

    /// Check the parameters and precompute what evaluation needs (for the ellipse, a table of
    /// 2049 nodes, about 0.5 ms).
    pub fn build(&self) -> Result<Path, SpecError> {
        self.check()?;
        let kind = match *self {
            PathSpec::Ellipse(s) => Kind::Ellipse(Ellipse::new(s.semi_major, s.eccentricity)),
            PathSpec::Circle(_) => Kind::Circle,
            PathSpec::Line(_) => Kind::Line,
        };
        let (orientation, period, start_phase, centre) = match *self {
            PathSpec::Ellipse(s) => (s.orientation, s.period, s.start_phase, s.centre),
            PathSpec::Circle(s) => (s.orientation, s.period, s.start_phase, s.centre),
            PathSpec::Line(s) => (s.orientation, s.period, s.start_phase, s.centre),
        };
        let inv_period = 1.0 / period;
        let (speed, sign) = match (&kind, self) {
            (Kind::Ellipse(e), PathSpec::Ellipse(s)) => (
                e.perimeter() * inv_period,
                if s.clockwise { -1.0 } else { 1.0 },
            ),
            _ => (0.0, 1.0),
        };
        Ok(Path {
            spec: *self,
            kind,
            centre,
            rot: [orientation.cos(), orientation.sin()],
            inv_period,
            start_phase,
            speed,
            sign,
        })
    }
}

#[derive(Debug, Clone)]
enum Kind {
    Ellipse(Ellipse),
    Circle,
    Line,
}

/// A checked path, ready to be sampled. Cloning is cheap (the ellipse table is shared).
#[derive(Debug, Clone)]
pub struct Path {
    spec: PathSpec,
    kind: Kind,
    centre: [f64; 2],
    rot: [f64; 2],
    inv_period: f64,
    start_phase: f64,
    /// Ellipse: the speed along the arc (m/s) and the direction sign (-1 clockwise), worked
    /// out once (0 and 1 for the other shapes).
    speed: f64,
    sign: f64,
}

/// `x.floor()` for every `x` (signed zeros, NaN and infinities included), inline: without
/// SSE4.1 `f64::floor` is a library call, once per sample.
#[inline]
fn floor_f64(x: f64) -> f64 {
    // The usual case, a positive lap count below 2^52: the truncation is the floor, of the
    // same (positive) sign (false for NaN; zeros take the general path for their sign).
    if x > 0.0 && x < 4_503_599_627_370_496.0 {
        return x as i64 as f64;
    }
    // 2^52: from here on every f64 is a whole number
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x.floor();
    }
    let t = x as i64 as f64;
    let f = if t > x { t - 1.0 } else { t };
    f.copysign(x)
}

impl Path {
    /// The spec this path was built from.
    pub fn spec(&self) -> &PathSpec {
        &self.spec
    }

    /// Length of one lap along the path (m); for the line, out and back (2 x length).
    pub fn lap_length(&self) -> f64 {
        match (&self.kind, &self.spec) {
            (Kind::Ellipse(e), _) => e.perimeter(),
            (Kind::Circle, PathSpec::Circle(s)) => TAU * s.radius,
            (Kind::Line, PathSpec::Line(s)) => 2.0 * s.length,
            _ => unreachable!("kind and spec are built together"),
        }
    }

    /// Time of one lap (s).
    pub fn period(&self) -> f64 {
        1.0 / self.inv_period
    }

    /// The target at time `t` (s). Allocation-free.
    #[inline]
    pub fn sample(&self, t: f64) -> Sample {
        let laps = self.start_phase + t * self.inv_period;
        let lap = floor_f64(laps);
        let mut phase = laps - lap;
        if phase >= 1.0 {
            phase = 0.0; // rounding of laps - floor(laps) just below an integer
        }
        let (p, v, a) = match (&self.kind, &self.spec) {
            (Kind::Ellipse(e), PathSpec::Ellipse(_)) => e.local(phase, self.speed, self.sign),
            (Kind::Circle, PathSpec::Circle(s)) => {
                let w = TAU * self.inv_period;
                let sign = if s.clockwise { -1.0 } else { 1.0 };
                let th = TAU * phase;
                let (sn, cs) = th.sin_cos();
                let r = s.radius;
                (
                    [r * cs, sign * r * sn],
                    [-r * w * sn, sign * r * w * cs],
                    [-r * w * w * cs, -sign * r * w * w * sn],
                )
            }
            (Kind::Line, PathSpec::Line(s)) => {
                let w = TAU * self.inv_period;
                let half = 0.5 * s.length;
                let (sn, cs) = (TAU * phase).sin_cos();
                (
                    [-half * cs, 0.0],
                    [half * w * sn, 0.0],
                    [half * w * w * cs, 0.0],
                )
            }
            _ => unreachable!("kind and spec are built together"),
        };
        let [c, s] = self.rot;
        let rot = |q: [f64; 2]| [c * q[0] - s * q[1], s * q[0] + c * q[1]];
        let pr = rot(p);
        Sample {
            pos: [self.centre[0] + pr[0], self.centre[1] + pr[1]],
            vel: rot(v),
            acc: rot(a),
            phase,
            lap,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::floor_f64;

    #[test]
    fn inline_floor_matches_the_library() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 - f64::EPSILON / 2.0,
            -1e-300,
            5e-324,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for k in 0..10_000 {
            let x = (k as f64 - 5000.0) * 0.000_731 * (1.0 + k as f64);
            xs.extend([x, x.next_up(), x.next_down()]);
        }
        for x in xs {
            assert_eq!(floor_f64(x).to_bits(), x.floor().to_bits(), "{x}");
        }
        assert!(floor_f64(f64::NAN).is_nan());
    }
}
