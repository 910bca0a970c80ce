//! A borrowed planar signal: x and y sampled at the same instants.

use crate::error::{check_same_len, check_series, Result};

/// A planar signal given as two equally long columns, e.g. the hand position (m, table
/// frame) or a force (N). Construction validates lengths and finiteness once, so the
/// metrics need not.
#[derive(Debug, Clone, Copy)]
pub struct PlanarSeries<'a> {
    name: &'a str,
    x: &'a [f64],
    y: &'a [f64],
}

impl<'a> PlanarSeries<'a> {
    /// Wraps `x` and `y`; `name` appears in error messages (e.g. `"hand"`).
    ///
    /// Errors when the columns differ in length, are empty, or hold a non-finite sample.
    pub fn new(name: &'a str, x: &'a [f64], y: &'a [f64]) -> Result<Self> {
        check_same_len(&format!("{name}.x"), x, &format!("{name}.y"), y)?;
        check_series(&format!("{name}.x"), x, 1)?;
        check_series(&format!("{name}.y"), y, 1)?;
        Ok(Self { name, x, y })
    }

    /// Name given at construction.
    pub fn name(&self) -> &str {
        self.name
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Always false: construction rejects empty series.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The x column.
    pub fn x(&self) -> &'a [f64] {
        self.x
    }

    /// The y column.
    pub fn y(&self) -> &'a [f64] {
        self.y
    }

    /// Sample `i` as `[x, y]`.
    pub fn point(&self, i: usize) -> [f64; 2] {
        [self.x[i], self.y[i]]
    }

    /// Iterator over the samples as `[x, y]`.
    pub fn points(&self) -> impl Iterator<Item = [f64; 2]> + 'a {
        self.x.iter().zip(self.y).map(|(&x, &y)| [x, y])
    }

    /// Euclidean magnitude of every sample, e.g. speed from velocity (same unit).
    pub fn magnitudes(&self) -> Vec<f64> {
        self.points().map(|[x, y]| x.hypot(y)).collect()
    }

    /// Errors unless `other` has as many samples as `self`.
    pub fn check_same_len(&self, other: &PlanarSeries<'_>) -> Result<()> {
        check_same_len(self.name, self.x, other.name, other.x)
    }
}
