//! The robot's rigid-body motion: `M(q) qdd + c(q, qd) + f(qd) = tau + J^T F_B` (see
//! [`LumpedDynamics`]), advanced by semi-implicit (symplectic) Euler sub-steps:
//! `qd += h M^-1 (tau + J^T F_B - c - f)`, then `q += h qd`, with the force at B evaluated
//! once per sub-step from the state at its start. Symplectic Euler keeps the energy of the
//! free mechanism bounded (no drift) and lets the strap impulse of a sub-step be exactly
//! `F_B h`, which is what makes action equal reaction across the coupling.

use pulsr_controllers::robot_model::{jacobian_sc_pub, mat_t_vec, mat_vec, solve2};
use pulsr_controllers::RobotModel;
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

/// The true robot (plant) model and its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    pub model: RobotModel,
    pub state: JointState,
}

impl Plant {
    pub fn new(model: RobotModel, state: JointState) -> Self {
        Self { model, state }
    }

    /// B's position and velocity now.
    #[inline]
    pub fn end_effector(&self) -> EndEffector {
        let k = self.model.kinematics(self.state.q, self.state.qd);
        EndEffector { x: k.x, v: k.v }
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&self) -> f64 {
        self.model
            .dynamics
            .kinetic_energy(self.state.q, self.state.qd)
    }

    /// One sub-step of `h` (s) with joint torques `tau` (N m) and the force on B given by
    /// `force(x_B, v_B)` at the sub-step's start. Returns that force (N) and the friction
    /// torques used (N m).
    #[inline]
    pub fn substep<F: FnOnce([f64; 2], [f64; 2]) -> [f64; 2]>(
        &mut self,
        tau: [f64; 2],
        h: f64,
        force: F,
    ) -> ([f64; 2], [f64; 2]) {
        let g = &self.model.geometry;
        let d = &self.model.dynamics;
        let JointState { q, qd } = self.state;
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let jac = jacobian_sc_pub(g, s1, c1, s2, c2);
        let x = [g.l1 * c1 + g.l4 * c2, g.l1 * s1 + g.l4 * s2];
        let v = mat_vec(&jac, qd);
        let fb = force(x, v);
        let cphi = c2 * c1 + s2 * s1;
        let sphi = s2 * c1 - c2 * s1;
        let m = d.mass_matrix_cs(cphi);
        let c = d.centrifugal_s(sphi, qd);
        let fr = d.friction(qd);
        let jtf = mat_t_vec(&jac, fb);
        let rhs = [
            tau[0] + jtf[0] - c[0] - fr[0],
            tau[1] + jtf[1] - c[1] - fr[1],
        ];
        // M is positive definite (validated), so the solve cannot fail
        let qdd = solve2(&m, rhs).unwrap_or([0.0; 2]);
        let qd_new = [qd[0] + h * qdd[0], qd[1] + h * qdd[1]];
        self.state = JointState {
            q: [q[0] + h * qd_new[0], q[1] + h * qd_new[1]],
            qd: qd_new,
        };
        (fb, fr)
    }
}
