//! Kinematics and lumped rigid-body dynamics of the PULSR five-link parallelogram arm.
//!
//! Geometry (paper Table 1 and Fig. 5): link 1 (length `l1`) is driven from A by theta1 and
//! ends at elbow C; link 2 (`l2`) is driven from A by theta2 and ends at D; link 3 (`l3`,
//! which must equal `l1`) joins D to the point E of link 4; link 4 starts at C, passes E at
//! distance `l2` from C (closing the parallelogram A-C-E-D) and carries the end effector B
//! at its end, `l4` from C. Link 4 therefore stays parallel to link 2 and link 3 to link 1,
//! which are the DH angles of Table 1 (theta4 = theta2 - theta1, theta3 = pi + theta1 -
//! theta2). With absolute angles q = [theta1, theta2] (rad, from table +x, CCW positive):
//!
//! `B = l1 u(theta1) + l4 u(theta2)`, `u(a) = [cos a, sin a]`.
//!
//! The relative angle `phi = theta2 - theta1` must stay inside `[phi_min, phi_max]` within
//! (0, pi): at 0 and pi the parallelogram folds and the Jacobian is singular
//! (`det J = l1 l4 sin phi`). The inverse kinematics returns the branch with `phi` in (0, pi),
//! which puts the elbow C on the clockwise side of the line A->B.

use serde::{Deserialize, Serialize};
use std::fmt;

/// 2x2 matrix, row-major: `m[row][col]`.
pub type Mat2 = [[f64; 2]; 2];

/// Lengths (m) and the relative-angle limits (rad) of the parallelogram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Link 1, A to elbow C (m).
    pub l1: f64,
    /// Link 2, A to D; also the distance C to E along link 4 (m).
    pub l2: f64,
    /// Link 3, D to E (m); equals `l1` in a parallelogram.
    pub l3: f64,
    /// Link 4, C to the end effector B (m).
    pub l4: f64,
    /// Smallest allowed `theta2 - theta1` (rad).
    pub phi_min: f64,
    /// Largest allowed `theta2 - theta1` (rad).
    pub phi_max: f64,
}

impl Default for Geometry {
    fn default() -> Self {
        Self::paper()
    }
}

/// Why a pose is not reachable or not usable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KinematicsError {
    /// Distance |AB| outside the annulus the links can span.
    OutOfReach { r: f64, r_min: f64, r_max: f64 },
    /// Reachable by the links but the parallelogram angle is outside its limits.
    JointLimit {
        phi: f64,
        phi_min: f64,
        phi_max: f64,
    },
    /// A non-finite input coordinate.
    NotFinite,
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            KinematicsError::OutOfReach { r, r_min, r_max } => write!(
                f,
                "end-effector position at {r:.4} m from axis A is out of reach (expected {r_min:.4}..{r_max:.4} m)"
            ),
            KinematicsError::JointLimit { phi, phi_min, phi_max } => write!(
                f,
                "parallelogram angle theta2-theta1 = {:.2} deg outside its limits {:.2}..{:.2} deg",
                phi.to_degrees(),
                phi_min.to_degrees(),
                phi_max.to_degrees()
            ),
            KinematicsError::NotFinite => write!(f, "end-effector position is not finite"),
        }
    }
}

impl std::error::Error for KinematicsError {}

impl Geometry {
    /// The paper's Table 1: links 1-3 of 0.3 m, link 4 of 0.6 m; limits 15..165 deg.
    pub fn paper() -> Self {
        Self::with_lengths(0.3, 0.3, 0.3, 0.6)
    }

    /// The paper's second geometry (section 4): links 1-3 of 0.4 m, link 4 of 0.6 m.
    pub fn paper_second() -> Self {
        Self::with_lengths(0.4, 0.4, 0.4, 0.6)
    }

    /// Given lengths with the default angle limits 15..165 deg (an assumption: the paper
    /// gives none; they keep |sin phi| >= 0.26 so the Jacobian stays well conditioned).
    pub fn with_lengths(l1: f64, l2: f64, l3: f64, l4: f64) -> Self {
        Self {
            l1,
            l2,
            l3,
            l4,
            phi_min: 15f64.to_radians(),
            phi_max: 165f64.to_radians(),
        }
    }

    /// Checks lengths and limits; the error names the offending field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("l1", self.l1),
            ("l2", self.l2),
            ("l3", self.l3),
            ("l4", self.l4),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 10.0) {
                return Err(format!(
                    "link length {name} = {v} m: expected a finite length in (0, 10) m"
                ));
            }
        }
        if (self.l3 - self.l1).abs() > 1e-9 {
            return Err(format!(
                "link length l3 = {} m must equal l1 = {} m for the links to form a parallelogram",
                self.l3, self.l1
            ));
        }
        if self.l4 < self.l2 {
            return Err(format!(
                "link length l4 = {} m must be at least l2 = {} m (E, where link 3 joins link 4, lies on link 4)",
                self.l4, self.l2
            ));
        }
        if !(self.phi_min > 0.0
            && self.phi_min < self.phi_max
            && self.phi_max < std::f64::consts::PI)
        {
            return Err(format!(
                "parallelogram angle limits phi_min = {} rad, phi_max = {} rad: expected 0 < phi_min < phi_max < pi",
                self.phi_min, self.phi_max
            ));
        }
        Ok(())
    }

    /// Elbow C (m, table frame).
    #[inline]
    pub fn elbow(&self, q: [f64; 2]) -> [f64; 2] {
        let (s1, c1) = q[0].sin_cos();
        [self.l1 * c1, self.l1 * s1]
    }

    /// End effector B (m, table frame).
    #[inline]
    pub fn forward(&self, q: [f64; 2]) -> [f64; 2] {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        [self.l1 * c1 + self.l4 * c2, self.l1 * s1 + self.l4 * s2]
    }

    /// Jacobian dB/dq (m/rad).
    #[inline]
    pub fn jacobian(&self, q: [f64; 2]) -> Mat2 {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        jacobian_sc(self, s1, c1, s2, c2)
    }

    /// Time derivative of the Jacobian along the motion q, qd (m/(rad s)).
    #[inline]
    pub fn jacobian_dot(&self, q: [f64; 2], qd: [f64; 2]) -> Mat2 {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        jacobian_dot_sc(self, s1, c1, s2, c2, qd)
    }

    /// Radial reach of B from A: (min, max) m.
    pub fn reach(&self) -> (f64, f64) {
        (self.radius_at(self.phi_max), self.radius_at(self.phi_min))
    }

    /// |AB| for a parallelogram angle phi (m).
    pub fn radius_at(&self, phi: f64) -> f64 {
        (self.l1 * self.l1 + self.l4 * self.l4 + 2.0 * self.l1 * self.l4 * phi.cos()).sqrt()
    }

    /// Inverse kinematics: joint angles putting B at `p` (branch phi in (0, pi)).
    pub fn inverse(&self, p: [f64; 2]) -> Result<[f64; 2], KinematicsError> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(KinematicsError::NotFinite);
        }
        let r2 = p[0] * p[0] + p[1] * p[1];
        let r = r2.sqrt();
        let (l1, l4) = (self.l1, self.l4);
        let cphi = (r2 - l1 * l1 - l4 * l4) / (2.0 * l1 * l4);
        if !(-1.0..=1.0).contains(&cphi) {
            return Err(KinematicsError::OutOfReach {
                r,
                r_min: (l4 - l1).abs(),
                r_max: l1 + l4,
            });
        }
        let phi = cphi.acos();
        if phi < self.phi_min - 1e-12 || phi > self.phi_max + 1e-12 {
            return Err(KinematicsError::JointLimit {
                phi,
                phi_min: self.phi_min,
                phi_max: self.phi_max,
            });
        }
        let th1 = p[1].atan2(p[0]) - (l4 * phi.sin()).atan2(l1 + l4 * cphi);
        Ok([th1, th1 + phi])
    }

    /// True when the relative angle is inside its limits.
    #[inline]
    pub fn within_limits(&self, q: [f64; 2]) -> bool {
        let phi = q[1] - q[0];
        // rem_euclid is the identity on [0, 2 pi) (and a library call)
        let phi = if (0.0..std::f64::consts::TAU).contains(&phi) {
            phi
        } else {
            phi.rem_euclid(std::f64::consts::TAU)
        };
        phi >= self.phi_min && phi <= self.phi_max
    }
}

#[inline]
pub(crate) fn jacobian_sc(g: &Geometry, s1: f64, c1: f64, s2: f64, c2: f64) -> Mat2 {
    [[-g.l1 * s1, -g.l4 * s2], [g.l1 * c1, g.l4 * c2]]
}

#[inline]
pub(crate) fn jacobian_dot_sc(
    g: &Geometry,
    s1: f64,
    c1: f64,
    s2: f64,
    c2: f64,
    qd: [f64; 2],
) -> Mat2 {
    [
        [-g.l1 * c1 * qd[0], -g.l4 * c2 * qd[1]],
        [-g.l1 * s1 * qd[0], -g.l4 * s2 * qd[1]],
    ]
}

/// `x.floor() as i64` for every `x` (NaN gives 0, out-of-range values saturate), inline:
/// without SSE4.1, `f64::floor` is a library call.
#[inline]
pub fn floor_i64(x: f64) -> i64 {
    // 2^62: inside, the conversion needs no saturation and i - 1 cannot overflow (the
    // usual case: an encoder count)
    if x.abs() < 4_611_686_018_427_387_904.0 {
        let i = x as i64;
        return if (i as f64) > x { i - 1 } else { i };
    }
    let i = x as i64; // toward zero, saturating
    if (i as f64) > x {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// `x.ceil()` for every `x` (signed zeros, NaN and infinities included), inline.
#[inline]
pub fn ceil_f64(x: f64) -> f64 {
    // 2^52: from here on every f64 is a whole number
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x.ceil();
    }
    let t = x as i64 as f64;
    let c = if t < x { t + 1.0 } else { t };
    c.copysign(x)
}

/// `m v`.
#[inline]
pub fn mat_vec(m: &Mat2, v: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * v[0] + m[0][1] * v[1],
        m[1][0] * v[0] + m[1][1] * v[1],
    ]
}

/// `m^T v`.
#[inline]
pub fn mat_t_vec(m: &Mat2, v: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * v[0] + m[1][0] * v[1],
        m[0][1] * v[0] + m[1][1] * v[1],
    ]
}

/// Solves `m x = b` for a 2x2 `m` by Cramer's rule; `None` when `m` is singular to
/// working precision (|det| below `1e-14` times the squared norm of `m`).
#[inline]
pub fn solve2(m: &Mat2, b: [f64; 2]) -> Option<[f64; 2]> {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    // A plain compare, not f64::max (whose NaN handling costs six instructions per use): a
    // NaN entry makes det NaN, which is refused below either way.
    let max = |a: f64, b: f64| if a > b { a } else { b };
    let scale = max(
        max(m[0][0].abs(), m[0][1].abs()),
        max(m[1][0].abs(), m[1][1].abs()),
    );
    if det.is_nan() || det.abs() <= 1e-14 * scale * scale {
        return None;
    }
    Some(solve2_with_det(m, b, det))
}

/// [`solve2`]'s solution once its singularity test has passed for `det` = its determinant.
#[inline(always)]
fn solve2_with_det(m: &Mat2, b: [f64; 2], det: f64) -> [f64; 2] {
    [
        (m[1][1] * b[0] - m[0][1] * b[1]) / det,
        (m[0][0] * b[1] - m[1][0] * b[0]) / det,
    ]
}

/// The parallelogram's rigid-body dynamics in lumped form. Every body of the mechanism has
/// its centre of mass at `alpha u(theta1) + beta u(theta2)` and turns with theta1 or
/// theta2, so the kinetic energy is `T = 1/2 qd^T M(q) qd` with
///
/// `M(q) = [[a11, b cos(phi)], [b cos(phi), a22]]`, `phi = theta2 - theta1`,
///
/// and Lagrange's equations give `M(q) qdd + c(q, qd) + f(qd) = tau + J^T F_B` with the
/// centrifugal terms `c = [-b sin(phi) theta2_dot^2, b sin(phi) theta1_dot^2]` (no Coriolis
/// cross terms survive for the parallelogram) and the joint friction
/// `f_i = viscous_i qd_i + coulomb_i * qd_i / sqrt(qd_i^2 + w^2)` (Coulomb smoothed over
/// the velocity width `w` so the integrator stays well behaved near zero speed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LumpedDynamics {
    /// Inertia about A of everything turning with or carried by theta1, incl. the reflected
    /// rotor inertia of motor 1 (kg m^2).
    pub a11: f64,
    /// Same for theta2 (kg m^2).
    pub a22: f64,
    /// Coupling coefficient (kg m^2): sum of m * alpha * beta over the bodies.
    pub b: f64,
    /// Viscous joint friction (N m s/rad) per joint.
    pub viscous: [f64; 2],
    /// Coulomb joint friction (N m) per joint.
    pub coulomb: [f64; 2],
    /// Smoothing velocity width of the Coulomb term (rad/s).
    pub coulomb_width: f64,
}

impl LumpedDynamics {
    /// Mass matrix (kg m^2).
    #[inline]
    pub fn mass_matrix_cs(&self, cphi: f64) -> Mat2 {
        let m12 = self.b * cphi;
        [[self.a11, m12], [m12, self.a22]]
    }

    /// A bound on |M12| = |b cos(phi)| (kg m^2) up to which [`solve2`] of the mass matrix
    /// certainly passes its singularity test (|det| above `1e-14 scale^2`): |b| (1 + 1e-9),
    /// which covers every rounded cosine, when a11 a22 - bound^2 is at least `1e-12` times
    /// the largest entry squared (100 times the test's threshold, far beyond the rounding
    /// of the determinant, a few 1e-16 of it); -1 (no M12 passes) otherwise.
    #[inline]
    pub fn mass_solve_bound(&self) -> f64 {
        let bound = self.b.abs() * (1.0 + 1e-9);
        // plain compares (f64::max's NaN handling costs several instructions each): a NaN
        // anywhere fails the final test either way
        let max = |a: f64, b: f64| if a > b { a } else { b };
        let scale = max(max(self.a11, self.a22), bound);
        if scale <= f64::MAX && self.a11 * self.a22 - bound * bound >= 1e-12 * scale * scale {
            bound
        } else {
            -1.0
        }
    }

    /// `M(cos phi)^-1 rhs`: exactly [`solve2`] of [`mass_matrix_cs`](Self::mass_matrix_cs),
    /// with its singularity test left out where `bound` ([`mass_solve_bound`](Self::mass_solve_bound))
    /// vouches that it passes (a NaN M12 fails the bound and takes the full test).
    #[inline(always)]
    pub fn solve_mass_cs(&self, cphi: f64, rhs: [f64; 2], bound: f64) -> Option<[f64; 2]> {
        let m = self.mass_matrix_cs(cphi);
        if m[0][1].abs() <= bound {
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            return Some(solve2_with_det(&m, rhs, det));
        }
        solve2(&m, rhs)
    }

    /// Mass matrix at q (kg m^2).
    pub fn mass_matrix(&self, q: [f64; 2]) -> Mat2 {
        self.mass_matrix_cs((q[1] - q[0]).cos())
    }

    /// Centrifugal torques (N m) given sin(phi).
    #[inline]
    pub fn centrifugal_s(&self, sphi: f64, qd: [f64; 2]) -> [f64; 2] {
        [
            -self.b * sphi * qd[1] * qd[1],
            self.b * sphi * qd[0] * qd[0],
        ]
    }

    /// Centrifugal torques (N m) at q, qd.
    pub fn centrifugal(&self, q: [f64; 2], qd: [f64; 2]) -> [f64; 2] {
        self.centrifugal_s((q[1] - q[0]).sin(), qd)
    }

    /// Friction torques opposing the motion (N m).
    #[inline]
    pub fn friction(&self, qd: [f64; 2]) -> [f64; 2] {
        let w2 = self.coulomb_width * self.coulomb_width;
        let f = |i: usize| {
            let v = qd[i];
            self.viscous[i] * v + self.coulomb[i] * v / (v * v + w2).sqrt()
        };
        [f(0), f(1)]
    }

    /// Friction power dissipated (W, >= 0).
    pub fn friction_power(&self, qd: [f64; 2]) -> f64 {
        let f = self.friction(qd);
        f[0] * qd[0] + f[1] * qd[1]
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&self, q: [f64; 2], qd: [f64; 2]) -> f64 {
        let m = self.mass_matrix(q);
        let mv = mat_vec(&m, qd);
        0.5 * (qd[0] * mv[0] + qd[1] * mv[1])
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.a11 > 0.0 && self.a22 > 0.0 && self.a11.is_finite() && self.a22.is_finite()) {
            return Err(format!(
                "lumped inertias a11 = {}, a22 = {} kg m^2: expected positive",
                self.a11, self.a22
            ));
        }
        if !(self.b.is_finite() && self.b * self.b < self.a11 * self.a22) {
            return Err(format!(
                "coupling inertia b = {} kg m^2: expected b^2 < a11 a22 = {} so the mass matrix is positive definite",
                self.b,
                self.a11 * self.a22
            ));
        }
        for i in 0..2 {
            if !(self.viscous[i] >= 0.0
                && self.coulomb[i] >= 0.0
                && self.viscous[i].is_finite()
                && self.coulomb[i].is_finite())
            {
                return Err(format!(
                    "joint {} friction: expected viscous and coulomb >= 0",
                    i + 1
                ));
            }
        }
        if !(self.coulomb_width > 0.0 && self.coulomb_width.is_finite()) {
            return Err(format!(
                "coulomb_width = {} rad/s: expected > 0",
                self.coulomb_width
            ));
        }
        Ok(())
    }
}

/// A controller's model of the robot: kinematics plus lumped dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobotModel {
    pub geometry: Geometry,
    pub dynamics: LumpedDynamics,
}

/// Everything a model-based law needs at one configuration, computed with one pair of
/// sin/cos evaluations.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    /// End effector B (m).
    pub x: [f64; 2],
    /// End-effector velocity (m/s).
    pub v: [f64; 2],
    pub jac: Mat2,
    /// J-dot times qd (m/s^2).
    pub jdot_qd: [f64; 2],
    /// cos and sin of phi = theta2 - theta1.
    pub cphi: f64,
    pub sphi: f64,
}

impl RobotModel {
    /// Position, velocity, Jacobian and phi terms at q, qd; `jdot_qd` is left at zero
    /// (cheaper, for the plant's integrator, which does not need it).
    #[inline]
    pub fn kinematics_pos_vel(&self, q: [f64; 2], qd: [f64; 2]) -> Kinematics {
        let g = &self.geometry;
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let jac = jacobian_sc(g, s1, c1, s2, c2);
        Kinematics {
            x: [g.l1 * c1 + g.l4 * c2, g.l1 * s1 + g.l4 * s2],
            v: mat_vec(&jac, qd),
            jac,
            jdot_qd: [0.0; 2],
            cphi: c2 * c1 + s2 * s1,
            sphi: s2 * c1 - c2 * s1,
        }
    }

    /// Kinematic quantities at q, qd.
    #[inline]
    pub fn kinematics(&self, q: [f64; 2], qd: [f64; 2]) -> Kinematics {
        let g = &self.geometry;
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let jac = jacobian_sc(g, s1, c1, s2, c2);
        let jd = jacobian_dot_sc(g, s1, c1, s2, c2, qd);
        Kinematics {
            x: [g.l1 * c1 + g.l4 * c2, g.l1 * s1 + g.l4 * s2],
            v: mat_vec(&jac, qd),
            jac,
            jdot_qd: mat_vec(&jd, qd),
            // phi = theta2 - theta1: cos(a-b), sin(a-b) from the products
            cphi: c2 * c1 + s2 * s1,
            sphi: s2 * c1 - c2 * s1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inline floor and ceil are the library's, bit for bit, on a spread of values
    /// including halves, near-integers, signed zeros, huge values, infinities and NaN.
    #[test]
    fn inline_floor_and_ceil_match_the_library() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.5,
            -2.5,
            1e-300,
            -1e-300,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9.3e18,
            -9.3e18,
            i64::MAX as f64,
            (i64::MAX as f64).next_down(),
            i64::MIN as f64,
            (i64::MIN as f64).next_up(),
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
        ];
        for k in 0..4000 {
            let x = (k as f64 - 2000.0) * 0.123_456_789;
            xs.extend([
                x,
                x.next_up(),
                x.next_down(),
                x.round(),
                x.round().next_down(),
            ]);
        }
        for x in xs {
            assert_eq!(floor_i64(x), x.floor() as i64, "floor {x:e}");
            assert_eq!(ceil_f64(x).to_bits(), x.ceil().to_bits(), "ceil {x:e}");
        }
    }

    /// The cheaper scale compare refuses exactly what the f64::max version refused.
    #[test]
    fn solve2_refuses_singular_and_nan_matrices() {
        assert_eq!(
            solve2(&[[2.0, 1.0], [1.0, 3.0]], [3.0, 5.0]),
            Some([0.8, 1.4])
        );
        assert_eq!(solve2(&[[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0]), None);
        assert_eq!(solve2(&[[f64::NAN, 0.0], [0.0, 1.0]], [1.0, 1.0]), None);
        assert_eq!(solve2(&[[1.0, f64::NAN], [0.0, 1.0]], [1.0, 1.0]), None);
        assert_eq!(solve2(&[[1e-10, 0.0], [0.0, 1e10]], [1.0, 1.0]), None);
        assert!(solve2(&[[1e-3, 0.0], [0.0, 1e3]], [1.0, 1.0]).is_some());
    }

    /// The mass solve with its test left out gives solve2's bits, across the whole range of
    /// cos(phi) (and a hair beyond), for the paper's robot and for nearly singular couplings;
    /// where the bound does not vouch, the full test decides as before.
    #[test]
    fn mass_solve_is_solve2_bit_for_bit() {
        let paper = LumpedDynamics {
            a11: 0.31,
            a22: 0.45,
            b: 0.21,
            viscous: [0.1; 2],
            coulomb: [0.2; 2],
            coulomb_width: 0.05,
        };
        let nearly = |b2: f64| LumpedDynamics {
            b: (b2 * paper.a11 * paper.a22).sqrt(),
            ..paper
        };
        for d in [
            paper,
            nearly(0.999),
            nearly(1.0 - 1e-10),
            nearly(1.0 - 1e-14),
            nearly(1.0),
        ] {
            let bound = d.mass_solve_bound();
            for k in 0..=20_000 {
                let cphi = -1.0 - 1e-13 + (2.0 + 2e-13) * k as f64 / 20_000.0;
                for rhs in [[1.0, -2.0], [3.5e-3, 7.0], [0.0, -0.0]] {
                    let full = solve2(&d.mass_matrix_cs(cphi), rhs).map(|x| x.map(f64::to_bits));
                    let fast = d
                        .solve_mass_cs(cphi, rhs, bound)
                        .map(|x| x.map(f64::to_bits));
                    assert_eq!(fast, full, "b = {}, cphi = {cphi}", d.b);
                }
            }
            assert_eq!(d.solve_mass_cs(f64::NAN, [1.0, 1.0], bound), None);
        }
        assert!(paper.mass_solve_bound() > paper.b);
        assert_eq!(nearly(1.0 - 1e-14).mass_solve_bound(), -1.0);
    }

    #[test]
    fn within_limits_wraps_the_angle() {
        let g = Geometry::paper();
        assert!(g.within_limits([0.2, 0.2 + 1.0]));
        assert!(g.within_limits([0.2 + std::f64::consts::TAU, 1.2]));
        assert!(!g.within_limits([1.0, 1.0]));
        assert!(!g.within_limits([1.0, 0.9]));
        assert!(!g.within_limits([0.0, f64::NAN]));
    }

    #[test]
    fn validate_rejects_non_parallelogram_and_bad_limits() {
        let mut g = Geometry::paper();
        assert!(g.validate().is_ok());
        g.l3 = 0.35;
        assert!(g.validate().unwrap_err().contains("l3"));
        let mut g = Geometry::paper();
        g.phi_max = 4.0;
        assert!(g.validate().unwrap_err().contains("phi_max"));
        let mut g = Geometry::paper();
        g.l1 = f64::NAN;
        assert!(g.validate().unwrap_err().contains("l1"));
    }

    #[test]
    fn inverse_errors_instead_of_nan() {
        let g = Geometry::paper();
        assert!(matches!(
            g.inverse([0.0, 0.95]),
            Err(KinematicsError::OutOfReach { .. })
        ));
        assert!(matches!(
            g.inverse([0.0, 0.1]),
            Err(KinematicsError::OutOfReach { .. })
        ));
        // reachable by the links but folded beyond phi_max
        assert!(matches!(
            g.inverse([0.0, 0.31]),
            Err(KinematicsError::JointLimit { .. })
        ));
        assert!(matches!(
            g.inverse([f64::NAN, 0.5]),
            Err(KinematicsError::NotFinite)
        ));
        let e = g.inverse([0.0, 0.95]).unwrap_err().to_string();
        assert!(e.contains("out of reach"), "{e}");
    }

    #[test]
    fn elbow_on_clockwise_side() {
        let g = Geometry::paper();
        let q = g.inverse([-0.35, 0.45]).unwrap();
        let c = g.elbow(q);
        let b = g.forward(q);
        let cross = b[0] * c[1] - b[1] * c[0];
        assert!(cross < 0.0);
    }
}
