//! The arm model file (JSON): skeleton, muscles, paths and the muscle groups the impairments
//! act on. The shipped file `models/das3_planar_arm.json` is embedded as the default; a user
//! may edit or replace it (in the FMU: the `model_file` parameter).

use crate::muscle::{MuscleConsts, MuscleParams};
use crate::path::PathPoly;
use crate::skeleton::{PassiveJoint, Segment, Skeleton};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// The shipped model file, embedded.
pub const DEFAULT_MODEL_JSON: &str = include_str!("../models/das3_planar_arm.json");
/// File name of the model inside the FMU's resources directory.
pub const RESOURCE_FILE_NAME: &str = "das3_planar_arm.json";

/// An error in a model file, naming the field and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError(pub String);

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "arm model file: {}", self.0)
    }
}
impl std::error::Error for ModelError {}

/// Skeleton section of the file (degrees where the name says so).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkeletonFile {
    pub upper_arm: Segment,
    pub forearm: Segment,
    pub shoulder_range_deg: [f64; 2],
    pub elbow_range_deg: [f64; 2],
    pub neutral_deg: [f64; 2],
    pub k_in: f64,
    pub k_out: f64,
    pub damping: f64,
}

/// Path polynomial as written in the file: `a0` null = chosen at load (fibre at L_CEopt and
/// tendon at slack at the reference posture).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathFile {
    pub a0: Option<f64>,
    /// [c1, c2] about the shoulder (m/rad, m/rad^2).
    pub shoulder: [f64; 2],
    /// [c1, c2] about the elbow.
    pub elbow: [f64; 2],
}

/// One muscle element as written in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleFile {
    pub name: String,
    pub das3_group: String,
    pub role: String,
    pub fmax_n: f64,
    pub lceopt_m: f64,
    pub see_slack_m: f64,
    pub pee_slack: f64,
    pub pennation_deg: f64,
    pub t_act_ms: f64,
    pub t_deact_ms: f64,
    pub path: PathFile,
}

/// The whole model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    pub name: String,
    pub description: String,
    pub sources: Vec<String>,
    pub skeleton: SkeletonFile,
    pub path_offset_deg: [f64; 2],
    pub reference_posture_deg: [f64; 2],
    pub muscles: Vec<MuscleFile>,
    /// Named muscle groups: `spastic`, `biceps`, `triceps`, `flexion_synergy`,
    /// `extension_synergy`, `fes` are required.
    pub groups: BTreeMap<String, Vec<String>>,
    #[serde(default)]
    pub group_notes: BTreeMap<String, String>,
}

/// The groups an arm model must define.
pub const REQUIRED_GROUPS: [&str; 6] = [
    "spastic",
    "biceps",
    "triceps",
    "flexion_synergy",
    "extension_synergy",
    "fes",
];

/// Muscle groups as index lists.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Groups {
    pub spastic: Vec<usize>,
    pub biceps: Vec<usize>,
    pub triceps: Vec<usize>,
    pub flexion_synergy: Vec<usize>,
    pub extension_synergy: Vec<usize>,
    pub fes: Vec<usize>,
}

/// A compiled arm model: skeleton (shoulder at the origin until placed), muscles, paths.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ArmModel {
    pub name: String,
    pub skeleton: Skeleton,
    pub names: Vec<String>,
    pub params: Vec<MuscleParams>,
    pub consts: Vec<MuscleConsts>,
    pub paths: Vec<PathPoly>,
    pub groups: Groups,
    /// Posture (rad) at which the automatic a0 puts fibres at L_CEopt.
    pub reference_posture: [f64; 2],
}

fn positive(v: f64, what: &str) -> Result<f64, ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ModelError(format!(
            "{what} must be a positive finite number, got {v}"
        )))
    }
}

impl ArmModel {
    /// The shipped model.
    pub fn default_model() -> ArmModel {
        // The embedded file is checked by a test; a failure here is a build defect, not input.
        Self::from_json(DEFAULT_MODEL_JSON).expect("embedded arm model is valid")
    }

    /// Parse and validate a model file.
    pub fn from_json(text: &str) -> Result<ArmModel, ModelError> {
        let f: ModelFile = serde_json::from_str(text)
            .map_err(|e| ModelError(format!("not a valid model file: {e}")))?;
        Self::from_file(&f)
    }

    /// Read a model file from disk.
    pub fn from_path(path: &std::path::Path) -> Result<ArmModel, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError(format!("cannot read '{}': {e}", path.display())))?;
        Self::from_json(&text).map_err(|e| ModelError(format!("'{}': {}", path.display(), e.0)))
    }

    /// Validate and compile a parsed model file.
    pub fn from_file(f: &ModelFile) -> Result<ArmModel, ModelError> {
        let s = &f.skeleton;
        for (seg, n) in [
            (&s.upper_arm, "skeleton.upper_arm"),
            (&s.forearm, "skeleton.forearm"),
        ] {
            positive(seg.length, &format!("{n}.length (m)"))?;
            positive(seg.mass, &format!("{n}.mass (kg)"))?;
            positive(seg.inertia_com, &format!("{n}.inertia_com (kg m^2)"))?;
            if !(seg.com.is_finite() && seg.com >= 0.0 && seg.com <= seg.length) {
                return Err(ModelError(format!(
                    "{n}.com must lie between 0 and the segment length, got {}",
                    seg.com
                )));
            }
        }
        for (r, n) in [
            (s.shoulder_range_deg, "skeleton.shoulder_range_deg"),
            (s.elbow_range_deg, "skeleton.elbow_range_deg"),
        ] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                return Err(ModelError(format!(
                    "{n} must be [min, max] with min < max, got {r:?}"
                )));
            }
        }
        for (v, n) in [
            (s.k_in, "skeleton.k_in"),
            (s.k_out, "skeleton.k_out"),
            (s.damping, "skeleton.damping"),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ModelError(format!("{n} must be >= 0, got {v}")));
            }
        }
        let rad = std::f64::consts::PI / 180.0;
        let joint = |r: [f64; 2], neutral: f64| PassiveJoint {
            range: [r[0] * rad, r[1] * rad],
            neutral: neutral * rad,
            k_in: s.k_in,
            k_out: s.k_out,
            damping: s.damping,
        };
        let skeleton = Skeleton {
            upper_arm: s.upper_arm,
            forearm: s.forearm,
            passive: [
                joint(s.shoulder_range_deg, s.neutral_deg[0]),
                joint(s.elbow_range_deg, s.neutral_deg[1]),
            ],
            shoulder: [0.0, 0.0],
        };
        if f.muscles.is_empty() {
            return Err(ModelError("muscles: at least one muscle is needed".into()));
        }
        let qref = [
            f.reference_posture_deg[0] * rad,
            f.reference_posture_deg[1] * rad,
        ];
        let offset = [f.path_offset_deg[0] * rad, f.path_offset_deg[1] * rad];
        let mut names = Vec::new();
        let mut params = Vec::new();
        let mut paths = Vec::new();
        for (i, m) in f.muscles.iter().enumerate() {
            let n = format!("muscles[{i}] ({})", m.name);
            if m.name.is_empty()
                || !m
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_')
            {
                return Err(ModelError(format!(
                    "{n}.name must be non-empty ASCII letters, digits or '_'"
                )));
            }
            if names.contains(&m.name) {
                return Err(ModelError(format!("{n}.name is used twice")));
            }
            let pen = m.pennation_deg;
            if !(pen.is_finite() && (0.0..60.0).contains(&pen)) {
                return Err(ModelError(format!(
                    "{n}.pennation_deg must be in [0, 60), got {pen}"
                )));
            }
            let p = MuscleParams {
                fmax: positive(m.fmax_n, &format!("{n}.fmax_n"))?,
                lceopt: positive(m.lceopt_m, &format!("{n}.lceopt_m"))?,
                see_slack: positive(m.see_slack_m, &format!("{n}.see_slack_m"))?,
                pee_slack: positive(m.pee_slack, &format!("{n}.pee_slack"))?,
                pennation: pen * rad,
                t_act: positive(m.t_act_ms, &format!("{n}.t_act_ms"))? * 1e-3,
                t_deact: positive(m.t_deact_ms, &format!("{n}.t_deact_ms"))? * 1e-3,
            };
            if p.t_act > p.t_deact {
                return Err(ModelError(format!(
                    "{n}: t_act_ms must not exceed t_deact_ms (eq 2 needs c1 >= 0)"
                )));
            }
            for v in m.path.shoulder.iter().chain(m.path.elbow.iter()) {
                if !v.is_finite() {
                    return Err(ModelError(format!("{n}.path coefficients must be finite")));
                }
            }
            let mut path = PathPoly {
                a0: 0.0,
                c1: [m.path.shoulder[0], m.path.elbow[0]],
                c2: [m.path.shoulder[1], m.path.elbow[1]],
                offset,
            };
            path.a0 = match m.path.a0 {
                Some(a0) => positive(a0, &format!("{n}.path.a0 (m)"))?,
                None => p.lceopt * p.pennation.cos() + p.see_slack - path.length(qref),
            };
            names.push(m.name.clone());
            params.push(p);
            paths.push(path);
        }
        let idx = |g: &str| -> Result<Vec<usize>, ModelError> {
            let list = f.groups.get(g).ok_or_else(|| {
                ModelError(format!(
                    "groups.{g} is missing (required: {REQUIRED_GROUPS:?})"
                ))
            })?;
            list.iter()
                .map(|m| {
                    names.iter().position(|n| n == m).ok_or_else(|| {
                        ModelError(format!(
                            "groups.{g} names '{m}', which is not a muscle of this model"
                        ))
                    })
                })
                .collect()
        };
        let groups = Groups {
            spastic: idx("spastic")?,
            biceps: idx("biceps")?,
            triceps: idx("triceps")?,
            flexion_synergy: idx("flexion_synergy")?,
            extension_synergy: idx("extension_synergy")?,
            fes: idx("fes")?,
        };
        if groups.biceps.is_empty() || groups.triceps.is_empty() {
            return Err(ModelError(
                "groups.biceps and groups.triceps must not be empty (eq 9's a_m)".into(),
            ));
        }
        let consts = params.iter().map(MuscleConsts::new).collect();
        Ok(ArmModel {
            name: f.name.clone(),
            skeleton,
            names,
            params,
            consts,
            paths,
            groups,
            reference_posture: qref,
        })
    }

    /// Number of muscle elements.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when the model has no muscles (never, after validation).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Index of a muscle by name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}
