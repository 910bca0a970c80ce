//! The export macro: the 34 symbols exist with the C signatures and reach the model.
mod common;

use common::*;
use fmi_export::ffi::fmi2Status::*;
use fmi_export::ffi::*;
use std::ffi::{c_char, c_int, CStr};

fmi_export::export_fmu!(common::Osc);

extern "C" {
    fn fmi2GetVersion() -> *const c_char;
    fn fmi2GetTypesPlatform() -> *const c_char;
    fn fmi2Instantiate(
        name: fmi2String,
        t: c_int,
        guid: fmi2String,
        res: fmi2String,
        cb: *const fmi2CallbackFunctions,
        visible: fmi2Boolean,
        logging: fmi2Boolean,
    ) -> fmi2Component;
    fn fmi2SetupExperiment(
        c: fmi2Component,
        td: c_int,
        tol: f64,
        t0: f64,
        sd: c_int,
        stop: f64,
    ) -> fmi2Status;
    fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status;
    fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status;
    fn fmi2DoStep(c: fmi2Component, t: f64, h: f64, nsp: c_int) -> fmi2Status;
    fn fmi2GetReal(c: fmi2Component, vr: *const u32, n: usize, v: *mut f64) -> fmi2Status;
    fn fmi2FreeInstance(c: fmi2Component);
}

#[test]
fn exported_symbols_drive_the_model() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str(), Ok("2.0"));
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str(),
            Ok("default")
        );
        let sink = Box::<LogSink>::default();
        let cb = callbacks(&sink);
        let guid = guid_c::<Osc>();
        let c = fmi2Instantiate(
            c"m".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.5, 1), fmi2OK);
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(c, &VR_X, 1, &mut x), fmi2OK);
        assert_eq!(x, exact_step(1.0, 4.0, 0.4, 1.0, 0.0, 0.5).0);
        fmi2FreeInstance(c);
    }
}

#[test]
fn the_list_has_the_34_cs_functions() {
    assert_eq!(fmi_export::EXPORTED_FUNCTIONS.len(), 34);
    let mut names = fmi_export::EXPORTED_FUNCTIONS.to_vec();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 34);
}
