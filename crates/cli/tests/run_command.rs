//! `pulsr-sim run` end to end: the files it writes and its error reporting.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn pulsr_sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pulsr-sim"))
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("results.csv written");
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    (header, rows)
}

/// The in-process two-mass example (no FMU needed) runs and matches the exact solution to
/// the accuracy of the second-order iterative scheme.
#[test]
fn run_two_masses_example() {
    let out = tempfile::tempdir().unwrap();
    let status = pulsr_sim()
        .args(["run", "--quiet", "--system"])
        .arg(repo().join("examples/two_masses.json"))
        .arg("--out")
        .arg(out.path())
        .status()
        .unwrap();
    assert!(status.success());
    let (header, rows) = read_csv(&out.path().join("results.csv"));
    assert_eq!(header, ["time", "a.x", "a.v", "b.x", "b.v"]);
    assert_eq!(rows.len(), 501);
    let a = pulsr_master::analytic::SpringMassParams {
        m: 1.0,
        k: 4.0,
        kc: 2.0,
        x0: 0.1,
        v0: 0.0,
    };
    let b = pulsr_master::analytic::SpringMassParams {
        m: 2.0,
        k: 1.0,
        kc: 2.0,
        x0: -0.05,
        v0: 0.3,
    };
    for r in &rows {
        let ex = pulsr_master::analytic::two_mass_exact(&a, &b, r[0]);
        assert!(
            (r[1] - ex[0]).abs() < 1e-4 && (r[3] - ex[2]).abs() < 1e-4,
            "{r:?} vs {ex:?}"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["steps"], 500);
    assert_eq!(summary["algorithm"], "iterative_gauss_seidel");
    assert!(
        summary["iterations"]["mean_passes_per_step"]
            .as_f64()
            .unwrap()
            > 1.0
    );
}

#[test]
fn bad_system_is_reported_without_panic() {
    let dir = tempfile::tempdir().unwrap();
    let sys = dir.path().join("sys.json");
    std::fs::write(
        &sys,
        r#"{"fmus": [{"name": "a", "model": "spring_mass"}, {"name": "b", "model": "spring_mass"}],
            "connections": [{"from": "a.x", "to": "c.x_other"}],
            "step_size": 0.01, "stop_time": 1}"#,
    )
    .unwrap();
    let out = pulsr_sim()
        .args(["run", "--system"])
        .arg(&sys)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown instance 'c'") && err.contains("nearest:"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");

    let out = pulsr_sim()
        .args(["run", "--system", "/no/such/file.json", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/no/such/file.json"), "{err}");
}
