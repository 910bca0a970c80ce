//! scripts/fmpy_master.py (fmpy as the co-simulation master) against the Rust master over the
//! same packaged FMUs: one paper trial, the same system-description JSON, Gauss-Seidel in the
//! same order and on the same time grid. The call sequences match, so the hand trajectory
//! must agree to 1e-9 m at every recorded point (it is expected bit for bit).

mod common;

use pulsr_experiment::trial::{self, Models};
use std::process::Command;

/// Parses the CSV the fmpy master writes: header, then rows of numbers.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| {
                    x.parse::<f64>()
                        .unwrap_or_else(|e| panic!("bad number {x:?}: {e}"))
                })
                .collect::<Vec<f64>>()
        })
        .collect();
    (header, rows)
}

#[test]
fn fmpy_master_reproduces_the_rust_masters_hand_trajectory() {
    let python = common::python_with_fmpy();
    let models = Models::Fmus(common::fmu_dir());
    let spec = common::trial(1.0);
    let desc = trial::system(&spec, &models);

    // Rust master through FMI.
    let mut sim = trial::loader(&models)
        .build(&desc)
        .expect("the trial builds");
    sim.run().expect("the trial runs");
    let rust = sim.into_recording();

    // fmpy master on the same description.
    let dir = tempfile::tempdir().expect("temp dir");
    let json = dir.path().join("system.json");
    let csv = dir.path().join("fmpy.csv");
    std::fs::write(&json, desc.to_json()).expect("write system.json");
    let out = Command::new(&python)
        .arg(common::root().join("scripts/fmpy_master.py"))
        .arg("--system")
        .arg(&json)
        .arg("--out")
        .arg(&csv)
        .output()
        .expect("running scripts/fmpy_master.py");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "scripts/fmpy_master.py failed:\n{stdout}\n{stderr}"
    );
    println!("{stdout}");
    let (header, rows) = read_csv(&csv);

    assert_eq!(header[0], "time");
    assert_eq!(&header[1..], rust.names(), "recorded columns differ");
    assert_eq!(rows.len(), rust.len(), "recorded row counts differ");
    assert_eq!(
        rows.len(),
        5001,
        "1 lap of 5 s at 1 ms plus the initial row"
    );
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(
            row[0].to_bits(),
            rust.row(i)[0].to_bits(),
            "row {i}: communication points differ ({} vs {})",
            row[0],
            rust.row(i)[0]
        );
    }

    // The hand must travel the ellipse (about 0.22 m by 0.075 m) for the check to mean anything.
    assert!(common::extent(&rust, "arm.hand_y") > 0.15);
    assert!(common::extent(&rust, "arm.hand_x") > 0.05);

    let mut hand_max = 0.0f64;
    for name in ["arm.hand_x", "arm.hand_y"] {
        let j = header.iter().position(|h| h == name).expect("column");
        for (i, row) in rows.iter().enumerate() {
            let d = (row[j] - rust.row(i)[j]).abs();
            assert!(
                d <= 1e-9,
                "{name} at t = {} s: fmpy {} vs Rust {} (|d| = {d:e} m)",
                row[0],
                row[j],
                rust.row(i)[j]
            );
            hand_max = hand_max.max(d);
        }
    }
    let mut all_max = 0.0f64;
    let mut identical = 0;
    for j in 1..header.len() {
        let m = rows
            .iter()
            .enumerate()
            .map(|(i, r)| (r[j] - rust.row(i)[j]).abs())
            .fold(0.0, f64::max);
        let same = rows
            .iter()
            .enumerate()
            .all(|(i, r)| r[j].to_bits() == rust.row(i)[j].to_bits());
        identical += usize::from(same);
        all_max = all_max.max(m);
    }
    println!(
        "fmpy vs Rust master: max |hand difference| {hand_max:e} m; max over all {} columns {all_max:e}; {identical} columns bit-identical",
        header.len() - 1
    );
}
