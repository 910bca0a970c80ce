//! The robot's rigid-body motion: `M(q) qdd + c(q, qd) + f(qd) = tau + J^T F_B` (see
//! [`LumpedDynamics`](pulsr_robot_model::LumpedDynamics)), advanced by semi-implicit (symplectic) Euler sub-steps:
//! `qd += h M^-1 (tau + J^T F_B - c - f)`, then `q += h qd`, with the force at B evaluated
//! once per sub-step from the state at its start. Symplectic Euler keeps the energy of the
//! free mechanism bounded (no drift) and lets the strap impulse of a sub-step be exactly
//! `F_B h`, which is what makes action equal reaction across the coupling.
//!
//! The mechanical end stops ([`EndStops`]) add their torque on the inter-link angle to the
//! joint torques of each sub-step.

use crate::params::EndStops;
use pulsr_controllers::RobotModel;
use pulsr_robot_model::{mat_t_vec, Kinematics};
use serde::{Deserialize, Serialize};

/// Joint state (rad, rad/s).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    pub q: [f64; 2],
    pub qd: [f64; 2],
}

/// End-effector quantities at one joint state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EndEffector {
    /// Position of B (m).
    pub x: [f64; 2],
    /// Velocity of B (m/s).
    pub v: [f64; 2],
}

/// sin and cos of both joint angles at the angles `q` (rad): computed once per
/// communication step and carried across the sub-steps by rotation, which replaces two
/// `sin_cos` calls per sub-step by a few multiplications.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointTrig {
    pub q: [f64; 2],
    pub s: [f64; 2],
    pub c: [f64; 2],
}

/// Largest angle increment (rad) [`JointTrig::advanced`] rotates by; beyond it the sines are
/// recomputed. At 1e-2 the series' truncation error is below 3e-18 (d^7/5040).
const ROTATE_MAX: f64 = 1e-2;

impl JointTrig {
    /// sin and cos at `q` by the library functions.
    #[inline]
    pub fn new(q: [f64; 2]) -> Self {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        Self {
            q,
            s: [s1, s2],
            c: [c1, c2],
        }
    }

    /// The same at `q_new`, by rotating through d = q_new - q (exact in floating point for a
    /// small step) with the Taylor series of sin d and cos d - 1 (truncation below 3e-18):
    /// equal to [`JointTrig::new`] within a few units in the last place.
    #[inline]
    pub fn advanced(&self, q_new: [f64; 2]) -> Self {
        let d = [q_new[0] - self.q[0], q_new[1] - self.q[1]];
        // both increments checked before either is used (a plain loop with an exit in the
        // middle stays a loop); NaN fails the comparison
        if !(d[0].abs() <= ROTATE_MAX && d[1].abs() <= ROTATE_MAX) {
            return Self::new(q_new);
        }
        let rotate = |i: usize| {
            let d = d[i];
            let d2 = d * d;
            let sd = d
                * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
            let cm1 = -0.5 * d2 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
            let (s, c) = (self.s[i], self.c[i]);
            (s + (s * cm1 + c * sd), c + (c * cm1 - s * sd))
        };
        let (s0, c0) = rotate(0);
        let (s1, c1) = rotate(1);
        Self {
            q: q_new,
            s: [s0, s1],
            c: [c0, c1],
        }
    }
}

/// The true robot (plant) model and its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    pub model: RobotModel,
    pub state: JointState,
    /// End stops at the model geometry's `phi_min`, `phi_max`.
    #[serde(default)]
    pub end_stops: EndStops,
}

impl Plant {
    /// A plant with the default end stops.
    pub fn new(model: RobotModel, state: JointState) -> Self {
        Self {
            model,
            state,
            end_stops: EndStops::default(),
        }
    }

    /// The same plant with the end stops `stops`.
    pub fn with_end_stops(mut self, stops: EndStops) -> Self {
        self.end_stops = stops;
        self
    }

    /// Torque of the end stops on theta2 now (N m; theta1 gets the opposite).
    #[inline]
    pub fn end_stop_torque(&self) -> f64 {
        let JointState { q, qd } = self.state;
        let g = &self.model.geometry;
        self.end_stops
            .torque(q[1] - q[0], qd[1] - qd[0], g.phi_min, g.phi_max)
    }

    /// B's position and velocity now.
    #[inline]
    pub fn end_effector(&self) -> EndEffector {
        let k = self.model.kinematics_pos_vel(self.state.q, self.state.qd);
        EndEffector { x: k.x, v: k.v }
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&self) -> f64 {
        self.model
            .dynamics
            .kinetic_energy(self.state.q, self.state.qd)
    }

    /// Kinematics at the current state, to be passed to [`advance`](Self::advance) (one
    /// pair of sin/cos per sub-step).
    #[inline]
    pub fn kinematics(&self) -> Kinematics {
        self.model.kinematics_pos_vel(self.state.q, self.state.qd)
    }

    /// [`kinematics`](Self::kinematics) with the joint angles' sin and cos given (`t` must
    /// be at the current angles).
    #[inline(always)]
    pub fn kinematics_trig(&self, t: &JointTrig) -> Kinematics {
        let g = &self.model.geometry;
        let ([s1, s2], [c1, c2]) = (t.s, t.c);
        let jac = [[-g.l1 * s1, -g.l4 * s2], [g.l1 * c1, g.l4 * c2]];
        let qd = self.state.qd;
        Kinematics {
            x: [g.l1 * c1 + g.l4 * c2, g.l1 * s1 + g.l4 * s2],
            v: [
                jac[0][0] * qd[0] + jac[0][1] * qd[1],
                jac[1][0] * qd[0] + jac[1][1] * qd[1],
            ],
            jac,
            jdot_qd: [0.0; 2],
            cphi: c2 * c1 + s2 * s1,
            sphi: s2 * c1 - c2 * s1,
        }
    }

    /// One sub-step of `h` (s) with joint torques `tau` (N m) and the force `fb` (N) on B,
    /// from the state `k` was computed at. Returns the generalised force of `fb`
    /// (J^T fb, N m) and the friction torques used (N m).
    #[inline]
    pub fn advance(
        &mut self,
        k: &Kinematics,
        tau: [f64; 2],
        fb: [f64; 2],
        h: f64,
    ) -> ([f64; 2], [f64; 2]) {
        let stop = self.end_stop_torque();
        self.advance_with_stop(k, tau, fb, h, stop)
    }

    /// [`advance`](Self::advance) with the end-stop torque `stop` (N m on theta2) given, as
    /// [`end_stop_torque`](Self::end_stop_torque) returns it now (a caller that needs it
    /// too computes it once).
    #[inline(always)]
    pub fn advance_with_stop(
        &mut self,
        k: &Kinematics,
        tau: [f64; 2],
        fb: [f64; 2],
        h: f64,
        stop: f64,
    ) -> ([f64; 2], [f64; 2]) {
        let bound = self.model.dynamics.mass_solve_bound();
        self.advance_bounded(k, tau, fb, h, stop, bound)
    }

    /// [`advance_with_stop`](Self::advance_with_stop) with the mass solve's bound
    /// ([`LumpedDynamics::mass_solve_bound`](pulsr_robot_model::LumpedDynamics::mass_solve_bound))
    /// of the plant's dynamics given (worked out once for a run of sub-steps).
    #[inline(always)]
    pub fn advance_bounded(
        &mut self,
        k: &Kinematics,
        tau: [f64; 2],
        fb: [f64; 2],
        h: f64,
        stop: f64,
        bound: f64,
    ) -> ([f64; 2], [f64; 2]) {
        let d = &self.model.dynamics;
        let JointState { q, qd } = self.state;
        let c = d.centrifugal_s(k.sphi, qd);
        let fr = d.friction(qd);
        let jtf = mat_t_vec(&k.jac, fb);
        let rhs = [
            tau[0] - stop + jtf[0] - c[0] - fr[0],
            tau[1] + stop + jtf[1] - c[1] - fr[1],
        ];
        // M is positive definite (validated), so the solve cannot fail
        let qdd = d.solve_mass_cs(k.cphi, rhs, bound).unwrap_or([0.0; 2]);
        let qd_new = [qd[0] + h * qdd[0], qd[1] + h * qdd[1]];
        self.state = JointState {
            q: [q[0] + h * qd_new[0], q[1] + h * qd_new[1]],
            qd: qd_new,
        };
        (jtf, fr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::RobotParams;

    #[test]
    fn rotated_trig_matches_library_and_kinematics() {
        let model = RobotParams::paper().model();
        let mut q = [0.7, 2.4];
        let mut t = JointTrig::new(q);
        // 4000 rotations by increments up to 5e-3 rad: the error stays at rounding level
        for k in 0..4000 {
            let d = [
                5e-3 * (k as f64 * 0.37).sin(),
                -3e-3 * (k as f64 * 0.11).cos(),
            ];
            q = [q[0] + d[0], q[1] + d[1]];
            t = t.advanced(q);
            let e = JointTrig::new(q);
            for i in 0..2 {
                assert!((t.s[i] - e.s[i]).abs() < 2e-14, "sin {k} {i}");
                assert!((t.c[i] - e.c[i]).abs() < 2e-14, "cos {k} {i}");
            }
        }
        // a large jump falls back to the library
        let t2 = t.advanced([q[0] + 0.5, q[1]]);
        assert_eq!(t2, JointTrig::new([q[0] + 0.5, q[1]]));
        let plant = Plant::new(model, JointState { q, qd: [0.3, -1.2] });
        let a = plant.kinematics_trig(&JointTrig::new(q));
        let b = plant.kinematics();
        assert_eq!(
            (a.x, a.v, a.jac, a.cphi, a.sphi),
            (b.x, b.v, b.jac, b.cphi, b.sphi)
        );
    }
}
