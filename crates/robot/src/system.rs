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
//!    next step (action = reaction across the step; see docs/findings.md, coupling).
//!
//! External mode (a controller FMU): the sensors are not read at the control instants but
//! once at the end of each step (and at initialisation), which is exactly the sample a
//! built-in law would take at the first control instant of the next step; the outputs
//! (`encoder_theta`, `omega_est`, `force_sensor`) publish it, the controller FMU steps
//! before the robot and computes `tau_external`, which the robot applies over the next step.
//! With the control period equal to the communication step this reproduces the built-in
//! law's trajectory bit for bit (tested in `pulsr-fmu-models`).

use crate::actuator::{ActuatorParams, Actuators};
use crate::params::RobotParams;
use crate::plant::{JointState, JointTrig, Plant};
use crate::sensors::{EncoderParams, ForceSensor, ForceSensorParams, VelocityEstimator};
use crate::strap::{HandState, StrapParams};
pub use pulsr_controllers::LawGains;
use pulsr_controllers::{
    Controller, ControllerInput, ControllerOutput, ImpedanceGains, ImpedanceMode, LawRegistry,
    LawSetup, Reference, RobotModel,
};
use pulsr_robot_model::{ceil_f64, solve2};
use serde::{Deserialize, Serialize};

/// Who commands the motors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ControlMode {
    /// The built-in impedance controller in the given mode (gains: [`PulsrConfig::gains`]).
    Impedance(ImpedanceMode),
    /// Torques (and FES) come from the `tau_external` (`fes_external`) inputs: a controller
    /// FMU. The sensors are then sampled once per communication step, at its end, so that
    /// the controller can act on them before the robot's next step (see
    /// [`PulsrSystem::step`]).
    External,
    /// Built-in admittance law ([`LawGains::admittance`]).
    Admittance,
    /// Built-in assist-as-needed law ([`LawGains::aan`]).
    AssistAsNeeded,
    /// Built-in path (tunnel) law ([`LawGains::path`]).
    Path,
    /// Built-in PD position law ([`LawGains::pd`]).
    Pd,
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

/// The robot's built-in controller: a law of the registry ([`pulsr_controllers::registry`]).
pub use pulsr_controllers::Law as BuiltinController;

impl ControlMode {
    /// The registry name of the law this mode selects (pulsr's `controller_mode` item);
    /// `None` in external mode.
    pub fn law_name(self) -> Option<&'static str> {
        Some(match self {
            ControlMode::Impedance(ImpedanceMode::Fml) => "fml",
            ControlMode::Impedance(ImpedanceMode::Tc) => "tc",
            ControlMode::Impedance(ImpedanceMode::At) => "at",
            ControlMode::External => return None,
            ControlMode::Admittance => "admittance",
            ControlMode::AssistAsNeeded => "aan",
            ControlMode::Path => "path",
            ControlMode::Pd => "pd",
        })
    }
}

impl PulsrConfig {
    /// What the robot's laws are built from: the controller's robot model
    /// (`controller_model` or the true one) and the gains; with `compensate_velocity_lag`
    /// the velocity lag is `control_period / 2 + velocity_filter_tau`.
    pub fn law_setup(&self) -> LawSetup {
        let mut gains = self.gains;
        if self.compensate_velocity_lag {
            gains.velocity_lag = 0.5 * self.control_period + self.velocity_filter_tau;
        }
        LawSetup {
            model: self.controller_model.unwrap_or(self.robot.model()),
            gains,
            laws: self.laws,
        }
    }

    /// The built-in law `control` selects, from `registry` (`None` in external mode). A
    /// standalone controller FMU builds its law from the same setup.
    pub fn build_law(&self, registry: &LawRegistry) -> Result<Option<BuiltinController>, String> {
        match self.control.law_name() {
            None => Ok(None),
            Some(name) => registry.build(name, &self.law_setup()).map(Some),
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
    /// Gains of the impedance law; its estimator settings serve every built-in law.
    pub gains: ImpedanceGains,
    /// Gains of the other built-in laws.
    pub laws: LawGains,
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
            laws: LawGains::default(),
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
        self.laws.validate()?;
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
    /// FES level used in external mode (clipped to 0..1).
    pub fes_external: f64,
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
    /// External mode: the sensor sample taken at the end of the last step (the start of
    /// the next), which the outputs publish for the controller FMU.
    presample: Option<ControllerInput>,
    /// External mode: the push of the last step (held into the end-of-step sample).
    push_prev: [f64; 2],
    /// Hand input at the start of the coming step.
    hand_prev: HandState,
    /// Current motor commands (held between control instants).
    command: ControllerOutput,
    tau_applied: [f64; 2],
    since_control: f64,
    last_sample_time: f64,
    /// The last step had exactly one control sample, at its start: the next step's first
    /// sample interval is then exactly that step's size `prev_h` (not a difference of
    /// accumulated times, which differs in the last bits from the master's step).
    #[serde(default)]
    regular_samples: bool,
    #[serde(default)]
    prev_h: f64,
    time: f64,
    outputs: PulsrOutputs,
    /// Energy bookkeeping over the whole run (J): work of the motors, of the forces on B,
    /// and dissipated by friction.
    energy: EnergyLedger,
    /// The ledger is kept (the default; see [`PulsrSystem::set_energy_ledger`]).
    #[serde(default = "ledger_on")]
    ledger: bool,
    /// sin/cos of the joint angles at the end of the last step (a cache: used only when the
    /// state is still at those angles). Serialised with the state, because the rotated
    /// sines differ from fresh ones in the last bits: a restored FMU state must continue
    /// bit for bit.
    #[serde(default)]
    trig: TrigCache,
    /// The encoders' resolution (rad per count) from the configuration; 0 = not computed
    /// (a state saved without it).
    #[serde(default)]
    encoder_res: EncoderResolution,
    #[serde(skip)]
    substep_cache: SubstepCache,
}

/// The sub-step split of the last step size ([`PulsrSystem::substeps`]): a pure function of
/// the step size and the configuration, so it takes no part in comparisons and is not saved.
#[derive(Debug, Clone, Copy, Default)]
struct SubstepCache {
    h: f64,
    n: usize,
    nf: f64,
    hs: f64,
}

impl PartialEq for SubstepCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// What the sub-steps of one step leave for its end ([`PulsrSystem::run_substeps`]).
struct SubstepRun {
    /// sum(F h_s) of the strap force on the robot (N s).
    impulse: [f64; 2],
    saturated: [bool; 2],
    singular_ctrl: bool,
    /// Control samples taken, and whether the first was at the step's start.
    samples: u32,
    first_at_start: bool,
    /// sin/cos at the last sub-step's start angles.
    trig: JointTrig,
}

/// A cached [`EncoderParams::resolution`]: a pure function of the configuration, so it takes
/// no part in comparisons.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct EncoderResolution(f64);

impl PartialEq for EncoderResolution {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A cache of [`JointTrig`], with the number of steps it has been carried by rotation since
/// it was last computed afresh. It is compared with the rest of the state: two systems whose
/// caches differ continue differently in the last bits.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct TrigCache(Option<JointTrig>, u32);

/// Steps the end-of-step sines are carried by rotation before they are recomputed by the
/// library (bounds the accumulated rounding to ~1e-14).
const TRIG_REFRESH: u32 = 64;

/// A state saved before the ledger could be switched off kept it.
fn ledger_on() -> bool {
    true
}

/// Cumulative energy flows (J), computed consistently with the discrete integrator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyLedger {
    pub motor_work: f64,
    pub external_work: f64,
    pub friction_loss: f64,
    /// Work of the end stops on the linkage (negative: their damping dissipates; their
    /// spring's stored energy returns when they release).
    #[serde(default)]
    pub end_stop_work: f64,
}

impl PulsrSystem {
    /// A system at rest at the reference pose q = IK of (0, 0.6 l1 + 0.6 l4) until
    /// [`initialize`](Self::initialize) places it.
    pub fn new(config: PulsrConfig) -> Result<Self, String> {
        let law = config.build_law(&LawRegistry::builtin())?;
        Self::with_law(config, law)
    }

    /// As [`new`](Self::new) with the controller `law` (e.g. built from an extended
    /// [`LawRegistry`] with [`PulsrConfig::law_setup`]) in place of the one `control` names;
    /// `None` only in external mode.
    pub fn with_law(config: PulsrConfig, law: Option<BuiltinController>) -> Result<Self, String> {
        config.validate()?;
        if law.is_some() == (config.control == ControlMode::External) {
            return Err(format!(
                "pulsr: control mode {:?} needs {} law",
                config.control,
                if law.is_some() { "no" } else { "a" }
            ));
        }
        let true_model = config.robot.model();
        let controller = law;
        let g = &config.robot.geometry;
        let q = g
            .inverse([0.0, g.radius_at(0.5 * (g.phi_min + g.phi_max))])
            .map_err(|e| format!("pulsr: no rest pose: {e}"))?;
        Ok(Self {
            plant: Plant::new(true_model, JointState { q, qd: [0.0; 2] })
                .with_end_stops(config.robot.end_stops),
            actuators: Actuators::new(config.actuators),
            velocity: VelocityEstimator::new(config.velocity_filter_tau),
            force_sensor: ForceSensor::new(config.force_sensor),
            controller,
            presample: None,
            push_prev: [0.0; 2],
            hand_prev: HandState::default(),
            command: ControllerOutput::default(),
            tau_applied: [0.0; 2],
            since_control: f64::INFINITY,
            last_sample_time: 0.0,
            regular_samples: false,
            prev_h: 0.0,
            time: 0.0,
            outputs: PulsrOutputs::default(),
            energy: EnergyLedger::default(),
            ledger: true,
            trig: TrigCache::default(),
            encoder_res: EncoderResolution(config.encoder.resolution()),
            substep_cache: SubstepCache::default(),
            config,
        })
    }

    pub fn config(&self) -> &PulsrConfig {
        &self.config
    }

    /// `ceil(h / max_substep)`: a bound on the plant sub-steps of a step of `h` (s) (for
    /// the FMU layer's work limit; [`step`](Self::step) takes at most that many).
    #[inline]
    pub fn internal_step_bound(&self, h: f64) -> f64 {
        ceil_f64(h / self.config.max_substep)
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
        self.regular_samples = false;
        self.prev_h = 0.0;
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
        self.presample = None;
        self.push_prev = [0.0; 2];
        if self.config.control == ControlMode::External {
            self.presample(reference);
        }
        Ok(())
    }

    /// External mode: samples the sensors now, at the end of a step (= the start of the
    /// next), exactly as the built-in controller samples them at the first control instant
    /// of the next step (same state, same hand, the last step's push, same noise stream),
    /// and publishes the reading in the outputs. A controller FMU stepped between this
    /// robot's steps thus sees what a built-in law would see, with no extra delay.
    fn presample(&mut self, reference: Reference) {
        // the same sines the next step's first sub-step uses (bit-for-bit with a built-in law)
        let kin = self.plant.kinematics_trig(&self.trig_now());
        let strap = self.config.strap;
        let hand = self.hand_prev;
        let fs = if strap.attached {
            strap.force_on_robot(kin.x, kin.v, hand.pos, hand.vel)
        } else {
            [0.0; 2]
        };
        let fb = [fs[0] + self.push_prev[0], fs[1] + self.push_prev[1]];
        let t = self.time;
        // the previous sample was at the end of the previous step: the interval is the
        // step just taken
        let dt = if self.presample.is_none() {
            self.config.control_period
        } else {
            self.prev_h
        };
        let force = self.force_sensor.read(fb);
        let theta = self.encoder_angles();
        let omega = self.velocity.update(theta, dt);
        self.last_sample_time = t;
        self.presample = Some(ControllerInput {
            time: t,
            theta,
            omega,
            force,
            reference,
        });
        self.outputs.omega_est = omega;
        self.outputs.force_sensor = force;
    }

    /// External mode: the sensor sample published at the end of the last step (the
    /// controller FMU's input for the coming step); `None` in the built-in modes.
    pub fn external_sample(&self) -> Option<&ControllerInput> {
        self.presample.as_ref()
    }

    /// The built-in law, if any.
    pub fn controller(&self) -> Option<&BuiltinController> {
        self.controller.as_ref()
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

    /// The energy ledger since [`initialize`](Self::initialize); `None` when it is not kept
    /// ([`set_energy_ledger`](Self::set_energy_ledger)).
    pub fn energy(&self) -> Option<EnergyLedger> {
        self.ledger.then_some(self.energy)
    }

    /// Keep the energy ledger (`true`, the default) or not. It is bookkeeping that no output
    /// reads (about 100 instructions a step), so a host that never asks for it (the FMU)
    /// switches it off; the motion is the same bit for bit either way. Switching it on
    /// starts it from zero.
    pub fn set_energy_ledger(&mut self, on: bool) {
        if on && !self.ledger {
            self.energy = EnergyLedger::default();
        }
        self.ledger = on;
    }

    /// The encoders' angles at the current joint angles. At the start of a step the state is
    /// the one the outputs were refreshed at, whose readings are already in the outputs.
    #[inline]
    fn encoder_angles(&self) -> [f64; 2] {
        let q = self.plant.state.q;
        if q == self.outputs.theta {
            return self.outputs.encoder_theta;
        }
        let res = self.encoder_resolution();
        let e = &self.config.encoder;
        [
            e.angle_at(e.count_at(q[0], res), res),
            e.angle_at(e.count_at(q[1], res), res),
        ]
    }

    /// [`EncoderParams::resolution`] of the configuration, computed once.
    #[inline]
    fn encoder_resolution(&self) -> f64 {
        match self.encoder_res.0 {
            r if r > 0.0 => r,
            _ => self.config.encoder.resolution(),
        }
    }

    /// sin/cos of the current joint angles: the cached ones when the state has not moved.
    #[inline]
    fn trig_now(&self) -> JointTrig {
        let q = self.plant.state.q;
        match self.trig.0 {
            Some(t) if t.q == q => t,
            _ => JointTrig::new(q),
        }
    }

    fn refresh_state_outputs(&mut self, singular_ctrl: bool) {
        self.refresh_state_outputs_from(singular_ctrl, None);
    }

    /// `rotated`: the sines at the current angles carried by rotation, used unless the cache
    /// is due for a fresh computation.
    fn refresh_state_outputs_from(&mut self, singular_ctrl: bool, rotated: Option<JointTrig>) {
        let s = self.plant.state;
        let age = self.trig.1 + 1;
        let trig = match rotated {
            Some(t) if age < TRIG_REFRESH && t.q == s.q => {
                self.trig = TrigCache(Some(t), age);
                t
            }
            _ => {
                let t = JointTrig::new(s.q);
                self.trig = TrigCache(Some(t), 0);
                t
            }
        };
        let ee = self.plant.kinematics_trig(&trig);
        let res = self.encoder_resolution();
        let e = &self.config.encoder;
        let o = &mut self.outputs;
        o.ee_pos = ee.x;
        o.ee_vel = ee.v;
        // theta and encoder_theta change together only here (encoder_angles relies on it)
        o.theta = s.q;
        o.omega = s.qd;
        o.encoder_count = [e.count_at(s.q[0], res), e.count_at(s.q[1], res)];
        o.encoder_theta = [
            e.angle_at(o.encoder_count[0], res),
            e.angle_at(o.encoder_count[1], res),
        ];
        let g = &self.config.robot.geometry;
        let sphi = ee.sphi.abs();
        o.singular =
            singular_ctrl || !g.within_limits(s.q) || sphi < self.config.gains.singular_sin;
    }

    /// Advances the robot by `h` (s). See the module documentation for the order.
    pub fn step(&mut self, h: f64, inp: &StepInputs) -> Result<(), String> {
        // finite and positive, in two compares (false for NaN)
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(format!("pulsr: step size {h} s: expected > 0"));
        }
        let (n, nf, hs) = self.substeps(h);
        let strap = self.config.strap;
        let hand1 = if strap.attached {
            inp.hand
        } else {
            self.hand_prev
        };
        // one copy of the sub-step loop with the ledger, one without (no test per sub-step)
        let run = if self.ledger {
            self.run_substeps::<true>(n, nf, hs, hand1, inp)
        } else {
            self.run_substeps::<false>(n, nf, hs, hand1, inp)
        };
        let impulse = run.impulse;
        self.time += h;
        self.regular_samples = run.samples == 1 && run.first_at_start;
        self.prev_h = h;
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
        self.outputs.saturated = run.saturated;
        self.outputs.over_rating = self.actuators.over_rating;
        let end_trig = run.trig.advanced(self.plant.state.q);
        self.refresh_state_outputs_from(run.singular_ctrl, Some(end_trig));
        if self.config.control == ControlMode::External {
            self.push_prev = inp.push;
            self.presample(inp.reference);
        }
        Ok(())
    }

    /// The `n` sub-steps of size `hs` (s) of a step, with the hand moving from `hand_prev`
    /// to `hand1`; `LEDGER`: the energy ledger is kept.
    #[inline(always)]
    fn run_substeps<const LEDGER: bool>(
        &mut self,
        n: usize,
        nf: f64,
        hs: f64,
        hand1: HandState,
        inp: &StepInputs,
    ) -> SubstepRun {
        let strap = self.config.strap;
        let hand0 = self.hand_prev;
        let mut impulse = [0.0; 2];
        let mut saturated = [false; 2];
        let mut singular_ctrl = false;
        let push = inp.push;
        let mut samples = 0u32;
        let mut first_at_start = false;
        let mut trig = self.trig_now();
        // the ledger and the sample clock in locals across the sub-steps (the same sums in
        // the same order; only the stores to self between them are saved)
        let mut energy = self.energy;
        let mut since_control = self.since_control;
        let sample_due = self.config.control_period * (1.0 - 1e-9);
        let bound = self.plant.model.dynamics.mass_solve_bound();
        // The kinematics and the forces at sub-step k's start state.
        let prepare = |plant: &Plant, k: usize, trig: &JointTrig| {
            // k as f64 (exact), by the one-instruction signed conversion
            let kf = k as i64 as f64;
            let hand = hand0.lerp(&hand1, kf / nf);
            let kin = plant.kinematics_trig(trig);
            let fs = if strap.attached {
                strap.force_on_robot(kin.x, kin.v, hand.pos, hand.vel)
            } else {
                [0.0; 2]
            };
            let fb = [fs[0] + push[0], fs[1] + push[1]];
            (kf, kin, fs, fb)
        };
        // Segments of sub-steps between control instants: a control instant (a call)
        // starts a segment, whose sub-steps then run with no call in between.
        let mut k = 0;
        let (mut kf, mut kin, mut fs, mut fb) = prepare(&self.plant, k, &trig);
        'segments: loop {
            if since_control >= sample_due {
                let t = self.time + kf * hs;
                let dt = if since_control.is_infinite() {
                    self.config.control_period
                } else if k == 0 && self.regular_samples {
                    self.prev_h
                } else {
                    (t - self.last_sample_time).max(1e-12)
                };
                self.control(t, dt, fb, inp, hs);
                since_control = 0.0;
                samples += 1;
                first_at_start |= k == 0;
                singular_ctrl |= self.controller.as_ref().is_some_and(|c| c.near_singular());
                saturated[0] |= self.actuators.saturated[0];
                saturated[1] |= self.actuators.saturated[1];
            }
            let tau = self.tau_applied;
            loop {
                let qd0 = self.plant.state.qd;
                let stop = self.plant.end_stop_torque();
                let (jtf, fr) = self.plant.advance_bounded(&kin, tau, fb, hs, stop, bound);
                impulse[0] += fs[0] * hs;
                impulse[1] += fs[1] * hs;
                if LEDGER {
                    // energy ledger: each generalised force times hs times the mean of the
                    // velocities before and after the sub-step, which is exactly the kinetic
                    // energy change of a symplectic Euler step at constant M
                    let qd1 = self.plant.state.qd;
                    let dq = [0.5 * hs * (qd0[0] + qd1[0]), 0.5 * hs * (qd0[1] + qd1[1])];
                    energy.motor_work += tau[0] * dq[0] + tau[1] * dq[1];
                    energy.external_work += jtf[0] * dq[0] + jtf[1] * dq[1];
                    energy.friction_loss += fr[0] * dq[0] + fr[1] * dq[1];
                    energy.end_stop_work += stop * (dq[1] - dq[0]);
                }
                since_control += hs;
                k += 1;
                if k >= n {
                    break 'segments;
                }
                trig = trig.advanced(self.plant.state.q);
                (kf, kin, fs, fb) = prepare(&self.plant, k, &trig);
                if since_control >= sample_due {
                    continue 'segments;
                }
            }
        }
        if LEDGER {
            self.energy = energy;
        }
        self.since_control = since_control;
        SubstepRun {
            impulse,
            saturated,
            singular_ctrl,
            samples,
            first_at_start,
            trig,
        }
    }

    /// The sub-steps of a step of `h` (s): their number n, n as f64 and their size h / n
    /// (s); worked out once per step size (the master's steps are all the same).
    #[inline]
    fn substeps(&mut self, h: f64) -> (usize, f64, f64) {
        let c = self.substep_cache;
        if c.h == h && c.n > 0 {
            return (c.n, c.nf, c.hs);
        }
        // The tolerance keeps a step of (n+1)h - nh, a hair above h in floating point, at
        // the same sub-step count as h itself.
        let n = ceil_f64(h / self.config.max_substep - 1e-9).max(1.0) as usize;
        let nf = n as f64;
        let hs = h / nf;
        self.substep_cache = SubstepCache { h, n, nf, hs };
        (n, nf, hs)
    }

    /// One control instant: sample the sensors, run the law, set the drive torques.
    /// `f_true` is the force on B (N) at this instant (strap plus push).
    #[cold]
    #[inline(never)]
    fn control(&mut self, t: f64, dt: f64, f_true: [f64; 2], inp: &StepInputs, hold: f64) {
        let held = self.config.control_period.max(hold);
        if self.controller.is_none() {
            // external mode: the sensors were sampled at the end of the last step
            self.command = ControllerOutput {
                tau: inp.tau_external,
                fes: inp.fes_external.clamp(0.0, 1.0),
            };
            if !self.command.fes.is_finite() {
                self.command.fes = 0.0;
            }
            self.tau_applied = self.actuators.apply(self.command.tau, held);
            return;
        }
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
        if let Some(c) = &mut self.controller {
            self.command = c.update(&input, dt);
        }
        self.command.fes = self.command.fes.clamp(0.0, 1.0);
        self.tau_applied = self.actuators.apply(self.command.tau, held);
        self.outputs.omega_est = omega;
        self.outputs.force_sensor = force;
    }
}
