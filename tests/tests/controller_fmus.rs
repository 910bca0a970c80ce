//! A law built into pulsr.fmu and the same law as a standalone controller FMU
//! (controller-NAME.fmu with pulsr.fmu in external mode) give the same trial, bit for bit,
//! with the virtual human in the loop; and the in-process twin of the controller FMU too.

mod common;

use pulsr_experiment::controller::ControllerChoice;
use pulsr_experiment::trial::{self, Models};
use pulsr_master::Recording;

fn run(law: ControllerChoice, models: &Models) -> Recording {
    let mut spec = common::trial(1.0);
    spec.subject = "weakness-moderate".into();
    spec.controller = Some(law);
    let mut loader = trial::loader(models);
    let path = trial::planned_path().unwrap();
    let out = trial::run_trial(&spec, models, &mut loader, &path).unwrap();
    assert_eq!(
        out.record.controller.as_deref(),
        Some(spec.controller.as_ref().unwrap().label().as_str())
    );
    out.trace
}

fn same_trajectory(law: &str) {
    let dir = common::fmu_dir();
    let fmus = Models::Fmus(dir.clone());
    let builtin = run(ControllerChoice::Builtin(law.into()), &fmus);
    let standalone = dir.join(format!("controller-{law}.fmu"));
    let external = run(ControllerChoice::Fmu(standalone.clone()), &fmus);
    // In-process: pulsr's built-in law and the controller FMU's registered twin. (FMI vs
    // in-process identity is tests/tests/in_process_trial.rs's subject; comparing like with
    // like keeps this test independent of whether the FMUs were rebuilt.)
    let builtin_ip = run(ControllerChoice::Builtin(law.into()), &Models::InProcess);
    let twin = run(ControllerChoice::Fmu(standalone), &Models::InProcess);
    assert!(
        common::extent(&builtin, "arm.hand_y") > 0.2,
        "the hand must travel"
    );
    for name in [
        "arm.hand_x",
        "arm.hand_y",
        "pulsr.tau1_applied",
        "pulsr.tau2_applied",
        "pulsr.force_hand_x",
    ] {
        let d = common::max_abs_diff(&builtin, &external, name);
        assert_eq!(
            d, 0.0,
            "{law}: {name} differs by {d} between built-in and controller FMU"
        );
        let d = common::max_abs_diff(&builtin_ip, &twin, name);
        assert_eq!(
            d, 0.0,
            "{law}: {name} differs by {d} between built-in and in-process twin"
        );
    }
}

#[test]
fn pd_builtin_and_standalone_fmu_agree_bit_for_bit() {
    same_trajectory("pd");
}

#[test]
fn admittance_builtin_and_standalone_fmu_agree_bit_for_bit() {
    same_trajectory("admittance");
}
