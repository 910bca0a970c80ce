//! The trajectory FMU adapter: its modelDescription is in sync, and through the generic FMI
//! functions it delivers the path of pulsr-trajectory, restores states and refuses bad input.
use fmi_export::abi;
use fmi_export::ffi::fmi2Status::*;
use fmi_export::ffi::*;
use pulsr_fmu_models::trajectory::{vr, TrajectoryFmu};
use pulsr_trajectory::{EllipseSpec, LineSpec, PathSpec};
use std::ffi::CString;
use std::path::PathBuf;

type M = TrajectoryFmu;

#[test]
fn model_description_is_in_sync() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription/trajectory.xml");
    fmi_export::xml::check_model_description::<M>(&path);
}

struct Inst(fmi2Component);
impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { abi::free_instance::<M>(self.0) }
    }
}

fn new() -> Inst {
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let guid = CString::new(fmi_export::guid::<M>()).unwrap();
    let c = unsafe {
        abi::instantiate::<M>(
            c"traj".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    Inst(c)
}

const OUTS: [u32; 8] = [
    vr::TARGET_X,
    vr::TARGET_Y,
    vr::TARGET_VX,
    vr::TARGET_VY,
    vr::TARGET_AX,
    vr::TARGET_AY,
    vr::PHASE,
    vr::LAP,
];

fn outs(c: &Inst) -> [f64; 8] {
    let mut v = [0.0; 8];
    assert_eq!(
        unsafe { abi::get_real::<M>(c.0, OUTS.as_ptr(), 8, v.as_mut_ptr()) },
        fmi2OK
    );
    v
}

fn set(c: &Inst, r: u32, v: f64) -> fmi2Status {
    unsafe { abi::set_real::<M>(c.0, &r, 1, &v) }
}

#[test]
fn outputs_follow_the_path_from_the_start_time() {
    let c = new();
    assert_eq!(set(&c, vr::START_PHASE, 0.2), fmi2OK);
    assert_eq!(set(&c, vr::CENTRE_X, 0.05), fmi2OK);
    unsafe {
        assert_eq!(abi::setup_experiment::<M>(c.0, 0, 0.0, 2.0, 0, 0.0), fmi2OK);
        assert_eq!(abi::enter_initialization_mode::<M>(c.0), fmi2OK);
    }
    let path = PathSpec::Ellipse(EllipseSpec {
        start_phase: 0.2,
        centre: [0.05, 0.45],
        ..Default::default()
    })
    .build()
    .unwrap();
    let s0 = path.sample(0.0);
    let o = outs(&c);
    assert_eq!(
        &o[0..2],
        &s0.pos,
        "outputs valid in initialization mode, at t_start"
    );
    let mut len = 0.0;
    assert_eq!(
        unsafe { abi::get_real::<M>(c.0, &vr::LAP_LENGTH, 1, &mut len) },
        fmi2OK
    );
    assert_eq!(len, path.lap_length());
    assert_eq!(unsafe { abi::exit_initialization_mode::<M>(c.0) }, fmi2OK);
    let h = 1e-3;
    for n in 0..6000 {
        assert_eq!(
            unsafe { abi::do_step::<M>(c.0, 2.0 + n as f64 * h, h, 0) },
            fmi2OK
        );
    }
    let s = path.sample(6000.0 * h);
    let o = outs(&c);
    for i in 0..2 {
        assert!((o[i] - s.pos[i]).abs() < 1e-12 && (o[2 + i] - s.vel[i]).abs() < 1e-12);
    }
    assert!((o[6] - s.phase).abs() < 1e-9 && o[7] == 1.0, "{o:?}");
}

#[test]
fn line_shape_and_parameter_errors() {
    let c = new();
    let three = 3;
    assert_eq!(
        unsafe { abi::set_integer::<M>(c.0, &vr::SHAPE, 1, &three) },
        fmi2OK
    );
    assert_eq!(
        set(&c, vr::ECCENTRICITY, 1.5),
        fmi2Error,
        "checked for every shape"
    );
    assert_eq!(set(&c, vr::PERIOD, -1.0), fmi2Error);
    assert_eq!(set(&c, vr::LINE_LENGTH, 0.3), fmi2OK);
    unsafe {
        abi::setup_experiment::<M>(c.0, 0, 0.0, 0.0, 0, 0.0);
        abi::enter_initialization_mode::<M>(c.0);
        abi::exit_initialization_mode::<M>(c.0);
    }
    let want = PathSpec::Line(LineSpec {
        length: 0.3,
        ..Default::default()
    })
    .build()
    .unwrap()
    .sample(0.0);
    assert_eq!(&outs(&c)[0..2], &want.pos);
    // fixed parameters cannot change after initialisation
    assert_eq!(set(&c, vr::PERIOD, 2.0), fmi2Error);
}

#[test]
fn serialised_state_restores_in_another_instance() {
    let a = new();
    unsafe {
        abi::setup_experiment::<M>(a.0, 0, 0.0, 0.0, 0, 0.0);
        abi::enter_initialization_mode::<M>(a.0);
        abi::exit_initialization_mode::<M>(a.0);
        for n in 0..1234 {
            abi::do_step::<M>(a.0, n as f64 * 1e-3, 1e-3, 0);
        }
    }
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0;
    unsafe {
        assert_eq!(abi::get_fmu_state::<M>(a.0, &mut st), fmi2OK);
        assert_eq!(
            abi::serialized_fmu_state_size::<M>(a.0, st, &mut size),
            fmi2OK
        );
    }
    assert!(
        size < 400,
        "the path table is not serialised ({size} bytes)"
    );
    let mut bytes = vec![0u8; size];
    unsafe {
        assert_eq!(
            abi::serialize_fmu_state::<M>(a.0, st, bytes.as_mut_ptr() as *mut fmi2Byte, size),
            fmi2OK
        );
    }
    let b = new();
    let mut st2: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            abi::deserialize_fmu_state::<M>(b.0, bytes.as_ptr() as *const fmi2Byte, size, &mut st2),
            fmi2OK
        );
        assert_eq!(abi::set_fmu_state::<M>(b.0, st2), fmi2OK);
    }
    assert_eq!(outs(&a), outs(&b));
    for n in 1234..2000 {
        unsafe {
            assert_eq!(abi::do_step::<M>(a.0, n as f64 * 1e-3, 1e-3, 0), fmi2OK);
            assert_eq!(abi::do_step::<M>(b.0, n as f64 * 1e-3, 1e-3, 0), fmi2OK);
        }
        let (x, y) = (outs(&a), outs(&b));
        assert_eq!(x.map(f64::to_bits), y.map(f64::to_bits));
    }
    unsafe {
        abi::free_fmu_state::<M>(a.0, &mut st);
        abi::free_fmu_state::<M>(b.0, &mut st2);
    }
}
