//! One trial: the co-simulated system of trajectory, virtual human and robot (and a controller
//! FMU when one is chosen), run with the Gauss-Seidel predictor-corrector (arm first, robot
//! corrects), and its metrics.

use crate::controller::{
    apply_controller, inspect_controller, ControllerChoice, ControllerFit, CONTROLLER_INSTANCE,
};
use crate::setup::{self, Condition};
use pulsr_analysis::metrics::{
    force_stats, ldlj, path_deviation, peak_motor_torque, robot_work, sparc_from_velocity,
    tracking_rmse, PathIndex, PlanarSeries, Polyline, SparcParams,
};
use pulsr_analysis::report::TrialRecord;
use pulsr_controllers::impedance::ImpedanceGains;
use pulsr_master::{
    AlgorithmSpec, Backend, Loader, ModelRegistry, Recording, SystemDescription, UnitSpec,
};
use std::path::{Path, PathBuf};

/// Where the models of a trial come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Models {
    /// The packaged FMUs `trajectory.fmu`, `arm.fmu`, `pulsr.fmu` in this directory, run
    /// through their C API.
    Fmus(PathBuf),
    /// The same adapters linked in-process (no FMI).
    InProcess,
}

/// Everything that defines one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSpec {
    pub condition: Condition,
    pub subject: String,
    /// Trial number within (condition, subject), from 0.
    pub trial: u32,
    /// Seed of every random draw of the trial.
    pub seed: u64,
    /// Revolutions of the ellipse.
    pub laps: f64,
    /// The controller; `None`: the condition's own impedance mode (the paper's experiment).
    pub controller: Option<ControllerChoice>,
}

/// Variables recorded in every trial, in trace-column order.
pub const RECORDED: [&str; 17] = [
    "trajectory.target_x",
    "trajectory.target_y",
    "arm.hand_x",
    "arm.hand_y",
    "arm.hand_vx",
    "arm.hand_vy",
    "arm.shoulder_angle",
    "arm.elbow_angle",
    "arm.elbow_velocity",
    "pulsr.ee_x",
    "pulsr.ee_y",
    "pulsr.force_hand_x",
    "pulsr.force_hand_y",
    "pulsr.tau1_applied",
    "pulsr.tau2_applied",
    "pulsr.fes",
    "arm.shortfall_elbow",
];

/// The in-process twins of the three FMUs and of the five standalone controller FMUs
/// (`controller_impedance`, `controller_admittance`, `controller_aan`, `controller_path`,
/// `controller_pd`).
pub fn registry() -> ModelRegistry {
    use pulsr_fmu_models::controller as c;
    ModelRegistry::new()
        .with::<pulsr_fmu_models::trajectory::TrajectoryFmu>()
        .with::<pulsr_fmu_models::arm::ArmFmu>()
        .with::<pulsr_fmu_models::pulsr::PulsrFmu>()
        .with::<c::ImpedanceControllerFmu>()
        .with::<c::AdmittanceControllerFmu>()
        .with::<c::AanControllerFmu>()
        .with::<c::PathControllerFmu>()
        .with::<c::PdControllerFmu>()
}

fn unit(name: &str, models: &Models) -> UnitSpec {
    match models {
        Models::Fmus(dir) => UnitSpec::fmu(name, dir.join(format!("{name}.fmu"))),
        Models::InProcess => UnitSpec::model(name, name),
    }
}

/// The system description of one trial with a built-in controller (instance names equal the
/// model identifiers). A controller FMU is wired by [`system_with`], which needs its
/// [`ControllerFit`]; here it is assumed to have the whole interface (as the built-in
/// controller FMUs do) and no parameters.
pub fn system(spec: &TrialSpec, models: &Models) -> SystemDescription {
    let fit = match &spec.controller {
        Some(ControllerChoice::Fmu(path)) => Some(ControllerFit {
            path: path.clone(),
            model_identifier: String::new(),
            has_fes: true,
            has_force_z: true,
            parameters: Default::default(),
        }),
        _ => None,
    };
    // The only error of apply_controller here would be a missing pulsr instance.
    system_with(spec, models, fit.as_ref()).unwrap_or_else(|_| paper_system(spec, models))
}

/// The system description of one trial, the controller FMU (if any) wired as `fit` says.
/// With in-process models, a controller FMU whose modelIdentifier has a registered twin runs
/// in-process; others run through FMI (the [`loader`] says so for instance `controller`).
pub fn system_with(
    spec: &TrialSpec,
    models: &Models,
    fit: Option<&ControllerFit>,
) -> Result<SystemDescription, String> {
    let mut desc = paper_system(spec, models);
    if let Some(choice) = &spec.controller {
        let twins = registry();
        let twins = matches!(models, Models::InProcess).then_some(&twins);
        apply_controller(&mut desc, "pulsr", choice, fit, twins)?;
    }
    Ok(desc)
}

/// The paper's three-unit system of `spec`'s condition.
fn paper_system(spec: &TrialSpec, models: &Models) -> SystemDescription {
    let [l1, l2, l3, l4] = spec.condition.links();
    let stop = setup::PERIOD * spec.laps;
    let seed = spec.seed as i32;
    // The load the robot renders in FML (and under TC's spring): the paper's 1.5 kg in a
    // 30 N s/m viscous medium (section 3.3).
    let fml_load = ImpedanceGains::paper();
    let trajectory = unit("trajectory", models)
        .param("shape", "ellipse")
        .param("centre_x", setup::ELLIPSE_CENTRE[0])
        .param("centre_y", setup::ELLIPSE_CENTRE[1])
        .param("semi_major", setup::SEMI_MAJOR)
        .param("eccentricity", setup::ECCENTRICITY)
        .param("orientation", setup::ORIENTATION)
        .param("period", setup::PERIOD);
    let arm = unit("arm", models)
        .param("subject", spec.subject.as_str())
        .param("seed", seed)
        .param("shoulder_x", setup::SHOULDER[0])
        .param("shoulder_y", setup::SHOULDER[1])
        // The subject is practised on the FML load (arm.fmu alone expects no load): its
        // internal load model is the load the robot renders in FML and TC.
        .param("load_mass", fml_load.mass)
        .param("load_damping", fml_load.damping);
    let pulsr = unit("pulsr", models)
        .param("controller_mode", spec.condition.controller_mode())
        .param("link1_length", l1)
        .param("link2_length", l2)
        .param("link3_length", l3)
        .param("link4_length", l4)
        .param("shoulder_x", setup::SHOULDER[0])
        .param("shoulder_y", setup::SHOULDER[1])
        .param("force_noise_seed", seed);
    let mut desc = SystemDescription::new(setup::STEP, stop)
        .unit(trajectory)
        .unit(arm)
        .unit(pulsr);
    for v in ["x", "y", "vx", "vy", "ax", "ay"] {
        desc = desc
            .connect(
                &format!("trajectory.target_{v}"),
                &format!("arm.target_{v}"),
            )
            .connect(
                &format!("trajectory.target_{v}"),
                &format!("pulsr.target_{v}"),
            );
    }
    for v in ["x", "y", "vx", "vy"] {
        desc = desc.connect(&format!("arm.hand_{v}"), &format!("pulsr.hand_{v}"));
    }
    desc = desc
        .connect("pulsr.force_hand_x", "arm.force_x")
        .connect("pulsr.force_hand_y", "arm.force_y")
        .connect("pulsr.fes", "arm.fes");
    desc.algorithm = AlgorithmSpec::GaussSeidel {
        order: setup::STEPPING_ORDER.map(String::from).to_vec(),
    };
    desc.record = RECORDED.iter().map(|s| s.to_string()).collect();
    desc
}

/// A loader for trials: FMUs through FMI, or the registered in-process models.
pub fn loader(models: &Models) -> Loader {
    let backend = match models {
        Models::Fmus(_) => Backend::Fmi,
        Models::InProcess => Backend::InProcess,
    };
    // A controller FMU without an in-process twin runs through FMI even with in-process
    // models (system_with names twins by model identifier, without a path).
    Loader::new()
        .with_registry(registry())
        .backend(backend)
        .instance_backend(CONTROLLER_INSTANCE, Backend::Fmi)
}

/// What one trial produced.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct TrialOutcome {
    pub record: TrialRecord,
    pub signature: Signature,
    pub trace: Recording,
    /// Wall time of the co-simulation alone (s).
    pub wall_time_s: f64,
}

/// Runs one trial with `loader` (which caches unpacked FMUs) and computes its metrics.
pub fn run_trial(
    spec: &TrialSpec,
    models: &Models,
    loader: &mut Loader,
    path: &PathIndex,
) -> Result<TrialOutcome, String> {
    run_trial_with(spec, models, loader, path, |_| Ok(()))
}

/// Runs one trial like [`run_trial`], with `edit` applied to its system description first
/// (e.g. a sweep's subject and gain parameters; the controller is already wired).
pub fn run_trial_with(
    spec: &TrialSpec,
    models: &Models,
    loader: &mut Loader,
    path: &PathIndex,
    edit: impl FnOnce(&mut SystemDescription) -> Result<(), String>,
) -> Result<TrialOutcome, String> {
    let fit = match &spec.controller {
        Some(ControllerChoice::Fmu(path)) => Some(inspect_controller(loader, path)?),
        _ => None,
    };
    let mut desc = system_with(spec, models, fit.as_ref())?;
    edit(&mut desc)?;
    // A controller FMU run through FMI may be a pythonfmu one: those run one at a time.
    let serial = desc
        .fmus
        .iter()
        .any(|u| u.name == CONTROLLER_INSTANCE && u.path.is_some())
        .then(crate::python_host::serial_guard)
        .flatten();
    let mut sim = loader.build(&desc).map_err(|e| e.to_string())?;
    let summary = sim.run().map_err(|e| e.to_string())?;
    let trace = sim.into_recording();
    // (into_recording freed the instances.)
    drop(serial);
    let cols = Columns::of(&trace)?;
    let record = metrics_of(spec, &cols, path)?;
    let signature = signature_of(&cols);
    Ok(TrialOutcome {
        record,
        signature,
        trace,
        wall_time_s: summary.wall_time_s,
    })
}

/// The planned path as a fine polyline (2000 vertices; chord error under 1 µm) with its nearest-point index.
pub fn planned_path() -> Result<PathIndex, String> {
    let path = pulsr_trajectory::PathSpec::Ellipse(setup::ellipse_spec())
        .build()
        .map_err(|e| e.to_string())?;
    let n = 2000;
    let period = path.period();
    let poly =
        Polyline::from_fn(n, true, |u| path.sample(u * period).pos).map_err(|e| e.to_string())?;
    Ok(PathIndex::new(poly))
}

/// The columns of a trace that the metrics and the signature read, taken in one pass over
/// its rows (the time, then [`Columns::NAMES`]).
struct Columns {
    cols: [Vec<f64>; 12],
}

impl Columns {
    const NAMES: [&'static str; 11] = [
        "trajectory.target_x",
        "trajectory.target_y",
        "arm.hand_x",
        "arm.hand_y",
        "arm.hand_vx",
        "arm.hand_vy",
        "pulsr.force_hand_x",
        "pulsr.force_hand_y",
        "pulsr.tau1_applied",
        "pulsr.tau2_applied",
        "arm.elbow_velocity",
    ];

    fn of(trace: &Recording) -> Result<Columns, String> {
        let mut at = [0usize; 12];
        for (a, name) in at[1..].iter_mut().zip(Self::NAMES) {
            // Row index: the time comes first.
            *a = 1 + trace
                .names()
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| format!("the trace has no column '{name}'"))?;
        }
        let n = trace.len();
        let mut cols: [Vec<f64>; 12] = std::array::from_fn(|_| Vec::with_capacity(n));
        // Rows are transposed a block at a time through a small buffer on the stack, whose
        // columns are then appended whole: no zero-filled buffer and no capacity check per
        // value (a pass per column through `Recording::column` costs a quarter more).
        const BLOCK: usize = 64;
        let mut block = [[0.0f64; BLOCK]; 12];
        let mut start = 0;
        while start < n {
            let m = BLOCK.min(n - start);
            for r in 0..m {
                let row = trace.row(start + r);
                for (col, &j) in block.iter_mut().zip(&at) {
                    col[r] = row[j];
                }
            }
            for (c, col) in cols.iter_mut().zip(&block) {
                c.extend_from_slice(&col[..m]);
            }
            start += m;
        }
        Ok(Columns { cols })
    }

    /// The time (s).
    fn time(&self) -> &[f64] {
        &self.cols[0]
    }

    /// The columns of [`Columns::NAMES`], in its order.
    fn v(&self) -> [&[f64]; 11] {
        std::array::from_fn(|k| self.cols[k + 1].as_slice())
    }
}

/// The trial's row of metrics from its trace.
pub fn metrics(
    spec: &TrialSpec,
    trace: &Recording,
    path: &PathIndex,
) -> Result<TrialRecord, String> {
    metrics_of(spec, &Columns::of(trace)?, path)
}

fn metrics_of(spec: &TrialSpec, c: &Columns, path: &PathIndex) -> Result<TrialRecord, String> {
    let e = |x: pulsr_analysis::AnalysisError| x.to_string();
    let time = c.time();
    let [tx, ty, hx, hy, hvx, hvy, fx, fy, t1, t2, _] = c.v();
    let hand = PlanarSeries::new("hand", hx, hy).map_err(e)?;
    let target = PlanarSeries::new("target", tx, ty).map_err(e)?;
    let vel = PlanarSeries::new("hand velocity", hvx, hvy).map_err(e)?;
    let force = PlanarSeries::new("force on hand", fx, fy).map_err(e)?;
    let fs = 1.0 / setup::STEP;
    let dev = path_deviation(&hand, path);
    let forces = force_stats(&force);
    let work = robot_work(time, &force, &vel).map_err(e)?;
    Ok(TrialRecord {
        condition: spec.condition.name().to_string(),
        subject: spec.subject.clone(),
        trial: spec.trial,
        seed: spec.seed,
        rmse_mm: 1e3 * tracking_rmse(&hand, &target).map_err(e)?,
        path_rmse_mm: 1e3 * dev.rms,
        max_deviation_mm: 1e3 * dev.max,
        sparc: sparc_from_velocity(&vel, fs, &SparcParams::default())
            .map_err(e)?
            .value,
        ldlj: ldlj(&vel, fs).map_err(e)?,
        interaction_force_rms_n: forces.rms,
        interaction_force_peak_n: forces.peak,
        robot_work_assist_j: work.assistive_j,
        robot_work_resist_j: work.resistive_j,
        peak_motor_torque_nm: peak_motor_torque(t1, t2).map_err(e)?,
        sim_time_s: time.last().copied().unwrap_or(0.0) - time.first().copied().unwrap_or(0.0),
        controller: spec.controller.as_ref().map(ControllerChoice::label),
    })
}

/// Directory of packaged FMUs by default: `$CARGO_TARGET_DIR/fmus` or `target/fmus`.
pub fn default_fmu_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"))
        .join("fmus")
}

/// Checks that the three FMUs exist in `dir`, naming the missing ones.
pub fn check_fmu_dir(dir: &Path) -> Result<(), String> {
    let missing: Vec<String> = ["trajectory", "arm", "pulsr"]
        .iter()
        .map(|n| dir.join(format!("{n}.fmu")))
        .filter(|p| !p.is_file())
        .map(|p| p.display().to_string())
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "missing FMU(s): {} (run scripts/build-fmus first, or pass --fmu-dir)",
            missing.join(", ")
        ))
    }
}

/// The measures behind the paper's qualitative findings, per trial.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Signature {
    /// Mean lateral distance of the hand from the ellipse's major axis over the mean lateral
    /// distance of the target, while the target moves inward (toward the subject, vy < 0):
    /// below 1 the ellipse is flattened on the inward stroke.
    pub inward_width_ratio: f64,
    /// The same on the outward stroke (vy > 0).
    pub outward_width_ratio: f64,
    /// RMS hand jerk (m/s^3) while the elbow extends (elbow velocity < 0).
    pub jerk_extension_rms: f64,
    /// RMS hand jerk (m/s^3) while the elbow flexes.
    pub jerk_flexion_rms: f64,
}

/// Computes the [`Signature`] of a trace.
pub fn signature(trace: &Recording) -> Result<Signature, String> {
    Ok(signature_of(&Columns::of(trace)?))
}

fn signature_of(c: &Columns) -> Signature {
    let [tx, ty, hx, _, hvx, hvy, _, _, _, _, elbow_v] = c.v();
    let cx = setup::ELLIPSE_CENTRE[0];
    let (mut hin, mut tin, mut hout, mut tout) = (0.0, 0.0, 0.0, 0.0);
    let n = tx.len().min(ty.len()).min(hx.len());
    for i in 0..n {
        let (h, t) = ((hx[i] - cx).abs(), (tx[i] - cx).abs());
        let tvy = target_vy(ty, i);
        if tvy < 0.0 {
            hin += h;
            tin += t;
        } else if tvy > 0.0 {
            hout += h;
            tout += t;
        }
    }
    // Jerk by second differences of the recorded velocity (the hand velocity is an output of
    // the arm's integrator, so this is its own third derivative of position).
    let dt = setup::STEP;
    let (mut je, mut ne, mut jf, mut nf) = (0.0, 0usize, 0.0, 0usize);
    for i in 1..hvx.len().saturating_sub(1) {
        let jx = (hvx[i + 1] - 2.0 * hvx[i] + hvx[i - 1]) / (dt * dt);
        let jy = (hvy[i + 1] - 2.0 * hvy[i] + hvy[i - 1]) / (dt * dt);
        let j2 = jx * jx + jy * jy;
        if elbow_v[i] < 0.0 {
            je += j2;
            ne += 1;
        } else {
            jf += j2;
            nf += 1;
        }
    }
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
    let rms = |s: f64, n: usize| {
        if n > 0 {
            (s / n as f64).sqrt()
        } else {
            f64::NAN
        }
    };
    Signature {
        inward_width_ratio: ratio(hin, tin),
        outward_width_ratio: ratio(hout, tout),
        jerk_extension_rms: rms(je, ne),
        jerk_flexion_rms: rms(jf, nf),
    }
}

fn target_vy(ty: &[f64], i: usize) -> f64 {
    // The target's velocity is not recorded; differentiate its position (central
    // differences, one-sided at the ends; only the sign is used).
    let (a, b) = (i.saturating_sub(1), (i + 1).min(ty.len() - 1));
    ty[b] - ty[a]
}
