//! Co-simulation coupling of the robot with a point-mass "hand" stepped Gauss-Seidel at
//! 1 ms (hand first with the force the robot last reported, then the robot with the new
//! hand state), against a reference run at 10 us communication steps. With the
//! mean-impulse force (action = reaction across the step) the coupled system is stable and
//! accurate for strap stiffness 3e3..1e5 N/m; the force recomputed after the robot's update
//! is worse.
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    ControlMode, ForceOutput, HandState, ImpedanceMode, PulsrConfig, PulsrSystem, Reference,
    StepInputs, StrapParams,
};

const HAND_MASS: f64 = 2.0;
/// The arm's own postural stiffness (N/m) and damping (N s/m) around the start point.
const HAND_STIFFNESS: f64 = 200.0;
const HAND_DAMPING: f64 = 10.0;

/// The subject's own force on the hand (N): smooth, 6 N peak, two frequencies per axis.
fn user_force(t: f64) -> [f64; 2] {
    let w = std::f64::consts::TAU;
    [
        4.0 * (w * 0.7 * t).sin() + 2.0 * (w * 1.9 * t).sin(),
        4.0 * (w * 0.5 * t + 1.0).sin() + 2.0 * (w * 1.3 * t).cos(),
    ]
}

/// Runs 3 s; returns the hand trajectory sampled every 1 ms (or None if it blew up).
fn run(
    k: f64,
    c: f64,
    h: f64,
    mode: ControlMode,
    force_output: ForceOutput,
) -> Option<Vec<[f64; 2]>> {
    let cfg = PulsrConfig {
        control: mode,
        strap: StrapParams {
            stiffness: k,
            damping: c,
            attached: true,
        },
        force_output,
        ..Default::default()
    };
    let mut robot = PulsrSystem::new(cfg).unwrap();
    let mut hand = HandState {
        pos: ELLIPSE_CENTRE,
        vel: [0.0; 2],
    };
    robot
        .initialize(
            0.0,
            hand,
            Reference {
                pos: ELLIPSE_CENTRE,
                ..Default::default()
            },
        )
        .unwrap();
    let n = (3.0 / h).round() as usize;
    let every = (1e-3 / h).round() as usize;
    let mut out = Vec::with_capacity(3001);
    for step in 0..n {
        let t = step as f64 * h;
        // predictor: the hand steps with the force the robot reported (exact for a constant force)
        let fu = user_force(t);
        let fr = robot.outputs().force_hand;
        for i in 0..2 {
            let fa =
                -HAND_STIFFNESS * (hand.pos[i] - ELLIPSE_CENTRE[i]) - HAND_DAMPING * hand.vel[i];
            let a = (fu[i] + fr[i] + fa) / HAND_MASS;
            hand.pos[i] += h * hand.vel[i] + 0.5 * h * h * a;
            hand.vel[i] += h * a;
        }
        // corrector: the robot steps with the new hand state
        robot
            .step(
                h,
                &StepInputs {
                    hand,
                    reference: Reference {
                        pos: ELLIPSE_CENTRE,
                        ..Default::default()
                    },
                    ..Default::default()
                },
            )
            .ok()?;
        if (step + 1) % every == 0 {
            if !(hand.pos[0].is_finite() && hand.pos[1].is_finite())
                || (hand.pos[0] - ELLIPSE_CENTRE[0]).hypot(hand.pos[1] - ELLIPSE_CENTRE[1]) > 0.2
            {
                return None;
            }
            out.push(hand.pos);
        }
    }
    Some(out)
}

fn max_dev(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .fold(0.0, f64::max)
}

fn amplitude(a: &[[f64; 2]]) -> f64 {
    a.iter()
        .map(|p| (p[0] - ELLIPSE_CENTRE[0]).hypot(p[1] - ELLIPSE_CENTRE[1]))
        .fold(0.0, f64::max)
}

#[test]
fn mean_impulse_coupling_is_stable_and_accurate_from_3e3_to_1e5_n_per_m() {
    for mode in [
        ControlMode::External,
        ControlMode::Impedance(ImpedanceMode::Fml),
    ] {
        for k in [3e3, 1e4, 3e4, 1e5] {
            // strap damping at a fixed damping ratio of 0.3 against the 1.5 kg load
            // (40 N s/m at 3e3 N/m, 232 N s/m at 1e5 N/m)
            let c = 2.0 * 0.3 * (k * 1.5f64).sqrt();
            let reference =
                run(k, c, 1e-5, mode, ForceOutput::MeanImpulse).expect("reference run stable");
            let good = run(k, c, 1e-3, mode, ForceOutput::MeanImpulse)
                .expect("mean-impulse coupling must be stable");
            let dev = max_dev(&good, &reference);
            let amp = amplitude(&reference);
            let bad = run(k, c, 1e-3, mode, ForceOutput::RecomputedAtEnd);
            let bad_dev = bad.as_ref().map(|b| max_dev(b, &reference));
            eprintln!(
                "{mode:?} k = {k:>6}, c = {c:.0}: hand amplitude {:.1} mm; mean-impulse max deviation {:.4} mm; recomputed {}",
                amp * 1e3,
                dev * 1e3,
                bad_dev.map_or("UNSTABLE".to_string(), |d| format!("{:.4} mm", d * 1e3))
            );
            assert!(amp > 0.005, "the hand must move");
            assert!(dev < 0.2e-3, "deviation {dev} at k = {k}");
            // on the passive robot the recomputed force is clearly worse (1.4x at 3e3 to
            // 2.1x at 1e5 N/m); under FML the controller's force feedback dominates and the
            // two are alike, so only the passive case is asserted
            if mode == ControlMode::External {
                let bd = bad_dev.unwrap_or(f64::INFINITY);
                assert!(
                    bd > 1.3 * dev,
                    "the recomputed force should be worse at k = {k}"
                );
            }
        }
    }
}

#[test]
fn fixed_strap_damping_limit() {
    // With the default 40 N s/m held fixed the explicit force exchange adds a negative
    // damping of about k h (the hand uses a force one step old): stable at 3e4 N/m,
    // unstable at 1e5 N/m. Stiff straps need damping that grows with sqrt(k).
    let m = ControlMode::External;
    assert!(run(3e4, 40.0, 1e-3, m, ForceOutput::MeanImpulse).is_some());
    assert!(run(1e5, 40.0, 1e-3, m, ForceOutput::MeanImpulse).is_none());
}
