//! Musculotendon paths: length as a polynomial in the joint angles (after MotorNet's
//! Kistemaker-style arm, Codol et al. 2024), with the moment arm its negative gradient.

use serde::{Deserialize, Serialize};

/// Musculotendon length L(q) = a0 + sum_j (c1_j d_j + c2_j d_j^2), d = q - offset (m, rad).
/// The moment arm about joint j is r_j = -dL/dq_j = -(c1_j + 2 c2_j d_j) (m): positive r means
/// the muscle's tension flexes the joint (increases q_j).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathPoly {
    pub a0: f64,
    /// [shoulder, elbow] linear coefficients (m/rad).
    pub c1: [f64; 2],
    /// [shoulder, elbow] quadratic coefficients (m/rad^2).
    pub c2: [f64; 2],
    /// Angle offsets [shoulder, elbow] (rad); MotorNet uses [pi/2, 0].
    pub offset: [f64; 2],
}

impl PathPoly {
    /// Musculotendon length (m).
    #[inline]
    pub fn length(&self, q: [f64; 2]) -> f64 {
        let d0 = q[0] - self.offset[0];
        let d1 = q[1] - self.offset[1];
        self.a0 + (self.c1[0] + self.c2[0] * d0) * d0 + (self.c1[1] + self.c2[1] * d1) * d1
    }

    /// Moment arms [shoulder, elbow] (m), r = -dL/dq.
    #[inline]
    pub fn moment_arms(&self, q: [f64; 2]) -> [f64; 2] {
        [
            -(self.c1[0] + 2.0 * self.c2[0] * (q[0] - self.offset[0])),
            -(self.c1[1] + 2.0 * self.c2[1] * (q[1] - self.offset[1])),
        ]
    }
}
