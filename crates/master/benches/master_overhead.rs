//! Master overhead per unit per communication step.
//!
//! - `master/integrator_pair/*`: two trivial units (y' = u) coupled both ways: the cost of
//!   the master loop itself (input gather, set, do_step, get) per macro step, per algorithm.
//!
//! The FMI-versus-in-process comparison on the trajectory FMU is in
//! crates/cli/benches/fmi_overhead.rs (it needs the FMU adapters).
//!
//! Each iteration is one macro step; divide by the number of units for per-unit figures.

use criterion::{criterion_group, criterion_main, Criterion};
use pulsr_master::analytic::Integrator;
use pulsr_master::*;

/// Enough steps that a benchmark never reaches the end; one recorded row.
const STEPS: f64 = 1e9;
const H: f64 = 1e-3;

fn endless(desc: SystemDescription) -> SystemDescription {
    let desc = SystemDescription {
        stop_time: STEPS * H,
        ..desc
    };
    desc.record_every(STEPS as usize)
}

fn integrator_pair(c: &mut Criterion) {
    let mut g = c.benchmark_group("master/integrator_pair");
    let algorithms = [
        ("gauss_seidel", AlgorithmSpec::GaussSeidel { order: vec![] }),
        ("jacobi", AlgorithmSpec::Jacobi { order: vec![] }),
        (
            "iterative_gauss_seidel",
            AlgorithmSpec::IterativeGaussSeidel {
                order: vec![],
                tolerance: 1e-12,
                max_iterations: 3,
                hold: InputHold::End,
            },
        ),
    ];
    for (name, alg) in algorithms {
        let desc = endless(
            SystemDescription::new(H, 1.0)
                .unit(
                    UnitSpec::model("a", "integrator")
                        .param("gain", -1.0)
                        .param("y0", 1.0),
                )
                .unit(UnitSpec::model("b", "integrator").param("gain", 1.0))
                .connect("a.y", "b.u")
                .connect("b.y", "a.u")
                .algorithm(alg),
        );
        let mut sim = Loader::new()
            .with_registry(ModelRegistry::new().with::<Integrator>())
            .build(&desc)
            .expect("bench system builds");
        sim.initialize().expect("initializes");
        g.bench_function(name, |b| b.iter(|| sim.do_step().expect("steps")));
    }
    g.finish();
}

criterion_group!(benches, integrator_pair);
criterion_main!(benches);
