//! Energy: conserved with no torque, friction or strap (to integration accuracy); with
//! torque and friction the motor work equals the change of kinetic energy plus the
//! friction dissipation, less the work of the end stops.
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    ControlMode, EndStops, JointState, PulsrConfig, PulsrSystem, RobotParams, StepInputs,
    StrapParams,
};

fn free_system(max_substep: f64, friction: bool) -> PulsrSystem {
    let mut robot = RobotParams::paper();
    if !friction {
        robot.viscous = [0.0; 2];
        robot.coulomb = [0.0; 2];
        // the free linkage spins through its angle limits: no (damped) end stops
        robot.end_stops = EndStops {
            stiffness: 0.0,
            damping: 0.0,
        };
    }
    let cfg = PulsrConfig {
        robot,
        control: ControlMode::External,
        strap: StrapParams {
            attached: false,
            ..Default::default()
        },
        max_substep,
        ..Default::default()
    };
    let mut sys = PulsrSystem::new(cfg).unwrap();
    let q = sys.config().robot.geometry.inverse(ELLIPSE_CENTRE).unwrap();
    sys.set_state(0.0, JointState { q, qd: [1.5, -2.0] });
    sys
}

fn energy_error(max_substep: f64) -> f64 {
    let mut sys = free_system(max_substep, false);
    let e0 = sys.plant().kinetic_energy();
    let mut worst: f64 = 0.0;
    for _ in 0..3000 {
        sys.step(1e-3, &StepInputs::default()).unwrap();
        worst = worst.max((sys.plant().kinetic_energy() - e0).abs() / e0);
    }
    worst
}

#[test]
fn energy_is_conserved_without_torque_friction_or_strap() {
    let e1 = energy_error(2.5e-4);
    let e2 = energy_error(1.25e-4);
    eprintln!("relative energy error over 3 s: {e1:.3e} (0.25 ms), {e2:.3e} (0.125 ms)");
    assert!(e1 < 2e-3, "{e1}");
    // first-order symplectic scheme: halving the step halves the (bounded) error
    assert!(e2 < 0.6 * e1 && e2 > 0.4 * e1, "{e1} {e2}");
}

#[test]
fn motor_work_equals_kinetic_energy_change_plus_friction_loss() {
    for hs in [2.5e-4, 1.25e-4] {
        let mut sys = free_system(hs, true);
        sys.set_state(
            0.0,
            JointState {
                q: sys.state().q,
                qd: [0.0; 2],
            },
        );
        let e0 = sys.plant().kinetic_energy();
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let inp = StepInputs {
                tau_external: [3.0 * (6.0 * t).sin(), 2.0 * (4.0 * t + 1.0).cos()],
                ..Default::default()
            };
            sys.step(1e-3, &inp).unwrap();
        }
        let led = sys.energy().expect("the ledger is kept by default");
        let de = sys.plant().kinetic_energy() - e0;
        let balance = led.motor_work - led.friction_loss + led.end_stop_work - de;
        eprintln!(
            "hs {hs}: motor work {:.5} J, friction {:.5} J, end stops {:.5} J, dKE {de:.5} J, imbalance {balance:.2e} J",
            led.motor_work, led.friction_loss, led.end_stop_work
        );
        assert!(led.friction_loss > 0.01 * led.motor_work.abs());
        assert!(balance.abs() < 5e-4 * led.motor_work.abs(), "{balance}");
    }
}

/// The ledger is bookkeeping: without it (as in the FMU) the motion, the outputs and the
/// state are the same bit for bit, under the built-in law with the strap on a moving hand.
#[test]
fn switching_the_ledger_off_changes_no_result() {
    let mut on = PulsrSystem::new(PulsrConfig::default()).unwrap();
    let mut off = on.clone();
    off.set_energy_ledger(false);
    assert!(off.energy().is_none());
    let w = std::f64::consts::TAU / 5.0;
    let input = |t: f64| {
        let (s, c) = (w * t).sin_cos();
        let pos = [ELLIPSE_CENTRE[0] + 0.04 * c, ELLIPSE_CENTRE[1] + 0.03 * s];
        let vel = [-0.04 * w * s, 0.03 * w * c];
        StepInputs {
            hand: pulsr_robot::HandState { pos, vel },
            reference: pulsr_robot::Reference {
                pos,
                vel,
                acc: [-w * w * 0.04 * c, -w * w * 0.03 * s],
            },
            ..Default::default()
        }
    };
    let i0 = input(0.0);
    for sys in [&mut on, &mut off] {
        sys.initialize(0.0, i0.hand, i0.reference).unwrap();
    }
    for k in 1..=3000 {
        let inp = input(k as f64 * 1e-3);
        on.step(1e-3, &inp).unwrap();
        off.step(1e-3, &inp).unwrap();
        assert_eq!(on.outputs(), off.outputs(), "step {k}");
        let (a, b) = (on.state(), off.state());
        let bits = |s: JointState| [s.q, s.qd].map(|v| v.map(f64::to_bits));
        assert_eq!(bits(a), bits(b), "step {k}");
    }
    let led = on.energy().unwrap();
    assert!(led.motor_work != 0.0 && led.friction_loss > 0.0);
    assert!(off.energy().is_none());
    // switched on again, it starts from zero
    off.set_energy_ledger(true);
    assert_eq!(off.energy(), Some(Default::default()));
}
