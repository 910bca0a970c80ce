//! Machinery shared by the model-based task-space laws (admittance, assist-as-needed, path
//! and PD): the joint-state estimate from the encoders and the computed-torque map from a
//! wanted end-effector acceleration or force to the two motor torques.
//!
//! Joint state: the same critically damped observer as [`crate::ImpedanceController`]
//! (predict with the joint acceleration the command implies, correct with the encoder
//! angle at bandwidth `observer_bandwidth`), or with `observer_bandwidth` = 0 the encoder
//! angle and the input velocity estimate plus `velocity_lag` times the last predicted
//! acceleration. The prediction uses the law's own robot model and the force-sensor reading:
//! `qdd_pred = M^-1 (tau - c - f(qd) + J^T F)`, the acceleration the plant would have if the
//! model were exact.
//!
//! Torques (plant: `M qdd + c + f = tau + J^T F_B`):
//! - [`TaskSpaceCore::torque_for_acceleration`]: `qdd_d = J^-1 (xdd_d - Jdot qd)`,
//!   `tau = M qdd_d + c + kf f - J^T F_c`, with `F_c` the part of the measured force the law
//!   cancels (then B accelerates at xdd_d whatever that force is);
//! - [`TaskSpaceCore::torque_for_force`]: `tau = M J^-1 (a_ff - Jdot qd) + c + kf f + J^T F_t`,
//!   a model feed-forward of the acceleration `a_ff` plus a task-space force `F_t` applied at
//!   B through the transposed Jacobian (the user then feels exactly `F_t`).
//!
//! Near the singularity (|sin phi| < `singular_sin`) J^-1 is a damped least-squares inverse
//! and the update is flagged.

use crate::controller::ControllerInput;
use crate::impedance::ImpedanceGains;
use pulsr_robot_model::{mat_t_vec, mat_vec, solve2, Kinematics, Mat2, RobotModel};
use serde::{Deserialize, Serialize};

/// Estimation and model-compensation settings shared by the task-space laws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EstimatorGains {
    /// Bandwidth of the joint-state observer (rad/s); 0 = encoder angles and the input
    /// velocity estimate with lag compensation.
    pub observer_bandwidth: f64,
    /// Known delay of the input velocity estimate (s), used only without the observer.
    pub velocity_lag: f64,
    /// Fraction (0..1) of the modelled joint friction fed forward.
    pub friction_compensation: f64,
    /// |sin(theta2 - theta1)| below which the damped inverse is used.
    pub singular_sin: f64,
}

impl Default for EstimatorGains {
    /// The impedance controller's defaults (20 rad/s observer, full friction feed-forward,
    /// damped inverse below |sin phi| = 0.17).
    fn default() -> Self {
        Self::from(&ImpedanceGains::paper())
    }
}

impl From<&ImpedanceGains> for EstimatorGains {
    fn from(g: &ImpedanceGains) -> Self {
        Self {
            observer_bandwidth: g.observer_bandwidth,
            velocity_lag: g.velocity_lag,
            friction_compensation: g.friction_compensation,
            singular_sin: g.singular_sin,
        }
    }
}

impl EstimatorGains {
    pub fn validate(&self) -> Result<(), String> {
        let ok = |name: &str, v: f64, hi: f64| {
            if v.is_finite() && (0.0..=hi).contains(&v) {
                Ok(())
            } else {
                Err(format!("{name} = {v}: expected a finite value in 0..{hi}"))
            }
        };
        ok("observer_bandwidth", self.observer_bandwidth, f64::MAX)?;
        ok("velocity_lag", self.velocity_lag, f64::MAX)?;
        ok("friction_compensation", self.friction_compensation, 1.0)?;
        ok("singular_sin", self.singular_sin, 1.0)
    }
}

/// The robot model, the joint-state estimate and the computed-torque map of one law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskSpaceCore {
    pub model: RobotModel,
    pub gains: EstimatorGains,
    /// Joint acceleration predicted for the coming period (rad/s^2).
    qdd_pred: [f64; 2],
    /// Observer state (q rad, qd rad/s); `None` before the first sample.
    observer: Option<([f64; 2], [f64; 2])>,
    /// Joint velocity used at the last sample (rad/s).
    qd: [f64; 2],
    singular: bool,
}

impl TaskSpaceCore {
    pub fn new(model: RobotModel, gains: EstimatorGains) -> Result<Self, String> {
        model.geometry.validate()?;
        model.dynamics.validate()?;
        gains.validate()?;
        Ok(Self {
            model,
            gains,
            qdd_pred: [0.0; 2],
            observer: None,
            qd: [0.0; 2],
            singular: false,
        })
    }

    /// Forgets the estimate (the next sample restarts it from the measurement).
    pub fn reset(&mut self) {
        self.qdd_pred = [0.0; 2];
        self.observer = None;
        self.qd = [0.0; 2];
        self.singular = false;
    }

    /// True when the last torque used the damped inverse.
    pub fn near_singular(&self) -> bool {
        self.singular
    }

    /// The joint state estimate at this sample and the kinematics there.
    #[inline]
    pub fn sample(&mut self, inp: &ControllerInput, dt: f64) -> Kinematics {
        let (q, qd) = if self.gains.observer_bandwidth > 0.0 {
            self.observe(inp, dt)
        } else {
            let lag = self.gains.velocity_lag;
            (
                inp.theta,
                [
                    inp.omega[0] + lag * self.qdd_pred[0],
                    inp.omega[1] + lag * self.qdd_pred[1],
                ],
            )
        };
        self.qd = qd;
        self.model.kinematics(q, qd)
    }

    #[inline]
    fn observe(&mut self, inp: &ControllerInput, dt: f64) -> ([f64; 2], [f64; 2]) {
        observe_joints(
            &mut self.observer,
            self.qdd_pred,
            self.gains.observer_bandwidth,
            inp,
            dt,
        )
    }

    /// Solves J x = rhs, damped near the singularity (same inverse as the impedance law).
    #[inline]
    fn solve_jacobian(&mut self, jac: &Mat2, rhs: [f64; 2], sphi: f64) -> [f64; 2] {
        let g = &self.model.geometry;
        let (x, singular) = damped_solve(jac, rhs, sphi, self.gains.singular_sin, g.l1 * g.l4);
        self.singular = singular;
        x
    }

    /// Model terms at the last sample: mass matrix, centrifugal and friction torques.
    #[inline]
    fn model_terms(&self, k: &Kinematics) -> (Mat2, [f64; 2], [f64; 2]) {
        let d = &self.model.dynamics;
        (
            d.mass_matrix_cs(k.cphi),
            d.centrifugal_s(k.sphi, self.qd),
            d.friction(self.qd),
        )
    }

    /// Stores the acceleration the plant would have under `tau` and the measured force.
    #[inline]
    fn predict(
        &mut self,
        k: &Kinematics,
        m: &Mat2,
        c: [f64; 2],
        fr: [f64; 2],
        tau: [f64; 2],
        f_meas: [f64; 2],
    ) {
        let jtf = mat_t_vec(&k.jac, f_meas);
        let rhs = [
            tau[0] - c[0] - fr[0] + jtf[0],
            tau[1] - c[1] - fr[1] + jtf[1],
        ];
        self.qdd_pred = solve2(m, rhs).unwrap_or([0.0; 2]);
    }

    /// Torques making B accelerate at `a_d` (m/s^2) while cancelling the force `f_cancel`
    /// (N) at B; `f_meas` (N) is the measured force at B, for the observer's prediction.
    #[inline]
    pub fn torque_for_acceleration(
        &mut self,
        k: &Kinematics,
        a_d: [f64; 2],
        f_cancel: [f64; 2],
        f_meas: [f64; 2],
    ) -> [f64; 2] {
        let rhs = [a_d[0] - k.jdot_qd[0], a_d[1] - k.jdot_qd[1]];
        let qdd = self.solve_jacobian(&k.jac, rhs, k.sphi);
        let (m, c, fr) = self.model_terms(k);
        let mq = mat_vec(&m, qdd);
        let jtf = mat_t_vec(&k.jac, f_cancel);
        let kf = self.gains.friction_compensation;
        let tau = [
            mq[0] + c[0] + kf * fr[0] - jtf[0],
            mq[1] + c[1] + kf * fr[1] - jtf[1],
        ];
        self.predict(k, &m, c, fr, tau, f_meas);
        tau
    }

    /// Torques feeding forward the acceleration `a_ff` (m/s^2) through the model and
    /// applying the task-space force `f_task` (N) at B; `f_meas` as above.
    #[inline]
    pub fn torque_for_force(
        &mut self,
        k: &Kinematics,
        a_ff: [f64; 2],
        f_task: [f64; 2],
        f_meas: [f64; 2],
    ) -> [f64; 2] {
        let rhs = [a_ff[0] - k.jdot_qd[0], a_ff[1] - k.jdot_qd[1]];
        let qdd = self.solve_jacobian(&k.jac, rhs, k.sphi);
        let (m, c, fr) = self.model_terms(k);
        let mq = mat_vec(&m, qdd);
        let jtf = mat_t_vec(&k.jac, f_task);
        let kf = self.gains.friction_compensation;
        let tau = [
            mq[0] + c[0] + kf * fr[0] + jtf[0],
            mq[1] + c[1] + kf * fr[1] + jtf[1],
        ];
        self.predict(k, &m, c, fr, tau, f_meas);
        tau
    }
}

/// Checks that `v` is finite and within `lo..=hi`; the error names the gain.
pub(crate) fn check_range(law: &str, name: &str, v: f64, lo: f64, hi: f64) -> Result<(), String> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(format!(
            "{law} gain {name} = {v}: expected a finite value in {lo}..{hi}"
        ))
    }
}

/// One step of the joint-state observer shared by the model-based laws: predict with the
/// joint acceleration `qdd` commanded for the period, correct with the encoder angle
/// (alpha-beta gains of a critically damped loop at bandwidth `w` rad/s). The first sample,
/// or a non-finite estimate, starts it from the measurement. Returns (q rad, qd rad/s).
#[inline]
pub(crate) fn observe_joints(
    observer: &mut Option<([f64; 2], [f64; 2])>,
    qdd: [f64; 2],
    w: f64,
    inp: &ControllerInput,
    dt: f64,
) -> ([f64; 2], [f64; 2]) {
    let (q, qd) = match *observer {
        None => (inp.theta, inp.omega),
        Some((q, qd)) => {
            let alpha = (2.0 * w * dt).min(1.0);
            let beta = (w * dt) * (w * dt);
            let mut qn = [0.0; 2];
            let mut qdn = [0.0; 2];
            for i in 0..2 {
                let qp = q[i] + qd[i] * dt + 0.5 * qdd[i] * dt * dt;
                let qdp = qd[i] + qdd[i] * dt;
                let e = inp.theta[i] - qp;
                qn[i] = qp + alpha * e;
                qdn[i] = qdp + beta / dt * e;
            }
            (qn, qdn)
        }
    };
    // one sum for the usual case (finite exactly when every term is, unless finite terms
    // overflow it: then the value by value test)
    let finite = ((q[0] + q[1]) + (qd[0] + qd[1])).is_finite()
        || q.iter().chain(qd.iter()).all(|v| v.is_finite());
    let (q, qd) = if finite {
        (q, qd)
    } else {
        (inp.theta, inp.omega)
    };
    *observer = Some((q, qd));
    (q, qd)
}

/// Solves J x = rhs; where |sin phi| of the linkage is below `s_min`, by the damped
/// least-squares inverse x = J^T (J J^T + lambda^2 I)^-1 rhs with lambda^2 growing from 0 at
/// the threshold (scaled by `l1_l4`, m^2). Returns x and whether the damped inverse was used.
#[inline]
pub(crate) fn damped_solve(
    jac: &Mat2,
    rhs: [f64; 2],
    sphi: f64,
    s_min: f64,
    l1_l4: f64,
) -> ([f64; 2], bool) {
    if sphi.abs() >= s_min {
        if let Some(x) = solve2(jac, rhs) {
            return (x, false);
        }
    }
    let lambda2 = l1_l4 * (s_min - sphi.abs()).max(1e-3);
    let jjt = [
        [
            jac[0][0] * jac[0][0] + jac[0][1] * jac[0][1] + lambda2,
            jac[0][0] * jac[1][0] + jac[0][1] * jac[1][1],
        ],
        [
            jac[0][0] * jac[1][0] + jac[0][1] * jac[1][1],
            jac[1][0] * jac[1][0] + jac[1][1] * jac[1][1] + lambda2,
        ],
    ];
    let y = solve2(&jjt, rhs).unwrap_or([0.0; 2]);
    (mat_t_vec(jac, y), true)
}
