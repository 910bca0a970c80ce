//! The robot's rigid-body motion: `M(q) qdd + c(q, qd) + f(qd) = tau + J^T F_B` (see
//! [`LumpedDynamics`]), advanced by semi-implicit (symplectic) Euler sub-steps:
//! `qd += h M^-1 (tau + J^T F_B - c - f)`, then `q += h qd`, with the force at B evaluated
//! once per sub-step from the state at its start. Symplectic Euler keeps the energy of the
//! free mechanism bounded (no drift) and lets the strap impulse of a sub-step be exactly
//! `F_B h`, which is what makes action equal reaction across the coupling.

use pulsr_controllers::robot_model::{mat_t_vec, solve2, Kinematics};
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
        let d = &self.model.dynamics;
        let JointState { q, qd } = self.state;
        let m = d.mass_matrix_cs(k.cphi);
        let c = d.centrifugal_s(k.sphi, qd);
        let fr = d.friction(qd);
        let jtf = mat_t_vec(&k.jac, fb);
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
        (jtf, fr)
    }
}
