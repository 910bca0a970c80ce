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

/// The paths of a set of muscles as arrays (struct of arrays), so that the per-step loops over
/// the muscles vectorise. The same arithmetic as [`PathPoly::length`] and
/// [`PathPoly::moment_arms`], in the same order (bitwise the same values).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct PathSoa {
    pub(crate) a0: Vec<f64>,
    pub(crate) c1: [Vec<f64>; 2],
    pub(crate) c2: [Vec<f64>; 2],
    pub(crate) offset: [Vec<f64>; 2],
}

impl PathSoa {
    /// The arrays of `paths`.
    pub fn new(paths: &[PathPoly]) -> PathSoa {
        let col = |f: &dyn Fn(&PathPoly) -> f64| paths.iter().map(f).collect::<Vec<f64>>();
        PathSoa {
            a0: col(&|p| p.a0),
            c1: [col(&|p| p.c1[0]), col(&|p| p.c1[1])],
            c2: [col(&|p| p.c2[0]), col(&|p| p.c2[1])],
            offset: [col(&|p| p.offset[0]), col(&|p| p.offset[1])],
        }
    }

    /// Number of paths.
    pub fn len(&self) -> usize {
        self.a0.len()
    }

    /// Whether it holds no path.
    pub fn is_empty(&self) -> bool {
        self.a0.is_empty()
    }

    /// Musculotendon lengths (m) at posture `q` into `out` (as many as there are paths).
    #[inline(always)]
    pub fn lengths(&self, q: [f64; 2], out: &mut [f64]) {
        let n = self.len();
        let (a0, out) = (&self.a0[..n], &mut out[..n]);
        let (c10, c11, c20, c21) = (
            &self.c1[0][..n],
            &self.c1[1][..n],
            &self.c2[0][..n],
            &self.c2[1][..n],
        );
        let (o0, o1) = (&self.offset[0][..n], &self.offset[1][..n]);
        for i in 0..n {
            let d0 = q[0] - o0[i];
            let d1 = q[1] - o1[i];
            out[i] = a0[i] + (c10[i] + c20[i] * d0) * d0 + (c11[i] + c21[i] * d1) * d1;
        }
    }

    /// Moment arms (m) about the shoulder (`r0`) and the elbow (`r1`) at posture `q`.
    #[inline(always)]
    pub fn moment_arms(&self, q: [f64; 2], r0: &mut [f64], r1: &mut [f64]) {
        let n = self.len();
        let (r0, r1) = (&mut r0[..n], &mut r1[..n]);
        let (c10, c11, c20, c21) = (
            &self.c1[0][..n],
            &self.c1[1][..n],
            &self.c2[0][..n],
            &self.c2[1][..n],
        );
        let (o0, o1) = (&self.offset[0][..n], &self.offset[1][..n]);
        for i in 0..n {
            r0[i] = -(c10[i] + 2.0 * c20[i] * (q[0] - o0[i]));
            r1[i] = -(c11[i] + 2.0 * c21[i] * (q[1] - o1[i]));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ArmModel;

    #[test]
    fn arrays_give_the_polynomials_bit_for_bit() {
        let m = ArmModel::default_model();
        let soa = PathSoa::new(&m.paths);
        let n = m.paths.len();
        assert_eq!(soa.len(), n);
        let (mut l, mut r0, mut r1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 0..100 {
            let t = k as f64 * 0.1;
            let q = [0.2 + 1.1 * t.sin(), 0.1 + 1.2 * (1.0 + (0.7 * t).cos())];
            soa.lengths(q, &mut l);
            soa.moment_arms(q, &mut r0, &mut r1);
            for (i, p) in m.paths.iter().enumerate() {
                assert_eq!(l[i].to_bits(), p.length(q).to_bits(), "length {i} at {q:?}");
                let r = p.moment_arms(q);
                assert_eq!(r0[i].to_bits(), r[0].to_bits(), "shoulder arm {i}");
                assert_eq!(r1[i].to_bits(), r[1].to_bits(), "elbow arm {i}");
            }
        }
    }
}
