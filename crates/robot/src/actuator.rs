//! The two motor drives: torque saturation at the peak rating and a continuous-rating
//! monitor. Paper section 3.1: 12.5 N m continuous and 35 N m peak at the joint (after
//! the 100:1 gearbox). The drive is an ideal torque source below saturation (the current
//! loop of a BLDC drive is far faster than 1 ms).

use serde::{Deserialize, Serialize};

/// Ratings of each drive, at the joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActuatorParams {
    /// Peak torque (N m): commands beyond it are clipped. Paper: 35.
    pub peak: f64,
    /// Continuous torque rating (N m RMS). Paper: 12.5.
    pub continuous: f64,
    /// Time constant of the exponentially weighted RMS the rating is checked on (s).
    /// Assumed 5 s (a stand-in for the motor's thermal time constant, which is minutes).
    pub rating_window: f64,
}

impl Default for ActuatorParams {
    fn default() -> Self {
        Self {
            peak: 35.0,
            continuous: 12.5,
            rating_window: 5.0,
        }
    }
}

impl ActuatorParams {
    pub fn validate(&self) -> Result<(), String> {
        if !(self.peak.is_finite() && self.peak > 0.0) {
            return Err(format!(
                "actuator peak torque = {} N m: expected > 0",
                self.peak
            ));
        }
        if !(self.continuous.is_finite() && self.continuous > 0.0) {
            return Err(format!(
                "actuator continuous rating = {} N m: expected > 0",
                self.continuous
            ));
        }
        if !(self.rating_window.is_finite() && self.rating_window > 0.0) {
            return Err(format!(
                "actuator rating window = {} s: expected > 0",
                self.rating_window
            ));
        }
        Ok(())
    }
}

/// State of both drives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Actuators {
    pub params: ActuatorParams,
    /// Exponentially weighted mean of the squared applied torque (N^2 m^2).
    mean_square: [f64; 2],
    /// The last command was clipped (per joint).
    pub saturated: [bool; 2],
    /// The weighted RMS exceeds the continuous rating (per joint).
    pub over_rating: [bool; 2],
    /// The monitor's weight 1 - exp(-dt / window) for the hold time it was made for (the
    /// hold is the same every control instant: one exp per run instead of per sample).
    /// Zero for dt = 0, which is the formula's value there.
    #[serde(skip)]
    weight: WeightCache,
}

/// (hold time s, weight): a cache that takes no part in comparisons.
#[derive(Debug, Clone, Copy, Default)]
struct WeightCache(f64, f64);

impl PartialEq for WeightCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Actuators {
    pub fn new(params: ActuatorParams) -> Self {
        Self {
            params,
            mean_square: [0.0; 2],
            saturated: [false; 2],
            over_rating: [false; 2],
            weight: WeightCache(0.0, 0.0),
        }
    }

    /// Clips `cmd` to the peak (a non-finite command gives 0 and is flagged), updates the
    /// rating monitor for the `dt` (s) the torque will be held, and returns the applied
    /// torques (N m).
    pub fn apply(&mut self, cmd: [f64; 2], dt: f64) -> [f64; 2] {
        let p = self.params.peak;
        if dt != self.weight.0 {
            self.weight = WeightCache(dt, 1.0 - (-dt / self.params.rating_window).exp());
        }
        let w = self.weight.1;
        let mut out = [0.0; 2];
        for i in 0..2 {
            let c = cmd[i];
            let (t, sat) = if !c.is_finite() {
                (0.0, true)
            } else if c.abs() > p {
                (p.copysign(c), true)
            } else {
                (c, false)
            };
            self.saturated[i] = sat;
            self.mean_square[i] += w * (t * t - self.mean_square[i]);
            self.over_rating[i] = self.mean_square[i].sqrt() > self.params.continuous;
            out[i] = t;
        }
        out
    }

    /// Weighted RMS torque per joint (N m).
    pub fn rms(&self) -> [f64; 2] {
        [self.mean_square[0].sqrt(), self.mean_square[1].sqrt()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_and_flags_peak() {
        let mut a = Actuators::new(ActuatorParams::default());
        let t = a.apply([50.0, -34.0], 1e-3);
        assert_eq!(t, [35.0, -34.0]);
        assert_eq!(a.saturated, [true, false]);
        let t = a.apply([-40.0, f64::NAN], 1e-3);
        assert_eq!(t, [-35.0, 0.0]);
        assert_eq!(a.saturated, [true, true]);
    }

    #[test]
    fn rating_monitor_trips_after_its_window() {
        let mut a = Actuators::new(ActuatorParams::default());
        // 20 N m held: RMS after time t is 20 sqrt(1 - exp(-t/5)); crosses 12.5 at t = 2.52 s
        let mut trip = None;
        for k in 0..10_000 {
            a.apply([20.0, 10.0], 1e-3);
            if a.over_rating[0] && trip.is_none() {
                trip = Some(k as f64 * 1e-3);
            }
        }
        let t = trip.expect("20 N m must trip the 12.5 N m rating");
        let expected = -5.0 * (1.0 - (12.5f64 / 20.0).powi(2)).ln();
        assert!(
            (t - expected).abs() < 0.01,
            "tripped at {t}, expected {expected}"
        );
        assert!(!a.over_rating[1], "10 N m stays within the rating");
    }
}
