//! pulsr-arm: the virtual human of the PULSR co-simulator — a planar horizontal shoulder +
//! elbow arm driven by 16 DAS3 muscle elements (the paper's eqs 1-5), the paper's online neural
//! controller (IK eq 13 -> inverse dynamics eq 6 -> static optimisation -> noise and impairment
//! -> forward dynamics eq 11) and the seven subjects (weakness eq 7, spasticity eq 8,
//! synergies eq 9). No FMI here: the FMU adapter is `pulsr_fmu_models::arm`.
//!
//! Frames and units: SI; table frame with origin at robot axis A, x to the subject's right,
//! y away from the subject; joint angles in radians (see [`skeleton`]).

pub mod arm;
pub mod history;
pub mod model;
pub mod muscle;
pub mod path;
pub mod rng;
pub mod skeleton;
pub mod static_opt;
pub mod strength;
pub mod subject;
pub mod task;

pub use arm::{SettingsError, Target, VirtualArm};
pub use model::{ArmModel, ModelError};
pub use subject::{Subject, SubjectParams, SUBJECT_NAMES};

/// Default shoulder position in the table frame (m): the paper's ellipse centre lies 0.40 m in
/// front of the shoulder, so with pulsr-trajectory's default centre (0, 0.45) the shoulder is at
/// (0, 0.05). Change it with the arm's shoulder parameters when the task sits elsewhere.
pub const DEFAULT_SHOULDER: [f64; 2] = [0.0, 0.05];
/// Distance from the shoulder to the ellipse centre straight ahead (m).
pub const ELLIPSE_CENTRE_FROM_SHOULDER: f64 = 0.40;
