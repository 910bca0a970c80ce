//! Tracking error of the hand: time-aligned against the moving target, and against the path
//! regardless of timing (which does not punish lagging behind).

use super::path::PathIndex;
use super::series::PlanarSeries;
use crate::error::Result;

/// Time-aligned RMSE: `sqrt(mean(|hand_i - target_i|^2))` over samples taken at the same
/// instants, in the unit of the inputs (m for positions; multiply by 1000 for mm).
///
/// Errors when the two series differ in length.
pub fn tracking_rmse(hand: &PlanarSeries<'_>, target: &PlanarSeries<'_>) -> Result<f64> {
    hand.check_same_len(target)?;
    let sum: f64 = hand
        .points()
        .zip(target.points())
        .map(|(h, t)| (h[0] - t[0]).powi(2) + (h[1] - t[1]).powi(2))
        .sum();
    Ok((sum / hand.len() as f64).sqrt())
}

/// Statistics of the distance from each hand sample to the nearest point of the path (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathDeviation {
    /// Root mean square of the distances (m): the path RMSE.
    pub rms: f64,
    /// Mean distance (m).
    pub mean: f64,
    /// Maximum distance (m): the maximum deviation.
    pub max: f64,
    /// Index of the sample with the maximum distance.
    pub max_index: usize,
}

/// Path RMSE, mean and maximum deviation of `hand` from the indexed path, with exact
/// point-to-segment distances (m). Each sample's search starts from the previous sample's
/// nearest segment, which only speeds it up.
pub fn path_deviation(hand: &PlanarSeries<'_>, path: &PathIndex) -> PathDeviation {
    let (mut sum2, mut sum, mut max, mut max_index) = (0.0, 0.0, 0.0_f64, 0);
    let mut hint = None;
    for (i, p) in hand.points().enumerate() {
        let nearest = match hint {
            Some(h) => path.nearest_with_hint(p, h),
            None => path.nearest(p),
        };
        hint = Some(nearest.segment);
        let d = nearest.distance;
        sum2 += d * d;
        sum += d;
        if d > max {
            max = d;
            max_index = i;
        }
    }
    let n = hand.len() as f64;
    PathDeviation {
        rms: (sum2 / n).sqrt(),
        mean: sum / n,
        max,
        max_index,
    }
}
