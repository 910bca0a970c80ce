//! Movement smoothness: spectral arc length (SPARC) and log dimensionless jerk (LDLJ).
//!
//! Both follow the reference implementation of Balasubramanian et al. (github.com/siva82kb/
//! SPARC, `scripts/smoothness.py`), which accompanies
//! S. Balasubramanian, A. Melendez-Calderon, E. Burdet, "A robust and sensitive metric for
//! quantifying movement smoothness", IEEE TBME 59(8), 2012, and
//! S. Balasubramanian, A. Melendez-Calderon, A. Roby-Brami, E. Burdet, "On the analysis of
//! movement smoothness", J NeuroEng Rehabil 12:112, 2015.
//! LDLJ is Hogan & Sternad's dimensionless jerk ("Sensitivity of smoothness measures to
//! movement duration, amplitude, and arrests", J Motor Behav 41(6), 2009) in the peak-speed
//! normalisation of the 2015 paper, computed from the velocity vector (jerk magnitude).

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

use super::series::PlanarSeries;
use crate::error::{check_positive, check_series, AnalysisError, Result};

/// SPARC parameters; the defaults are the published ones.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SparcParams {
    /// Zero padding: the FFT length is `2^(ceil(log2 n) + pad_level)` (default 4).
    pub pad_level: u32,
    /// Upper bound of the adaptive cut-off frequency (Hz, default 10).
    pub max_cutoff_hz: f64,
    /// Normalised magnitude threshold that sets the adaptive cut-off (default 0.05).
    pub amplitude_threshold: f64,
}

impl Default for SparcParams {
    fn default() -> Self {
        Self {
            pad_level: 4,
            max_cutoff_hz: 10.0,
            amplitude_threshold: 0.05,
        }
    }
}

/// Result of a SPARC computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sparc {
    /// The smoothness value (dimensionless, negative; more negative is less smooth). A
    /// single minimum-jerk movement gives about -1.40.
    pub value: f64,
    /// First frequency of the selected band (Hz), 0 unless the DC bin is below threshold.
    pub band_start_hz: f64,
    /// The adaptive cut-off: last frequency of the selected band (Hz).
    pub cutoff_hz: f64,
    /// FFT length used.
    pub nfft: usize,
}

/// SPARC of a speed profile (any unit; the metric is dimensionless) sampled at
/// `sample_rate_hz`. Convenience wrapper over [`SparcEstimator`], which reuses FFT plans.
pub fn sparc(speed: &[f64], sample_rate_hz: f64, params: &SparcParams) -> Result<Sparc> {
    SparcEstimator::new().sparc(speed, sample_rate_hz, params)
}

/// SPARC of the speed of a planar velocity (the 2015 paper's recommendation for position
/// data: use the speed `|v|`).
pub fn sparc_from_velocity(
    velocity: &PlanarSeries<'_>,
    sample_rate_hz: f64,
    params: &SparcParams,
) -> Result<Sparc> {
    sparc(&velocity.magnitudes(), sample_rate_hz, params)
}

/// Computes SPARC repeatedly, keeping FFT plans and buffers between calls (one per thread).
pub struct SparcEstimator {
    planner: FftPlanner<f64>,
    plan: Option<Arc<dyn Fft<f64>>>,
    buffer: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl Default for SparcEstimator {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for SparcEstimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparcEstimator")
            .field("nfft", &self.buffer.len())
            .finish()
    }
}

impl SparcEstimator {
    /// An estimator with no plans yet.
    pub fn new() -> Self {
        Self {
            planner: FftPlanner::new(),
            plan: None,
            buffer: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// SPARC of `speed` sampled at `sample_rate_hz`; see [`sparc`].
    ///
    /// The algorithm is the reference one: magnitude spectrum of the zero-padded signal,
    /// normalised by its maximum; keep the bins at or below `max_cutoff_hz`; within those keep
    /// the range from the first to the last bin at or above `amplitude_threshold`; return
    /// minus the arc length of that piece of spectrum with frequency normalised by the
    /// band's width.
    pub fn sparc(
        &mut self,
        speed: &[f64],
        sample_rate_hz: f64,
        params: &SparcParams,
    ) -> Result<Sparc> {
        check_series("speed", speed, 2)?;
        check_positive("sample_rate_hz", sample_rate_hz)?;
        check_positive("max_cutoff_hz", params.max_cutoff_hz)?;
        if params.max_cutoff_hz > sample_rate_hz / 2.0 {
            return Err(AnalysisError::InvalidParameter {
                name: "max_cutoff_hz".into(),
                expected: format!("at most the Nyquist frequency {} Hz", sample_rate_hz / 2.0),
                got: params.max_cutoff_hz.to_string(),
            });
        }
        if !(params.amplitude_threshold > 0.0 && params.amplitude_threshold < 1.0) {
            return Err(AnalysisError::InvalidParameter {
                name: "amplitude_threshold".into(),
                expected: "a value in (0, 1)".into(),
                got: params.amplitude_threshold.to_string(),
            });
        }
        if params.pad_level > 8 {
            return Err(AnalysisError::InvalidParameter {
                name: "pad_level".into(),
                expected: "at most 8".into(),
                got: params.pad_level.to_string(),
            });
        }
        let nfft = speed.len().next_power_of_two() << params.pad_level;
        if self.buffer.len() != nfft || self.plan.is_none() {
            let plan = self.planner.plan_fft_forward(nfft);
            self.scratch = vec![Complex::default(); plan.get_inplace_scratch_len()];
            self.buffer = vec![Complex::default(); nfft];
            self.plan = Some(plan);
        }
        for (b, &s) in self.buffer.iter_mut().zip(speed) {
            *b = Complex::new(s, 0.0);
        }
        self.buffer[speed.len()..].fill(Complex::default());
        let plan = self.plan.as_ref().expect("plan set above");
        plan.process_with_scratch(&mut self.buffer, &mut self.scratch);

        // The input is real, so |X| is symmetric: the maximum over 0..=nfft/2 is the maximum
        // over all bins, as the reference takes it.
        let half = &self.buffer[..=nfft / 2];
        let max = half.iter().map(|c| c.norm()).fold(0.0_f64, f64::max);
        if max <= 0.0 {
            return Err(AnalysisError::Degenerate {
                what: "SPARC".into(),
                reason: "the speed profile is zero everywhere".into(),
            });
        }
        // Frequencies as the reference forms them: k * (fs / nfft), kept while <= cut-off.
        let df = sample_rate_hz / nfft as f64;
        let n_sel = (0..=nfft / 2)
            .take_while(|&k| k as f64 * df <= params.max_cutoff_hz)
            .count();
        let mag = |k: usize| half[k].norm() / max;
        let first = (0..n_sel).find(|&k| mag(k) >= params.amplitude_threshold);
        let last = (0..n_sel).rev().find(|&k| mag(k) >= params.amplitude_threshold);
        let (Some(first), Some(last)) = (first, last) else {
            return Err(AnalysisError::Degenerate {
                what: "SPARC".into(),
                reason: format!(
                    "no spectral magnitude at or below {} Hz reaches the threshold {}",
                    params.max_cutoff_hz, params.amplitude_threshold
                ),
            });
        };
        let f0 = first as f64 * df;
        let f1 = last as f64 * df;
        let width = f1 - f0;
        let mut arc = 0.0;
        let mut prev = mag(first);
        for k in first + 1..=last {
            let m = mag(k);
            let dfn = df / width;
            arc += (dfn * dfn + (m - prev) * (m - prev)).sqrt();
            prev = m;
        }
        Ok(Sparc {
            value: -arc,
            band_start_hz: f0,
            cutoff_hz: f1,
            nfft,
        })
    }
}

/// Dimensionless jerk of a planar velocity sampled at `sample_rate_hz`:
/// `-(T^3 / v_peak^2) * sum(|d^2 v / dt^2|^2) * dt`, with `T = n / fs` and the jerk from
/// second differences, exactly as the reference implementation (negative by its convention).
pub fn dimensionless_jerk(velocity: &PlanarSeries<'_>, sample_rate_hz: f64) -> Result<f64> {
    check_positive("sample_rate_hz", sample_rate_hz)?;
    let n = velocity.len();
    if n < 3 {
        return Err(AnalysisError::TooFewSamples {
            input: velocity.name().into(),
            needed: 3,
            got: n,
        });
    }
    let dt = 1.0 / sample_rate_hz;
    let (vx, vy) = (velocity.x(), velocity.y());
    let peak2 = velocity
        .points()
        .map(|[x, y]| x * x + y * y)
        .fold(0.0, f64::max);
    if peak2 <= 0.0 {
        return Err(AnalysisError::Degenerate {
            what: "dimensionless jerk".into(),
            reason: format!("the velocity `{}` is zero everywhere", velocity.name()),
        });
    }
    let mut sum = 0.0;
    for i in 0..n - 2 {
        let jx = vx[i + 2] - 2.0 * vx[i + 1] + vx[i];
        let jy = vy[i + 2] - 2.0 * vy[i + 1] + vy[i];
        sum += jx * jx + jy * jy;
    }
    // sum((d2v/dt^2)^2) dt = sum(d2v^2) / dt^3.
    let duration = n as f64 * dt;
    Ok(-(duration.powi(3) / peak2) * sum / dt.powi(3))
}

/// Log dimensionless jerk `-ln|DLJ|` of a planar velocity (dimensionless, negative; more
/// negative is less smooth). A minimum-jerk reach gives `-ln(204.8) = -5.322` in the
/// continuous limit.
pub fn ldlj(velocity: &PlanarSeries<'_>, sample_rate_hz: f64) -> Result<f64> {
    let dlj = dimensionless_jerk(velocity, sample_rate_hz)?;
    if dlj == 0.0 {
        return Err(AnalysisError::Degenerate {
            what: "log dimensionless jerk".into(),
            reason: format!("the velocity `{}` has zero jerk", velocity.name()),
        });
    }
    Ok(-dlj.abs().ln())
}
