//! The pulsr FMU adapter: the PULSR robot plus its built-in controller
//! ([`pulsr_robot::PulsrSystem`]) behind the FMI variable table.
//!
//! Parameters (all fixed: set before initialisation ends) configure the geometry, masses,
//! friction, strap, drives, sensors and the controller; `controller_mode` selects the
//! built-in impedance law in mode fml, tc or at (1-3), `external` (4), in which the
//! `tau1_cmd`, `tau2_cmd` and `fes_cmd` inputs drive the motors and the FES output (that is
//! how a controller FMU is swapped in; see docs/controller-interface.md), or one of the
//! other built-in laws admittance (5), aan (assist-as-needed, 6), path (7) and pd (8), each
//! with its `admittance_*`, `aan_*`, `path_*`/`tunnel_*`, `pd_*` gains. In external mode
//! the sensor outputs (`encoder_theta*`, `omega*_est`, `force_sensor_*`) after a step are
//! the sample at its end, which the controller FMU turns into the next step's command.
//! Exit of initialisation places B on the hand (`hand_*` inputs; with `strap_attached` =
//! false, on the target) with the strap at rest. Each `fmi2DoStep` is one
//! [`PulsrSystem::step`]: the hand inputs are the hand at the end of the step (the arm stepped
//! first) and `force_hand_*` afterwards is the mean strap force on the hand over the step.

use crate::fast_io::{real_run, RealRun, RunInputs};
use crate::params::{
    AanParams, AdmittanceParams, EstimatorParams, FesParams, ImpedanceLoadParams, ModelScaleParams,
    PathEllipseParams, PdParams, ReferenceInputs, RobotModelParams, TunnelParams,
};
use fmi_export::{
    Access, InstantiateContext, Model, ModelInfo, ModelResult, Variable, VariableBlock,
};
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    ActuatorParams, ControlMode, EncoderParams, ForceOutput, ForceSensorParams, HandState,
    ImpedanceMode, LawGains, PulsrConfig, PulsrSystem, StepInputs, StrapParams,
};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Items of the `ControllerMode` enumeration (FMI value = index + 1): the impedance law's
/// modes fml, tc, at (1-3), external torque inputs (4), then the other built-in laws.
pub const CONTROLLER_MODES: &[&str] = &[
    "fml",
    "tc",
    "at",
    "external",
    "admittance",
    "aan",
    "path",
    "pd",
];

/// pulsr.fmu's own parameters: the strap, the drives, the sensors and the timing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "parameter", variability = "fixed")]
pub struct DriveParams {
    /// Stiffness of the strap between B and the hand
    #[fmu(unit = "N/m", start = 3000.0, min = 0.0, max = 1e5)]
    pub strap_stiffness: f64,
    /// Damping of the strap between B and the hand
    #[fmu(unit = "N.s/m", start = 40.0, min = 0.0, max = 1000.0)]
    pub strap_damping: f64,
    /// Peak motor torque at the joint; commands beyond are clipped
    #[fmu(unit = "N.m", start = 35.0, min = 0.01, max = 1000.0)]
    pub torque_peak: f64,
    /// Continuous torque rating (RMS) at the joint
    #[fmu(unit = "N.m", start = 12.5, min = 0.01, max = 1000.0)]
    pub torque_continuous: f64,
    /// Time constant of the weighted RMS checked against the rating
    #[fmu(unit = "s", start = 5.0, min = 0.001, max = 3600.0)]
    pub rating_window: f64,
    /// Encoder pulses per revolution per channel
    #[fmu(start = 600.0, min = 1.0, max = 1e6)]
    pub encoder_ppr: f64,
    /// Counts per pulse of the quadrature decoder (1, 2 or 4)
    #[fmu(start = 4.0, min = 1.0, max = 4.0)]
    pub encoder_decoding: f64,
    /// Encoder revolutions per joint revolution (1: on the joint)
    #[fmu(start = 1.0, min = 0.01, max = 100.0)]
    pub encoder_mount_ratio: f64,
    /// Low-pass time constant of the finite-difference velocity estimate
    #[fmu(unit = "s", start = 0.005, min = 0.0, max = 1.0)]
    pub velocity_filter_tau: f64,
    /// Standard deviation of the force sensor noise per axis
    #[fmu(unit = "N", start = 0.0, min = 0.0, max = 100.0)]
    pub force_noise_sd: f64,
    /// Force sensor bias, x
    #[fmu(unit = "N", start = 0.0, min = -100.0, max = 100.0)]
    pub force_bias_x: f64,
    /// Force sensor bias, y
    #[fmu(unit = "N", start = 0.0, min = -100.0, max = 100.0)]
    pub force_bias_y: f64,
    /// Force sensor bias, z
    #[fmu(unit = "N", start = 0.0, min = -100.0, max = 100.0)]
    pub force_bias_z: f64,
    /// Largest internal integration sub-step of the robot
    #[fmu(unit = "s", start = 2.5e-4, min = 1e-6, max = 0.01)]
    pub max_substep: f64,
    /// Sample period of the built-in controller
    #[fmu(unit = "s", start = 1e-3, min = 1e-5, max = 0.1)]
    pub control_period: f64,
}

/// The mechanical end stops of the parallelogram (pulsr_robot::EndStops): a damped bumper on
/// theta2 - theta1 beyond phi_min and phi_max. The plant's alone: no controller models them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "parameter", variability = "fixed")]
pub struct EndStopParams {
    /// Stiffness of the mechanical end stops on theta2 - theta1 beyond phi_min and phi_max (0: no stops)
    #[fmu(unit = "N.m/rad", start = 1e4, min = 0.0, max = 1e7)]
    pub end_stop_stiffness: f64,
    /// Damping of the end stops while in contact
    #[fmu(unit = "N.m.s/rad", start = 50.0, min = 0.0, max = 1e5)]
    pub end_stop_damping: f64,
}

/// Every parameter of pulsr.fmu: the Reals at value references 0-76 (the shared blocks in
/// the order robot, drive, impedance load, estimator, FES, model scale, admittance, aan,
/// path ellipse, tunnel, pd, then the end stops), then the Integers and the Boolean.
#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "parameter", variability = "fixed")]
pub struct PulsrParams {
    #[fmu(flatten)]
    pub robot: RobotModelParams,
    #[fmu(flatten)]
    pub drive: DriveParams,
    #[fmu(flatten)]
    pub load: ImpedanceLoadParams,
    #[fmu(flatten)]
    pub estimator: EstimatorParams,
    #[fmu(flatten)]
    pub fes: FesParams,
    #[fmu(flatten)]
    pub scale: ModelScaleParams,
    #[fmu(flatten)]
    pub admittance: AdmittanceParams,
    #[fmu(flatten)]
    pub aan: AanParams,
    #[fmu(flatten)]
    pub path: PathEllipseParams,
    #[fmu(flatten)]
    pub tunnel: TunnelParams,
    #[fmu(flatten)]
    pub pd: PdParams,
    #[fmu(flatten)]
    pub end_stops: EndStopParams,
    /// Seed of the force sensor noise
    #[fmu(vr = 100, start = 1)]
    pub force_noise_seed: i32,
    /// Controller: impedance law in mode fml, tc or at; external (tau1_cmd, tau2_cmd, fes_cmd inputs from a controller FMU); or the built-in admittance, aan (assist-as-needed), path (tunnel) or pd law
    #[fmu(type_name = "ControllerMode", items = CONTROLLER_MODES, start = 1)]
    pub controller_mode: i32,
    /// Assist-as-needed: number of phase bins of the path
    #[fmu(start = 100, min = 1, max = 100_000)]
    pub aan_bins: i32,
    /// A hand is strapped to B (false: the robot runs free and starts on the target)
    #[fmu(vr = 150, start = true)]
    pub strap_attached: bool,
}

/// The inputs of pulsr.fmu (value references 200-212). In declaration order (`repr(C)`), so
/// that the batched set places a value by its index alone (`INPUT_RUN`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "input", variability = "continuous")]
#[repr(C)]
pub struct PulsrInputs {
    /// Hand position x (end of the step), table frame
    #[fmu(unit = "m", start = ELLIPSE_CENTRE[0])]
    pub hand_x: f64,
    /// Hand position y
    #[fmu(unit = "m", start = ELLIPSE_CENTRE[1])]
    pub hand_y: f64,
    /// Hand velocity x
    #[fmu(unit = "m/s", start = 0.0)]
    pub hand_vx: f64,
    /// Hand velocity y
    #[fmu(unit = "m/s", start = 0.0)]
    pub hand_vy: f64,
    #[fmu(flatten)]
    pub reference: ReferenceInputs,
    /// Motor 1 torque command at the joint (external mode)
    #[fmu(unit = "N.m", start = 0.0)]
    pub tau1_cmd: f64,
    /// Motor 2 torque command at the joint (external mode)
    #[fmu(unit = "N.m", start = 0.0)]
    pub tau2_cmd: f64,
    /// FES level command on the triceps, 0..1 (external mode; passed to the fes output)
    #[fmu(start = 0.0)]
    pub fes_cmd: f64,
}

/// What places B at t0 (on the hand, or on the target with the strap detached): the
/// inverse kinematics of links 1 and 4 (link 3 must equal link 1).
const POSE: &[&str] = &[
    "hand_x",
    "hand_y",
    "target_x",
    "target_y",
    "strap_attached",
    "link1_length",
    "link4_length",
];
/// [`POSE`] and the velocity B starts with (the hand's, or the target's).
const MOTION: &[&str] = &[
    "hand_x",
    "hand_y",
    "target_x",
    "target_y",
    "strap_attached",
    "link1_length",
    "link4_length",
    "hand_vx",
    "hand_vy",
    "target_vx",
    "target_vy",
];
/// [`POSE`] read by the encoders.
const ENCODER: &[&str] = &[
    "hand_x",
    "hand_y",
    "target_x",
    "target_y",
    "strap_attached",
    "link1_length",
    "link4_length",
    "encoder_ppr",
    "encoder_decoding",
    "encoder_mount_ratio",
];

/// The force sensor's x reading at t0: in external mode the strap force (B placed on the
/// hand: only rounding leaves a stretch), bias and a noise draw; otherwise its bias.
const SENSOR_X: &[&str] = &[
    "hand_x",
    "hand_y",
    "hand_vx",
    "hand_vy",
    "strap_attached",
    "link1_length",
    "link4_length",
    "strap_stiffness",
    "strap_damping",
    "controller_mode",
    "force_noise_sd",
    "force_noise_seed",
    "force_bias_x",
];
/// [`SENSOR_X`] for y.
const SENSOR_Y: &[&str] = &[
    "hand_x",
    "hand_y",
    "hand_vx",
    "hand_vy",
    "strap_attached",
    "link1_length",
    "link4_length",
    "strap_stiffness",
    "strap_damping",
    "controller_mode",
    "force_noise_sd",
    "force_noise_seed",
    "force_bias_y",
];
/// [`MOTION`] as the velocity estimate starts (in external mode, from the counts sampled at
/// t0, filtered over the control period).
const ESTIMATE: &[&str] = &[
    "hand_x",
    "hand_y",
    "target_x",
    "target_y",
    "strap_attached",
    "link1_length",
    "link4_length",
    "hand_vx",
    "hand_vy",
    "target_vx",
    "target_vy",
    "controller_mode",
    "control_period",
    "velocity_filter_tau",
];

/// The outputs of pulsr.fmu: Reals at 300-323, encoder counts at 400-401, flags at 500-504.
/// Initialization Mode dependencies (`depends`): B placed at rest relative to the hand (or
/// target), the sensors read there; forces, torques, FES and the motor flags are 0 until
/// the first step. In declaration order (`repr(C)`), so that the batched read finds a Real by its index
/// alone (`OUTPUT_RUN`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "output", variability = "continuous", depends = &[])]
#[repr(C)]
pub struct PulsrFmuOutputs {
    /// Strap force ON the hand, x: minus the mean force the robot felt over the last step
    #[fmu(unit = "N")]
    pub force_hand_x: f64,
    /// Strap force ON the hand, y
    #[fmu(unit = "N")]
    pub force_hand_y: f64,
    /// End effector B position x
    #[fmu(unit = "m", depends = POSE)]
    pub ee_x: f64,
    /// End effector B position y
    #[fmu(unit = "m", depends = POSE)]
    pub ee_y: f64,
    /// End effector B velocity x
    #[fmu(unit = "m/s", depends = MOTION)]
    pub ee_vx: f64,
    /// End effector B velocity y
    #[fmu(unit = "m/s", depends = MOTION)]
    pub ee_vy: f64,
    /// Joint angle of link 1 from the table x axis
    #[fmu(unit = "rad", depends = POSE)]
    pub theta1: f64,
    /// Joint angle of link 2 from the table x axis
    #[fmu(unit = "rad", depends = POSE)]
    pub theta2: f64,
    /// Joint velocity 1
    #[fmu(unit = "rad/s", depends = MOTION)]
    pub omega1: f64,
    /// Joint velocity 2
    #[fmu(unit = "rad/s", depends = MOTION)]
    pub omega2: f64,
    /// Encoder 1 reading as an angle (count x resolution)
    #[fmu(unit = "rad", depends = ENCODER)]
    pub encoder_theta1: f64,
    /// Encoder 2 reading as an angle
    #[fmu(unit = "rad", depends = ENCODER)]
    pub encoder_theta2: f64,
    /// Joint velocity 1 estimated from the counts (last control sample)
    #[fmu(unit = "rad/s", depends = ESTIMATE)]
    pub omega1_est: f64,
    /// Joint velocity 2 estimated from the counts
    #[fmu(unit = "rad/s", depends = ESTIMATE)]
    pub omega2_est: f64,
    /// Force sensor reading x (force of the user on the robot, with bias and noise)
    #[fmu(unit = "N", depends = SENSOR_X)]
    pub force_sensor_x: f64,
    /// Force sensor reading y
    #[fmu(unit = "N", depends = SENSOR_Y)]
    pub force_sensor_y: f64,
    /// Force sensor reading z
    #[fmu(unit = "N", depends = &["force_bias_z", "controller_mode", "force_noise_sd", "force_noise_seed"])]
    pub force_sensor_z: f64,
    /// Motor 1 torque command (controller or input)
    #[fmu(unit = "N.m")]
    pub tau1_command: f64,
    /// Motor 2 torque command
    #[fmu(unit = "N.m")]
    pub tau2_command: f64,
    /// Motor 1 torque applied after saturation
    #[fmu(unit = "N.m")]
    pub tau1_applied: f64,
    /// Motor 2 torque applied after saturation
    #[fmu(unit = "N.m")]
    pub tau2_applied: f64,
    /// Weighted RMS of motor 1 torque
    #[fmu(unit = "N.m")]
    pub tau1_rms: f64,
    /// Weighted RMS of motor 2 torque
    #[fmu(unit = "N.m")]
    pub tau2_rms: f64,
    /// FES level on the triceps (0..1; AT mode)
    pub fes: f64,
    /// Encoder count (x4 quadrature: 2400 per joint revolution by default)
    #[fmu(vr = 100, variability = "discrete", depends = ENCODER)]
    pub encoder1_count: i32,
    /// Encoder count (x4 quadrature: 2400 per joint revolution by default)
    #[fmu(variability = "discrete", depends = ENCODER)]
    pub encoder2_count: i32,
    /// Motor 1 command clipped at the peak torque during the last step
    #[fmu(vr = 200, variability = "discrete")]
    pub saturated1: bool,
    /// Motor 2 command clipped at the peak torque during the last step
    #[fmu(variability = "discrete")]
    pub saturated2: bool,
    /// Motor 1 weighted RMS torque above the continuous rating
    #[fmu(variability = "discrete")]
    pub over_rating1: bool,
    /// Motor 2 weighted RMS torque above the continuous rating
    #[fmu(variability = "discrete")]
    pub over_rating2: bool,
    /// Configuration outside the parallelogram's angle limits or near its singularity
    #[fmu(variability = "discrete", depends = &["hand_x", "hand_y", "target_x", "target_y", "strap_attached", "link1_length", "link4_length", "phi_min", "phi_max", "singular_sin"])]
    pub singular: bool,
}

/// Every variable of pulsr.fmu.
#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
pub struct PulsrVars {
    #[fmu(flatten)]
    pub params: PulsrParams,
    #[fmu(flatten, vr = 200)]
    pub inputs: PulsrInputs,
    #[fmu(flatten, vr = 300)]
    pub out: PulsrFmuOutputs,
}

/// The Real inputs (value references 200-212), which the master sets before every step.
const INPUT_RUN: RealRun<PulsrVars, 13> = {
    use crate::params::ReferenceInputs as R;
    use PulsrInputs as I;
    const B: u32 = PulsrVars::INPUTS;
    real_run!(PulsrVars, B;
        B + I::HAND_X => inputs.hand_x;
        B + I::HAND_Y => inputs.hand_y;
        B + I::HAND_VX => inputs.hand_vx;
        B + I::HAND_VY => inputs.hand_vy;
        B + I::REFERENCE + R::TARGET_X => inputs.reference.target_x;
        B + I::REFERENCE + R::TARGET_Y => inputs.reference.target_y;
        B + I::REFERENCE + R::TARGET_VX => inputs.reference.target_vx;
        B + I::REFERENCE + R::TARGET_VY => inputs.reference.target_vy;
        B + I::REFERENCE + R::TARGET_AX => inputs.reference.target_ax;
        B + I::REFERENCE + R::TARGET_AY => inputs.reference.target_ay;
        B + I::TAU1_CMD => inputs.tau1_cmd;
        B + I::TAU2_CMD => inputs.tau2_cmd;
        B + I::FES_CMD => inputs.fes_cmd;
    )
};

/// The Real outputs (value references 300-323), which the master reads after every step.
const OUTPUT_RUN: RealRun<PulsrVars, 24> = {
    use PulsrFmuOutputs as O;
    const B: u32 = PulsrVars::OUT;
    real_run!(PulsrVars, B;
        B + O::FORCE_HAND_X => out.force_hand_x;
        B + O::FORCE_HAND_Y => out.force_hand_y;
        B + O::EE_X => out.ee_x;
        B + O::EE_Y => out.ee_y;
        B + O::EE_VX => out.ee_vx;
        B + O::EE_VY => out.ee_vy;
        B + O::THETA1 => out.theta1;
        B + O::THETA2 => out.theta2;
        B + O::OMEGA1 => out.omega1;
        B + O::OMEGA2 => out.omega2;
        B + O::ENCODER_THETA1 => out.encoder_theta1;
        B + O::ENCODER_THETA2 => out.encoder_theta2;
        B + O::OMEGA1_EST => out.omega1_est;
        B + O::OMEGA2_EST => out.omega2_est;
        B + O::FORCE_SENSOR_X => out.force_sensor_x;
        B + O::FORCE_SENSOR_Y => out.force_sensor_y;
        B + O::FORCE_SENSOR_Z => out.force_sensor_z;
        B + O::TAU1_COMMAND => out.tau1_command;
        B + O::TAU2_COMMAND => out.tau2_command;
        B + O::TAU1_APPLIED => out.tau1_applied;
        B + O::TAU2_APPLIED => out.tau2_applied;
        B + O::TAU1_RMS => out.tau1_rms;
        B + O::TAU2_RMS => out.tau2_rms;
        B + O::FES => out.fes;
    )
};

/// The pulsr FMU model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PulsrFmu {
    vars: PulsrVars,
    system: Option<PulsrSystem>,
    /// In Initialization Mode: every accepted set recomputes the t0 outputs.
    in_init: bool,
}

impl PulsrFmu {
    /// The parameters (for in-process use and tests).
    pub fn params(&self) -> &PulsrParams {
        &self.vars.params
    }

    /// The robot configuration the parameters describe.
    pub fn config(&self) -> Result<PulsrConfig, String> {
        let p = &self.vars.params;
        p.check_ranges()?;
        let d = &p.drive;
        let mut robot = p.robot.robot()?;
        robot.end_stops = pulsr_robot::EndStops {
            stiffness: p.end_stops.end_stop_stiffness,
            damping: p.end_stops.end_stop_damping,
        };
        robot.validate()?;
        let model = p.scale.model(&robot)?;
        let control = match p.controller_mode {
            1 => ControlMode::Impedance(ImpedanceMode::Fml),
            2 => ControlMode::Impedance(ImpedanceMode::Tc),
            3 => ControlMode::Impedance(ImpedanceMode::At),
            4 => ControlMode::External,
            5 => ControlMode::Admittance,
            6 => ControlMode::AssistAsNeeded,
            7 => ControlMode::Path,
            8 => ControlMode::Pd,
            m => return Err(mode_error(m)),
        };
        let laws = LawGains {
            admittance: p.admittance.gains(),
            aan: p.aan.gains(p.aan_bins, &p.path)?,
            path: p.tunnel.gains(&p.path),
            pd: p.pd.gains(),
        };
        let cfg = PulsrConfig {
            robot,
            controller_model: Some(model),
            control,
            gains: crate::params::impedance_gains(&p.load, &p.estimator, &p.fes, 0.0),
            laws,
            compensate_velocity_lag: true,
            strap: StrapParams {
                stiffness: d.strap_stiffness,
                damping: d.strap_damping,
                attached: p.strap_attached,
            },
            actuators: ActuatorParams {
                peak: d.torque_peak,
                continuous: d.torque_continuous,
                rating_window: d.rating_window,
            },
            encoder: EncoderParams {
                pulses_per_rev: d.encoder_ppr,
                decoding: d.encoder_decoding,
                mount_ratio: d.encoder_mount_ratio,
            },
            velocity_filter_tau: d.velocity_filter_tau,
            force_sensor: ForceSensorParams {
                noise_sd: d.force_noise_sd,
                bias: [d.force_bias_x, d.force_bias_y, d.force_bias_z],
                seed: p.force_noise_seed as u32 as u64,
            },
            max_substep: d.max_substep,
            control_period: d.control_period,
            force_output: ForceOutput::MeanImpulse,
        };
        cfg.validate()?;
        Ok(cfg)
    }

    fn step_inputs(&self) -> StepInputs {
        let i = &self.vars.inputs;
        StepInputs {
            hand: HandState {
                pos: [i.hand_x, i.hand_y],
                vel: [i.hand_vx, i.hand_vy],
            },
            reference: i.reference.reference(),
            tau_external: [i.tau1_cmd, i.tau2_cmd],
            fes_external: i.fes_cmd,
            push: [0.0; 2],
        }
    }

    /// Initialization Mode: the system built from the current parameters and placed at t0
    /// with B on the hand (or on the target, strap detached) at rest; the outputs then hold
    /// their t0 values.
    fn place(&mut self) -> ModelResult<()> {
        self.system = None;
        let cfg = self.config()?;
        let mut sys = PulsrSystem::new(cfg)?;
        // no output reads the energy ledger
        sys.set_energy_ledger(false);
        let inp = self.step_inputs();
        sys.initialize(0.0, inp.hand, inp.reference).map_err(|e| {
            let g = &self.vars.params.robot;
            format!(
                "{e} (link2_length = {} m, link4_length = {} m; the hand_* inputs)",
                fmi_export::vars::fmt_num(g.link2_length),
                fmi_export::vars::fmt_num(g.link4_length)
            )
        })?;
        self.system = Some(sys);
        self.publish()
    }

    /// After every accepted set: in Initialization Mode the outputs follow at once (a set
    /// that leaves the parameters inconsistent keeps no system; exit reports it).
    fn after_set(&mut self) {
        if self.in_init {
            let _ = self.place();
        }
    }

    /// Copies the system's outputs into the output variables.
    fn publish(&mut self) -> ModelResult<()> {
        let Some(s) = &self.system else {
            return Ok(());
        };
        let o = s.outputs();
        let v = &mut self.vars.out;
        [v.force_hand_x, v.force_hand_y] = o.force_hand;
        [v.ee_x, v.ee_y] = o.ee_pos;
        [v.ee_vx, v.ee_vy] = o.ee_vel;
        [v.theta1, v.theta2] = o.theta;
        [v.omega1, v.omega2] = o.omega;
        [v.encoder_theta1, v.encoder_theta2] = o.encoder_theta;
        [v.omega1_est, v.omega2_est] = o.omega_est;
        [v.force_sensor_x, v.force_sensor_y, v.force_sensor_z] = o.force_sensor;
        [v.tau1_command, v.tau2_command] = o.tau_cmd;
        [v.tau1_applied, v.tau2_applied] = o.tau_applied;
        [v.tau1_rms, v.tau2_rms] = o.tau_rms;
        v.fes = o.fes;
        let count = |c: i64| {
            i32::try_from(c).map_err(|_| format!("encoder count {c} does not fit an FMI Integer"))
        };
        v.encoder1_count = count(o.encoder_count[0])?;
        v.encoder2_count = count(o.encoder_count[1])?;
        [v.saturated1, v.saturated2] = o.saturated;
        [v.over_rating1, v.over_rating2] = o.over_rating;
        v.singular = o.singular;
        Ok(())
    }

    /// The system after initialisation (for in-process use and tests).
    pub fn system(&self) -> Option<&PulsrSystem> {
        self.system.as_ref()
    }
}

/// [`Model::get_reals`] from the `k`-th reference on, through the block's table and
/// methods (out of line: the run serves the master's reads).
#[inline(never)]
fn get_reals_from(vars: &PulsrVars, vrs: &[u32], out: &mut [f64], k: usize) -> ModelResult<()> {
    fmi_export::vars::get_reals(vars, &vrs[k..], &mut out[k..])
}

impl PulsrFmu {}

fn mode_error(m: i32) -> String {
    fmi_export::vars::check_choice("controller_mode", m, CONTROLLER_MODES)
        .err()
        .unwrap_or_default()
}

impl Model for PulsrFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "pulsr",
            model_name: "pulsr",
            description: "PULSR parallelogram rehabilitation robot with its built-in controller (impedance FML/TC/AT, admittance, assist-as-needed, path, PD) or external torque inputs, drives, encoders, force sensor and the strap to the hand",
            default_step: 0.001,
            default_stop: 10.0,
            direct_feedthrough: false,
        }
    }

    fn variables() -> &'static [Variable] {
        static V: OnceLock<Vec<Variable>> = OnceLock::new();
        V.get_or_init(fmi_export::vars::table::<PulsrVars>)
    }

    fn instantiate(_ctx: &InstantiateContext) -> ModelResult<Self> {
        Ok(PulsrFmu {
            vars: PulsrVars::start_values(),
            system: None,
            in_init: false,
        })
    }

    fn enter_initialization(&mut self, _start_time: f64) -> ModelResult<()> {
        self.in_init = true;
        // the parameters set so far must make a robot; the hand inputs may still come
        self.config()?;
        let _ = self.place();
        Ok(())
    }

    fn exit_initialization(&mut self) -> ModelResult<()> {
        self.place()?;
        self.in_init = false;
        Ok(())
    }

    fn internal_steps(&self, h: f64) -> Option<f64> {
        self.system.as_ref().map(|s| s.internal_step_bound(h))
    }

    fn do_step(&mut self, _t: f64, h: f64) -> ModelResult<()> {
        let inp = self.step_inputs();
        match &mut self.system {
            Some(s) => s.step(h, &inp)?,
            None => return Err("pulsr: do_step before exit_initialization".into()),
        }
        self.publish()
    }

    // The get/set methods of `fmi_export::delegate_variables!(vars, after_set)`, with the
    // batched read and the batched input set going through the runs above first.
    fn get_real(&self, vr: u32) -> ModelResult<f64> {
        self.vars.real(vr)
    }
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.vars.put_real(vr, value)?;
        self.after_set();
        Ok(())
    }
    fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        self.vars.integer(vr)
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.vars.put_integer(vr, value)?;
        self.after_set();
        Ok(())
    }
    fn get_boolean(&self, vr: u32) -> ModelResult<bool> {
        self.vars.boolean(vr)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> ModelResult<()> {
        self.vars.put_boolean(vr, value)?;
        self.after_set();
        Ok(())
    }
    fn get_string(&self, vr: u32) -> ModelResult<String> {
        self.vars.string(vr)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> ModelResult<()> {
        self.vars.put_string(vr, value)?;
        self.after_set();
        Ok(())
    }
    fn outputs_finite(&self) -> Option<bool> {
        VariableBlock::outputs_finite(&self.vars)
    }
    // the run and the block's table answer only Reals
    const GET_REALS_REFUSES_NON_REALS: bool = true;
    fn get_reals(&self, vrs: &[u32], out: &mut [f64]) -> ModelResult<()> {
        let k = OUTPUT_RUN.get(&self.vars, vrs, out);
        if k == vrs.len().min(out.len()) {
            return Ok(());
        }
        get_reals_from(&self.vars, vrs, out, k)
    }
    #[inline]
    fn set_inputs(&mut self, vrs: &[u32], values: &[f64]) -> usize {
        self.run_set_inputs(vrs, values)
    }
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> ModelResult<()> {
        self.run_set_reals(vrs, values)
    }
}

impl RunInputs for PulsrFmu {
    type Vars = PulsrVars;
    #[inline(always)]
    fn store_run(&mut self, vrs: &[u32], values: &[f64]) -> usize {
        INPUT_RUN.set(&mut self.vars, vrs, values)
    }
    #[inline(always)]
    fn vars_mut(&mut self) -> &mut PulsrVars {
        &mut self.vars
    }
    #[inline(always)]
    fn in_init(&self) -> bool {
        self.in_init
    }
    #[inline(always)]
    fn input_set_hook(&mut self) {
        self.after_set();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulsr_robot::{ImpedanceGains, RobotParams};

    fn by_name(name: &str) -> u32 {
        PulsrFmu::value_reference(name).unwrap_or_else(|| panic!("no variable {name}"))
    }

    fn instance() -> PulsrFmu {
        PulsrFmu::instantiate(&InstantiateContext {
            instance_name: "p".into(),
            resources_dir: None,
        })
        .unwrap()
    }

    #[test]
    fn model_description_matches_the_checked_in_file() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../modelDescription/pulsr.xml");
        fmi_export::xml::check_model_description::<PulsrFmu>(&path);
    }

    #[test]
    fn default_parameters_give_the_paper_robot() {
        let m = instance();
        let cfg = m.config().unwrap();
        assert_eq!(cfg.robot.lumped(), RobotParams::paper().lumped());
        assert_eq!(cfg.control, ControlMode::Impedance(ImpedanceMode::Fml));
        assert_eq!(cfg.gains, ImpedanceGains::paper());
        assert_eq!(cfg.laws, LawGains::default());
        // the path parameters default to the trajectory FMU's ellipse
        let t = pulsr_trajectory::EllipseSpec::default();
        assert_eq!(cfg.laws.path.path.centre, t.centre);
        assert_eq!(cfg.laws.path.path.semi_major, t.semi_major);
        assert_eq!(cfg.laws.path.path.eccentricity, t.eccentricity);
        assert_eq!(cfg.laws.path.path.orientation, t.orientation);
        assert_eq!(by_name("fes"), 323);
        assert_eq!(by_name("singular"), 504);
    }

    #[test]
    fn exit_initialization_places_b_on_the_hand_at_rest() {
        let mut m = instance();
        m.set_real(by_name("hand_x"), -0.30).unwrap();
        m.set_real(by_name("hand_y"), 0.50).unwrap();
        m.set_real(by_name("hand_vx"), 0.05).unwrap();
        m.enter_initialization(0.0).unwrap();
        m.exit_initialization().unwrap();
        assert!((m.get_real(by_name("ee_x")).unwrap() + 0.30).abs() < 1e-12);
        assert!((m.get_real(by_name("ee_y")).unwrap() - 0.50).abs() < 1e-12);
        assert!((m.get_real(by_name("ee_vx")).unwrap() - 0.05).abs() < 1e-12);
        assert_eq!(m.get_real(by_name("force_hand_x")).unwrap(), 0.0);
        // unreachable hand: a clear error, not a NaN
        let mut m = instance();
        m.set_real(by_name("hand_y"), 2.0).unwrap();
        let e = m.exit_initialization().unwrap_err();
        assert!(e.contains("hand") && e.contains("out of reach"), "{e}");
    }

    #[test]
    fn external_mode_drives_the_motors_and_flags_saturation() {
        let mut m = instance();
        m.set_integer(by_name("controller_mode"), 4).unwrap();
        m.set_boolean(by_name("strap_attached"), false).unwrap();
        m.exit_initialization().unwrap();
        m.set_real(by_name("tau1_cmd"), 50.0).unwrap();
        m.set_real(by_name("tau2_cmd"), -3.0).unwrap();
        m.do_step(0.0, 1e-3).unwrap();
        assert_eq!(m.get_real(by_name("tau1_applied")).unwrap(), 35.0);
        assert_eq!(m.get_real(by_name("tau2_applied")).unwrap(), -3.0);
        assert!(m.get_boolean(by_name("saturated1")).unwrap());
        assert!(!m.get_boolean(by_name("saturated2")).unwrap());
        assert!(m.get_real(by_name("omega1")).unwrap() > 0.0);
        assert!(m
            .set_integer(by_name("controller_mode"), 9)
            .unwrap_err()
            .contains("controller_mode = 9: expected one of 1 (fml)"));
    }

    #[test]
    fn tc_tracks_a_moving_target_through_the_fmu_interface() {
        let mut m = instance();
        m.set_integer(by_name("controller_mode"), 2).unwrap();
        m.set_boolean(by_name("strap_attached"), false).unwrap();
        // with the load fed forward along the reference, TC alone tracks the ellipse
        // (the default kappa = 0 leaves the lag B_d v / K_K for a subject to close)
        m.set_real(by_name("tc_feedforward"), 1.0).unwrap();
        let c = ELLIPSE_CENTRE;
        let w = std::f64::consts::TAU / 5.0;
        let (a, b) = (0.0375, 0.11);
        let target = |t: f64| {
            let (s, co) = (w * t).sin_cos();
            [
                c[0] + a * co,
                c[1] + b * s,
                -a * w * s,
                b * w * co,
                -a * w * w * co,
                -b * w * w * s,
            ]
        };
        let names = [
            "target_x",
            "target_y",
            "target_vx",
            "target_vy",
            "target_ax",
            "target_ay",
        ];
        let set = |m: &mut PulsrFmu, t: f64| {
            for (n, v) in names.iter().zip(target(t)) {
                m.set_real(by_name(n), v).unwrap();
            }
        };
        set(&mut m, 0.0);
        m.exit_initialization().unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            set(&mut m, t);
            m.do_step(t, 1e-3).unwrap();
            let tg = target(t + 1e-3);
            let e = (m.get_real(by_name("ee_x")).unwrap() - tg[0])
                .hypot(m.get_real(by_name("ee_y")).unwrap() - tg[1]);
            worst = worst.max(e);
        }
        assert!(worst < 2e-3, "worst tracking error {worst}");
        // a cloned state (fmi2GetFMUstate) continues bit for bit like the original
        let mut copy = m.clone();
        for k in 0..100 {
            let t = 5.0 + k as f64 * 1e-3;
            set(&mut m, t);
            set(&mut copy, t);
            m.do_step(t, 1e-3).unwrap();
            copy.do_step(t, 1e-3).unwrap();
        }
        assert_eq!(
            m.system().unwrap().outputs(),
            copy.system().unwrap().outputs()
        );
    }
}
