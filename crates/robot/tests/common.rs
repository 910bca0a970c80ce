//! Helpers shared by the integration tests.
#![allow(dead_code)]
use pulsr_robot::Reference;

/// The paper's ellipse (eccentricity 0.94, semi-major 0.11 m along y, period 5 s) around
/// `centre`, parameterised by angle (good enough for tests of the robot alone).
pub fn ellipse(centre: [f64; 2], t: f64) -> Reference {
    let b = 0.11;
    let a = b * (1.0f64 - 0.94 * 0.94).sqrt();
    let w = std::f64::consts::TAU / 5.0;
    let (s, c) = (w * t).sin_cos();
    Reference {
        pos: [centre[0] + a * c, centre[1] + b * s],
        vel: [-a * w * s, b * w * c],
        acc: [-a * w * w * c, -b * w * w * s],
    }
}

/// Least squares for y = X theta with two regressors.
pub fn lsq2(rows: &[([f64; 2], f64)]) -> [f64; 2] {
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, y) in rows {
        a11 += x[0] * x[0];
        a12 += x[0] * x[1];
        a22 += x[1] * x[1];
        b1 += x[0] * y;
        b2 += x[1] * y;
    }
    let det = a11 * a22 - a12 * a12;
    [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det]
}
