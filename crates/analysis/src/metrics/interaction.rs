//! Interaction between robot and hand: strap force, work done by the robot on the hand,
//! motor torque.

use super::series::PlanarSeries;
use crate::error::{check_same_len, check_series, AnalysisError, Result};

/// Magnitude statistics of a planar force (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceStats {
    /// `sqrt(mean(fx^2 + fy^2))` (N).
    pub rms: f64,
    /// `max(sqrt(fx^2 + fy^2))` (N).
    pub peak: f64,
    /// Mean magnitude (N).
    pub mean: f64,
}

/// RMS, peak and mean magnitude of the interaction force samples (N).
pub fn force_stats(force: &PlanarSeries<'_>) -> ForceStats {
    let (mut sum2, mut sum, mut peak) = (0.0, 0.0, 0.0_f64);
    for [x, y] in force.points() {
        let m2 = x * x + y * y;
        sum2 += m2;
        let m = m2.sqrt();
        sum += m;
        peak = peak.max(m);
    }
    let n = force.len() as f64;
    ForceStats {
        rms: (sum2 / n).sqrt(),
        peak,
        mean: sum / n,
    }
}

/// Work done by the robot on the hand, split by the sign of the power (J).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotWork {
    /// Integral of the positive part of `P = F_robot_on_hand . v_hand` (J, >= 0): energy the
    /// robot put into the hand's motion (assistance).
    pub assistive_j: f64,
    /// Integral of the negative part of the power, as a positive magnitude (J, >= 0): energy
    /// the robot took out of the hand's motion (resistance).
    pub resistive_j: f64,
}

impl RobotWork {
    /// Net work on the hand, `assistive_j - resistive_j` (J).
    pub fn net_j(&self) -> f64 {
        self.assistive_j - self.resistive_j
    }
}

/// Work of the robot on the hand from the force it applies to the hand (N, table frame) and
/// the hand velocity (m/s) sampled at `time` (s, strictly increasing). The power is
/// integrated with the trapezoidal rule, and an interval whose power changes sign is split
/// at the linear zero crossing, so the split is exact for piecewise-linear power.
pub fn robot_work(
    time: &[f64],
    force_on_hand: &PlanarSeries<'_>,
    hand_velocity: &PlanarSeries<'_>,
) -> Result<RobotWork> {
    check_series("time", time, 2)?;
    check_same_len("time", time, force_on_hand.name(), force_on_hand.x())?;
    force_on_hand.check_same_len(hand_velocity)?;
    if let Some(i) = time.windows(2).position(|w| w[1] <= w[0]) {
        return Err(AnalysisError::InvalidParameter {
            name: "time".into(),
            expected: "strictly increasing instants".into(),
            got: format!(
                "time[{}] = {} after time[{}] = {}",
                i + 1,
                time[i + 1],
                i,
                time[i]
            ),
        });
    }
    let power = |i: usize| {
        let f = force_on_hand.point(i);
        let v = hand_velocity.point(i);
        f[0] * v[0] + f[1] * v[1]
    };
    let (mut pos, mut neg) = (0.0, 0.0);
    let mut p0 = power(0);
    for i in 1..time.len() {
        let p1 = power(i);
        let h = time[i] - time[i - 1];
        if p0 >= 0.0 && p1 >= 0.0 {
            pos += 0.5 * (p0 + p1) * h;
        } else if p0 <= 0.0 && p1 <= 0.0 {
            neg -= 0.5 * (p0 + p1) * h;
        } else {
            // Opposite signs: zero at the fraction s of the interval.
            let s = p0 / (p0 - p1);
            let (a, b) = (0.5 * p0 * s * h, 0.5 * p1 * (1.0 - s) * h);
            if p0 > 0.0 {
                pos += a;
                neg -= b;
            } else {
                neg -= a;
                pos += b;
            }
        }
        p0 = p1;
    }
    Ok(RobotWork {
        assistive_j: pos,
        resistive_j: neg,
    })
}

/// Largest absolute torque over both motors (N m).
pub fn peak_motor_torque(tau1: &[f64], tau2: &[f64]) -> Result<f64> {
    check_series("tau1", tau1, 1)?;
    check_series("tau2", tau2, 1)?;
    Ok(tau1
        .iter()
        .chain(tau2)
        .fold(0.0, |m: f64, t| m.max(t.abs())))
}
