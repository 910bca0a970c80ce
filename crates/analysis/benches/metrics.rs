//! Cost of the trial metrics on a 10 s trial sampled at 1 kHz (10 001 samples): the hand
//! runs round the paper-like ellipse (e = 0.94, semi-major axis 100 mm, period 5 s) with a
//! lag and a few millimetres of wobble.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use pulsr_analysis::metrics::*;

const FS: f64 = 1000.0;
const N: usize = 10_001;
const A: f64 = 0.1;
const PERIOD: f64 = 5.0;

fn b() -> f64 {
    A * (1.0f64 - 0.94 * 0.94).sqrt()
}

fn ellipse_at(s: f64) -> [f64; 2] {
    let th = 2.0 * PI * s;
    [b() * th.cos(), 0.45 + A * th.sin()]
}

struct Trial {
    target: (Vec<f64>, Vec<f64>),
    hand: (Vec<f64>, Vec<f64>),
    hand_v: (Vec<f64>, Vec<f64>),
}

fn trial() -> Trial {
    let (mut tx, mut ty, mut hx, mut hy) = (vec![], vec![], vec![], vec![]);
    for i in 0..N {
        let t = i as f64 / FS;
        let s = t / PERIOD;
        let p = ellipse_at(s);
        tx.push(p[0]);
        ty.push(p[1]);
        let q = ellipse_at(s - 0.01);
        let w = 0.003 * (2.0 * PI * 1.7 * t).sin();
        hx.push(q[0] + w);
        hy.push(q[1] + 0.5 * w * (2.0 * PI * 0.3 * t).cos());
    }
    let diff = |v: &[f64]| -> Vec<f64> {
        (0..v.len())
            .map(|i| {
                let (a, c) = (i.saturating_sub(1), (i + 1).min(v.len() - 1));
                (v[c] - v[a]) * FS / (c - a) as f64
            })
            .collect()
    };
    let hand_v = (diff(&hx), diff(&hy));
    Trial {
        target: (tx, ty),
        hand: (hx, hy),
        hand_v,
    }
}

fn bench(c: &mut Criterion) {
    let tr = trial();
    let hand = PlanarSeries::new("hand", &tr.hand.0, &tr.hand.1).unwrap();
    let target = PlanarSeries::new("target", &tr.target.0, &tr.target.1).unwrap();
    let vel = PlanarSeries::new("hand_v", &tr.hand_v.0, &tr.hand_v.1).unwrap();
    let speed = vel.magnitudes();
    let params = SparcParams::default();

    for vertices in [1000usize, 4000] {
        let path = Polyline::from_fn(vertices, true, ellipse_at).unwrap();
        c.bench_function(&format!("path_index_build_{vertices}v"), |bch| {
            bch.iter(|| PathIndex::new(black_box(path.clone())))
        });
        let index = PathIndex::new(path.clone());
        c.bench_function(&format!("path_deviation_10s_1kHz_{vertices}v"), |bch| {
            bch.iter(|| path_deviation(black_box(&hand), &index))
        });
        // Brute force on a tenth of the samples, for scale.
        c.bench_function(
            &format!("path_brute_force_1000_samples_{vertices}v"),
            |bch| {
                bch.iter(|| {
                    (0..1000)
                        .map(|i| path.nearest_brute_force(hand.point(i * 10)).distance)
                        .sum::<f64>()
                })
            },
        );
    }
    c.bench_function("sparc_10s_1kHz_fresh_planner", |bch| {
        bch.iter(|| sparc(black_box(&speed), FS, &params).unwrap())
    });
    let mut est = SparcEstimator::new();
    c.bench_function("sparc_10s_1kHz_reused_estimator", |bch| {
        bch.iter(|| est.sparc(black_box(&speed), FS, &params).unwrap())
    });
    c.bench_function("ldlj_10s_1kHz", |bch| {
        bch.iter(|| ldlj(black_box(&vel), FS).unwrap())
    });
    c.bench_function("tracking_rmse_10s_1kHz", |bch| {
        bch.iter(|| tracking_rmse(black_box(&hand), &target).unwrap())
    });
    let time: Vec<f64> = (0..N).map(|i| i as f64 / FS).collect();
    c.bench_function("robot_work_10s_1kHz", |bch| {
        bch.iter(|| robot_work(black_box(&time), &vel, &hand).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
