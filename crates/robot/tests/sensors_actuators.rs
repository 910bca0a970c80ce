//! Through the whole system: a command above 35 N m is clipped and flagged; the encoder
//! readings move in steps of 2 pi / 2400 rad.
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    ControlMode, HandState, PulsrConfig, PulsrSystem, Reference, StepInputs, StrapParams,
};

fn external() -> PulsrSystem {
    let cfg = PulsrConfig {
        control: ControlMode::External,
        strap: StrapParams {
            attached: false,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut sys = PulsrSystem::new(cfg).unwrap();
    sys.initialize(
        0.0,
        HandState::default(),
        Reference {
            pos: ELLIPSE_CENTRE,
            ..Default::default()
        },
    )
    .unwrap();
    sys
}

#[test]
fn torque_above_peak_is_clipped_and_flagged() {
    let mut sys = external();
    sys.step(
        1e-3,
        &StepInputs {
            tau_external: [40.0, -20.0],
            ..Default::default()
        },
    )
    .unwrap();
    let o = sys.outputs();
    assert_eq!(o.tau_cmd, [40.0, -20.0]);
    assert_eq!(o.tau_applied, [35.0, -20.0]);
    assert_eq!(o.saturated, [true, false]);
    sys.step(
        1e-3,
        &StepInputs {
            tau_external: [1.0, -36.0],
            ..Default::default()
        },
    )
    .unwrap();
    let o = sys.outputs();
    assert_eq!(o.tau_applied, [1.0, -35.0]);
    assert_eq!(o.saturated, [false, true]);
    // the clipped torque is what moved the robot: compare with a run commanded exactly 35
    let mut a = external();
    let mut b = external();
    a.step(
        1e-3,
        &StepInputs {
            tau_external: [80.0, 0.0],
            ..Default::default()
        },
    )
    .unwrap();
    b.step(
        1e-3,
        &StepInputs {
            tau_external: [35.0, 0.0],
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(a.state(), b.state());
}

#[test]
fn encoder_quantisation_is_visible() {
    let mut sys = external();
    let res = std::f64::consts::TAU / 2400.0;
    let mut seen = std::collections::BTreeSet::new();
    for _ in 0..300 {
        sys.step(
            1e-3,
            &StepInputs {
                tau_external: [0.5, 0.0],
                ..Default::default()
            },
        )
        .unwrap();
        let o = sys.outputs();
        let err = o.encoder_theta[0] - o.theta[0];
        assert!(err.abs() <= 0.5 * res + 1e-12);
        assert!((o.encoder_theta[0] - o.encoder_count[0] as f64 * res).abs() < 1e-15);
        seen.insert(o.encoder_count[0]);
    }
    let first = *seen.iter().next().unwrap();
    let last = *seen.iter().last().unwrap();
    // every count passed, one at a time: consecutive integers
    assert!(last - first >= 5, "the motion must span several counts");
    assert_eq!(seen.len() as i64, last - first + 1);
}
