//! Master overhead per unit per communication step.
//!
//! - `master/integrator_pair/*`: two trivial units (y' = u) coupled both ways: the cost of
//!   the master loop itself (input gather, set, do_step, get) per macro step, per algorithm.
//! - `trajectory/*`: the trajectory model alone with its 6 kinematic outputs read every
//!   step: bare model calls, the master with the in-process unit, the master with the FMU
//!   (target/fmus/trajectory.fmu; skipped when not built). The FMU minus in-process
//!   difference is the FMI overhead per unit per step.
//!
//! Each iteration is one macro step; divide by the number of units for per-unit figures.

use criterion::{criterion_group, criterion_main, Criterion};
use fmi_export::{InstantiateContext, Model};
use pulsr_fmu_models::trajectory::TrajectoryFmu;
use pulsr_master::analytic::Integrator;
use pulsr_master::*;
use std::hint::black_box;
use std::path::PathBuf;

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

fn fmu_path() -> PathBuf {
    std::env::var_os("PULSR_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/fmus"))
        .join("trajectory.fmu")
}

const OUTPUTS: [&str; 6] = [
    "target_x",
    "target_y",
    "target_vx",
    "target_vy",
    "target_ax",
    "target_ay",
];

fn trajectory(c: &mut Criterion) {
    let mut g = c.benchmark_group("trajectory");
    // Bare model: the floor under any master.
    {
        let mut m = TrajectoryFmu::instantiate(&InstantiateContext {
            instance_name: "t".into(),
            resources_dir: None,
        })
        .expect("instantiates");
        let vrs: Vec<u32> = OUTPUTS
            .iter()
            .map(|n| {
                TrajectoryFmu::variables()
                    .iter()
                    .find(|v| v.name == *n)
                    .expect("trajectory output")
                    .value_reference
            })
            .collect();
        m.enter_initialization(0.0).expect("init");
        m.exit_initialization().expect("init");
        let mut n = 0u64;
        g.bench_function("bare_model", |b| {
            b.iter(|| {
                m.do_step(n as f64 * H, H).expect("step");
                n += 1;
                for &vr in &vrs {
                    black_box(m.get_real(vr).expect("get"));
                }
            })
        });
    }
    let path = fmu_path();
    let recorded: Vec<String> = OUTPUTS.iter().map(|n| format!("trajectory.{n}")).collect();
    let desc = endless(
        SystemDescription::new(H, 1.0)
            .unit(UnitSpec::fmu("trajectory", &path))
            .record_all(recorded.iter().map(String::as_str)),
    );
    let registry = ModelRegistry::new().with::<TrajectoryFmu>();
    let mut backends = vec![("master_in_process", Backend::InProcess)];
    if path.is_file() {
        backends.push(("master_fmu", Backend::Fmi));
    } else {
        eprintln!(
            "{} not built: FMU benchmark skipped (run scripts/build-fmus)",
            path.display()
        );
    }
    for (name, backend) in backends {
        let mut sim = Loader::new()
            .with_registry(registry.clone())
            .backend(backend)
            .build(&desc)
            .expect("bench system builds");
        sim.initialize().expect("initializes");
        g.bench_function(name, |b| b.iter(|| sim.do_step().expect("steps")));
    }
    g.finish();
}

criterion_group!(benches, integrator_pair, trajectory);
criterion_main!(benches);
