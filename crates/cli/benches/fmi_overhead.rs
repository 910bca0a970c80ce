//! FMI overhead per unit per communication step: the trajectory model alone with its 6
//! kinematic outputs read every step, (1) as bare model calls, (2) through the master with
//! the in-process unit, (3) through the master with the FMU (target/fmus/trajectory.fmu or
//! $PULSR_FMU_DIR/trajectory.fmu; skipped when not built). (3) - (2) is the cost of the
//! FMI C ABI per unit per step; (2) - (1) the master's own cost.
//!
//! Each iteration is one macro step of 1 ms.

use criterion::{criterion_group, criterion_main, Criterion};
use fmi_export::{InstantiateContext, Model};
use pulsr_fmu_models::trajectory::TrajectoryFmu;
use pulsr_master::*;
use std::hint::black_box;
use std::path::PathBuf;

/// Enough steps that a benchmark never reaches the end; one recorded row.
const STEPS: f64 = 1e9;
const H: f64 = 1e-3;

const OUTPUTS: [&str; 6] = [
    "target_x",
    "target_y",
    "target_vx",
    "target_vy",
    "target_ax",
    "target_ay",
];

fn fmu_path() -> PathBuf {
    std::env::var_os("PULSR_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/fmus"))
        .join("trajectory.fmu")
}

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
    let desc = SystemDescription {
        stop_time: STEPS * H,
        ..SystemDescription::new(H, 1.0)
    }
    .unit(UnitSpec::fmu("trajectory", &path))
    .record_all(recorded.iter().map(String::as_str))
    .record_every(STEPS as usize);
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

criterion_group!(benches, trajectory);
criterion_main!(benches);
