//! Cost of one path evaluation (position, velocity, acceleration, phase).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use pulsr_trajectory::{CircleSpec, EllipseSpec, LineSpec, PathSpec};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("path_sample");
    for (name, spec) in [
        ("ellipse", PathSpec::Ellipse(EllipseSpec::default())),
        ("circle", PathSpec::Circle(CircleSpec::default())),
        ("line", PathSpec::Line(LineSpec::default())),
    ] {
        let p = spec.build().unwrap();
        let mut t = 0.0;
        g.bench_function(name, |b| {
            b.iter(|| {
                t += 1e-3;
                black_box(p.sample(black_box(t)))
            })
        });
    }
    g.bench_function("ellipse_build", |b| {
        b.iter(|| black_box(PathSpec::Ellipse(EllipseSpec::default()).build().unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
