//! A third-party controller: a task-space PD law written in Python with pythonfmu
//! (tests/python/pd_task_controller.py), built into an FMU here and run by our master with
//! trajectory.fmu, arm.fmu and pulsr.fmu in external mode. Its torques must reach the robot
//! unchanged, be the law applied to the robot's own sensor sample, and change the motion.
//! Also: an FMU without the controller interface is refused with everything it lacks.
//!
//! Needs the packaged FMUs (scripts/build-fmus) and a Python with pythonfmu (PULSR_PYTHON or
//! .venv, made by .ci/run) whose libpython is shared (see pulsr_experiment::python_host).

mod common;

use pulsr_experiment::controller::{inspect_controller, ControllerChoice};
use pulsr_experiment::trial::{self, Models};
use pulsr_experiment::TrialSpec;
use pulsr_master::{ParamValue, Recording};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Python with pythonfmu: PULSR_PYTHON, else <root>/.venv/bin/python.
fn python_with_pythonfmu() -> PathBuf {
    let python = std::env::var_os("PULSR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| common::root().join(".venv/bin/python"));
    let ok = Command::new(&python)
        .args(["-c", "import pythonfmu"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        ok,
        "no Python with pythonfmu at {} (set PULSR_PYTHON, or run .ci/run, which installs it into .venv)",
        python.display()
    );
    python
}

/// Builds tests/python/pd_task_controller.py into `dir/PdTaskController.fmu`.
fn build_python_fmu(dir: &Path) -> PathBuf {
    let python = python_with_pythonfmu();
    let script = common::root().join("tests/python/pd_task_controller.py");
    let out = Command::new(&python)
        .args(["-m", "pythonfmu", "build", "-f"])
        .arg(&script)
        .arg("-d")
        .arg(dir)
        .current_dir(dir)
        .output()
        .expect("running pythonfmu build");
    let fmu = dir.join("PdTaskController.fmu");
    assert!(
        out.status.success() && fmu.is_file(),
        "pythonfmu build failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    fmu
}

fn spec(controller: Option<ControllerChoice>) -> TrialSpec {
    let mut s = common::trial(0.4); // 2 s of the spastic subject
    s.controller = controller;
    s
}

fn col(r: &Recording, n: &str) -> Vec<f64> {
    r.column(n).unwrap_or_else(|| panic!("no column {n}"))
}

/// The Python law, recomputed here (the robot's links 1 and 4: 0.3 m and 0.6 m; K = 300 N/m,
/// D = 30 N s/m).
fn task_pd(q: [f64; 2], w: [f64; 2], xr: [f64; 2], vr: [f64; 2]) -> [f64; 2] {
    let (l1, l4, k, d) = (0.3, 0.6, 300.0, 30.0);
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let b = [l1 * c1 + l4 * c2, l1 * s1 + l4 * s2];
    let j = [[-l1 * s1, -l4 * s2], [l1 * c1, l4 * c2]];
    let v = [
        j[0][0] * w[0] + j[0][1] * w[1],
        j[1][0] * w[0] + j[1][1] * w[1],
    ];
    let f = [
        k * (xr[0] - b[0]) + d * (vr[0] - v[0]),
        k * (xr[1] - b[1]) + d * (vr[1] - v[1]),
    ];
    [
        j[0][0] * f[0] + j[1][0] * f[1],
        j[0][1] * f[0] + j[1][1] * f[1],
    ]
}

#[test]
fn a_pythonfmu_controller_drives_the_robot() {
    let fmus = common::fmu_dir();
    let work = tempfile::tempdir().unwrap();
    let fmu = build_python_fmu(work.path());
    let models = Models::Fmus(fmus.clone());
    let mut loader = trial::loader(&models);

    // Under our master, with the Python runtime loaded for it.
    let fit = inspect_controller(&mut loader, &fmu)
        .expect("the pythonfmu FMU loads and has the interface");
    assert_eq!(fit.model_identifier, "PdTaskController");
    assert!(fit.has_fes && fit.has_force_z);
    let s = spec(Some(ControllerChoice::Fmu(fmu.clone())));
    let mut desc = trial::system_with(&s, &models, Some(&fit)).unwrap();
    for v in [
        "controller.tau1_cmd",
        "controller.tau2_cmd",
        "pulsr.encoder_theta1",
        "pulsr.encoder_theta2",
        "pulsr.omega1_est",
        "pulsr.omega2_est",
        "trajectory.target_vx",
        "trajectory.target_vy",
    ] {
        desc.record.push(v.into());
    }
    let mut sim = loader.build(&desc).unwrap();
    sim.run().unwrap();
    let py = sim.into_recording();

    // 1. The commands reach the motors unchanged (no saturation at these gains): the
    // torque pulsr applied over [t_(k-1), t_k] is the command the controller output at t_k's
    // row (computed at t_(k-1) and held).
    let (c1, c2) = (
        col(&py, "controller.tau1_cmd"),
        col(&py, "controller.tau2_cmd"),
    );
    let (a1, a2) = (
        col(&py, "pulsr.tau1_applied"),
        col(&py, "pulsr.tau2_applied"),
    );
    assert!(c1.len() > 1900, "{} rows", c1.len());
    for k in 1..c1.len() {
        assert_eq!(a1[k], c1[k], "tau1 at row {k}");
        assert_eq!(a2[k], c2[k], "tau2 at row {k}");
    }
    // (Row 0 is the output of the controller's initialisation, from the robot's outputs
    // before the robot initialised; the robot applies only commands of do_step.)
    let peak = c1[1..]
        .iter()
        .chain(&c2[1..])
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak > 0.2 && peak < 35.0, "peak command {peak} N m");

    // 2. The command is the Python law on the robot's own sample at t_(k-1) and the
    // reference as the controller received it (the trajectory steps first).
    let (q1, q2) = (
        col(&py, "pulsr.encoder_theta1"),
        col(&py, "pulsr.encoder_theta2"),
    );
    let (w1, w2) = (col(&py, "pulsr.omega1_est"), col(&py, "pulsr.omega2_est"));
    let (tx, ty) = (
        col(&py, "trajectory.target_x"),
        col(&py, "trajectory.target_y"),
    );
    let (tvx, tvy) = (
        col(&py, "trajectory.target_vx"),
        col(&py, "trajectory.target_vy"),
    );
    for k in 1..c1.len() {
        let tau = task_pd(
            [q1[k - 1], q2[k - 1]],
            [w1[k - 1], w2[k - 1]],
            [tx[k], ty[k]],
            [tvx[k], tvy[k]],
        );
        assert!(
            (tau[0] - c1[k]).abs() <= 1e-9 * (1.0 + tau[0].abs())
                && (tau[1] - c2[k]).abs() <= 1e-9 * (1.0 + tau[1].abs()),
            "row {k}: Python gave ({}, {}), the law gives ({}, {})",
            c1[k],
            c2[k],
            tau[0],
            tau[1]
        );
    }

    // 3. The motion differs from the robot with zero torque (external mode, nothing
    // connected), and the PD pull toward the reference lowers the tracking error.
    let mut zero = trial::system(&spec(None), &models);
    zero.fmus[2]
        .parameters
        .insert("controller_mode".into(), ParamValue::from("external"));
    let mut sim = loader.build(&zero).unwrap();
    sim.run().unwrap();
    let free = sim.into_recording();
    assert!(col(&free, "pulsr.tau1_applied").iter().all(|&t| t == 0.0));
    let dx = common::max_abs_diff(&py, &free, "arm.hand_x");
    let dy = common::max_abs_diff(&py, &free, "arm.hand_y");
    assert!(dx.max(dy) > 1e-3, "hand paths differ by only {dx}, {dy} m");
    let rmse = |r: &Recording| {
        let (hx, hy) = (col(r, "arm.hand_x"), col(r, "arm.hand_y"));
        let (tx, ty) = (col(r, "trajectory.target_x"), col(r, "trajectory.target_y"));
        let s: f64 = (0..hx.len())
            .map(|i| (hx[i] - tx[i]).powi(2) + (hy[i] - ty[i]).powi(2))
            .sum();
        (s / hx.len() as f64).sqrt()
    };
    let (e_py, e_free) = (rmse(&py), rmse(&free));
    println!(
        "tracking RMSE: Python PD {:.3} mm, zero torque {:.3} mm",
        1e3 * e_py,
        1e3 * e_free
    );
    assert!(e_py < e_free, "PD {e_py} m vs zero torque {e_free} m");
}

#[test]
fn an_fmu_without_the_interface_is_refused_listing_what_it_lacks() {
    let fmus = common::fmu_dir();
    let models = Models::Fmus(fmus.clone());
    let traj = fmus.join("trajectory.fmu");
    let mut loader = trial::loader(&models);
    let e = inspect_controller(&mut loader, &traj).unwrap_err();
    for missing in [
        "encoder_theta1 (input)",
        "encoder_theta2 (input)",
        "omega1_est (input)",
        "omega2_est (input)",
        "force_sensor_x (input)",
        "force_sensor_y (input)",
        "tau1_cmd (output)",
        "tau2_cmd (output)",
    ] {
        assert!(e.contains(missing), "{missing} not in: {e}");
    }
    assert!(e.contains("missing 8 required variable(s)"), "{e}");
    // The trajectory has target_x, but as an output.
    assert!(
        e.contains("target_x is a Real Output variable, expected a Real input"),
        "{e}"
    );
    // A trial with it fails with the same message, before anything runs.
    let s = spec(Some(ControllerChoice::Fmu(traj)));
    let path = trial::planned_path().unwrap();
    let err = trial::run_trial(&s, &models, &mut loader, &path).unwrap_err();
    assert!(err.contains("missing 8 required variable(s)"), "{err}");
}
