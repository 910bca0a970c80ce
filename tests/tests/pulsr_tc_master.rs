//! pulsr.fmu with trajectory.fmu under the Rust master, no arm (strap detached): TC tracks
//! the paper's ellipse. With the load fed forward along the reference (tc_feedforward = 1)
//! the error decays as the second-order system of the gains and tracking is sub-millimetre;
//! with the default (no feed-forward: TC renders the FML load plus the spring-damper, for a
//! subject who pushes the load) the robot alone lags by about B_d v / K_K.

mod common;

use pulsr_master::{AlgorithmSpec, Loader, SystemDescription, UnitSpec};

fn run(feedforward: f64) -> (f64, f64) {
    let dir = common::fmu_dir();
    let mut desc = SystemDescription::new(1e-3, 10.0)
        .unit(
            UnitSpec::fmu("trajectory", dir.join("trajectory.fmu"))
                .param("centre_x", -0.35)
                .param("centre_y", 0.45),
        )
        .unit(
            UnitSpec::fmu("pulsr", dir.join("pulsr.fmu"))
                .param("controller_mode", "tc")
                .param("strap_attached", false)
                .param("tc_feedforward", feedforward),
        );
    for v in ["x", "y", "vx", "vy", "ax", "ay"] {
        desc = desc.connect(
            &format!("trajectory.target_{v}"),
            &format!("pulsr.target_{v}"),
        );
    }
    desc.algorithm = AlgorithmSpec::GaussSeidel {
        order: vec!["trajectory".into(), "pulsr".into()],
    };
    desc.record = [
        "trajectory.target_x",
        "trajectory.target_y",
        "pulsr.ee_x",
        "pulsr.ee_y",
    ]
    .map(String::from)
    .to_vec();
    let mut sim = Loader::new().build(&desc).expect("system builds");
    sim.run().expect("runs");
    let r = sim.recording();
    let c = |n: &str| r.column(n).unwrap();
    let (tx, ty, ex, ey) = (
        c("trajectory.target_x"),
        c("trajectory.target_y"),
        c("pulsr.ee_x"),
        c("pulsr.ee_y"),
    );
    // after the first second (the start transient)
    let errs: Vec<f64> = (1000..tx.len())
        .map(|i| (ex[i] - tx[i]).hypot(ey[i] - ty[i]))
        .collect();
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    let max = errs.iter().cloned().fold(0.0, f64::max);
    (rms, max)
}

#[test]
fn tc_tracks_the_ellipse_under_the_master_without_an_arm() {
    let (rms1, max1) = run(1.0);
    eprintln!(
        "TC, feed-forward 1: RMS {:.3} mm, max {:.3} mm",
        rms1 * 1e3,
        max1 * 1e3
    );
    assert!(rms1 < 0.5e-3 && max1 < 1.5e-3, "rms {rms1} max {max1}");

    let (rms0, max0) = run(0.0);
    eprintln!(
        "TC, feed-forward 0: RMS {:.3} mm, max {:.3} mm",
        rms0 * 1e3,
        max0 * 1e3
    );
    // Lag of the damping load against the spring: B_d v / K_K with B_d = 30 N s/m, K_K =
    // 600 N/m and the ellipse's speed (perimeter 0.484 m in 5 s: 0.097 m/s) is 4.8 mm; the
    // reference damping adds its own share of the error dynamics but not of the lag.
    let lag = 30.0 * 0.484 / 5.0 / 600.0;
    assert!(
        (rms0 - lag).abs() < 0.25 * lag,
        "rms {rms0} against the predicted lag {lag}"
    );
    assert!(max0 < 2.0 * lag);
}
