//! Shared by the cross-host trial tests: where the packaged FMUs and the Python live, the
//! paper trial they run, and trajectory comparison.
#![allow(dead_code)] // each test file uses part of it

use pulsr_experiment::setup::trial_seed;
use pulsr_experiment::{Condition, TrialSpec};
use pulsr_master::Recording;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// The packaged FMUs: PULSR_FMU_DIR, else $CARGO_TARGET_DIR/fmus, else <root>/target/fmus
/// (as tests/tests/fmu_hosts.rs). Fails naming the missing files and scripts/build-fmus.
pub fn fmu_dir() -> PathBuf {
    let root = root();
    let dir = if let Some(d) = std::env::var_os("PULSR_FMU_DIR") {
        PathBuf::from(d)
    } else {
        std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .map(|t| if t.is_absolute() { t } else { root.join(t) })
            .unwrap_or_else(|| root.join("target"))
            .join("fmus")
    };
    if let Err(e) = pulsr_experiment::trial::check_fmu_dir(&dir) {
        panic!("{e}");
    }
    dir
}

/// Python with fmpy: PULSR_PYTHON, else <root>/.venv/bin/python; fails with how to get it.
pub fn python_with_fmpy() -> PathBuf {
    let python = std::env::var_os("PULSR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".venv/bin/python"));
    let ok = Command::new(&python)
        .args(["-c", "import fmpy"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        ok,
        "no Python with fmpy at {} (set PULSR_PYTHON, or run .ci/run, which creates .venv)",
        python.display()
    );
    python
}

/// One paper trial: FML, the spastic subject (whose jerky elbow extension exercises every
/// part of the arm model), trial 0 of master seed 1, `laps` revolutions (5 s each).
pub fn trial(laps: f64) -> TrialSpec {
    TrialSpec {
        condition: Condition::Fml,
        subject: "spasticity".into(),
        trial: 0,
        seed: trial_seed(1, "spasticity", 0),
        laps,
        controller: None,
    }
}

/// Largest |a - b| over the column `name` of two recordings of equal length.
pub fn max_abs_diff(a: &Recording, b: &Recording, name: &str) -> f64 {
    let x = a.column(name).unwrap_or_else(|| panic!("no column {name}"));
    let y = b.column(name).unwrap_or_else(|| panic!("no column {name}"));
    assert_eq!(x.len(), y.len(), "{name}: row counts differ");
    x.iter()
        .zip(&y)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// The extent (max - min) of a column: the hand must actually travel for a comparison to
/// mean anything.
pub fn extent(rec: &Recording, name: &str) -> f64 {
    let x = rec
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"));
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    hi - lo
}
