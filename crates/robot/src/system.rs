//! The robot with its drives, sensors, strap and built-in controller, stepped at the
//! co-simulation's communication step.
//!
//! One communication step from t to t + h with inputs (the hand state at t + h, the
//! reference, the external torque commands):
//! 1. the step is cut into `n = ceil(h / max_substep)` plant sub-steps; the hand moves
//!    between its previous input (at t) and the new one (at t + h) by linear interpolation
//!    of position and velocity (the hand is never held: a held hand makes a stiff strap
//!    see a position jump each step);
//! 2. at each control instant (every `control_period`, first at t) the sensors are sampled
//!    (encoders, the velocity estimate, the force sensor with the strap force at that
//!    instant) and the controller (or the external torques) sets the motor commands, held
//!    until the next control instant, clipped by the drives;
//! 3. every sub-step applies the strap force computed from the sub-step's start state;
//!    the impulse sum(F h_s) is accumulated;
//! 4. the output force on the hand is `-impulse / h`: exactly the mean of the force the
//!    robot applied to itself over the step it just took, which the arm then uses for its
//!    next step (action = reaction across the step; see FINDINGS.md, coupling).

use crate::actuator::{ActuatorParams, Actuators};
use crate::params::RobotParams;
use crate::plant::{JointState, Plant};
use crate::sensors::{EncoderParams, ForceSensor, ForceSensorParams, VelocityEstimator};
use crate::strap::{HandState, StrapParams};
use pulsr_controllers::robot_model::solve2;
use pulsr_controllers::{
    Controller, ControllerInput, ControllerOutput, ImpedanceController, ImpedanceGains,
    ImpedanceMode, Reference, RobotModel,
};
use serde::{Deserialize, Serialize};

/// Who commands the motors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ControlMode {
    /// The built-in impedance controller in the given mode.
    Impedance(ImpedanceMode),
    /// Torques come from the `tau_external` inputs (a controller FMU).
    External,
}

/// What force the robot reports to the arm for its next step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ForceOutput {
    /// The mean force over the step just taken (impulse / h): the correct coupling.
    MeanImpulse,
    /// The strap force recomputed at the end of the step. Wrong (it is not what the robot
    /// felt); kept only to demonstrate the spurious k h v force it injects.
    RecomputedAtEnd,
}

/// Built-in control laws (more laws join this enum).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum BuiltinController {
    Impedance(ImpedanceController),
}

impl Controller for BuiltinController {
    fn name(&self) -> &'static str {
        match self {
            BuiltinController::Impedance(c) => c.name(),
        }
    }
    fn reset(&mut self, input: &ControllerInput) {
        match self {
            BuiltinController::Impedance(c) => c.reset(input),
        }
    }
    #[inline]
    fn update(&mut self, input: &ControllerInput, dt: f64) -> ControllerOutput {
        match self {
            BuiltinController::Impedance(c) => c.update(input, dt),
        }
    }
    fn near_singular(&self) -> bool {
        match self {
            BuiltinController::Impedance(c) => c.near_singular(),
        }
    }
}

/// Configuration of a [`PulsrSystem`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PulsrConfig {
    /// The true robot.
    pub robot: RobotParams,
    /// The controller's model of the robot; `None` = the true model.
    pub controller_model: Option<RobotModel>,
    pub control: ControlMode,
    pub gains: ImpedanceGains,
    /// Compensate the velocity estimator's delay in the controller (sets the gains'
    /// `velocity_lag` from the estimator's filter and the control period).
    pub compensate_velocity_lag: bool,
    pub strap: StrapParams,
    pub actuators: ActuatorParams,
    pub encoder: EncoderParams,
    /// Time constant of the velocity estimate's low-pass filter (s).
    pub velocity_filter_tau: f64,
    pub force_sensor: ForceSensorParams,
    /// Largest plant sub-step (s).
    pub max_substep: f64,
    /// Controller sample period (s).
    pub control_period: f64,
    pub force_output: ForceOutput,
}

impl Default for PulsrConfig {
    fn default() -> Self {
        Self {
            robot: RobotParams::paper(),
            controller_model: None,
            control: ControlMode::Impedance(ImpedanceMode::Fml),
            gains: ImpedanceGains::paper(),
            compensate_velocity_lag: true,
            strap: StrapParams::default(),
            actuators: ActuatorParams::default(),
            encoder: EncoderParams::default(),
            velocity_filter_tau: 0.005,
            force_sensor: ForceSensorParams::default(),
            max_substep: 2.5e-4,
            control_period: 1e-3,
            force_output: ForceOutput::MeanImpulse,
        }
    }
}

impl PulsrConfig {
    pub fn validate(&self) -> Result<(), String> {
        self.robot.validate()?;
        if let Some(m) = &self.controller_model {
            m.geometry.validate()?;
            m.dynamics.validate()?;
        }
        self.gains.validate()?;
        self.strap.validate()?;
        self.actuators.validate()?;
        self.encoder.validate()?;
        self.force_sensor.validate()?;
        if !(self.velocity_filter_tau.is_finite() && self.velocity_filter_tau >= 0.0) {
            return Err(format!(
                "velocity filter tau = {} s: expected >= 0",
                self.velocity_filter_tau
            ));
        }
        if !(self.max_substep.is_finite() && self.max_substep > 0.0) {
            return Err(format!(
                "max substep = {} s: expected > 0",
                self.max_substep
            ));
        }
        if !(self.control_period.is_finite() && self.control_period > 0.0) {
            return Err(format!(
                "control period = {} s: expected > 0",
                self.control_period
            ));
        }
        Ok(())
    }
}

/// Inputs of one communication step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StepInputs {
    /// The hand at the end of the step (after the arm's predictor step).
    pub hand: HandState,
    pub reference: Reference,
    /// Motor torque commands used in external mode (N m).
    pub tau_external: [f64; 2],
    /// An extra force pushed directly on B (N), e.g. a test's known force profile; the
    /// force sensor measures it with the strap force.
    pub push: [f64; 2],
}

/// Everything the robot reports after a step (SI units, table frame).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PulsrOutputs {
    /// Force ON the hand (N): minus the mean strap force on the robot over the last step.
    pub force_hand: [f64; 2],
    /// End effector B position (m) and velocity (m/s).
    pub ee_pos: [f64; 2],
    pub ee_vel: [f64; 2],
    /// True joint angles (rad) and velocities (rad/s).
    pub theta: [f64; 2],
    pub omega: [f64; 2],
    /// Encoder counts and the angles they stand for (rad), at the end of the step.
    pub encoder_count: [i64; 2],
    pub encoder_theta: [f64; 2],
    /// Estimated joint velocities at the last control sample (rad/s).
    pub omega_est: [f64; 2],
    /// Force sensor reading at the last control sample (N; x, y, z).
    pub force_sensor: [f64; 3],
    /// Torque commands (N m) and torques applied after saturation (N m).
    pub tau_cmd: [f64; 2],
    pub tau_applied: [f64; 2],
    /// Weighted RMS torque (N m) per joint.
    pub tau_rms: [f64; 2],
    /// FES level (0..1).
    pub fes: f64,
    /// A command was clipped at the peak torque during the last step (per joint).
    pub saturated: [bool; 2],
    /// The continuous rating is exceeded (per joint).
    pub over_rating: [bool; 2],
    /// The configuration is outside the parallelogram's angle limits or the controller
    /// met a near-singular Jacobian during the last step.
    pub singular: bool,
}

/// The PULSR robot plus built-in controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PulsrSystem {
    config: PulsrConfig,
    plant: Plant,
    actuators: Actuators,
    velocity: VelocityEstimator,
    force_sensor: ForceSensor,
    controller: Option<BuiltinController>,
    /// Hand input at the start of the coming step.
    hand_prev: HandState,
    /// Current motor commands (held between control instants).
    command: ControllerOutput,
    tau_applied: [f64; 2],
    since_control: f64,
    last_sample_time: f64,
    time: f64,
    outputs: PulsrOutputs,
    /// Energy bookkeeping over the whole run (J): work of the motors, of the forces on B,
    /// and dissipated by friction.
    energy: EnergyLedger,
}

/// Cumulative energy flows (J), computed consistently with the discrete integrator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyLedger {
    pub motor_work: f64,
    pub external_work: f64,
    pub friction_loss: f64,
}

impl PulsrSystem {
    /// A system at rest at the reference pose q = IK of (0, 0.6 l1 + 0.6 l4) until
    /// [`initialize`](Self::initialize) places it.
    pub fn new(config: PulsrConfig) -> Result<Self, String> {
        config.validate()?;
        let true_model = config.robot.model();
        let controller = match config.control {
            ControlMode::Impedance(mode) => {
                let mut gains = config.gains;
                if config.compensate_velocity_lag {
                    gains.velocity_lag = 0.5 * config.control_period + config.velocity_filter_tau;
                }
                Some(BuiltinController::Impedance(ImpedanceController::new(
                    config.controller_model.unwrap_or(true_model),
                    mode,
                    gains,
                )?))
            }
            ControlMode::External => None,
        };
        let g = &config.robot.geometry;
        let q = g
            .inverse([0.0, g.radius_at(0.5 * (g.phi_min + g.phi_max))])
            .map_err(|e| format!("pulsr: no rest pose: {e}"))?;
        Ok(Self {
            plant: Plant::new(true_model, JointState { q, qd: [0.0; 2] }),
            actuators: Actuators::new(config.actuators),
            velocity: VelocityEstimator::new(config.velocity_filter_tau),
            force_sensor: ForceSensor::new(config.force_sensor),
            controller,
            hand_prev: HandState::default(),
            command: ControllerOutput::default(),
            tau_applied: [0.0; 2],
            since_control: f64::INFINITY,
            last_sample_time: 0.0,
            time: 0.0,
            outputs: PulsrOutputs::default(),
            energy: EnergyLedger::default(),
            config,
        })
    }

    pub fn config(&self) -> &PulsrConfig {
        &self.config
    }

    /// Places B at `hand` (strap attached; inverse kinematics, joint velocities from the
    /// hand velocity) or, with no strap, on the reference; the strap starts at rest. The
    /// estimator starts converged, the controller is reset; outputs are valid afterwards.
    pub fn initialize(
        &mut self,
        t0: f64,
        hand: HandState,
        reference: Reference,
    ) -> Result<(), String> {
        let (pos, vel, what) = if self.config.strap.attached {
            (hand.pos, hand.vel, "hand")
        } else {
            (reference.pos, reference.vel, "target")
        };
        let g = self.config.robot.geometry;
        let q = g.inverse(pos).map_err(|e| {
            format!(
                "pulsr: cannot place end effector B on the {what} at ({:.4}, {:.4}) m: {e}",
                pos[0], pos[1]
            )
        })?;
        let jac = g.jacobian(q);
        let qd = solve2(&jac, vel)
            .ok_or_else(|| format!("pulsr: singular Jacobian at the {what} position"))?;
        self.set_state(t0, JointState { q, qd });
        self.hand_prev = if self.config.strap.attached {
            hand
        } else {
            HandState { pos, vel }
        };
        let enc = self.encoder_angles();
        self.velocity.reset(enc, qd);
        self.actuators = Actuators::new(self.config.actuators);
        self.force_sensor = ForceSensor::new(self.config.force_sensor);
        self.command = ControllerOutput::default();
        self.tau_applied = [0.0; 2];
        self.since_control = f64::INFINITY;
        self.last_sample_time = t0;
        let input = ControllerInput {
            time: t0,
            theta: enc,
            omega: qd,
            force: self.force_sensor.params.bias,
            reference,
        };
        if let Some(c) = &mut self.controller {
            c.reset(&input);
        }
        self.energy = EnergyLedger::default();
        self.outputs.force_hand = [0.0; 2];
        self.outputs.omega_est = qd;
        self.outputs.force_sensor = input.force;
        self.outputs.tau_cmd = [0.0; 2];
        self.outputs.tau_applied = [0.0; 2];
        self.outputs.tau_rms = [0.0; 2];
        self.outputs.fes = 0.0;
        self.outputs.saturated = [false; 2];
        self.outputs.over_rating = [false; 2];
        self.refresh_state_outputs(false);
        Ok(())
    }

    /// Sets the joint state directly (tests, FMU state restore).
    pub fn set_state(&mut self, t: f64, state: JointState) {
        self.plant.state = state;
        self.time = t;
        self.refresh_state_outputs(false);
    }

    pub fn state(&self) -> JointState {
        self.plant.state
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn outputs(&self) -> &PulsrOutputs {
        &self.outputs
    }

    pub fn energy(&self) -> EnergyLedger {
        self.energy
    }

    fn encoder_angles(&self) -> [f64; 2] {
        let e = &self.config.encoder;
        let q = self.plant.state.q;
        [e.angle(e.count(q[0])), e.angle(e.count(q[1]))]
    }

    fn refresh_state_outputs(&mut self, singular_ctrl: bool) {
        let s = self.plant.state;
        let ee = self.plant.kinematics();
        let e = &self.config.encoder;
        let o = &mut self.outputs;
        o.ee_pos = ee.x;
        o.ee_vel = ee.v;
        o.theta = s.q;
        o.omega = s.qd;
        o.encoder_count = [e.count(s.q[0]), e.count(s.q[1])];
        o.encoder_theta = [e.angle(o.encoder_count[0]), e.angle(o.encoder_count[1])];
        let g = &self.config.robot.geometry;
        let sphi = (s.q[1] - s.q[0]).sin().abs();
        o.singular =
            singular_ctrl || !g.within_limits(s.q) || sphi < self.config.gains.singular_sin;
    }

    /// Advances the robot by `h` (s). See the module documentation for the order.
    pub fn step(&mut self, h: f64, inp: &StepInputs) -> Result<(), String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("pulsr: step size {h} s: expected > 0"));
        }
        let n = (h / self.config.max_substep).ceil().max(1.0) as usize;
        let hs = h / n as f64;
        let strap = self.config.strap;
        let hand0 = self.hand_prev;
        let hand1 = if strap.attached { inp.hand } else { hand0 };
        let mut impulse = [0.0; 2];
        let mut saturated = [false; 2];
        let mut singular_ctrl = false;
        let push = inp.push;
        for k in 0..n {
            let s = k as f64 / n as f64;
            let hand = hand0.lerp(&hand1, s);
            let kin = self.plant.kinematics();
            let fs = if strap.attached {
                strap.force_on_robot(kin.x, kin.v, hand.pos, hand.vel)
            } else {
                [0.0; 2]
            };
            let fb = [fs[0] + push[0], fs[1] + push[1]];
            if self.since_control >= self.config.control_period * (1.0 - 1e-9) {
                let t = self.time + k as f64 * hs;
                let dt = if self.since_control.is_infinite() {
                    self.config.control_period
                } else {
                    (t - self.last_sample_time).max(1e-12)
                };
                self.control(t, dt, fb, inp, hs);
                self.since_control = 0.0;
                singular_ctrl |= self.controller.as_ref().is_some_and(|c| c.near_singular());
                saturated[0] |= self.actuators.saturated[0];
                saturated[1] |= self.actuators.saturated[1];
            }
            let tau = self.tau_applied;
            let qd0 = self.plant.state.qd;
            let (jtf, fr) = self.plant.advance(&kin, tau, fb, hs);
            impulse[0] += fs[0] * hs;
            impulse[1] += fs[1] * hs;
            // energy ledger: each generalised force times hs times the mean of the
            // velocities before and after the sub-step, which is exactly the kinetic
            // energy change of a symplectic Euler step at constant M
            let qd1 = self.plant.state.qd;
            let dq = [0.5 * hs * (qd0[0] + qd1[0]), 0.5 * hs * (qd0[1] + qd1[1])];
            self.energy.motor_work += tau[0] * dq[0] + tau[1] * dq[1];
            self.energy.external_work += jtf[0] * dq[0] + jtf[1] * dq[1];
            self.energy.friction_loss += fr[0] * dq[0] + fr[1] * dq[1];
            self.since_control += hs;
        }
        self.time += h;
        self.hand_prev = hand1;
        self.outputs.force_hand = match self.config.force_output {
            ForceOutput::MeanImpulse => [-impulse[0] / h, -impulse[1] / h],
            ForceOutput::RecomputedAtEnd => {
                if strap.attached {
                    let ee = self.plant.end_effector();
                    let f = strap.force_on_robot(ee.x, ee.v, hand1.pos, hand1.vel);
                    [-f[0], -f[1]]
                } else {
                    [0.0; 2]
                }
            }
        };
        self.outputs.tau_cmd = self.command.tau;
        self.outputs.tau_applied = self.tau_applied;
        self.outputs.tau_rms = self.actuators.rms();
        self.outputs.fes = self.command.fes;
        self.outputs.saturated = saturated;
        self.outputs.over_rating = self.actuators.over_rating;
        self.refresh_state_outputs(singular_ctrl);
        Ok(())
    }

    /// One control instant: sample the sensors, run the law, set the drive torques.
    #[inline]
    /// `f_true` is the force on B (N) at this instant (strap plus push).
    fn control(&mut self, t: f64, dt: f64, f_true: [f64; 2], inp: &StepInputs, hold: f64) {
        let force = self.force_sensor.read(f_true);
        let theta = self.encoder_angles();
        let omega = self.velocity.update(theta, dt);
        self.last_sample_time = t;
        let input = ControllerInput {
            time: t,
            theta,
            omega,
            force,
            reference: inp.reference,
        };
        self.command = match &mut self.controller {
            Some(c) => c.update(&input, dt),
            None => ControllerOutput {
                tau: inp.tau_external,
                fes: 0.0,
            },
        };
        self.command.fes = self.command.fes.clamp(0.0, 1.0);
        let held = self.config.control_period.max(hold);
        self.tau_applied = self.actuators.apply(self.command.tau, held);
        self.outputs.omega_est = omega;
        self.outputs.force_sensor = force;
    }
}
