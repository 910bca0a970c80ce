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

/// Least-squares conic A x^2 + B xy + C y^2 + D x + E y = 1 through the points; returns
/// the coefficients and the max residual.
fn fit_conic(pts: &[(f64, f64)]) -> ([f64; 5], f64) {
    let mut n = [[0.0f64; 6]; 5];
    for &(x, y) in pts {
        let r = [x * x, x * y, y * y, x, y];
        for i in 0..5 {
            for j in 0..5 {
                n[i][j] += r[i] * r[j];
            }
            n[i][5] += r[i];
        }
    }
    // Gaussian elimination with partial pivoting.
    for c in 0..5 {
        let p = (c..5)
            .max_by(|&a, &b| n[a][c].abs().total_cmp(&n[b][c].abs()))
            .unwrap();
        n.swap(c, p);
        let pivot = n[c];
        for (r, row) in n.iter_mut().enumerate() {
            if r != c {
                let f = row[c] / pivot[c];
                for (x, p) in row.iter_mut().zip(pivot.iter()).skip(c) {
                    *x -= f * p;
                }
            }
        }
    }
    let q: [f64; 5] = std::array::from_fn(|i| n[i][5] / n[i][i]);
    let res = pts
        .iter()
        .map(|&(x, y)| {
            (q[0] * x * x + q[1] * x * y + q[2] * y * y + q[3] * x + q[4] * y - 1.0).abs()
        })
        .fold(0.0, f64::max);
    (q, res)
}

fn trajectory_fmu() -> PathBuf {
    // PULSR_FMU_DIR, else $CARGO_TARGET_DIR/fmus, else target/fmus (as scripts/build-fmus)
    let p = std::env::var_os("PULSR_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .map(|t| if t.is_absolute() { t } else { repo().join(t) })
                .unwrap_or_else(|| repo().join("target"))
                .join("fmus")
        })
        .join("trajectory.fmu");
    assert!(
        p.is_file(),
        "{} does not exist: run scripts/build-fmus first",
        p.display()
    );
    p
}

/// `pulsr-sim run` on examples/trajectory.json (the trajectory FMU alone) writes the
/// paper's ellipse: every point on one conic, an ellipse of eccentricity 0.94, traversed at
/// constant speed.
#[test]
fn run_trajectory_example_writes_the_ellipse() {
    let fmu = trajectory_fmu();
    let dir = tempfile::tempdir().unwrap();
    // The example refers to ../target/fmus; rewrite the path when PULSR_FMU_DIR is set.
    let mut desc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("examples/trajectory.json")).unwrap(),
    )
    .unwrap();
    desc["fmus"][0]["path"] = serde_json::Value::String(fmu.to_string_lossy().into_owned());
    let sys = dir.path().join("trajectory.json");
    std::fs::write(&sys, serde_json::to_string(&desc).unwrap()).unwrap();
    let out = dir.path().join("out");
    let o = pulsr_sim()
        .args(["run", "--system"])
        .arg(&sys)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.join("results.csv"));
    assert_eq!(header[0], "time");
    assert_eq!(header[1..3], ["trajectory.target_x", "trajectory.target_y"]);
    assert_eq!(rows.len(), 5001);
    assert_eq!(rows[5000][0], 5.0);
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r[1], r[2])).collect();
    let (q, res) = fit_conic(&pts);
    assert!(res < 1e-8, "points are not on one conic (residual {res})");
    let (a, b, c) = (q[0], q[1] / 2.0, q[2]);
    assert!(a * c - b * b > 0.0, "conic is not an ellipse: {q:?}");
    let mean = (a + c) / 2.0;
    let dev = (((a - c) / 2.0).powi(2) + b * b).sqrt();
    // Both eigenvalues share the sign of the form (negative when the origin is outside).
    let (l_small, l_big) = ((mean.abs() - dev), (mean.abs() + dev));
    let ecc = (1.0 - l_small / l_big).sqrt();
    assert!((ecc - 0.94).abs() < 1e-6, "eccentricity {ecc}");
    let speeds: Vec<f64> = rows.iter().map(|r| r[3].hypot(r[4])).collect();
    let m = speeds.iter().sum::<f64>() / speeds.len() as f64;
    assert!(
        speeds.iter().all(|s| (s - m).abs() < 1e-6 * m),
        "speed not constant"
    );
    // Same numbers in-process.
    let out2 = dir.path().join("out2");
    let o = pulsr_sim()
        .args(["run", "--in-process", "--quiet", "--system"])
        .arg(&sys)
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fmi = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let in_proc = std::fs::read_to_string(out2.join("results.csv")).unwrap();
    for (n, (a, b)) in fmi.lines().zip(in_proc.lines()).enumerate() {
        assert_eq!(a, b, "line {n} differs between FMI and --in-process");
    }
    assert_eq!(fmi.lines().count(), in_proc.lines().count());
}
