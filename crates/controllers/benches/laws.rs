//! One controller update (one 1 ms control period) of each law on its own, on a sample of
//! B moving on a circle, encoder-quantised, as the robot would give it.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use pulsr_controllers::{
    AanGains, AdmittanceController, AdmittanceGains, AssistAsNeededController, Controller,
    ControllerInput, EllipsePath, EstimatorGains, Geometry, ImpedanceController, ImpedanceGains,
    ImpedanceMode, LumpedDynamics, PathController, PathGains, PdController, PdGains, Reference,
    RobotModel,
};

fn model() -> RobotModel {
    // the paper robot's lumped parameters (pulsr-robot RobotParams::paper(), rounded)
    RobotModel {
        geometry: Geometry::paper(),
        dynamics: LumpedDynamics {
            a11: 0.27,
            a22: 0.52,
            b: 0.17,
            viscous: [0.05; 2],
            coulomb: [0.2; 2],
            coulomb_width: 0.02,
        },
    }
}

fn bench(c: &mut Criterion) {
    let centre = [-0.35, 0.45];
    let path = EllipsePath {
        centre,
        ..Default::default()
    };
    let est = EstimatorGains::default();
    let laws: Vec<(&str, Box<dyn Controller>)> = vec![
        (
            "impedance_tc",
            Box::new(
                ImpedanceController::new(model(), ImpedanceMode::Tc, ImpedanceGains::paper())
                    .unwrap(),
            ),
        ),
        (
            "admittance",
            Box::new(AdmittanceController::new(model(), est, AdmittanceGains::default()).unwrap()),
        ),
        (
            "aan",
            Box::new(
                AssistAsNeededController::new(
                    model(),
                    est,
                    AanGains {
                        path,
                        ..Default::default()
                    },
                )
                .unwrap(),
            ),
        ),
        (
            "path",
            Box::new(
                PathController::new(
                    model(),
                    est,
                    PathGains {
                        path,
                        ..Default::default()
                    },
                )
                .unwrap(),
            ),
        ),
        (
            "pd",
            Box::new(PdController::new(model(), est, PdGains::default()).unwrap()),
        ),
    ];
    let g = Geometry::paper();
    let res = std::f64::consts::TAU / 2400.0;
    for (name, mut law) in laws {
        let mut k = 0u64;
        c.bench_function(&format!("controller_update_{name}"), |b| {
            b.iter(|| {
                k += 1;
                let t = k as f64 * 1e-3;
                let w = std::f64::consts::TAU / 5.0;
                let (s, co) = (w * t).sin_cos();
                let pos = [centre[0] + 0.03 * co, centre[1] + 0.1 * s];
                let q = g.inverse(pos).unwrap_or([0.0, 1.9]);
                let inp = ControllerInput {
                    time: t,
                    theta: [(q[0] / res).floor() * res, (q[1] / res).floor() * res],
                    omega: [0.1, -0.1],
                    force: [1.0, -0.5, 0.0],
                    reference: Reference {
                        pos: [pos[0] + 0.002, pos[1]],
                        vel: [-0.03 * w * s, 0.1 * w * co],
                        acc: [0.0; 2],
                    },
                };
                black_box(law.update(black_box(&inp), 1e-3))
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
