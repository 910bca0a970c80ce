//! The arm FMU adapter: maps the arm.fmu variable table onto [`pulsr_arm::VirtualArm`].
//!
//! Parameters whose start is -1 take the chosen subject preset's value (the seven presets
//! differ in them); any value >= 0 overrides the preset. The muscle outputs are named after
//! the shipped model's muscles (`activation_<name>`, `force_<name>`); a replacement model file
//! must define the same muscles (in any order).

use crate::fast_io::{real_run, RealRun, RunInputs};
use fmi_export::vars::{all_finite, each_finite, lane_sum};
use fmi_export::{
    Causality, InstantiateContext, Model, ModelInfo, ModelResult, VarType, Variability, Variable,
    VariableBlock,
};
use pulsr_arm::impedance::DEFAULT_IMPEDANCE;
use pulsr_arm::model::{ModelError, DEFAULT_MODEL_JSON, RESOURCE_FILE_NAME};
use pulsr_arm::{ArmModel, Subject, Target, VirtualArm, DEFAULT_SHOULDER, SUBJECT_NAMES};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::{LazyLock, Mutex, OnceLock};

/// The start point (m, table frame) of the trajectory FMU's default path: arm.fmu's target
/// start value, so that the arm alone holds its hand still there.
static ELLIPSE_START: LazyLock<[f64; 2]> = LazyLock::new(|| {
    let spec = pulsr_trajectory::EllipseSpec::default();
    pulsr_trajectory::PathSpec::Ellipse(spec)
        .build()
        .map(|p| p.sample(0.0).pos)
        .unwrap_or(spec.centre)
});

/// "Take the preset's value."
const PRESET: f64 = -1.0;

/// The parameters of arm.fmu: the subject, the seed and the model file (value references
/// 1-3), then the Reals from 10. Those whose start is -1 take the subject preset's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "parameter", variability = "fixed")]
pub struct ArmParams {
    /// Virtual subject preset
    #[fmu(vr = 1, type_name = "Subject", items = &SUBJECT_NAMES, start = 1)]
    pub subject: i32,
    /// Seed of every random draw (same seed, same trial)
    #[fmu(start = 1)]
    pub seed: i32,
    /// Arm model JSON file (absolute, or relative to the working directory or to the FMU resources); empty = the shipped das3_planar_arm.json
    #[fmu(start = "")]
    pub model_file: String,
    /// Shoulder position x in the table frame (ellipse centre 0.40 m in front of it by default)
    #[fmu(unit = "m", start = DEFAULT_SHOULDER[0], vr = 10, min = -1.0, max = 1.0)]
    pub shoulder_x: f64,
    /// Shoulder position y in the table frame
    #[fmu(unit = "m", start = DEFAULT_SHOULDER[1], min = -1.0, max = 1.0)]
    pub shoulder_y: f64,
    /// Interval of the neural controller (IK, inverse dynamics, static optimisation)
    #[fmu(unit = "s", start = 0.005, min = 1e-4, max = 0.1)]
    pub control_interval: f64,
    /// Delay of the sensed tracking error
    #[fmu(unit = "s", start = 0.030, min = 0.0, max = 0.5)]
    pub sensory_delay: f64,
    /// Optional joint-space delayed PD feedback, natural frequency (0 = off, the default: the muscles and reflexes hold the arm); keep frequency x delay below about 0.4 rad
    #[fmu(unit = "rad/s", start = 0.0, min = 0.0, max = 200.0)]
    pub feedback_frequency: f64,
    /// Damping ratio of the delayed PD feedback
    #[fmu(start = 1.0, min = 0.0, max = 10.0)]
    pub feedback_damping: f64,
    /// Look-ahead of the feed-forward and of the activation-dynamics inversion
    #[fmu(unit = "s", start = 0.008, min = 1e-4, max = 0.1)]
    pub activation_lead: f64,
    /// Delay of the interaction-force feedback
    #[fmu(unit = "s", start = 0.030, min = 0.0, max = 0.5)]
    pub force_delay: f64,
    /// Optional gain on the delayed error of the internal load model (0..1; 0 = off, the default)
    #[fmu(start = 0.0, min = 0.0, max = 1.0)]
    pub force_feedback_gain: f64,
    /// Internal model of the load the hand moves: mass (0 = no load, the default for the arm alone; the paper's FML load is 1.5 kg)
    #[fmu(unit = "kg", start = 0.0, min = 0.0, max = 100.0)]
    pub load_mass: f64,
    /// Internal model of the load the hand moves: viscous damping (0 = none; the paper's FML load has 30 N s/m)
    #[fmu(unit = "N.s/m", start = 0.0, min = 0.0, max = 1e4)]
    pub load_damping: f64,
    /// Relative error of the internal load model
    #[fmu(start = 0.0, min = -0.99, max = 10.0)]
    pub load_model_error: f64,
    /// Relative error of the internal model of the arm's inertia
    #[fmu(start = 0.0, min = -0.99, max = 10.0)]
    pub limb_model_error: f64,
    /// Signal-dependent noise coefficient (-1: subject preset)
    #[fmu(start = PRESET, min = PRESET, max = 10.0)]
    pub noise_coefficient: f64,
    /// Correlation time of the motor noise (-1: subject preset)
    #[fmu(unit = "s", start = PRESET, min = PRESET, max = 10.0)]
    pub noise_correlation_time: f64,
    /// Baseline activation of every muscle (-1: subject preset)
    #[fmu(start = PRESET, min = PRESET, max = 1.0)]
    pub cocontraction: f64,
    /// Eq 7 contractile force scale, 1 = healthy (-1: subject preset)
    #[fmu(start = PRESET, min = PRESET, max = 1.0)]
    pub weakness_mu: f64,
    /// Eq 8 gain gamma on the elbow flexors, 0 = none (-1: subject preset)
    #[fmu(start = PRESET, min = PRESET, max = 100.0)]
    pub spasticity_gain: f64,
    /// Eq 8 slow-twitch weight wS (wF = 1 - wS)
    #[fmu(start = 0.5, min = 0.0, max = 1.0)]
    pub spasticity_w_slow: f64,
    /// Eq 8 length threshold (in optimal fibre lengths)
    #[fmu(start = 1.1, min = 1e-3, max = 10.0)]
    pub spasticity_lambda_l: f64,
    /// Eq 8 velocity threshold (fraction of Vmax = 10 L_CEopt/s)
    #[fmu(start = 0.01, min = 1e-4, max = 10.0)]
    pub spasticity_lambda_v: f64,
    /// Stretch-reflex loop delay
    #[fmu(unit = "s", start = 0.030, min = 0.0, max = 0.5)]
    pub reflex_delay: f64,
    /// Eq 9 gain of the flexion synergy, 0 = none (-1: subject preset)
    #[fmu(start = PRESET, min = PRESET, max = 100.0)]
    pub flexion_synergy_zeta: f64,
    /// Eq 9 gain of the extension synergy, 0 = none (-1: subject preset)
    #[fmu(start = PRESET, min = PRESET, max = 100.0)]
    pub extension_synergy_zeta: f64,
    /// Eq 9 lower elbow angle of the synergy window
    #[fmu(unit = "rad", start = 40.0 * std::f64::consts::PI / 180.0, min = 0.0, max = PI)]
    pub synergy_phi_min: f64,
    /// Eq 9 upper elbow angle of the synergy window
    #[fmu(unit = "rad", start = 150.0 * std::f64::consts::PI / 180.0, min = 0.0, max = PI)]
    pub synergy_phi_max: f64,
    /// Muscle stiffness per newton of muscle force (Selen et al. 2009, Table 1: 75)
    #[fmu(unit = "1/m", start = DEFAULT_IMPEDANCE.stiffness_per_force, min = 0.0, max = 300.0)]
    pub stiffness_per_force: f64,
    /// Muscle damping per unit of its stiffness (Selen et al. 2009, Table 1: 0.05)
    #[fmu(unit = "s", start = DEFAULT_IMPEDANCE.damping_per_stiffness, min = 0.0, max = 0.2)]
    pub damping_per_stiffness: f64,
    /// Short-latency stretch-reflex gain (excitation per optimal fibre length of stretch, per unit command)
    #[fmu(start = DEFAULT_IMPEDANCE.reflex_short_gain, min = 0.0, max = 40.0)]
    pub reflex_short_gain: f64,
    /// Short-latency stretch-reflex delay
    #[fmu(unit = "s", start = DEFAULT_IMPEDANCE.reflex_short_delay, min = 0.0, max = 0.3)]
    pub reflex_short_delay: f64,
    /// Long-latency stretch-reflex gain
    #[fmu(start = DEFAULT_IMPEDANCE.reflex_long_gain, min = 0.0, max = 40.0)]
    pub reflex_long_gain: f64,
    /// Long-latency stretch-reflex delay
    #[fmu(unit = "s", start = DEFAULT_IMPEDANCE.reflex_long_delay, min = 0.0, max = 0.3)]
    pub reflex_long_delay: f64,
    /// 1 = the subject relaxes after initialization (no neural command; reflexes of eq 8 and FES still act), for passive-stretch and examiner tests; 0 = the task controller runs
    #[fmu(start = 0.0, min = 0.0, max = 1.0)]
    pub relaxed: f64,
}

/// The inputs of arm.fmu (value references 100-108). In declaration order (`repr(C)`), so
/// that the master's batched set finds an input by its index (see `INPUT_RUN`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "input", variability = "continuous")]
#[repr(C)]
pub struct ArmInputs {
    /// Target position x (table frame); starts on the default ellipse's start point, where the hand is placed when nothing is connected
    #[fmu(unit = "m", start = ELLIPSE_START[0])]
    pub target_x: f64,
    /// Target position y
    #[fmu(unit = "m", start = ELLIPSE_START[1])]
    pub target_y: f64,
    /// Target velocity x
    #[fmu(unit = "m/s", start = 0.0)]
    pub target_vx: f64,
    /// Target velocity y
    #[fmu(unit = "m/s", start = 0.0)]
    pub target_vy: f64,
    /// Target acceleration x
    #[fmu(unit = "m/s2", start = 0.0)]
    pub target_ax: f64,
    /// Target acceleration y
    #[fmu(unit = "m/s2", start = 0.0)]
    pub target_ay: f64,
    /// Interaction force acting on the hand, x
    #[fmu(unit = "N", start = 0.0)]
    pub force_x: f64,
    /// Interaction force acting on the hand, y
    #[fmu(unit = "N", start = 0.0)]
    pub force_y: f64,
    /// FES level on the triceps (0..1)
    #[fmu(start = 0.0)]
    pub fes: f64,
}

/// Where the hand is placed at t0: on the target, by inverse kinematics from the shoulder
/// with the model file's segment lengths.
const PLACEMENT: &[&str] = &[
    "target_x",
    "target_y",
    "shoulder_x",
    "shoulder_y",
    "model_file",
];
/// [`PLACEMENT`] and the target's velocity, which the hand starts with.
const PLACED_MOTION: &[&str] = &[
    "target_x",
    "target_y",
    "target_vx",
    "target_vy",
    "shoulder_x",
    "shoulder_y",
    "model_file",
];

/// What the neural controller's first pass (at t0) asks of the muscles: the torque for the
/// target's motion with its internal limb and load models, led by the activation lead.
/// Delays, reflexes, impairments and the force/FES inputs act from the first step on.
const REQUESTED: &[&str] = &[
    "target_x",
    "target_y",
    "target_vx",
    "target_vy",
    "target_ax",
    "target_ay",
    "shoulder_x",
    "shoulder_y",
    "model_file",
    "activation_lead",
    "limb_model_error",
    "load_mass",
    "load_damping",
    "load_model_error",
    "force_feedback_gain",
];
/// [`REQUESTED`] shared among the muscles by static optimisation, with the subject and the
/// parameters that override its preset (strength, baseline activation, synergies, motor
/// noise and its seed) and the control interval: every muscle's activation and force, the
/// torques they make and the shortfall.
const NEURAL: &[&str] = &[
    "target_x",
    "target_y",
    "target_vx",
    "target_vy",
    "target_ax",
    "target_ay",
    "shoulder_x",
    "shoulder_y",
    "model_file",
    "activation_lead",
    "limb_model_error",
    "load_mass",
    "load_damping",
    "load_model_error",
    "force_feedback_gain",
    "subject",
    "seed",
    "control_interval",
    "cocontraction",
    "weakness_mu",
    "flexion_synergy_zeta",
    "extension_synergy_zeta",
    "synergy_phi_min",
    "synergy_phi_max",
    "noise_coefficient",
    "noise_correlation_time",
];

/// The joint-level outputs of arm.fmu (value references 200-213), with their
/// Initialization Mode dependencies (`depends`). In declaration order (`repr(C)`): the step
/// publishes them here and the master's batched read finds one by its index (see
/// `JOINT_RUN`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "output", variability = "continuous")]
#[repr(C)]
pub struct ArmOutputs {
    /// Hand position x (table frame)
    #[fmu(unit = "m", depends = PLACEMENT)]
    pub hand_x: f64,
    /// Hand position y
    #[fmu(unit = "m", depends = PLACEMENT)]
    pub hand_y: f64,
    /// Hand velocity x
    #[fmu(unit = "m/s", depends = PLACED_MOTION)]
    pub hand_vx: f64,
    /// Hand velocity y
    #[fmu(unit = "m/s", depends = PLACED_MOTION)]
    pub hand_vy: f64,
    /// Shoulder horizontal flexion angle (upper arm from +x, counter-clockwise)
    #[fmu(unit = "rad", depends = PLACEMENT)]
    pub shoulder_angle: f64,
    /// Elbow flexion angle (0 = straight)
    #[fmu(unit = "rad", depends = PLACEMENT)]
    pub elbow_angle: f64,
    /// Shoulder angular velocity
    #[fmu(unit = "rad/s", depends = PLACED_MOTION)]
    pub shoulder_velocity: f64,
    /// Elbow angular velocity
    #[fmu(unit = "rad/s", depends = PLACED_MOTION)]
    pub elbow_velocity: f64,
    /// Shoulder torque the neural controller asked of the muscles
    #[fmu(unit = "N.m", depends = REQUESTED)]
    pub torque_requested_shoulder: f64,
    /// Elbow torque the neural controller asked of the muscles
    #[fmu(unit = "N.m", depends = REQUESTED)]
    pub torque_requested_elbow: f64,
    /// Shoulder torque the muscles make
    #[fmu(unit = "N.m", depends = NEURAL)]
    pub torque_muscle_shoulder: f64,
    /// Elbow torque the muscles make
    #[fmu(unit = "N.m", depends = NEURAL)]
    pub torque_muscle_elbow: f64,
    /// Requested minus achievable shoulder muscle torque (static optimisation)
    #[fmu(unit = "N.m", depends = NEURAL)]
    pub shortfall_shoulder: f64,
    /// Requested minus achievable elbow muscle torque
    #[fmu(unit = "N.m", depends = NEURAL)]
    pub shortfall_elbow: f64,
}

/// Value references the muscle block may use (two per muscle).
const MUSCLE_SLOTS: u32 = 100;

/// The per-muscle outputs, named after the shipped model's muscles: `activation_<name>` at
/// 2k and `force_<name>` (N) at 2k + 1 from the block's base, k in the shipped order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MuscleOutputs {
    /// Activation of each muscle (0..1), shipped order.
    pub activation: Vec<f64>,
    /// Tendon force of each muscle (N), shipped order.
    pub force: Vec<f64>,
}

/// One variable of the muscle block.
enum MuscleVar {
    Activation(usize),
    Force(usize),
}

impl MuscleOutputs {
    fn locate(base: u32, vr: u32) -> Option<MuscleVar> {
        let off = vr.checked_sub(base)?;
        let k = (off / 2) as usize;
        (k < muscle_names().len()).then_some(if off % 2 == 0 {
            MuscleVar::Activation(k)
        } else {
            MuscleVar::Force(k)
        })
    }
}

impl VariableBlock for MuscleOutputs {
    const LEN: u32 = MUSCLE_SLOTS;
    fn declare(base: u32, out: &mut Vec<Variable>) {
        let output = |name: String, vr: u32, unit, description: String| Variable {
            name,
            value_reference: vr,
            causality: Causality::Output,
            variability: Variability::Continuous,
            ty: VarType::Real {
                start: None,
                unit,
                min: None,
                max: None,
            },
            description,
            initial_dependencies: Some(NEURAL),
        };
        for (k, m) in muscle_names().iter().enumerate() {
            let vr = base + 2 * k as u32;
            out.push(output(
                format!("activation_{m}"),
                vr,
                None,
                format!("Activation of {m}"),
            ));
            out.push(output(
                format!("force_{m}"),
                vr + 1,
                Some("N"),
                format!("Tendon force of {m}"),
            ));
        }
    }
    fn start_values() -> Self {
        let n = muscle_names().len();
        Self {
            activation: vec![0.0; n],
            force: vec![0.0; n],
        }
    }
    fn check_ranges(&self) -> ModelResult<()> {
        Ok(())
    }
    fn get_real(&self, base: u32, vr: u32) -> Option<f64> {
        Some(match Self::locate(base, vr)? {
            MuscleVar::Activation(k) => self.activation[k],
            MuscleVar::Force(k) => self.force[k],
        })
    }
    fn set_real(&mut self, base: u32, vr: u32, _value: f64) -> Option<ModelResult<()>> {
        let name = &muscle_names()[match Self::locate(base, vr)? {
            MuscleVar::Activation(k) | MuscleVar::Force(k) => k,
        }];
        Some(Err(format!("the outputs of muscle {name} cannot be set")))
    }
    fn get_integer(&self, _: u32, _: u32) -> Option<i32> {
        None
    }
    fn set_integer(&mut self, _: u32, _: u32, _: i32) -> Option<ModelResult<()>> {
        None
    }
    fn get_boolean(&self, _: u32, _: u32) -> Option<bool> {
        None
    }
    fn set_boolean(&mut self, _: u32, _: u32, _: bool) -> Option<ModelResult<()>> {
        None
    }
    fn get_string(&self, _: u32, _: u32) -> Option<&str> {
        None
    }
    fn set_string(&mut self, _: u32, _: u32, _: &str) -> Option<ModelResult<()>> {
        None
    }
    fn outputs_finite(&self) -> Option<bool> {
        Some(all_finite(&self.activation) && all_finite(&self.force))
    }
}

/// Every variable of arm.fmu.
#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
pub struct ArmVars {
    #[fmu(flatten)]
    pub params: ArmParams,
    #[fmu(flatten, vr = 100)]
    pub inputs: ArmInputs,
    #[fmu(flatten, vr = 200)]
    pub out: ArmOutputs,
    #[fmu(flatten, vr = 300)]
    pub muscles: MuscleOutputs,
}

fn muscle_names() -> &'static [String] {
    static NAMES: OnceLock<Vec<String>> = OnceLock::new();
    NAMES.get_or_init(|| shipped_model().names)
}

/// The arm FMU.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ArmFmu {
    vars: ArmVars,
    resources_dir: Option<PathBuf>,
    start_time: f64,
    /// The arm. In Initialization Mode: the arm as built from [`ArmFmu::template`]'s
    /// parameters at enter, not yet placed (exit places it, the placement of a read is made
    /// on a copy).
    arm: VirtualArm,
    /// Maps the FMU's muscle order (the shipped model's) onto the loaded model's.
    order: Vec<usize>,
    /// Upper-arm and forearm lengths of the loaded model (m): the reach of the hand.
    limbs: [f64; 2],
    /// In Initialization Mode: a set only marks the placement stale; a read of an output and
    /// exit place the arm for the values then set.
    in_init: bool,
    /// Initialization Mode only: the parameters `arm` was built from at enter (None: it was
    /// not, e.g. after a state restore).
    #[serde(skip)]
    template: Option<ArmParams>,
    /// Initialization Mode only: the last placement made for a read (behind a cell because a
    /// read takes `&self`).
    #[serde(skip)]
    init: RefCell<InitPlacement>,
    /// The muscle outputs were not copied from the arm since its last step: reads of one go
    /// to the arm itself (the same values [`ArmFmu::publish`] would copy), so a step does
    /// not pay for 32 outputs no host reads. The joint-level outputs are always in
    /// `vars.out` (the step publishes them: [`ArmFmu::publish_joints`]).
    #[serde(default)]
    muscles_live: bool,
}

/// First value reference of the joint-level outputs (`ArmVars::out`) and of the muscle
/// block (`ArmVars::muscles`).
const OUT_VR: u32 = ArmVars::OUT;
const MUSCLE_VR: u32 = ArmVars::MUSCLES;

/// The Real inputs (value references 100-108), which the master sets before every step.
const INPUT_RUN: RealRun<ArmVars, 9> = {
    use ArmInputs as I;
    const B: u32 = ArmVars::INPUTS;
    real_run!(ArmVars, B;
        B + I::TARGET_X => inputs.target_x;
        B + I::TARGET_Y => inputs.target_y;
        B + I::TARGET_VX => inputs.target_vx;
        B + I::TARGET_VY => inputs.target_vy;
        B + I::TARGET_AX => inputs.target_ax;
        B + I::TARGET_AY => inputs.target_ay;
        B + I::FORCE_X => inputs.force_x;
        B + I::FORCE_Y => inputs.force_y;
        B + I::FES => inputs.fes;
    )
};

/// The joint-level outputs (value references 200-213), which the step publishes and the
/// master reads after every step.
const JOINT_RUN: RealRun<ArmVars, 14> = {
    use ArmOutputs as O;
    const B: u32 = ArmVars::OUT;
    real_run!(ArmVars, B;
        B + O::HAND_X => out.hand_x;
        B + O::HAND_Y => out.hand_y;
        B + O::HAND_VX => out.hand_vx;
        B + O::HAND_VY => out.hand_vy;
        B + O::SHOULDER_ANGLE => out.shoulder_angle;
        B + O::ELBOW_ANGLE => out.elbow_angle;
        B + O::SHOULDER_VELOCITY => out.shoulder_velocity;
        B + O::ELBOW_VELOCITY => out.elbow_velocity;
        B + O::TORQUE_REQUESTED_SHOULDER => out.torque_requested_shoulder;
        B + O::TORQUE_REQUESTED_ELBOW => out.torque_requested_elbow;
        B + O::TORQUE_MUSCLE_SHOULDER => out.torque_muscle_shoulder;
        B + O::TORQUE_MUSCLE_ELBOW => out.torque_muscle_elbow;
        B + O::SHORTFALL_SHOULDER => out.shortfall_shoulder;
        B + O::SHORTFALL_ELBOW => out.shortfall_elbow;
    )
};

impl ArmOutputs {
    /// The 14 outputs in value-reference order.
    #[inline(always)]
    fn values(&self) -> [f64; 14] {
        [
            self.hand_x,
            self.hand_y,
            self.hand_vx,
            self.hand_vy,
            self.shoulder_angle,
            self.elbow_angle,
            self.shoulder_velocity,
            self.elbow_velocity,
            self.torque_requested_shoulder,
            self.torque_requested_elbow,
            self.torque_muscle_shoulder,
            self.torque_muscle_elbow,
            self.shortfall_shoulder,
            self.shortfall_elbow,
        ]
    }
}

/// An arm placed at t0 in Initialization Mode, for the outputs read there.
#[derive(Debug, Clone)]
struct Placed {
    arm: VirtualArm,
    order: Vec<usize>,
    limbs: [f64; 2],
}

/// The placement of Initialization Mode's reads.
#[derive(Debug, Clone, Default)]
struct InitPlacement {
    /// The last placement that succeeded since enter (the outputs read until another one
    /// succeeds; before any, the output variables).
    placed: Option<Placed>,
    /// Whether `placed` is the placement of the current parameters, inputs and start time
    /// (cleared by every accepted set).
    current: bool,
}

/// A parsed model file by its text, shared by the instances of the process: parsing and
/// compiling the shipped model costs more than building the rest of an arm, and every
/// instance parses the same text. Each instance gets its own copy (instances share nothing);
/// a file whose text changed is parsed again.
fn parse_model(text: &str) -> Result<ArmModel, ModelError> {
    static CACHE: Mutex<Vec<(String, ArmModel)>> = Mutex::new(Vec::new());
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, m)) = cache.iter().find(|(t, _)| t == text) {
        return Ok(m.clone());
    }
    let m = ArmModel::from_json(text)?;
    if cache.len() >= 4 {
        cache.remove(0);
    }
    cache.push((text.to_string(), m.clone()));
    Ok(m)
}

/// [`ArmModel::default_model`] through [`parse_model`].
fn shipped_model() -> ArmModel {
    // The embedded file is checked by a test; a failure here is a build defect, not input.
    parse_model(DEFAULT_MODEL_JSON).expect("embedded arm model is valid")
}

/// [`ArmModel::from_path`] through [`parse_model`] (the same errors).
fn model_from_path(path: &Path) -> Result<ArmModel, ModelError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ModelError(format!("cannot read '{}': {e}", path.display())))?;
    parse_model(&text).map_err(|e| ModelError(format!("'{}': {}", path.display(), e.0)))
}

impl ArmParams {
    /// The parameters that take the subject preset at -1 accept -1 or their range's
    /// non-negative part, nothing in between.
    fn check_presets(&self) -> ModelResult<()> {
        for (name, v) in [
            ("noise_coefficient", self.noise_coefficient),
            ("noise_correlation_time", self.noise_correlation_time),
            ("cocontraction", self.cocontraction),
            ("weakness_mu", self.weakness_mu),
            ("spasticity_gain", self.spasticity_gain),
            ("flexion_synergy_zeta", self.flexion_synergy_zeta),
            ("extension_synergy_zeta", self.extension_synergy_zeta),
        ] {
            if v != PRESET && v < 0.0 {
                return Err(format!(
                    "{name} = {}: expected -1 (the subject preset) or a value >= 0",
                    fmi_export::vars::fmt_num(v)
                ));
            }
        }
        if self.synergy_phi_min >= self.synergy_phi_max {
            return Err(format!(
                "synergy_phi_min = {} rad must be below synergy_phi_max = {} rad",
                fmi_export::vars::fmt_num(self.synergy_phi_min),
                fmi_export::vars::fmt_num(self.synergy_phi_max)
            ));
        }
        Ok(())
    }
}

impl ArmFmu {
    /// Resolve and load the model file of `p` (`res`: the resources directory).
    fn load_model(p: &ArmParams, res: Option<&Path>) -> ModelResult<ArmModel> {
        let file = &p.model_file;
        if file.is_empty() {
            return match res.map(|d| d.join(RESOURCE_FILE_NAME)) {
                Some(p) if p.is_file() => model_from_path(&p).map_err(|e| e.to_string()),
                _ => Ok(shipped_model()),
            };
        }
        let given = Path::new(file);
        let path = if given.is_file() {
            given.to_path_buf()
        } else if let Some(p) = res.map(|d| d.join(given)).filter(|p| p.is_file()) {
            p
        } else {
            return Err(format!(
                "parameter model_file: cannot find '{file}' (looked at it as given{})",
                res.map(|d| format!(" and in the resources directory {}", d.display()))
                    .unwrap_or_default()
            ));
        };
        model_from_path(&path).map_err(|e| format!("parameter model_file: {e}"))
    }

    /// Build the virtual arm from the parameters `p` (`res`: the resources directory), not
    /// placed.
    fn build(p: &ArmParams, res: Option<&Path>) -> ModelResult<Placed> {
        p.check_ranges()?;
        p.check_presets()?;
        let mut model = Self::load_model(p, res)?;
        let names = muscle_names();
        let mut order = Vec::with_capacity(names.len());
        for n in names {
            order.push(model.index_of(n).ok_or_else(|| {
                format!("parameter model_file: the model must define the muscle '{n}' (the FMU's outputs are named after the shipped model's muscles)")
            })?);
        }
        if model.len() != names.len() {
            return Err(format!("parameter model_file: the model has {} muscles; the FMU needs exactly the {} shipped ones", model.len(), names.len()));
        }
        model.skeleton.shoulder = [p.shoulder_x, p.shoulder_y];
        if !(p.shoulder_x.is_finite() && p.shoulder_y.is_finite()) {
            return Err("parameters shoulder_x/shoulder_y must be finite".into());
        }
        let subject = Subject::ALL
            .get((p.subject - 1) as usize)
            .copied()
            .ok_or_else(|| format!("parameter subject: expected 1..7, got {}", p.subject))?;
        let mut sp = subject.params();
        let c = &mut sp.controller;
        c.control_interval = p.control_interval;
        c.sensory_delay = p.sensory_delay;
        c.feedback_frequency = p.feedback_frequency;
        c.feedback_damping = p.feedback_damping;
        c.activation_lead = p.activation_lead;
        c.force_delay = p.force_delay;
        c.force_feedback_gain = p.force_feedback_gain;
        c.load_mass = p.load_mass;
        c.load_damping = p.load_damping;
        c.load_model_error = p.load_model_error;
        c.limb_model_error = p.limb_model_error;
        let over = |v: f64, preset: &mut f64| {
            if v != PRESET {
                *preset = v;
            }
        };
        over(p.noise_coefficient, &mut sp.error.noise_coefficient);
        over(
            p.noise_correlation_time,
            &mut sp.error.noise_correlation_time,
        );
        over(p.cocontraction, &mut sp.error.cocontraction);
        let im = &mut sp.impairment;
        over(p.weakness_mu, &mut im.weakness_mu);
        over(p.spasticity_gain, &mut im.spasticity.gain);
        im.spasticity.w_slow = p.spasticity_w_slow;
        im.spasticity.lambda_l = p.spasticity_lambda_l;
        im.spasticity.lambda_v = p.spasticity_lambda_v;
        im.spasticity.reflex_delay = p.reflex_delay;
        over(p.flexion_synergy_zeta, &mut im.flexion_synergy.zeta);
        over(p.extension_synergy_zeta, &mut im.extension_synergy.zeta);
        for s in [&mut im.flexion_synergy, &mut im.extension_synergy] {
            s.phi_min = p.synergy_phi_min;
            s.phi_max = p.synergy_phi_max;
        }
        let sk = &model.skeleton;
        let limbs = [sk.upper_arm.length, sk.forearm.length];
        let z = &mut sp.impedance;
        z.stiffness_per_force = p.stiffness_per_force;
        z.damping_per_stiffness = p.damping_per_stiffness;
        z.reflex_short_gain = p.reflex_short_gain;
        z.reflex_short_delay = p.reflex_short_delay;
        z.reflex_long_gain = p.reflex_long_gain;
        z.reflex_long_delay = p.reflex_long_delay;
        if !(p.relaxed == 0.0 || p.relaxed == 1.0) {
            return Err(format!(
                "parameter relaxed: expected 0 or 1, got {}",
                p.relaxed
            ));
        }
        let arm = VirtualArm::new(model, sp, p.seed as u32 as u64)
            .map_err(|e| format!("parameter {e}"))?;
        Ok(Placed { arm, order, limbs })
    }

    fn target(&self) -> Target {
        let i = &self.vars.inputs;
        Target {
            pos: [i.target_x, i.target_y],
            vel: [i.target_vx, i.target_vy],
            acc: [i.target_ax, i.target_ay],
        }
    }

    /// Refuses a start target the hand cannot reach from the shoulder (the posture would be
    /// the singular stretched arm) with upper-arm and forearm lengths `limbs` (m).
    fn check_reach(&self, limbs: [f64; 2], target: [f64; 2]) -> ModelResult<()> {
        let p = &self.vars.params;
        let d = (target[0] - p.shoulder_x).hypot(target[1] - p.shoulder_y);
        let [l1, l2] = limbs;
        let (lo, hi) = ((l1 - l2).abs() + 1e-3, l1 + l2 - 1e-3);
        if (lo..=hi).contains(&d) {
            return Ok(());
        }
        Err(format!(
            "the start target ({:.4}, {:.4}) m is {d:.4} m from the shoulder (shoulder_x, shoulder_y) = ({:.4}, {:.4}) m; the hand reaches {lo:.4} to {hi:.4} m from it",
            target[0], target[1], p.shoulder_x, p.shoulder_y
        ))
    }

    /// Whether `arm` is the unplaced arm of the current parameters (Initialization Mode).
    fn template_current(&self) -> bool {
        self.template.as_ref() == Some(&self.vars.params)
    }

    /// Places `a` (an unplaced arm of parameters `p`) at t0 = `start_time` with the hand on
    /// the target of `inputs` by IK, as exit does.
    fn place_arm(a: &mut VirtualArm, start_time: f64, p: &ArmParams, inputs: &ArmInputs) {
        let i = inputs;
        let tg = Target {
            pos: [i.target_x, i.target_y],
            vel: [i.target_vx, i.target_vy],
            acc: [i.target_ax, i.target_ay],
        };
        a.initialize(start_time, tg, [i.force_x, i.force_y], i.fes);
        if p.relaxed == 1.0 {
            a.relax();
        }
    }

    /// Initialization Mode: the arm of the current parameters placed at t0 for the current
    /// inputs, on a copy of the unplaced arm (built anew when a parameter changed since
    /// enter); `arm` stays as it is.
    fn placed_copy(&self) -> ModelResult<Placed> {
        let mut b = if self.template_current() {
            Placed {
                arm: self.arm.clone(),
                order: self.order.clone(),
                limbs: self.limbs,
            }
        } else {
            Self::build(&self.vars.params, self.resources_dir.as_deref())?
        };
        self.check_reach(b.limbs, self.target().pos)?;
        Self::place_arm(
            &mut b.arm,
            self.start_time,
            &self.vars.params,
            &self.vars.inputs,
        );
        Ok(b)
    }

    /// A read in Initialization Mode: the output `vr` of the placement for the values set
    /// now, placed first when a set made the last one stale (the values FMI requires, as if
    /// every set had placed the arm). When the values set cannot be placed (exit reports
    /// why), the last placement that succeeded since enter; None: `vr` is not an output, or
    /// no placement succeeded yet (the output variables hold the values).
    fn init_output(&self, vr: u32) -> Option<f64> {
        let is_output = vr.wrapping_sub(OUT_VR) < ArmOutputs::LEN
            || (vr.wrapping_sub(MUSCLE_VR) as usize) < 2 * muscle_names().len();
        if !is_output {
            return None;
        }
        let mut init = self.init.borrow_mut();
        if !init.current {
            if let Ok(p) = self.placed_copy() {
                init.placed = Some(p);
                init.current = true;
            }
        }
        let p = init.placed.as_ref()?;
        output_of(&p.arm, &p.order, vr)
    }

    /// After every accepted set: in Initialization Mode the placement is stale (a read or
    /// exit places the arm again).
    #[inline]
    fn after_set(&mut self) {
        if self.in_init {
            self.init.get_mut().current = false;
        }
    }

    fn force(&self) -> [f64; 2] {
        [self.vars.inputs.force_x, self.vars.inputs.force_y]
    }

    /// The wrapped virtual arm (for in-process use and tests).
    pub fn arm(&self) -> &VirtualArm {
        &self.arm
    }

    /// The muscle output with value reference `vr` as [`ArmFmu::publish`] would copy it from
    /// the arm now (None: `vr` is not a muscle output).
    #[inline]
    fn live_muscle(&self, vr: u32) -> Option<f64> {
        let m = vr.wrapping_sub(MUSCLE_VR) as usize;
        let j = *self.order.get(m / 2)?;
        let a = &self.arm;
        Some(if m.is_multiple_of(2) {
            a.activations()[j]
        } else {
            a.forces()[j]
        })
    }

    /// Whether every output is finite while the muscles are live: the published joint
    /// outputs and the arm's muscles in one pass of additions, whose sum is finite when every
    /// value is (a NaN or an infinity makes it non-finite); value by value only when it is
    /// not (it may also have overflowed).
    #[inline]
    fn live_outputs_finite(&self) -> bool {
        let joints = lane_sum(&self.vars.out.values());
        let a = &self.arm;
        let (act, force) = (a.activations(), a.forces());
        let muscles = match (<&[f64; 16]>::try_from(act), <&[f64; 16]>::try_from(force)) {
            // the shipped model's 16 muscles, all shown: a fixed-length pass over
            // activation + force, four lanes
            (Ok(act), Ok(force)) if self.order.len() == 16 => {
                let mut acc = [-0.0f64; 4];
                for (a, f) in act.chunks_exact(4).zip(force.chunks_exact(4)) {
                    for j in 0..4 {
                        acc[j] += a[j] + f[j];
                    }
                }
                (acc[0] + acc[2]) + (acc[1] + acc[3])
            }
            _ if self.order.len() == act.len() => lane_sum(act) + lane_sum(force),
            _ => self.order.iter().map(|&j| act[j] + force[j]).sum::<f64>(),
        };
        (joints + muscles).is_finite() || self.live_outputs_each_finite()
    }

    /// [`ArmFmu::live_outputs_finite`] value by value.
    #[cold]
    #[inline(never)]
    fn live_outputs_each_finite(&self) -> bool {
        let (act, force) = (self.arm.activations(), self.arm.forces());
        each_finite(&self.vars.out.values())
            && self
                .order
                .iter()
                .all(|&j| act[j].is_finite() && force[j].is_finite())
    }

    /// Copies the arm's joint-level state into the joint outputs, with `hand` the arm's
    /// hand position (m, table frame), which the caller has at hand: after every step, so
    /// that reads and the output check find them in `vars.out` (one hand velocity for both).
    #[inline]
    fn publish_joints(&mut self, hand: [f64; 2]) {
        let a = &self.arm;
        let o = &mut self.vars.out;
        [o.hand_x, o.hand_y] = hand;
        [o.hand_vx, o.hand_vy] = a.hand_velocity();
        [o.shoulder_angle, o.elbow_angle] = a.q();
        [o.shoulder_velocity, o.elbow_velocity] = a.qd();
        [o.torque_requested_shoulder, o.torque_requested_elbow] = a.requested_torque();
        [o.torque_muscle_shoulder, o.torque_muscle_elbow] = a.muscle_torque();
        [o.shortfall_shoulder, o.shortfall_elbow] = a.shortfall();
    }

    /// Copies the arm's state into every output variable (one forward-kinematics evaluation
    /// for the four hand outputs).
    fn publish(&mut self) {
        self.muscles_live = false;
        self.publish_joints(self.arm.hand());
        let a = &self.arm;
        let m = &mut self.vars.muscles;
        for (k, &j) in self.order.iter().enumerate() {
            m.activation[k] = a.activations()[j];
            m.force[k] = a.forces()[j];
        }
    }

    /// [`Model::get_reals`] from the `k`-th value on: the live muscles, anything else through
    /// the block (out of line: the joint outputs' run serves the master's reads).
    #[inline(never)]
    fn get_reals_from(&self, vrs: &[u32], out: &mut [f64], k: usize) -> ModelResult<()> {
        for (&vr, o) in vrs.iter().zip(out.iter_mut()).skip(k) {
            match self.muscles_live.then(|| self.live_muscle(vr)).flatten() {
                Some(v) => *o = v,
                None => fmi_export::vars::get_reals(
                    &self.vars,
                    std::slice::from_ref(&vr),
                    std::slice::from_mut(o),
                )?,
            }
        }
        Ok(())
    }
}

/// The output with value reference `vr` of arm `a` whose muscles map onto the FMU's by
/// `order` (None: `vr` is not an output).
#[inline]
fn output_of(a: &VirtualArm, order: &[usize], vr: u32) -> Option<f64> {
    let k = vr.wrapping_sub(OUT_VR);
    let pair = |p: [f64; 2]| p[(k & 1) as usize];
    Some(match k {
        0 | 1 => pair(a.hand()),
        2 | 3 => pair(a.hand_velocity()),
        4 | 5 => pair(a.q()),
        6 | 7 => pair(a.qd()),
        8 | 9 => pair(a.requested_torque()),
        10 | 11 => pair(a.muscle_torque()),
        12 | 13 => pair(a.shortfall()),
        _ => {
            let m = vr.wrapping_sub(MUSCLE_VR) as usize;
            let j = *order.get(m / 2)?;
            if m.is_multiple_of(2) {
                a.activations()[j]
            } else {
                a.forces()[j]
            }
        }
    })
}

impl Model for ArmFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "arm",
            model_name: "arm",
            description: "Virtual human: planar shoulder+elbow arm with 16 DAS3 muscles, the paper's neural controller and seven subjects",
            default_step: 0.001,
            default_stop: 10.0,
            direct_feedthrough: false,
        }
    }

    fn variables() -> &'static [Variable] {
        static T: OnceLock<Vec<Variable>> = OnceLock::new();
        T.get_or_init(fmi_export::vars::table::<ArmVars>)
    }

    fn instantiate(ctx: &InstantiateContext) -> ModelResult<Self> {
        let vars = ArmVars::start_values();
        let Placed { arm, order, limbs } = Self::build(&vars.params, ctx.resources_dir.as_deref())?;
        let mut f = ArmFmu {
            vars,
            resources_dir: ctx.resources_dir.clone(),
            start_time: 0.0,
            arm,
            order,
            limbs,
            in_init: false,
            template: None,
            init: RefCell::default(),
            muscles_live: false,
        };
        f.publish();
        Ok(f)
    }

    fn enter_initialization(&mut self, start_time: f64) -> ModelResult<()> {
        self.start_time = start_time;
        self.in_init = true;
        self.muscles_live = false;
        *self.init.get_mut() = InitPlacement::default();
        self.template = None;
        // the parameters set so far must build an arm (the model file is read again); the
        // start target may still come
        let b = Self::build(&self.vars.params, self.resources_dir.as_deref())?;
        (self.arm, self.order, self.limbs) = (b.arm, b.order, b.limbs);
        self.template = Some(self.vars.params.clone());
        Ok(())
    }

    fn exit_initialization(&mut self) -> ModelResult<()> {
        let init = self.init.get_mut();
        if init.current && init.placed.is_some() {
            // a read placed the arm for the values set now
            if let Some(p) = init.placed.take() {
                (self.arm, self.order, self.limbs) = (p.arm, p.order, p.limbs);
            }
        } else {
            if !self.template_current() {
                let b = Self::build(&self.vars.params, self.resources_dir.as_deref())?;
                (self.arm, self.order, self.limbs) = (b.arm, b.order, b.limbs);
                self.template = Some(self.vars.params.clone());
            }
            self.check_reach(self.limbs, self.target().pos)?;
            // the unplaced arm itself is placed (no copy: it is not needed after exit)
            Self::place_arm(
                &mut self.arm,
                self.start_time,
                &self.vars.params,
                &self.vars.inputs,
            );
        }
        *self.init.get_mut() = InitPlacement::default();
        self.publish();
        self.in_init = false;
        self.template = None;
        Ok(())
    }

    fn internal_steps(&self, h: f64) -> Option<f64> {
        Some((h / self.arm.max_step).ceil())
    }

    // inlined into the FMI entry point that calls it (one call a step)
    #[inline]
    fn do_step(&mut self, _t: f64, h: f64) -> ModelResult<()> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("do_step: communication step must be > 0, got {h}"));
        }
        let (tg, f) = (self.target(), self.force());
        self.arm.set_inputs(tg, f, self.vars.inputs.fes);
        self.arm.step(h);
        let hp = self.arm.hand();
        if !(hp[0].is_finite() && hp[1].is_finite()) {
            return Err("do_step: the arm state is no longer finite (unstable settings?)".into());
        }
        self.publish_joints(hp);
        // The muscle outputs are read from the arm until the next publish (lazy outputs).
        self.muscles_live = true;
        Ok(())
    }

    fn get_real(&self, vr: u32) -> ModelResult<f64> {
        if self.muscles_live {
            if let Some(v) = self.live_muscle(vr) {
                return Ok(v);
            }
        } else if self.in_init {
            if let Some(v) = self.init_output(vr) {
                return Ok(v);
            }
        }
        fmi_export::Access::real(&self.vars, vr)
    }
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        fmi_export::Access::put_real(&mut self.vars, vr, value)?;
        self.after_set();
        Ok(())
    }
    // inlined into the FMI entry point that calls it (one call a step)
    #[inline]
    fn get_reals(&self, vrs: &[u32], out: &mut [f64]) -> ModelResult<()> {
        if self.in_init {
            // the placement for the values set now (see `init_output`)
            for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
                *o = self.get_real(vr)?;
            }
            return Ok(());
        }
        let k = JOINT_RUN.get(&self.vars, vrs, out);
        if k == vrs.len().min(out.len()) {
            return Ok(());
        }
        self.get_reals_from(vrs, out, k)
    }
    // the run, the live muscles and the block answer only Reals
    const GET_REALS_REFUSES_NON_REALS: bool = true;
    // inlined into the FMI entry point that calls it (one call a step)
    #[inline]
    fn set_inputs(&mut self, vrs: &[u32], values: &[f64]) -> usize {
        self.run_set_inputs(vrs, values)
    }
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> ModelResult<()> {
        self.run_set_reals(vrs, values)
    }
    fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        fmi_export::Access::integer(&self.vars, vr)
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        fmi_export::Access::put_integer(&mut self.vars, vr, value)?;
        self.after_set();
        Ok(())
    }
    fn get_boolean(&self, vr: u32) -> ModelResult<bool> {
        fmi_export::Access::boolean(&self.vars, vr)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> ModelResult<()> {
        fmi_export::Access::put_boolean(&mut self.vars, vr, value)?;
        self.after_set();
        Ok(())
    }
    fn get_string(&self, vr: u32) -> ModelResult<String> {
        fmi_export::Access::string(&self.vars, vr)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> ModelResult<()> {
        fmi_export::Access::put_string(&mut self.vars, vr, value)?;
        self.after_set();
        Ok(())
    }
    // inlined into the FMI entry point that calls it (one call a step)
    #[inline]
    fn outputs_finite(&self) -> Option<bool> {
        if self.muscles_live {
            return Some(self.live_outputs_finite());
        }
        fmi_export::VariableBlock::outputs_finite(&self.vars)
    }
}

impl RunInputs for ArmFmu {
    type Vars = ArmVars;
    #[inline(always)]
    fn store_run(&mut self, vrs: &[u32], values: &[f64]) -> usize {
        INPUT_RUN.set(&mut self.vars, vrs, values)
    }
    #[inline(always)]
    fn vars_mut(&mut self) -> &mut ArmVars {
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

    /// The one-pass check of the live outputs agrees with reading every output, for a NaN
    /// or an infinity in each joint angle, joint velocity and muscle activation (which reach
    /// the hand outputs and the muscle forces too), and every value read is a value the
    /// check saw.
    #[test]
    fn live_output_check_finds_every_poisoned_value() {
        let mut f = ArmFmu::instantiate(&InstantiateContext {
            instance_name: "arm".into(),
            resources_dir: None,
        })
        .unwrap();
        f.enter_initialization(0.0).unwrap();
        f.exit_initialization().unwrap();
        f.do_step(0.0, 1e-3).unwrap();
        assert!(f.muscles_live);
        let outputs: Vec<u32> = ArmFmu::variables()
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.value_reference)
            .collect();
        let every_read_finite =
            |f: &ArmFmu| outputs.iter().all(|&v| f.get_real(v).unwrap().is_finite());
        assert!(f.live_outputs_finite() && every_read_finite(&f));
        let (q, qd, act) = (f.arm.q(), f.arm.qd(), f.arm.activations().to_vec());
        let mut poisoned = 0;
        for slot in 0..4 + act.len() {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut g = f.clone();
                let (mut q, mut qd, mut act) = (q, qd, act.clone());
                match slot {
                    0 | 1 => q[slot] = bad,
                    2 | 3 => qd[slot - 2] = bad,
                    k => act[k - 4] = bad,
                }
                g.arm.set_posture(q, qd, &act);
                // as the step publishes them
                let hand = g.arm.hand();
                g.publish_joints(hand);
                assert_eq!(
                    g.live_outputs_finite(),
                    every_read_finite(&g),
                    "{bad} in slot {slot}"
                );
                poisoned += usize::from(!every_read_finite(&g));
            }
        }
        // every value in a joint slot, and a NaN activation (an infinite one is clamped)
        assert!(
            poisoned >= 3 * 4 + act.len(),
            "{poisoned} poisoned states found"
        );
        // A NaN or an infinity at each position of the published joint outputs, with the
        // muscles live and with every output published (then also at each muscle position),
        // is seen by the check and by the read of that output, and no other read changes.
        let mut published = f.clone();
        published.publish();
        for base in [&f, &published] {
            assert_eq!(base.outputs_finite(), Some(true));
            let slots = if base.muscles_live {
                14
            } else {
                14 + 2 * act.len()
            };
            for k in 0..slots {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut g = base.clone();
                    let vr = if k < 14 {
                        let mut v = g.vars.out.values();
                        v[k] = bad;
                        set_joint_outputs(&mut g.vars.out, v);
                        ArmVars::OUT + k as u32
                    } else {
                        let m = k - 14;
                        let mu = &mut g.vars.muscles;
                        *if m % 2 == 0 {
                            &mut mu.activation[m / 2]
                        } else {
                            &mut mu.force[m / 2]
                        } = bad;
                        MUSCLE_VR + m as u32
                    };
                    assert_eq!(g.outputs_finite(), Some(false), "{bad} at vr {vr}");
                    assert!(!every_read_finite(&g));
                    for &v in &outputs {
                        let (x, y) = (g.get_real(v).unwrap(), base.get_real(v).unwrap());
                        if v == vr {
                            assert_eq!(x.to_bits(), bad.to_bits());
                        } else {
                            assert_eq!(x.to_bits(), y.to_bits(), "vr {v} with {bad} at {vr}");
                        }
                    }
                }
            }
        }
    }

    /// Writes the 14 joint outputs in value-reference order (the inverse of
    /// [`ArmOutputs::values`]).
    fn set_joint_outputs(o: &mut ArmOutputs, v: [f64; 14]) {
        [o.hand_x, o.hand_y, o.hand_vx, o.hand_vy] = [v[0], v[1], v[2], v[3]];
        [o.shoulder_angle, o.elbow_angle] = [v[4], v[5]];
        [o.shoulder_velocity, o.elbow_velocity] = [v[6], v[7]];
        [o.torque_requested_shoulder, o.torque_requested_elbow] = [v[8], v[9]];
        [o.torque_muscle_shoulder, o.torque_muscle_elbow] = [v[10], v[11]];
        [o.shortfall_shoulder, o.shortfall_elbow] = [v[12], v[13]];
        assert_eq!(o.values().map(f64::to_bits), v.map(f64::to_bits));
    }

    /// The inputs' run stores what `set_real` one at a time stores, in any order, and stops
    /// at a NaN or an infinity at any position (that one and the rest unset) or at a
    /// reference outside the run; in Initialization Mode every value goes through the hook
    /// (the arm is placed on the new target each time).
    #[test]
    fn the_input_run_sets_what_the_plain_path_sets() {
        let mut m = ArmFmu::instantiate(&InstantiateContext {
            instance_name: "arm".into(),
            resources_dir: None,
        })
        .unwrap();
        let reals = |c: Causality| -> Vec<u32> {
            ArmFmu::variables()
                .iter()
                .filter(|v| matches!(v.ty, VarType::Real { .. }) && v.causality == c)
                .map(|v| v.value_reference)
                .collect()
        };
        // every Real, through the plain path, as bits
        let snapshot = |m: &ArmFmu| -> Vec<(u32, u64)> {
            ArmFmu::variables()
                .iter()
                .filter(|v| matches!(v.ty, VarType::Real { .. }))
                .map(|v| {
                    (
                        v.value_reference,
                        m.get_real(v.value_reference).unwrap().to_bits(),
                    )
                })
                .collect()
        };
        m.enter_initialization(0.0).unwrap();
        m.exit_initialization().unwrap();
        m.do_step(0.0, 1e-3).unwrap();
        let mut inputs = reals(Causality::Input);
        assert_eq!(inputs.len(), 9);
        inputs.reverse();
        inputs.swap(1, 6);
        let values: Vec<f64> = (0..9).map(|k| 0.013 * k as f64 - 0.041).collect();
        let mut plain = m.clone();
        for (&vr, &v) in inputs.iter().zip(&values) {
            plain.set_real(vr, v).unwrap();
        }
        let mut fast = m.clone();
        assert_eq!(fast.set_inputs(&inputs, &values), 9);
        assert_eq!(snapshot(&fast), snapshot(&plain));
        let mut batch = m.clone();
        batch.set_reals(&inputs, &values).unwrap();
        assert_eq!(snapshot(&batch), snapshot(&plain));
        // stepping from there gives the same outputs
        plain.do_step(1e-3, 1e-3).unwrap();
        fast.do_step(1e-3, 1e-3).unwrap();
        assert_eq!(snapshot(&fast), snapshot(&plain));
        for bad_at in 0..9 {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut vals = values.clone();
                vals[bad_at] = bad;
                let mut plain = m.clone();
                for (&vr, &v) in inputs.iter().zip(&vals).take(bad_at) {
                    plain.set_real(vr, v).unwrap();
                }
                let mut fast = m.clone();
                assert_eq!(fast.set_inputs(&inputs, &vals), bad_at);
                assert_eq!(snapshot(&fast), snapshot(&plain), "{bad} at {bad_at}");
            }
        }
        // a parameter in the batch: the run stops there, the parameter is not an input
        let param = reals(Causality::Parameter)[0];
        let mut vrs = inputs.clone();
        vrs.insert(4, param);
        let mut fast = m.clone();
        assert_eq!(fast.set_inputs(&vrs, &[0.01; 10]), 4);
        // in Initialization Mode: the hook places the arm on the new target each time
        let mut init = ArmFmu::instantiate(&InstantiateContext {
            instance_name: "arm".into(),
            resources_dir: None,
        })
        .unwrap();
        init.enter_initialization(0.0).unwrap();
        let mut plain = init.clone();
        let target = [
            ArmFmu::value_reference("target_x").unwrap(),
            ArmFmu::value_reference("target_y").unwrap(),
        ];
        let pos = [ELLIPSE_START[0] + 0.03, ELLIPSE_START[1] - 0.02];
        for (&vr, &v) in target.iter().zip(&pos) {
            plain.set_real(vr, v).unwrap();
        }
        assert_eq!(init.set_inputs(&target, &pos), 2);
        assert_eq!(snapshot(&init), snapshot(&plain));
        init.exit_initialization().unwrap();
        let hand_x = ArmFmu::value_reference("hand_x").unwrap();
        let hand_y = ArmFmu::value_reference("hand_y").unwrap();
        assert!((init.get_real(hand_x).unwrap() - pos[0]).abs() < 1e-9);
        assert!((init.get_real(hand_y).unwrap() - pos[1]).abs() < 1e-9);
    }

    #[test]
    fn lazy_outputs_read_what_publish_copies() {
        // After steps the outputs are read from the arm; copying them into the variables (as
        // the FMU did after every step) must give the same bits for every output variable.
        let mut f = ArmFmu::instantiate(&InstantiateContext {
            instance_name: "arm".into(),
            resources_dir: None,
        })
        .unwrap();
        let vr = |n: &str| ArmFmu::value_reference(n).unwrap();
        f.set_integer(vr("subject"), 3).unwrap();
        f.enter_initialization(0.0).unwrap();
        f.exit_initialization().unwrap();
        let outputs: Vec<u32> = ArmFmu::variables()
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.value_reference)
            .collect();
        assert_eq!(outputs.len(), 14 + 2 * muscle_names().len());
        for k in 0..40 {
            f.set_real(vr("force_x"), 2.0 * (k as f64 * 0.1).sin())
                .unwrap();
            f.set_real(vr("fes"), if k > 20 { 0.3 } else { 0.0 })
                .unwrap();
            f.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            assert!(f.muscles_live);
            let mut copied = f.clone();
            copied.publish();
            assert!(!copied.muscles_live);
            assert_eq!(f.outputs_finite(), copied.outputs_finite());
            assert_eq!(f.outputs_finite(), Some(true));
            for &v in &outputs {
                let (lazy, stored) = (f.get_real(v).unwrap(), copied.get_real(v).unwrap());
                assert_eq!(lazy.to_bits(), stored.to_bits(), "vr {v} at step {k}");
            }
            // The batched read (outputs mixed with an input) gives the same values.
            let mut batch: Vec<u32> = outputs.iter().copied().step_by(3).collect();
            batch.insert(2, vr("force_x"));
            let (mut lazy, mut stored) = (vec![0.0; batch.len()], vec![0.0; batch.len()]);
            f.get_reals(&batch, &mut lazy).unwrap();
            copied.get_reals(&batch, &mut stored).unwrap();
            for ((v, a), b) in batch.iter().zip(&lazy).zip(&stored) {
                assert_eq!(a.to_bits(), b.to_bits(), "batched vr {v} at step {k}");
                assert_eq!(a.to_bits(), f.get_real(*v).unwrap().to_bits());
            }
        }
        // Non-outputs and unknown references read as before.
        assert_eq!(
            f.get_real(vr("force_x")).unwrap(),
            2.0 * (39.0f64 * 0.1).sin()
        );
        assert!(f.get_real(399).is_err() && f.get_real(250).is_err());
    }
}
