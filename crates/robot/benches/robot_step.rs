//! One 1 ms communication step of the robot with each built-in law (impedance FML and TC,
//! admittance, assist-as-needed, path, PD) and in external mode (fixed torques: the plant,
//! drives and sensors alone), strap attached to a hand moving on a circle, default 4
//! sub-steps, one control sample per step.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    ControlMode, HandState, ImpedanceMode, PulsrConfig, PulsrSystem, Reference, StepInputs,
};

fn bench(c: &mut Criterion) {
    for (name, control) in [
        ("fml", ControlMode::Impedance(ImpedanceMode::Fml)),
        ("tc", ControlMode::Impedance(ImpedanceMode::Tc)),
        ("admittance", ControlMode::Admittance),
        ("aan", ControlMode::AssistAsNeeded),
        ("path", ControlMode::Path),
        ("pd", ControlMode::Pd),
        ("external", ControlMode::External),
    ] {
        let mut cfg = PulsrConfig {
            control,
            ..Default::default()
        };
        cfg.laws.aan.path.centre = ELLIPSE_CENTRE;
        cfg.laws.path.path.centre = ELLIPSE_CENTRE;
        let mut sys = PulsrSystem::new(cfg).unwrap();
        let hand = HandState {
            pos: ELLIPSE_CENTRE,
            vel: [0.0; 2],
        };
        let reference = Reference {
            pos: ELLIPSE_CENTRE,
            ..Default::default()
        };
        sys.initialize(0.0, hand, reference).unwrap();
        let h = 1e-3;
        let mut k = 0u64;
        c.bench_function(&format!("robot_step_1ms_{name}"), |b| {
            b.iter(|| {
                k += 1;
                let t = k as f64 * h;
                let w = std::f64::consts::TAU / 5.0;
                let (s, co) = (w * t).sin_cos();
                let pos = [ELLIPSE_CENTRE[0] + 0.03 * co, ELLIPSE_CENTRE[1] + 0.03 * s];
                let vel = [-0.03 * w * s, 0.03 * w * co];
                let inp = StepInputs {
                    hand: HandState { pos, vel },
                    reference: Reference {
                        pos,
                        vel,
                        acc: [
                            -w * w * (pos[0] - ELLIPSE_CENTRE[0]),
                            -w * w * (pos[1] - ELLIPSE_CENTRE[1]),
                        ],
                    },
                    ..Default::default()
                };
                sys.step(h, black_box(&inp)).unwrap();
                black_box(sys.outputs().force_hand)
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
