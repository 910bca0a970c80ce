//! FMI overhead of the trajectory FMU: one communication step (fmi2DoStep + fmi2GetReal of the
//! 6 target outputs) through the generic ABI functions, against the same model called directly.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fmi_export::abi;
use fmi_export::ffi::*;
use fmi_export::{InstantiateContext, Model};
use pulsr_fmu_models::trajectory::{vr, TrajectoryFmu};
use std::ffi::CString;

const OUTS: [u32; 6] = [
    vr::TARGET_X,
    vr::TARGET_Y,
    vr::TARGET_VX,
    vr::TARGET_VY,
    vr::TARGET_AX,
    vr::TARGET_AY,
];

fn bench(c: &mut Criterion) {
    let h = 1e-3;
    let mut g = c.benchmark_group("trajectory_step");

    let ctx = InstantiateContext {
        instance_name: "bench".into(),
        resources_dir: None,
    };
    let mut m = TrajectoryFmu::instantiate(&ctx).unwrap();
    m.enter_initialization(0.0).unwrap();
    m.exit_initialization().unwrap();
    let mut n = 0u64;
    g.bench_function("direct", |b| {
        b.iter(|| {
            let t = n as f64 * h;
            m.do_step(t, h).unwrap();
            let mut out = [0.0; 6];
            for (o, &r) in out.iter_mut().zip(&OUTS) {
                *o = m.get_real(r).unwrap();
            }
            n += 1;
            black_box(out)
        })
    });

    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let guid = CString::new(fmi_export::guid::<TrajectoryFmu>()).unwrap();
    let comp = unsafe {
        abi::instantiate::<TrajectoryFmu>(
            c"bench".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    unsafe {
        abi::setup_experiment::<TrajectoryFmu>(comp, 0, 0.0, 0.0, 0, 0.0);
        abi::enter_initialization_mode::<TrajectoryFmu>(comp);
        abi::exit_initialization_mode::<TrajectoryFmu>(comp);
    }
    let mut n = 0u64;
    g.bench_function("fmi_abi", |b| {
        b.iter(|| {
            let t = n as f64 * h;
            let mut out = [0.0; 6];
            unsafe {
                abi::do_step::<TrajectoryFmu>(comp, t, h, 0);
                abi::get_real::<TrajectoryFmu>(comp, OUTS.as_ptr(), 6, out.as_mut_ptr());
            }
            n += 1;
            black_box(out)
        })
    });
    g.finish();
    unsafe { abi::free_instance::<TrajectoryFmu>(comp) };
}

criterion_group!(benches, bench);
criterion_main!(benches);
