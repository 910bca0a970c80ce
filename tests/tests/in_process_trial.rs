//! One paper trial with the models in-process (Backend::InProcess, the experiment's
//! --in-process path) against the same trial through the packaged FMUs: the adapters are the
//! same code and the master makes the same calls, so the trajectories must agree to 1e-12
//! (they are expected bit for bit).

mod common;

use pulsr_experiment::trial::{self, Models};
use pulsr_master::Recording;

fn run(models: &Models, laps: f64) -> Recording {
    let desc = trial::system(&common::trial(laps), models);
    let mut sim = trial::loader(models)
        .build(&desc)
        .expect("the trial builds");
    sim.run().expect("the trial runs");
    sim.into_recording()
}

#[test]
fn in_process_trial_equals_the_trial_through_the_fmus() {
    let fmi = run(&Models::Fmus(common::fmu_dir()), 1.0);
    let inproc = run(&Models::InProcess, 1.0);
    assert_eq!(fmi.names(), inproc.names());
    assert_eq!(fmi.len(), inproc.len());
    assert_eq!(fmi.len(), 5001);
    assert!(common::extent(&fmi, "arm.hand_y") > 0.15);
    assert!(common::extent(&fmi, "arm.hand_x") > 0.05);

    let hand = ["arm.hand_x", "arm.hand_y"]
        .map(|n| common::max_abs_diff(&fmi, &inproc, n))
        .into_iter()
        .fold(0.0, f64::max);
    assert!(
        hand <= 1e-12,
        "in-process hand differs from FMI by up to {hand:e} m"
    );
    let mut all = 0.0f64;
    let mut identical = 0;
    for n in fmi.names() {
        all = all.max(common::max_abs_diff(&fmi, &inproc, n));
        let (a, b) = (fmi.column(n).unwrap(), inproc.column(n).unwrap());
        identical += usize::from(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    for i in 0..fmi.len() {
        assert_eq!(fmi.row(i)[0].to_bits(), inproc.row(i)[0].to_bits());
    }
    println!(
        "in-process vs FMI: max |hand difference| {hand:e} m; max over all {} columns {all:e}; {identical} columns bit-identical",
        fmi.names().len()
    );
}
