//! Cost of the virtual arm: one 1 ms communication step (averaged over the 5 ms control cycle),
//! one 5 ms control interval, and the pieces (16 implicit fibre steps, one static optimisation).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use pulsr_arm::muscle;
use pulsr_arm::static_opt::StaticOptimizer;
use pulsr_arm::task::Ellipse;
use pulsr_arm::{ArmModel, Subject, VirtualArm, DEFAULT_SHOULDER, ELLIPSE_CENTRE_FROM_SHOULDER};

fn arm(subject: Subject) -> (VirtualArm, Ellipse) {
    let mut m = ArmModel::default_model();
    m.skeleton.shoulder = DEFAULT_SHOULDER;
    let e = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    let mut a = VirtualArm::new(m, subject.params(), 1).unwrap();
    a.initialize(0.0, e.target(0.0), [0.0; 2], 0.0);
    (a, e)
}

fn bench(c: &mut Criterion) {
    for s in [Subject::Unimpaired, Subject::Spasticity] {
        let (mut a, e) = arm(s);
        // Targets precomputed for a 5 s lap so the bench times the arm alone.
        let targets: Vec<_> = (0..5000).map(|k| e.target(k as f64 * 1e-3)).collect();
        let mut k = 0usize;
        c.bench_function(&format!("arm {} 1 ms communication step", s.name()), |b| {
            b.iter(|| {
                a.set_inputs(targets[k % 5000], [0.0; 2], 0.0);
                a.step(black_box(1e-3));
                k += 1;
            })
        });
    }
    let (mut a, e) = arm(Subject::Unimpaired);
    let targets: Vec<_> = (0..1000).map(|k| e.target(k as f64 * 5e-3)).collect();
    let mut k = 0usize;
    c.bench_function(
        "arm unimpaired 5 ms control interval (5 steps + 1 tick)",
        |b| {
            b.iter(|| {
                a.set_inputs(targets[k % 1000], [0.0; 2], 0.0);
                for _ in 0..5 {
                    a.step(black_box(1e-3));
                }
                k += 1;
            })
        },
    );

    let m = ArmModel::default_model();
    let q = m.reference_posture;
    let lens: Vec<f64> = m.paths.iter().map(|p| p.length(q)).collect();
    let mut xs: Vec<f64> = m
        .consts
        .iter()
        .zip(&lens)
        .map(|(c, l)| muscle::equilibrium_fibre_length(c, 0.05, 1.0, *l, 0.0).x)
        .collect();
    let mut t = 0.0f64;
    c.bench_function("16 implicit fibre steps (1 ms, moving arm)", |b| {
        b.iter(|| {
            t += 1e-3;
            let dl = 2e-3 * (6.0 * t).sin();
            for i in 0..xs.len() {
                let s = muscle::implicit_fibre_step(
                    &m.consts[i],
                    0.05,
                    1.0,
                    lens[i] + dl,
                    xs[i],
                    xs[i],
                    1e-3,
                );
                xs[i] = black_box(s.x);
            }
        })
    });
    let cols: Vec<[f64; 2]> = m
        .paths
        .iter()
        .zip(&m.consts)
        .map(|(p, c)| {
            let r = p.moment_arms(q);
            let (fa, _) = muscle::fibre_force_split(c, 1.0, 1.0, 0.0);
            [r[0] * fa, r[1] * fa]
        })
        .collect();
    let n = cols.len();
    let (lb, ub) = (vec![0.02; n], vec![1.0; n]);
    let mut act = vec![0.0; n];
    let mut so = StaticOptimizer::default();
    let mut j = 0.0f64;
    c.bench_function("static optimisation, 16 muscles (warm start)", |b| {
        b.iter(|| {
            j += 0.01;
            let r = so.solve(&cols, [1.5 * j.sin(), 0.8 * j.cos()], &lb, &ub, &mut act);
            black_box(r.iterations)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
