//! The standalone controller FMUs: one control law of `pulsr-controllers` behind the
//! documented controller interface (docs/controller-interface.md), to run with pulsr.fmu in
//! external mode.
//!
//! Every controller FMU has the same inputs and outputs:
//! - inputs `encoder_theta1/2` (rad), `omega1_est/omega2_est` (rad/s), `force_sensor_x/y/z`
//!   (N, the force the user exerts ON the robot at B, table frame), `target_x/y` (m),
//!   `target_vx/vy` (m/s), `target_ax/ay` (m/s2): the names of the pulsr and trajectory
//!   outputs they connect to; the sample time is the communication point of `fmi2DoStep`;
//! - outputs `tau1_cmd`, `tau2_cmd` (N m at the joints, positive counter-clockwise seen from
//!   above, i.e. increasing theta1/theta2) and `fes` (0..1), to pulsr's `tau1_cmd`,
//!   `tau2_cmd` and `fes_cmd` inputs; Boolean `near_singular`.
//!
//! Parameters: the robot model the law assumes (the same names, meanings and defaults as
//! pulsr's: link lengths, bar, masses, rotor inertia, gear ratio, friction,
//! `controller_inertia_scale`), the estimator (`observer_bandwidth`, `velocity_lag`,
//! `friction_compensation`, `singular_sin`) and the law's gains (named as in pulsr). The law
//! is built through [`pulsr_robot::BuiltinController::from_config`] from the pulsr parameter
//! set these give, so a controller FMU runs exactly the law pulsr.fmu runs built in.
//!
//! Timing: each `fmi2DoStep(t, h)` samples the inputs as they are at t, updates the law with
//! dt = the previous step's size (the interval since the last sample; h at the first step)
//! and holds the command as the output. In the
//! master's Gauss-Seidel order trajectory, (arm,) controller, pulsr, the robot applies over
//! [t, t + h] the command computed from its own sensor sample at t, exactly as its built-in
//! law would.

use fmi_export::{
    Causality, InstantiateContext, Model, ModelInfo, ModelResult, VarType, Variability, Variable,
};
use pulsr_controllers::{Controller, ControllerInput, ControllerOutput, Reference};
use pulsr_robot::BuiltinController;
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;
use std::sync::OnceLock;

use crate::pulsr::{PulsrFmu, REAL_PARAMS};

/// Robot-model and estimator parameters every controller FMU has (pulsr's names).
const COMMON_PARAMS: &[&str] = &[
    "link1_length",
    "link2_length",
    "link3_length",
    "link4_length",
    "phi_min",
    "phi_max",
    "bar_width",
    "bar_thickness",
    "bar_density",
    "link1_mass",
    "link2_mass",
    "link3_mass",
    "link4_mass",
    "mount_mass",
    "joint_mass",
    "rotor_inertia",
    "gear_ratio",
    "viscous1",
    "viscous2",
    "coulomb1",
    "coulomb2",
    "coulomb_width",
    "controller_inertia_scale",
    "observer_bandwidth",
    "friction_compensation",
    "singular_sin",
];

/// Value references.
pub mod vr {
    /// Real parameters: 0.. in the order of the FMU's parameter list.
    pub const IMPEDANCE_MODE: u32 = 100;
    pub const AAN_BINS: u32 = 101;
    /// Real inputs, in [`super::INPUTS`] order.
    pub const INPUT0: u32 = 200;
    pub const TAU1_CMD: u32 = 300;
    pub const TAU2_CMD: u32 = 301;
    pub const FES: u32 = 302;
    pub const NEAR_SINGULAR: u32 = 500;
}

/// The interface inputs: (name, unit, description).
pub const INPUTS: &[(&str, Option<&str>, &str)] = &[
    (
        "encoder_theta1",
        Some("rad"),
        "Encoder 1 angle (quantised theta1, from table +x, counter-clockwise)",
    ),
    (
        "encoder_theta2",
        Some("rad"),
        "Encoder 2 angle (quantised theta2)",
    ),
    (
        "omega1_est",
        Some("rad/s"),
        "Joint 1 velocity estimated from the encoder counts",
    ),
    (
        "omega2_est",
        Some("rad/s"),
        "Joint 2 velocity estimated from the encoder counts",
    ),
    (
        "force_sensor_x",
        Some("N"),
        "Force sensor at B, x: the force the user exerts ON the robot, table frame",
    ),
    (
        "force_sensor_y",
        Some("N"),
        "Force sensor at B, y (table frame, away from the subject)",
    ),
    (
        "force_sensor_z",
        Some("N"),
        "Force sensor at B, z (vertical; unused by the planar laws)",
    ),
    ("target_x", Some("m"), "Reference position x, table frame"),
    ("target_y", Some("m"), "Reference position y, table frame"),
    ("target_vx", Some("m/s"), "Reference velocity x"),
    ("target_vy", Some("m/s"), "Reference velocity y"),
    ("target_ax", Some("m/s2"), "Reference acceleration x"),
    ("target_ay", Some("m/s2"), "Reference acceleration y"),
];

/// Items of the impedance FMU's `impedance_mode` enumeration.
pub const IMPEDANCE_MODES: &[&str] = &["fml", "tc", "at"];

/// One law's facts for its FMU.
pub trait LawSpec: Clone + Send + 'static {
    /// Short name: the FMU is `controller-NAME.fmu`.
    const NAME: &'static str;
    /// `controller_NAME` (a C identifier: the .so name and the modelIdentifier).
    const MODEL_IDENTIFIER: &'static str;
    /// `controller-NAME`: the FMU file stem and the modelName.
    const MODEL_NAME: &'static str;
    const DESCRIPTION: &'static str;
    /// pulsr's `controller_mode` value of the law (impedance: from `impedance_mode`).
    const PULSR_MODE: i32;
    /// The law's gain parameters (pulsr's names).
    const GAINS: &'static [&'static str];
    /// The variable table (a static per law).
    fn table() -> &'static [Variable];
}

macro_rules! law_spec {
    ($ty:ident, $alias:ident, $name:literal, $id:literal, $mode:expr, $desc:literal, [$($g:literal),* $(,)?]) => {
        #[doc = concat!("The `", $name, "` law's FMU spec.")]
        #[derive(Debug, Clone, Copy)]
        pub struct $ty;
        impl LawSpec for $ty {
            const NAME: &'static str = $name;
            const MODEL_IDENTIFIER: &'static str = $id;
            const MODEL_NAME: &'static str = concat!("controller-", $name);
            const DESCRIPTION: &'static str = $desc;
            const PULSR_MODE: i32 = $mode;
            const GAINS: &'static [&'static str] = &[$($g),*];
            fn table() -> &'static [Variable] {
                static V: OnceLock<Vec<Variable>> = OnceLock::new();
                V.get_or_init(table::<$ty>)
            }
        }
        #[doc = concat!("controller-", $name, ".fmu.")]
        pub type $alias = ControllerFmu<$ty>;
    };
}

law_spec!(Impedance, ImpedanceControllerFmu, "impedance", "controller_impedance", 1,
    "The paper's impedance controller (eq. 14) in mode FML, TC or AT, behind the PULSR controller interface",
    ["impedance_mass", "impedance_damping", "tc_stiffness", "tc_ref_damping", "tc_feedforward",
     "fes_gain", "fes_deadband", "fes_max", "shoulder_x", "shoulder_y"]);
law_spec!(Admittance, AdmittanceControllerFmu, "admittance", "controller_admittance", 5,
    "Admittance control: the measured force drives a virtual mass-damper that an inner position loop tracks",
    ["admittance_mass", "admittance_damping", "admittance_kp", "admittance_kd", "admittance_force_ff"]);
law_spec!(AssistAsNeeded, AanControllerFmu, "aan", "controller_aan", 6,
    "Error-based assist-as-needed control with a forgetting factor (Emken et al. 2007), learned per phase bin of the path",
    ["aan_mass", "aan_damping", "aan_forgetting", "aan_learning_rate", "aan_max_stiffness",
     "aan_initial_stiffness", "path_centre_x", "path_centre_y", "path_semi_major",
     "path_eccentricity", "path_orientation"]);
law_spec!(Path, PathControllerFmu, "path", "controller_path", 7,
    "Path (tunnel) control (Duschau-Wicke et al. 2010): no force inside a channel around the path, walls outside, timing free",
    ["path_centre_x", "path_centre_y", "path_semi_major", "path_eccentricity", "path_orientation",
     "tunnel_half_width", "tunnel_stiffness", "tunnel_damping", "path_mass", "path_damping"]);
law_spec!(
    Pd,
    PdControllerFmu,
    "pd",
    "controller_pd",
    8,
    "PD position control (passive guidance) onto the reference with model feed-forward",
    ["pd_stiffness", "pd_damping", "pd_feedforward"]
);

/// Every controller FMU: (name, modelIdentifier).
pub const CONTROLLER_FMUS: &[(&str, &str)] = &[
    (Impedance::NAME, Impedance::MODEL_IDENTIFIER),
    (Admittance::NAME, Admittance::MODEL_IDENTIFIER),
    (AssistAsNeeded::NAME, AssistAsNeeded::MODEL_IDENTIFIER),
    (Path::NAME, Path::MODEL_IDENTIFIER),
    (Pd::NAME, Pd::MODEL_IDENTIFIER),
];

/// Default velocity lag: what pulsr compensates with its default 1 ms control period and
/// 5 ms velocity filter (`control_period / 2 + velocity_filter_tau`).
fn default_velocity_lag() -> f64 {
    0.5 * 1e-3 + 0.005
}

/// Input start values: the robot at rest with B on pulsr's default hand position (the
/// default ellipse centre, (-0.35, 0.45) m) and the reference there, so that an unconnected
/// controller FMU starts in a regular pose, not at the folded singularity of angles 0.
fn input_starts() -> [f64; 13] {
    let c = pulsr_robot::workspace::ELLIPSE_CENTRE;
    let q = pulsr_robot::Geometry::paper()
        .inverse(c)
        .unwrap_or([0.0, 1.9]);
    [
        q[0], q[1], 0.0, 0.0, 0.0, 0.0, 0.0, c[0], c[1], 0.0, 0.0, 0.0, 0.0,
    ]
}

/// Names of the Real parameters of law `S`, in value-reference order.
fn param_names<S: LawSpec>() -> impl Iterator<Item = &'static str> {
    COMMON_PARAMS
        .iter()
        .copied()
        .chain(std::iter::once("velocity_lag"))
        .chain(S::GAINS.iter().copied())
}

fn pulsr_param(
    name: &str,
) -> Option<&'static (&'static str, Option<&'static str>, f64, &'static str)> {
    REAL_PARAMS.iter().find(|p| p.0 == name)
}

fn table<S: LawSpec>() -> Vec<Variable> {
    let mut v = Vec::new();
    for (i, name) in param_names::<S>().enumerate() {
        let (unit, start, desc) = match pulsr_param(name) {
            Some(p) => (p.1, p.2, p.3.to_string()),
            None => (
                Some("s"),
                default_velocity_lag(),
                "Known delay of omega*_est, compensated when observer_bandwidth = 0".to_string(),
            ),
        };
        v.push(Variable {
            name: name.to_string(),
            value_reference: i as u32,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            ty: VarType::Real {
                start: Some(start),
                unit,
            },
            description: desc,
        });
    }
    if S::NAME == Impedance::NAME {
        v.push(Variable {
            name: "impedance_mode".into(),
            value_reference: vr::IMPEDANCE_MODE,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            ty: VarType::Enumeration {
                type_name: "ImpedanceMode",
                items: IMPEDANCE_MODES,
                start: Some(1),
            },
            description: "fml (free-moving load), tc (tracking control) or at (assistive FES)"
                .into(),
        });
    }
    if S::NAME == AssistAsNeeded::NAME {
        v.push(Variable {
            name: "aan_bins".into(),
            value_reference: vr::AAN_BINS,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            ty: VarType::Integer { start: Some(100) },
            description: "Number of phase bins of the path".into(),
        });
    }
    let starts = input_starts();
    for (i, (name, unit, desc)) in INPUTS.iter().enumerate() {
        v.push(Variable {
            name: name.to_string(),
            value_reference: vr::INPUT0 + i as u32,
            causality: Causality::Input,
            variability: Variability::Continuous,
            ty: VarType::Real {
                start: Some(starts[i]),
                unit: *unit,
            },
            description: desc.to_string(),
        });
    }
    for (vref, name, unit, desc) in [
        (
            vr::TAU1_CMD,
            "tau1_cmd",
            Some("N.m"),
            "Motor 1 torque command at the joint (+ increases theta1)",
        ),
        (
            vr::TAU2_CMD,
            "tau2_cmd",
            Some("N.m"),
            "Motor 2 torque command at the joint (+ increases theta2)",
        ),
        (
            vr::FES,
            "fes",
            None,
            "FES level on the triceps, 0..1 (to pulsr's fes_cmd)",
        ),
    ] {
        v.push(Variable {
            name: name.into(),
            value_reference: vref,
            causality: Causality::Output,
            variability: Variability::Discrete,
            ty: VarType::Real { start: None, unit },
            description: desc.into(),
        });
    }
    v.push(Variable {
        name: "near_singular".into(),
        value_reference: vr::NEAR_SINGULAR,
        causality: Causality::Output,
        variability: Variability::Discrete,
        ty: VarType::Boolean { start: None },
        description: "The last command used the damped inverse near the parallelogram singularity"
            .into(),
    });
    v
}

/// A standalone controller FMU running law `S`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct ControllerFmu<S: LawSpec> {
    params: Vec<f64>,
    impedance_mode: i32,
    aan_bins: i32,
    inputs: [f64; 13],
    law: Option<BuiltinController>,
    out: ControllerOutput,
    singular: bool,
    /// Size of the last communication step (s): the interval since the last sample.
    h_prev: Option<f64>,
    #[serde(skip)]
    _law: PhantomData<S>,
}

impl<S: LawSpec> ControllerFmu<S> {
    fn param(&self, name: &str) -> f64 {
        param_names::<S>()
            .position(|n| n == name)
            .and_then(|k| self.params.get(k).copied())
            .unwrap_or(f64::NAN)
    }

    /// Builds the law exactly as pulsr.fmu would with the same parameter values.
    pub fn build_law(&self) -> Result<BuiltinController, String> {
        let mut p = PulsrFmu::instantiate(&InstantiateContext {
            instance_name: "controller".into(),
            resources_dir: None,
        })?;
        for (name, v) in param_names::<S>().zip(&self.params) {
            if name != "velocity_lag" {
                p.set_param(name, *v)?;
            }
        }
        let mode = if S::NAME == Impedance::NAME {
            self.impedance_mode
        } else {
            S::PULSR_MODE
        };
        p.set_mode(mode, self.aan_bins);
        let mut cfg = p.config()?;
        cfg.compensate_velocity_lag = false;
        cfg.gains.velocity_lag = self.param("velocity_lag");
        BuiltinController::from_config(&cfg)?
            .ok_or_else(|| format!("{}: no built-in law for this mode", S::MODEL_IDENTIFIER))
    }

    fn input(&self, t: f64) -> ControllerInput {
        let i = &self.inputs;
        ControllerInput {
            time: t,
            theta: [i[0], i[1]],
            omega: [i[2], i[3]],
            force: [i[4], i[5], i[6]],
            reference: Reference {
                pos: [i[7], i[8]],
                vel: [i[9], i[10]],
                acc: [i[11], i[12]],
            },
        }
    }

    /// The law after initialisation (in-process use and tests).
    pub fn law(&self) -> Option<&BuiltinController> {
        self.law.as_ref()
    }

    /// The last command.
    pub fn output(&self) -> ControllerOutput {
        self.out
    }
}

impl<S: LawSpec> Model for ControllerFmu<S> {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: S::MODEL_IDENTIFIER,
            model_name: S::MODEL_NAME,
            description: S::DESCRIPTION,
            default_step: 0.001,
            default_stop: 10.0,
        }
    }

    fn variables() -> &'static [Variable] {
        S::table()
    }

    fn instantiate(_ctx: &InstantiateContext) -> ModelResult<Self> {
        let params = param_names::<S>()
            .map(|n| pulsr_param(n).map_or(default_velocity_lag(), |p| p.2))
            .collect();
        Ok(Self {
            params,
            impedance_mode: 1,
            aan_bins: 100,
            inputs: input_starts(),
            law: None,
            out: ControllerOutput::default(),
            singular: false,
            h_prev: None,
            _law: PhantomData,
        })
    }

    fn enter_initialization(&mut self, _start_time: f64) -> ModelResult<()> {
        self.law = None;
        Ok(())
    }

    fn exit_initialization(&mut self) -> ModelResult<()> {
        let mut law = self.build_law()?;
        law.reset(&self.input(0.0));
        self.law = Some(law);
        self.out = ControllerOutput::default();
        self.singular = false;
        self.h_prev = None;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> ModelResult<()> {
        // the interval since the last sample is the last step's size (h at the first)
        let dt = self.h_prev.unwrap_or(h);
        let inp = self.input(t);
        let Some(law) = &mut self.law else {
            return Err(format!(
                "{}: do_step before exit_initialization",
                S::MODEL_IDENTIFIER
            ));
        };
        let mut out = law.update(&inp, dt);
        if !(out.tau[0].is_finite() && out.tau[1].is_finite()) {
            return Err(format!(
                "{}: non-finite torque command at t = {t} s (inputs {:?})",
                S::MODEL_IDENTIFIER,
                self.inputs
            ));
        }
        out.fes = if out.fes.is_finite() {
            out.fes.clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.out = out;
        self.singular = law.near_singular();
        self.h_prev = Some(h);
        Ok(())
    }

    fn get_real(&self, vref: u32) -> ModelResult<f64> {
        let k = vref as usize;
        if k < self.params.len() {
            return Ok(self.params[k]);
        }
        if (vr::INPUT0..vr::INPUT0 + INPUTS.len() as u32).contains(&vref) {
            return Ok(self.inputs[(vref - vr::INPUT0) as usize]);
        }
        match vref {
            vr::TAU1_CMD => Ok(self.out.tau[0]),
            vr::TAU2_CMD => Ok(self.out.tau[1]),
            vr::FES => Ok(self.out.fes),
            _ => Err(format!("no Real variable with value reference {vref}")),
        }
    }

    fn set_real(&mut self, vref: u32, value: f64) -> ModelResult<()> {
        let k = vref as usize;
        if k < self.params.len() {
            self.params[k] = value;
            return Ok(());
        }
        if (vr::INPUT0..vr::INPUT0 + INPUTS.len() as u32).contains(&vref) {
            self.inputs[(vref - vr::INPUT0) as usize] = value;
            return Ok(());
        }
        Err(format!(
            "no settable Real variable with value reference {vref}"
        ))
    }

    fn get_integer(&self, vref: u32) -> ModelResult<i32> {
        match vref {
            vr::IMPEDANCE_MODE if S::NAME == Impedance::NAME => Ok(self.impedance_mode),
            vr::AAN_BINS if S::NAME == AssistAsNeeded::NAME => Ok(self.aan_bins),
            _ => Err(format!("no Integer variable with value reference {vref}")),
        }
    }

    fn set_integer(&mut self, vref: u32, value: i32) -> ModelResult<()> {
        match vref {
            vr::IMPEDANCE_MODE if S::NAME == Impedance::NAME => {
                if !(1..=3).contains(&value) {
                    return Err(format!(
                        "impedance_mode = {value}: expected 1 (fml), 2 (tc) or 3 (at)"
                    ));
                }
                self.impedance_mode = value;
                Ok(())
            }
            vr::AAN_BINS if S::NAME == AssistAsNeeded::NAME => {
                if !(1..=100_000).contains(&value) {
                    return Err(format!("aan_bins = {value}: expected 1..100000"));
                }
                self.aan_bins = value;
                Ok(())
            }
            _ => Err(format!(
                "no settable Integer variable with value reference {vref}"
            )),
        }
    }

    fn get_boolean(&self, vref: u32) -> ModelResult<bool> {
        if vref == vr::NEAR_SINGULAR {
            return Ok(self.singular);
        }
        Err(format!("no Boolean variable with value reference {vref}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path as FsPath;

    fn check<M: Model>() {
        let info = M::info();
        let path = FsPath::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../modelDescription")
            .join(format!("{}.xml", info.model_name));
        fmi_export::xml::check_model_description::<M>(&path);
    }

    #[test]
    fn model_descriptions_match_the_checked_in_files() {
        check::<ImpedanceControllerFmu>();
        check::<AdmittanceControllerFmu>();
        check::<AanControllerFmu>();
        check::<PathControllerFmu>();
        check::<PdControllerFmu>();
    }

    #[test]
    fn every_parameter_is_a_pulsr_parameter_with_the_same_default() {
        fn names<S: LawSpec>() {
            for n in param_names::<S>() {
                assert!(
                    n == "velocity_lag" || pulsr_param(n).is_some(),
                    "{} parameter {n} is not a pulsr parameter",
                    S::NAME
                );
            }
        }
        names::<Impedance>();
        names::<Admittance>();
        names::<AssistAsNeeded>();
        names::<Path>();
        names::<Pd>();
        assert!(
            REAL_PARAMS.len() < 100,
            "pulsr Real parameters overflow into vr 100"
        );
    }

    #[test]
    fn defaults_build_the_laws_pulsr_builds() {
        fn same<S: LawSpec>(pulsr_mode: i32) {
            let c = ControllerFmu::<S>::instantiate(&InstantiateContext {
                instance_name: "c".into(),
                resources_dir: None,
            })
            .unwrap();
            let law = c.build_law().unwrap();
            let mut p = PulsrFmu::instantiate(&InstantiateContext {
                instance_name: "p".into(),
                resources_dir: None,
            })
            .unwrap();
            p.set_mode(pulsr_mode, 100);
            let builtin = BuiltinController::from_config(&p.config().unwrap())
                .unwrap()
                .unwrap();
            assert_eq!(law, builtin, "{}", S::NAME);
            assert_eq!(
                law.name(),
                if S::NAME == "impedance" {
                    "impedance"
                } else {
                    S::NAME
                }
            );
        }
        same::<Impedance>(1);
        same::<Admittance>(5);
        same::<AssistAsNeeded>(6);
        same::<Path>(7);
        same::<Pd>(8);
    }

    #[test]
    fn bad_parameters_are_clear_errors() {
        let mut c = AdmittanceControllerFmu::instantiate(&InstantiateContext {
            instance_name: "c".into(),
            resources_dir: None,
        })
        .unwrap();
        let k = param_names::<Admittance>()
            .position(|n| n == "admittance_mass")
            .unwrap();
        c.set_real(k as u32, -1.0).unwrap();
        let e = c.exit_initialization().unwrap_err();
        assert!(e.contains("mass"), "{e}");
        assert!(c
            .do_step(0.0, 1e-3)
            .unwrap_err()
            .contains("before exit_initialization"));
        let mut i = ImpedanceControllerFmu::instantiate(&InstantiateContext {
            instance_name: "i".into(),
            resources_dir: None,
        })
        .unwrap();
        assert!(i
            .set_integer(vr::IMPEDANCE_MODE, 4)
            .unwrap_err()
            .contains("impedance_mode"));
        assert!(i.set_integer(vr::AAN_BINS, 4).is_err());
    }
}
