//! Every FMI function in every reachable state: legal calls are accepted, illegal ones return
//! fmi2Error and log which function was called in which state. The expected table is written
//! here independently from the layer's masks, from the FMI 2.0 standard section 4.2.4.
mod common;

use common::*;
use fmi_export::abi;
use fmi_export::ffi::fmi2Status::*;
use fmi_export::ffi::*;
use std::ffi::c_int;

#[derive(Debug, Clone, Copy, PartialEq)]
enum P {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    Fatal,
}
use P::*;

fn reach(p: P) -> Fmu<Osc> {
    let f = Fmu::<Osc>::new("sm");
    match p {
        Instantiated => {}
        InitializationMode => {
            f.setup(0.0, None);
            assert_eq!(f.enter(), fmi2OK);
        }
        StepComplete => f.init(),
        Terminated => {
            f.init();
            assert_eq!(unsafe { abi::terminate::<Osc>(f.c) }, fmi2OK);
        }
        Error => {
            f.set_integer(VR_MODE, 2);
            f.init();
            assert_eq!(f.step(0.0, 0.01), fmi2Error);
        }
        Fatal => {
            f.set_integer(VR_MODE, 3);
            f.init();
            assert_eq!(f.step(0.0, 0.01), fmi2Fatal);
        }
    }
    f.sink.clear();
    f
}

type Call = fn(&Fmu<Osc>, fmi2FMUstate) -> fmi2Status;

fn calls() -> Vec<(&'static str, Call, &'static [P])> {
    const ANY_BUT_FATAL: &[P] = &[
        Instantiated,
        InitializationMode,
        StepComplete,
        Terminated,
        Error,
    ];
    const GET: &[P] = &[InitializationMode, StepComplete, Terminated, Error];
    const SET: &[P] = &[Instantiated, InitializationMode, StepComplete];
    const STATUS: &[P] = &[StepComplete, Terminated];
    vec![
        (
            "fmi2SetDebugLogging",
            |f, _| unsafe { abi::set_debug_logging::<Osc>(f.c, 0, 0, std::ptr::null()) },
            ANY_BUT_FATAL,
        ),
        (
            "fmi2SetupExperiment",
            |f, _| f.setup(0.0, None),
            &[Instantiated],
        ),
        (
            "fmi2EnterInitializationMode",
            |f, _| f.enter(),
            &[Instantiated],
        ),
        (
            "fmi2ExitInitializationMode",
            |f, _| f.exit(),
            &[InitializationMode],
        ),
        (
            "fmi2Terminate",
            |f, _| unsafe { abi::terminate::<Osc>(f.c) },
            &[StepComplete],
        ),
        (
            "fmi2Reset",
            |f, _| unsafe { abi::reset::<Osc>(f.c) },
            ANY_BUT_FATAL,
        ),
        (
            "fmi2GetReal",
            |f, _| f.get_real(VR_X).map_or_else(|e| e, |_| fmi2OK),
            GET,
        ),
        (
            "fmi2GetInteger",
            |f, _| f.get_integer(VR_STEPS).map_or_else(|e| e, |_| fmi2OK),
            GET,
        ),
        (
            "fmi2GetBoolean",
            |f, _| {
                let mut b: c_int = 0;
                unsafe { abi::get_boolean::<Osc>(f.c, &VR_ACTIVE, 1, &mut b) }
            },
            GET,
        ),
        (
            "fmi2GetString",
            |f, _| f.get_string(VR_LABEL).map_or_else(|e| e, |_| fmi2OK),
            GET,
        ),
        ("fmi2SetReal", |f, _| f.set_real(VR_FORCE, 1.0), SET),
        ("fmi2SetInteger", |f, _| f.set_integer(VR_MODE, 1), SET),
        (
            "fmi2SetBoolean",
            |f, _| {
                let b: c_int = 1;
                unsafe { abi::set_boolean::<Osc>(f.c, &VR_ACTIVE, 1, &b) }
            },
            SET,
        ),
        (
            "fmi2SetString",
            |f, _| {
                let s = c"x";
                unsafe { abi::set_string::<Osc>(f.c, &VR_LABEL, 1, &s.as_ptr()) }
            },
            SET,
        ),
        (
            "fmi2GetFMUstate",
            |f, _| {
                let mut s: fmi2FMUstate = std::ptr::null_mut();
                let r = unsafe { abi::get_fmu_state::<Osc>(f.c, &mut s) };
                if !s.is_null() {
                    f.free_state(s)
                }
                r
            },
            ANY_BUT_FATAL,
        ),
        ("fmi2SetFMUstate", |f, st| f.set_state(st), ANY_BUT_FATAL),
        (
            "fmi2FreeFMUstate",
            |f, _| {
                let mut s: fmi2FMUstate = std::ptr::null_mut();
                unsafe { abi::free_fmu_state::<Osc>(f.c, &mut s) }
            },
            ANY_BUT_FATAL,
        ),
        (
            "fmi2SerializedFMUstateSize",
            |f, st| {
                let mut n = 0;
                unsafe { abi::serialized_fmu_state_size::<Osc>(f.c, st, &mut n) }
            },
            ANY_BUT_FATAL,
        ),
        (
            "fmi2SerializeFMUstate",
            |f, st| {
                let mut b = vec![0u8; 4096];
                unsafe {
                    abi::serialize_fmu_state::<Osc>(
                        f.c,
                        st,
                        b.as_mut_ptr() as *mut fmi2Byte,
                        b.len(),
                    )
                }
            },
            ANY_BUT_FATAL,
        ),
        (
            "fmi2DeSerializeFMUstate",
            |f, _| {
                let helper = Fmu::<Osc>::new("helper");
                let s = helper.get_state();
                let bytes = helper.serialize(s);
                helper.free_state(s);
                let mut out: fmi2FMUstate = std::ptr::null_mut();
                let r = unsafe {
                    abi::deserialize_fmu_state::<Osc>(
                        f.c,
                        bytes.as_ptr() as *const fmi2Byte,
                        bytes.len(),
                        &mut out,
                    )
                };
                if !out.is_null() {
                    helper.free_state(out)
                }
                r
            },
            ANY_BUT_FATAL,
        ),
        (
            "fmi2GetDirectionalDerivative",
            |f, _| {
                let mut d = [0.0];
                unsafe {
                    abi::get_directional_derivative::<Osc>(
                        f.c,
                        &VR_X,
                        1,
                        &VR_FORCE,
                        1,
                        d.as_ptr(),
                        d.as_mut_ptr(),
                    )
                }
            },
            GET,
        ),
        (
            "fmi2SetRealInputDerivatives",
            |f, _| {
                let d = [0.0];
                unsafe { abi::set_real_input_derivatives::<Osc>(f.c, &VR_FORCE, 1, &1, d.as_ptr()) }
            },
            SET,
        ),
        (
            "fmi2GetRealOutputDerivatives",
            |f, _| {
                let mut d = [0.0];
                unsafe {
                    abi::get_real_output_derivatives::<Osc>(f.c, &VR_X, 1, &1, d.as_mut_ptr())
                }
            },
            &[StepComplete, Terminated, Error],
        ),
        ("fmi2DoStep", |f, _| f.step(0.0, 0.01), &[StepComplete]),
        (
            "fmi2CancelStep",
            |f, _| unsafe { abi::cancel_step::<Osc>(f.c) },
            &[],
        ),
        (
            "fmi2GetStatus",
            |f, _| {
                let mut v = 0;
                unsafe { abi::get_status::<Osc>(f.c, fmi2DoStepStatus, &mut v) }
            },
            STATUS,
        ),
        (
            "fmi2GetRealStatus",
            |f, _| {
                let mut v = 0.0;
                unsafe { abi::get_real_status::<Osc>(f.c, fmi2LastSuccessfulTime, &mut v) }
            },
            STATUS,
        ),
        (
            "fmi2GetIntegerStatus",
            |f, _| {
                let mut v = 0;
                unsafe { abi::get_integer_status::<Osc>(f.c, fmi2DoStepStatus, &mut v) }
            },
            STATUS,
        ),
        (
            "fmi2GetBooleanStatus",
            |f, _| {
                let mut v = 0;
                unsafe { abi::get_boolean_status::<Osc>(f.c, fmi2Terminated, &mut v) }
            },
            STATUS,
        ),
        (
            "fmi2GetStringStatus",
            |f, _| {
                let mut v: fmi2String = std::ptr::null();
                unsafe { abi::get_string_status::<Osc>(f.c, fmi2PendingStatus, &mut v) }
            },
            STATUS,
        ),
    ]
}

#[test]
fn every_function_in_every_state() {
    let phases = [
        Instantiated,
        InitializationMode,
        StepComplete,
        Terminated,
        Error,
        Fatal,
    ];
    let mut checked = 0;
    let mut illegal = 0;
    for (name, call, legal) in calls() {
        for p in phases {
            let f = reach(p);
            let st = f.get_state_any();
            let status = call(&f, st);
            let errors = f.sink.errors();
            let flagged = errors
                .iter()
                .any(|m| m.contains(&format!("{name}: illegal call in state {p:?}")));
            if legal.contains(&p) {
                assert!(
                    !flagged,
                    "{name} is legal in {p:?} but was refused: {errors:?}"
                );
                assert_ne!(status, fmi2Fatal, "{name} in {p:?}");
            } else {
                illegal += 1;
                assert_eq!(status, fmi2Error, "{name} in {p:?} is illegal");
                assert!(
                    flagged,
                    "{name} in {p:?}: expected an 'illegal call' log, got {errors:?}"
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 30 * 6);
    assert!(illegal > 80, "{illegal}");
}

trait AnyState {
    fn get_state_any(&self) -> fmi2FMUstate;
}
impl AnyState for Fmu<Osc> {
    /// A valid FMU state for this model type, taken from a fresh helper instance (so that it
    /// can be passed in any state, also Fatal). Leaked on purpose: tiny, test-only.
    fn get_state_any(&self) -> fmi2FMUstate {
        let helper = Box::leak(Box::new(Fmu::<Osc>::new("state-source")));
        helper.get_state()
    }
}
