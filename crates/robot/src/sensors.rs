//! The robot's sensors as its controller sees them: quadrature-decoded incremental encoders
//! at the joints, a velocity estimate from the counts, and the 3-axis force sensor at B.

use pulsr_rng::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Encoder resolution. Paper: two-phase 600 pulse/rev encoders at A (and B). Decoded x4
/// (every edge of both channels) and mounted on the joint (`mount_ratio` = 1) this gives
/// 2400 counts per joint revolution, 2.618 mrad per count (0.79 mm at 0.3 m). A
/// `mount_ratio` of 100 models an encoder on the motor shaft instead.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EncoderParams {
    /// Pulses per revolution of one channel. Paper: 600.
    pub pulses_per_rev: f64,
    /// Counts per pulse from the decoder (1, 2 or 4). Default 4 (x4 quadrature).
    pub decoding: f64,
    /// Encoder revolutions per joint revolution.
    pub mount_ratio: f64,
}

impl Default for EncoderParams {
    fn default() -> Self {
        Self {
            pulses_per_rev: 600.0,
            decoding: 4.0,
            mount_ratio: 1.0,
        }
    }
}

impl EncoderParams {
    /// Counts per joint revolution.
    pub fn counts_per_rev(&self) -> f64 {
        self.pulses_per_rev * self.decoding * self.mount_ratio
    }

    /// Joint angle per count (rad).
    pub fn resolution(&self) -> f64 {
        TAU / self.counts_per_rev()
    }

    /// The count for a true joint angle (edges at half-counts, so the reading is the
    /// nearest multiple of the resolution).
    #[inline]
    pub fn count(&self, theta: f64) -> i64 {
        self.count_at(theta, self.resolution())
    }

    /// [`count`](Self::count) with the [`resolution`](Self::resolution) `res` (rad) given
    /// (computed once by a caller that reads the encoders every step).
    #[inline]
    pub fn count_at(&self, theta: f64, res: f64) -> i64 {
        pulsr_robot_model::floor_i64(theta / res + 0.5)
    }

    /// The angle a count stands for (rad).
    #[inline]
    pub fn angle(&self, count: i64) -> f64 {
        self.angle_at(count, self.resolution())
    }

    /// [`angle`](Self::angle) with the resolution `res` (rad) given.
    #[inline]
    pub fn angle_at(&self, count: i64, res: f64) -> f64 {
        count as f64 * res
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.pulses_per_rev.is_finite() && self.pulses_per_rev >= 1.0) {
            return Err(format!(
                "encoder pulses per revolution = {}: expected >= 1",
                self.pulses_per_rev
            ));
        }
        if ![1.0, 2.0, 4.0].contains(&self.decoding) {
            return Err(format!(
                "encoder decoding = {}: expected 1, 2 or 4",
                self.decoding
            ));
        }
        if !(self.mount_ratio.is_finite() && self.mount_ratio > 0.0) {
            return Err(format!(
                "encoder mount ratio = {}: expected > 0",
                self.mount_ratio
            ));
        }
        Ok(())
    }
}

/// Joint velocity from encoder counts as a real drive computes it: the backward finite
/// difference of the decoded angle over the sample interval, then a first-order low-pass
/// (`y += dt / (tau + dt) (raw - y)`). Its delay for slowly varying velocity is
/// `dt / 2 + tau` (half a sample for the difference, tau for the filter).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VelocityEstimator {
    /// Filter time constant (s).
    pub tau: f64,
    prev_angle: [f64; 2],
    omega: [f64; 2],
}

impl VelocityEstimator {
    pub fn new(tau: f64) -> Self {
        Self {
            tau,
            prev_angle: [0.0; 2],
            omega: [0.0; 2],
        }
    }

    /// Starts from a known state (the robot homed and at `omega`).
    pub fn reset(&mut self, angle: [f64; 2], omega: [f64; 2]) {
        self.prev_angle = angle;
        self.omega = omega;
    }

    /// New sample of the decoded angles after `dt` (s); returns the estimate (rad/s).
    #[inline]
    pub fn update(&mut self, angle: [f64; 2], dt: f64) -> [f64; 2] {
        let alpha = dt / (self.tau + dt);
        for ((w, a), p) in self.omega.iter_mut().zip(angle).zip(self.prev_angle) {
            *w += alpha * ((a - p) / dt - *w);
        }
        self.prev_angle = angle;
        self.omega
    }

    pub fn omega(&self) -> [f64; 2] {
        self.omega
    }

    /// Delay of the estimate for sample interval `dt` (s).
    pub fn delay(&self, dt: f64) -> f64 {
        0.5 * dt + self.tau
    }
}

/// The 3-axis force sensor at B: reading = true force + bias + white Gaussian noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceSensorParams {
    /// Standard deviation of the noise on each axis (N). Default 0.
    pub noise_sd: f64,
    /// Bias on x, y, z (N). Default 0.
    pub bias: [f64; 3],
    /// Seed of the noise stream.
    pub seed: u64,
}

impl Default for ForceSensorParams {
    fn default() -> Self {
        Self {
            noise_sd: 0.0,
            bias: [0.0; 3],
            seed: 1,
        }
    }
}

impl ForceSensorParams {
    pub fn validate(&self) -> Result<(), String> {
        if !(self.noise_sd.is_finite() && self.noise_sd >= 0.0) {
            return Err(format!(
                "force sensor noise sd = {} N: expected >= 0",
                self.noise_sd
            ));
        }
        if !self.bias.iter().all(|b| b.is_finite()) {
            return Err("force sensor bias: expected finite values".into());
        }
        Ok(())
    }
}

/// Force sensor with its seeded noise stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceSensor {
    pub params: ForceSensorParams,
    rng: Rng,
}

impl ForceSensor {
    pub fn new(params: ForceSensorParams) -> Self {
        Self {
            params,
            rng: Rng::new(params.seed),
        }
    }

    /// Reading (N, table frame x, y and vertical z) for the true planar force on B.
    #[inline]
    pub fn read(&mut self, force: [f64; 2]) -> [f64; 3] {
        let p = &self.params;
        let mut r = [force[0] + p.bias[0], force[1] + p.bias[1], p.bias[2]];
        if p.noise_sd > 0.0 {
            for v in &mut r {
                *v += p.noise_sd * self.rng.normal();
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoder_quantises_at_2400_counts() {
        let e = EncoderParams::default();
        assert_eq!(e.counts_per_rev(), 2400.0);
        let res = e.resolution();
        assert!((res - 2.617_993_877_991_494_4e-3).abs() < 1e-15);
        // a sweep of true angles: reading error within half a count, and it takes the full
        // half-count range (the quantisation is visible)
        let mut max_err: f64 = 0.0;
        for k in 0..10_000 {
            let th = -1.0 + 2.0 * k as f64 / 10_000.0;
            let err = e.angle(e.count(th)) - th;
            assert!(err.abs() <= 0.5 * res + 1e-15);
            max_err = max_err.max(err.abs());
        }
        assert!(max_err > 0.49 * res);
        // a motion smaller than half a count is invisible
        assert_eq!(e.count(0.1), e.count(0.1 + 0.2 * res));
    }

    #[test]
    fn velocity_estimate_lags_by_half_sample_plus_tau() {
        let e = EncoderParams {
            mount_ratio: 100.0,
            ..Default::default()
        };
        let mut v = VelocityEstimator::new(0.005);
        let dt = 1e-3;
        let a = 2.0; // rad/s^2 ramp of velocity
        v.reset([0.0; 2], [0.0; 2]);
        let mut est = [0.0; 2];
        for k in 1..=500 {
            let t = k as f64 * dt;
            let th = 0.5 * a * t * t;
            est = v.update([e.angle(e.count(th)); 2], dt);
        }
        let t = 0.5;
        let lagged = a * (t - v.delay(dt));
        assert!((est[0] - lagged).abs() < 0.01, "{} vs {}", est[0], lagged);
    }

    #[test]
    fn force_sensor_bias_noise_and_seed() {
        let p = ForceSensorParams {
            noise_sd: 0.5,
            bias: [1.0, -2.0, 0.5],
            seed: 9,
        };
        let mut a = ForceSensor::new(p);
        let mut b = ForceSensor::new(p);
        let n = 20_000;
        let mut mean = [0.0; 3];
        for _ in 0..n {
            let r = a.read([3.0, 4.0]);
            assert_eq!(r, b.read([3.0, 4.0]));
            for i in 0..3 {
                mean[i] += r[i] / n as f64;
            }
        }
        assert!(
            (mean[0] - 4.0).abs() < 0.02
                && (mean[1] - 2.0).abs() < 0.02
                && (mean[2] - 0.5).abs() < 0.02
        );
        let mut clean = ForceSensor::new(ForceSensorParams::default());
        assert_eq!(clean.read([3.0, 4.0]), [3.0, 4.0, 0.0]);
    }
}
