//! The 34 FMI 2.0 Co-Simulation functions, generic over the model. [`crate::export_fmu!`]
//! emits `#[no_mangle] extern "C"` wrappers that only call these, so the logic is testable in
//! process without loading a shared library.
//!
//! Every function: refuses a NULL or foreign component; checks the call is legal in the
//! instance's state (see [`crate::state::mask`]); validates pointers and values; runs inside
//! `catch_unwind` (a panic becomes `fmi2Fatal` for that instance, `fmi2Error`/NULL where no
//! instance exists yet) and logs every error through the host's logger, also with debug
//! logging off.
//!
//! Choices where the standard leaves room:
//! - an illegal call or an invalid argument returns `fmi2Error` and leaves the instance as it
//!   was (the host may go on or recover); a failing model computation (`enter_initialization`,
//!   `exit_initialization`, `do_step`, `terminate`) puts the instance into the Error state,
//!   from which `fmi2SetFMUstate`, `fmi2Reset` or `fmi2FreeInstance` lead out.
//! - `fmi2FreeInstance` is honoured in every state (also Fatal), to free the memory.
//!
//! # Safety
//! All functions are `unsafe`: the pointer arguments must satisfy the FMI 2.0 C API contract
//! (valid for the given lengths, components and states returned by this layer and not freed).
#![allow(clippy::missing_safety_doc, non_upper_case_globals)]

use crate::ffi::fmi2Status::{fmi2Error, fmi2Fatal, fmi2OK};
use crate::ffi::*;
use crate::instance::{category_index, category_names, emit, Instance, Kind, CAT_CALLS, CAT_ERROR};
use crate::model::{InstantiateContext, Model};
use crate::snapshot::{self, StateHandle};
use crate::state::{mask, Phase};
use std::any::TypeId;
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_uchar, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, OnceLock};

/// Default work limit of one `fmi2DoStep`, in the model's internal steps (100 s of simulated
/// time at the models' 1 ms internal step; the arm takes about 0.2 s of wall time for that).
pub const DEFAULT_MAX_INTERNAL_STEPS: f64 = 1e5;

/// Environment variable that overrides [`DEFAULT_MAX_INTERNAL_STEPS`] for every instance
/// created afterwards (a positive number, e.g. `PULSR_FMU_MAX_INTERNAL_STEPS=1e7`).
pub const MAX_INTERNAL_STEPS_ENV: &str = "PULSR_FMU_MAX_INTERNAL_STEPS";

/// The work limit of one `fmi2DoStep` in internal steps: [`MAX_INTERNAL_STEPS_ENV`] when set,
/// else [`DEFAULT_MAX_INTERNAL_STEPS`]. A step of a model whose
/// [`Model::internal_steps`] exceeds it is refused with `fmi2Error` (the instance stays in
/// StepComplete, unchanged) instead of running for minutes or for ever.
pub fn max_internal_steps() -> Result<f64, String> {
    match std::env::var(MAX_INTERNAL_STEPS_ENV) {
        Err(_) => Ok(DEFAULT_MAX_INTERNAL_STEPS),
        Ok(s) => match s.trim().parse::<f64>() {
            Ok(n) if n >= 1.0 && n.is_finite() => Ok(n),
            _ => Err(format!(
                "{MAX_INTERNAL_STEPS_ENV}={s:?}: expected a number >= 1 of internal steps per fmi2DoStep"
            )),
        },
    }
}

/// Relative tolerance of the `currentCommunicationPoint` and `stopTime` checks of
/// `fmi2DoStep`, relative to max(|time|, h).
pub const TIME_REL_TOL: f64 = 1e-9;

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Run `f` on the instance behind `c` if `fname` is legal now; panics become `fmi2Fatal`.
#[inline]
unsafe fn call<M: Model>(
    c: fmi2Component,
    fname: &'static str,
    allowed: u16,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    let Some(inst) = (unsafe { Instance::<M>::from_ptr(c) }) else {
        return null_component(fname);
    };
    let r = catch_unwind(AssertUnwindSafe(|| {
        if !inst.allowed(fname, allowed) {
            return fmi2Error;
        }
        f(inst)
    }));
    match r {
        Ok(s) => s,
        Err(p) => unsafe { panicked::<M>(c, fname, p) },
    }
}

/// A panic inside [`call`]: the instance goes to the Fatal state and the panic is logged.
/// Out of line, with `fname` by value, so that the hot entry points do not keep the name
/// in their frame for the panic path.
#[cold]
#[inline(never)]
unsafe fn panicked<M: Model>(
    c: fmi2Component,
    fname: &'static str,
    p: Box<dyn std::any::Any + Send>,
) -> fmi2Status {
    if let Some(inst) = unsafe { Instance::<M>::from_ptr(c) } {
        inst.phase = Phase::Fatal;
        let msg = format!(
            "{fname}: the model panicked ({}); this instance is now in the Fatal state",
            panic_text(&*p)
        );
        let _ = catch_unwind(AssertUnwindSafe(|| inst.log(fmi2Fatal, CAT_ERROR, &msg)));
    }
    fmi2Fatal
}

#[cold]
fn null_component(fname: &str) -> fmi2Status {
    // No instance, so no logger: stderr is the only channel left.
    eprintln!("{fname}: component is NULL or not an instance of this FMU; call refused");
    fmi2Error
}

/// A slice from a C array; `n == 0` allows NULL.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

unsafe fn c_str<'a>(p: fmi2String) -> Option<Result<&'a str, std::str::Utf8Error>> {
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_str())
}

// ---------------------------------------------------------------------------------------------
// Instance-free functions
// ---------------------------------------------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

pub fn get_version() -> *const c_char {
    VERSION.as_ptr()
}

// ---------------------------------------------------------------------------------------------
// Creation, destruction, logging
// ---------------------------------------------------------------------------------------------

/// `fmi2Instantiate`: NULL (with a logged reason) for a Model Exchange request, a GUID that is
/// not this model's, a bad resource URI, a missing instance name or a failing model.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: c_int,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        eprintln!("fmi2Instantiate: the callback functions pointer is NULL; refused");
        return std::ptr::null_mut();
    }
    let cb = unsafe { *functions };
    let r = catch_unwind(AssertUnwindSafe(|| unsafe {
        instantiate_inner::<M>(
            instance_name,
            fmu_type,
            fmu_guid,
            resource_location,
            &cb,
            logging_on,
        )
    }));
    match r {
        Ok(Ok(inst)) => Box::into_raw(Box::new(inst)) as fmi2Component,
        Ok(Err((name, msg))) => {
            emit(
                cb.logger,
                cb.componentEnvironment,
                &name,
                fmi2Error,
                c"logStatusError",
                &msg,
            );
            std::ptr::null_mut()
        }
        Err(p) => {
            let msg = format!("fmi2Instantiate: the model panicked ({})", panic_text(&*p));
            let _ = catch_unwind(AssertUnwindSafe(|| {
                emit(
                    cb.logger,
                    cb.componentEnvironment,
                    c"?",
                    fmi2Fatal,
                    c"logStatusError",
                    &msg,
                )
            }));
            std::ptr::null_mut()
        }
    }
}

/// [`crate::xml::validate_table`] of `M`'s info and variable table, checked once per model
/// type and process: both are fixed for the type (the table is built once per process), so
/// every instantiation after the first reads the verdict instead of checking the table again.
fn validated_table<M: Model>() -> Result<(), Vec<String>> {
    type Verdicts = HashMap<TypeId, Result<(), Vec<String>>>;
    static CACHE: OnceLock<Mutex<Verdicts>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let key = TypeId::of::<M>();
    if let Some(v) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return v.clone();
    }
    let verdict = crate::xml::validate_table(&M::info(), M::variables());
    cache
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .entry(key)
        .or_insert(verdict)
        .clone()
}

unsafe fn instantiate_inner<M: Model>(
    instance_name: fmi2String,
    fmu_type: c_int,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    cb: &fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> Result<Instance<M>, (CString, String)> {
    let fail = |name: &CStr, msg: String| Err((name.to_owned(), format!("fmi2Instantiate: {msg}")));
    let name = match unsafe { c_str(instance_name) } {
        Some(Ok(s)) if !s.is_empty() => s.to_string(),
        Some(Ok(_)) | None => return fail(c"?", "the instance name is NULL or empty".into()),
        Some(Err(_)) => return fail(c"?", "the instance name is not UTF-8".into()),
    };
    let cname = CString::new(name.clone()).unwrap_or_default();
    match fmu_type {
        fmi2CoSimulation => {}
        fmi2ModelExchange => {
            return fail(
                &cname,
                format!(
                    "fmuType fmi2ModelExchange requested, but '{}' is a Co-Simulation FMU only",
                    M::info().model_identifier
                ),
            )
        }
        t => {
            return fail(
                &cname,
                format!("unknown fmuType {t} (expected 1, fmi2CoSimulation)"),
            )
        }
    }
    if let Err(p) = validated_table::<M>() {
        return fail(
            &cname,
            format!("the model's variable table is invalid: {}", p.join("; ")),
        );
    }
    let guid = crate::guid::guid::<M>();
    match unsafe { c_str(fmu_guid) } {
        Some(Ok(g)) if g == guid => {}
        Some(Ok(g)) => {
            return fail(
                &cname,
                format!(
                    "GUID mismatch: the host passed {g}, this binary is {guid} (the modelDescription.xml the host read does not belong to this binary)"
                ),
            )
        }
        _ => return fail(&cname, format!("GUID is NULL or not UTF-8 (expected {guid})")),
    }
    let resources_dir = match unsafe { c_str(resource_location) } {
        None => None,
        Some(Ok("")) => None,
        Some(Ok(uri)) => match crate::uri::resource_path(uri) {
            Ok(p) => Some(p),
            Err(e) => return fail(&cname, e),
        },
        Some(Err(_)) => return fail(&cname, "the resource location is not UTF-8".into()),
    };
    let ctx = InstantiateContext {
        instance_name: name,
        resources_dir,
    };
    let max_steps = match max_internal_steps() {
        Ok(n) => n,
        Err(e) => return fail(&cname, e),
    };
    let model = match M::instantiate(&ctx) {
        Ok(m) => m,
        Err(e) => return fail(&cname, format!("the model refused to instantiate: {e}")),
    };
    let mut inst = Instance::new(
        cname,
        ctx,
        guid,
        cb.logger,
        cb.componentEnvironment,
        logging_on != 0,
        model,
    );
    inst.max_internal_steps = max_steps;
    if let Some(d) = &inst.ctx.resources_dir {
        if !d.is_dir() {
            inst.warning(&format!(
                "fmi2Instantiate: the resources directory {} does not exist",
                d.display()
            ));
        }
    }
    if inst.tracing() {
        inst.log(
            fmi2OK,
            CAT_CALLS,
            &format!(
                "fmi2Instantiate: GUID {guid}, resources {:?}",
                inst.ctx.resources_dir
            ),
        );
    }
    Ok(inst)
}

/// `fmi2FreeInstance`: frees the instance in any state; NULL is ignored.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(inst) = unsafe { Instance::<M>::from_ptr(c) } {
            if inst.tracing() {
                inst.log(fmi2OK, CAT_CALLS, "fmi2FreeInstance");
            }
            inst.invalidate();
            drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
        }
    }));
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
            let Some(cats) = slice(categories, n_categories) else {
                return inst.error("fmi2SetDebugLogging: categories is NULL but nCategories > 0");
            };
            let mut bits = if cats.is_empty() { u32::MAX } else { 0 };
            for &p in cats {
                match c_str(p) {
                    Some(Ok(name)) => match category_index(name) {
                        Some(i) => bits |= 1 << i,
                        None => {
                            return inst.error(&format!(
                                "fmi2SetDebugLogging: unknown log category '{name}' (known: {})",
                                category_names()
                            ))
                        }
                    },
                    _ => return inst.error("fmi2SetDebugLogging: a category is NULL or not UTF-8"),
                }
            }
            inst.set_logging(logging_on != 0, bits);
            fmi2OK
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Life cycle
// ---------------------------------------------------------------------------------------------

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi2Boolean,
    stop_time: f64,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
            if !start_time.is_finite() {
                return inst.error(&format!(
                    "fmi2SetupExperiment: startTime must be finite, got {start_time}"
                ));
            }
            let stop = (stop_time_defined != 0).then_some(stop_time);
            if let Some(s) = stop {
                if s.partial_cmp(&start_time) == Some(std::cmp::Ordering::Less) || s.is_nan() {
                    return inst.error(&format!(
                        "fmi2SetupExperiment: stopTime {s} is before startTime {start_time}"
                    ));
                }
            }
            if inst.tracing() {
                inst.log(
                    fmi2OK,
                    CAT_CALLS,
                    &format!("fmi2SetupExperiment: startTime {start_time}, stopTime {stop:?}"),
                );
            }
            inst.start_time = start_time;
            inst.time = start_time;
            inst.stop_time = stop;
            inst.step_checks_stale();
            fmi2OK
        })
    }
}

/// Log a model error, enter the Error state, return `fmi2Error`.
fn model_failed<M: Model>(inst: &mut Instance<M>, fname: &str, e: &str) -> fmi2Status {
    inst.phase = Phase::Error;
    inst.error(&format!("{fname}: {e}"))
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2EnterInitializationMode", mask::ENTER_INIT, |inst| {
            if inst.tracing() {
                inst.log(fmi2OK, CAT_CALLS, "fmi2EnterInitializationMode");
            }
            let t0 = inst.start_time;
            inst.time = t0;
            inst.step_checks_stale();
            match inst.model.enter_initialization(t0) {
                Ok(()) => {
                    inst.phase = Phase::InitializationMode;
                    fmi2OK
                }
                Err(e) => model_failed(inst, "fmi2EnterInitializationMode", &e),
            }
        })
    }
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2ExitInitializationMode", mask::EXIT_INIT, |inst| {
            if inst.tracing() {
                inst.log(fmi2OK, CAT_CALLS, "fmi2ExitInitializationMode");
            }
            inst.step_checks_stale();
            match inst.model.exit_initialization() {
                Ok(()) => {
                    if let Some(bad) = inst.non_finite_output() {
                        let msg = format!(
                            "{bad} at the end of initialization, t = {} s; likely cause: a parameter or start value outside the model's valid range",
                            inst.time
                        );
                        return model_failed(inst, "fmi2ExitInitializationMode", &msg);
                    }
                    inst.phase = Phase::StepComplete;
                    fmi2OK
                }
                Err(e) => model_failed(inst, "fmi2ExitInitializationMode", &e),
            }
        })
    }
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2Terminate", mask::TERMINATE, |inst| {
            if inst.tracing() {
                inst.log(fmi2OK, CAT_CALLS, "fmi2Terminate");
            }
            match inst.model.terminate() {
                Ok(()) => {
                    inst.phase = Phase::Terminated;
                    fmi2OK
                }
                Err(e) => model_failed(inst, "fmi2Terminate", &e),
            }
        })
    }
}

/// `fmi2Reset`: back to the state right after `fmi2Instantiate` (the model is instantiated
/// again from the saved context; time, stop time and parameter values are reset).
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2Reset", mask::RESET, |inst| {
            if inst.tracing() {
                inst.log(fmi2OK, CAT_CALLS, "fmi2Reset");
            }
            match M::instantiate(&inst.ctx) {
                Ok(m) => {
                    inst.model = m;
                    inst.phase = Phase::Instantiated;
                    inst.time = 0.0;
                    inst.start_time = 0.0;
                    inst.stop_time = None;
                    inst.strings.clear();
                    inst.step_checks_stale();
                    fmi2OK
                }
                Err(e) => model_failed(
                    inst,
                    "fmi2Reset",
                    &format!("the model refused to instantiate again: {e}"),
                ),
            }
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Get and set
// ---------------------------------------------------------------------------------------------

pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetReal", mask::GET, |inst| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return inst.error("fmi2GetReal: vr[] or value[] is NULL");
            };
            // Fast path: the whole batch in one model call. A model that refuses every
            // reference that is not one of its Reals checks them in that call
            // (GET_REALS_REFUSES_NON_REALS); for any other, one table byte each first. A
            // failure is explained by the checked loop, which reads again (reads change
            // nothing).
            if (M::GET_REALS_REFUSES_NON_REALS || vrs.iter().all(|&r| inst.lookup.fast_get_real(r)))
                && inst.model.get_reals(vrs, out).is_ok()
            {
                return fmi2OK;
            }
            get_real_checked(inst, vrs, out)
        })
    }
}

/// `fmi2GetReal` value by value, naming the first reference that cannot be read.
#[cold]
#[inline(never)]
fn get_real_checked<M: Model>(inst: &mut Instance<M>, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
    for (&r, o) in vrs.iter().zip(out.iter_mut()) {
        // A Real variable (one table byte), else the full check, which explains the refusal.
        let res = if inst.lookup.fast_get_real(r) {
            inst.model.get_real(r)
        } else {
            inst.readable("fmi2GetReal", r, Kind::Real)
                .and_then(|_| inst.model.get_real(r))
        };
        match res {
            Ok(v) => *o = v,
            Err(e) => return inst.error(&e),
        }
    }
    fmi2OK
}

pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetReal", mask::SET, |inst| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return inst.error("fmi2SetReal: vr[] or value[] is NULL");
            };
            // Fast path: the model stores finite values of Real inputs (settable in every
            // phase fmi2SetReal is legal in) and stops at the first other one, which the
            // checked path takes from there.
            let k = inst.model.set_inputs(vrs, vals);
            if k >= vrs.len() {
                return fmi2OK;
            }
            set_real_checked(inst, &vrs[k..], &vals[k..])
        })
    }
}

/// `fmi2SetReal` for what [`Model::set_inputs`] left: one model call when every value is
/// finite for a Real input (one table byte each), else value by value, naming the first
/// refused one (the values before it are set, that one keeps its previous value).
#[cold]
#[inline(never)]
fn set_real_checked<M: Model>(inst: &mut Instance<M>, vrs: &[u32], vals: &[f64]) -> fmi2Status {
    if vrs
        .iter()
        .zip(vals)
        .all(|(&r, v)| inst.lookup.fast_set_real(r) && v.is_finite())
    {
        return match inst.model.set_reals(vrs, vals) {
            Ok(()) => fmi2OK,
            Err(e) => inst.error(&format!("fmi2SetReal: {e}")),
        };
    }
    // a parameter may be set below: what the step checks rest on may change
    inst.step_checks_stale();
    for (&r, &v) in vrs.iter().zip(vals) {
        // A Real input, settable in every phase fmi2SetReal is legal in (one table byte);
        // otherwise the full causality/variability/phase check.
        if !inst.lookup.fast_set_real(r) {
            if let Err(e) = inst.writable("fmi2SetReal", r, Kind::Real) {
                return inst.error(&e);
            }
        }
        if !v.is_finite() {
            let name = &M::variables()[inst.lookup.get(r).map_or(0, |m| m.index) as usize].name;
            return inst.error(&format!(
                "fmi2SetReal: value {v} for '{name}' (vr {r}) refused: not a finite number; the previous value is kept"
            ));
        }
        if let Err(e) = inst.model.set_real(r, v) {
            return inst.error(&format!("fmi2SetReal: {e}"));
        }
    }
    fmi2OK
}

pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetInteger", mask::GET, |inst| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return inst.error("fmi2GetInteger: vr[] or value[] is NULL");
            };
            for (&r, o) in vrs.iter().zip(out.iter_mut()) {
                let res = inst
                    .readable("fmi2GetInteger", r, Kind::Integer)
                    .and_then(|_| inst.model.get_integer(r));
                match res {
                    Ok(v) => *o = v,
                    Err(e) => return inst.error(&e),
                }
            }
            fmi2OK
        })
    }
}

pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetInteger", mask::SET, |inst| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return inst.error("fmi2SetInteger: vr[] or value[] is NULL");
            };
            inst.step_checks_stale();
            for (&r, &v) in vrs.iter().zip(vals) {
                let meta = match inst.writable("fmi2SetInteger", r, Kind::Integer) {
                    Ok(m) => m,
                    Err(e) => return inst.error(&e),
                };
                if let Kind::Enumeration(n) = meta.kind {
                    if v < 1 || v > n {
                        let var = &M::variables()[meta.index as usize];
                        return inst.error(&format!(
                            "fmi2SetInteger: {v} is not an item of enumeration '{}' (vr {r}); expected 1..={n}",
                            var.name
                        ));
                    }
                }
                if let Err(e) = inst.model.set_integer(r, v) {
                    return inst.error(&format!("fmi2SetInteger: {e}"));
                }
            }
            fmi2OK
        })
    }
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetBoolean", mask::GET, |inst| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return inst.error("fmi2GetBoolean: vr[] or value[] is NULL");
            };
            for (&r, o) in vrs.iter().zip(out.iter_mut()) {
                let res = inst
                    .readable("fmi2GetBoolean", r, Kind::Boolean)
                    .and_then(|_| inst.model.get_boolean(r));
                match res {
                    Ok(v) => *o = v as fmi2Boolean,
                    Err(e) => return inst.error(&e),
                }
            }
            fmi2OK
        })
    }
}

pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetBoolean", mask::SET, |inst| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return inst.error("fmi2SetBoolean: vr[] or value[] is NULL");
            };
            inst.step_checks_stale();
            for (&r, &v) in vrs.iter().zip(vals) {
                if let Err(e) = inst.writable("fmi2SetBoolean", r, Kind::Boolean) {
                    return inst.error(&e);
                }
                if let Err(e) = inst.model.set_boolean(r, v != 0) {
                    return inst.error(&format!("fmi2SetBoolean: {e}"));
                }
            }
            fmi2OK
        })
    }
}

/// `fmi2GetString`: the returned pointers stay valid until the next `fmi2GetString` on this
/// instance (or its reset or free).
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetString", mask::GET, |inst| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return inst.error("fmi2GetString: vr[] or value[] is NULL");
            };
            let mut strings = Vec::with_capacity(nvr);
            for &r in vrs {
                let res = inst
                    .readable("fmi2GetString", r, Kind::String)
                    .and_then(|_| inst.model.get_string(r));
                match res {
                    Ok(s) => strings.push(CString::new(s.replace('\0', "")).unwrap_or_default()),
                    Err(e) => return inst.error(&e),
                }
            }
            for (o, s) in out.iter_mut().zip(&strings) {
                *o = s.as_ptr();
            }
            inst.strings = strings;
            fmi2OK
        })
    }
}

pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetString", mask::SET, |inst| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return inst.error("fmi2SetString: vr[] or value[] is NULL");
            };
            inst.step_checks_stale();
            for (&r, &p) in vrs.iter().zip(vals) {
                if let Err(e) = inst.writable("fmi2SetString", r, Kind::String) {
                    return inst.error(&e);
                }
                let s = match c_str(p) {
                    Some(Ok(s)) => s,
                    _ => {
                        return inst.error(&format!(
                            "fmi2SetString: value for vr {r} is NULL or not UTF-8"
                        ))
                    }
                };
                if let Err(e) = inst.model.set_string(r, s) {
                    return inst.error(&format!("fmi2SetString: {e}"));
                }
            }
            fmi2OK
        })
    }
}

// ---------------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------------

/// `fmi2GetFMUstate`: a new handle when `*state` is NULL, else overwrite that handle.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetFMUstate", mask::FMU_STATE, |inst| {
            if state.is_null() {
                return inst.error("fmi2GetFMUstate: FMUstate pointer is NULL");
            }
            if (*state).is_null() {
                let h = Box::new(StateHandle::new(inst.saved()));
                *state = Box::into_raw(h) as fmi2FMUstate;
            } else {
                match StateHandle::<M>::from_ptr(*state) {
                    Some(h) => {
                        h.saved.clone_from(&inst.saved());
                        h.bytes = None;
                    }
                    None => {
                        return inst.error(
                            "fmi2GetFMUstate: *FMUstate is not NULL and not a state of this FMU",
                        )
                    }
                }
            }
            fmi2OK
        })
    }
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SetFMUstate",
            mask::FMU_STATE,
            |inst| match StateHandle::<M>::from_ptr(state) {
                Some(h) => {
                    inst.restore(&h.saved);
                    inst.step_checks_stale();
                    fmi2OK
                }
                None => inst.error("fmi2SetFMUstate: FMUstate is NULL or not a state of this FMU"),
            },
        )
    }
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; a NULL `*state` is a no-op.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2FreeFMUstate", mask::FMU_STATE, |inst| {
            if state.is_null() || (*state).is_null() {
                return fmi2OK;
            }
            match StateHandle::<M>::from_ptr(*state) {
                Some(h) => {
                    h.magic = 0;
                    drop(Box::from_raw(*state as *mut StateHandle<M>));
                    *state = std::ptr::null_mut();
                    fmi2OK
                }
                None => inst.error("fmi2FreeFMUstate: *FMUstate is not a state of this FMU"),
            }
        })
    }
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SerializedFMUstateSize", mask::FMU_STATE, |inst| {
            let Some(h) = StateHandle::<M>::from_ptr(state) else {
                return inst.error(
                    "fmi2SerializedFMUstateSize: FMUstate is NULL or not a state of this FMU",
                );
            };
            if size.is_null() {
                return inst.error("fmi2SerializedFMUstateSize: size pointer is NULL");
            }
            if h.bytes.is_none() {
                match snapshot::encode(&h.saved, inst.guid) {
                    Ok(b) => h.bytes = Some(b),
                    Err(e) => return inst.error(&format!("fmi2SerializedFMUstateSize: {e}")),
                }
            }
            *size = h.bytes.as_ref().map_or(0, Vec::len);
            fmi2OK
        })
    }
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SerializeFMUstate", mask::FMU_STATE, |inst| {
            let Some(h) = StateHandle::<M>::from_ptr(state) else {
                return inst
                    .error("fmi2SerializeFMUstate: FMUstate is NULL or not a state of this FMU");
            };
            if h.bytes.is_none() {
                match snapshot::encode(&h.saved, inst.guid) {
                    Ok(b) => h.bytes = Some(b),
                    Err(e) => return inst.error(&format!("fmi2SerializeFMUstate: {e}")),
                }
            }
            let b = h.bytes.as_deref().unwrap_or_default();
            if size < b.len() {
                return inst.error(&format!(
                    "fmi2SerializeFMUstate: buffer of {size} bytes is too small; fmi2SerializedFMUstateSize says {}",
                    b.len()
                ));
            }
            let Some(out) = slice_mut(bytes as *mut c_uchar, b.len()) else {
                return inst.error("fmi2SerializeFMUstate: serializedState is NULL");
            };
            out.copy_from_slice(b);
            fmi2OK
        })
    }
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2DeSerializeFMUstate", mask::FMU_STATE, |inst| {
            let Some(b) = slice(bytes as *const c_uchar, size) else {
                return inst.error("fmi2DeSerializeFMUstate: serializedState is NULL");
            };
            if state.is_null() {
                return inst.error("fmi2DeSerializeFMUstate: FMUstate pointer is NULL");
            }
            match snapshot::decode::<M>(b, inst.guid) {
                Ok(saved) => {
                    let mut h = StateHandle::new(saved);
                    h.bytes = Some(b.to_vec());
                    *state = Box::into_raw(Box::new(h)) as fmi2FMUstate;
                    fmi2OK
                }
                Err(e) => inst.error(&format!("fmi2DeSerializeFMUstate: {e}")),
            }
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Unsupported optional features
// ---------------------------------------------------------------------------------------------

pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    _v_unknown: *const fmi2ValueReference,
    _n_unknown: usize,
    _v_known: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2GetDirectionalDerivative",
            mask::DIRECTIONAL_DERIVATIVE,
            |inst| {
                inst.error("fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative=\"false\")")
            },
        )
    }
}

pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const f64,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2SetRealInputDerivatives",
            mask::SET_INPUT_DERIVATIVES,
            |inst| {
                inst.error(
                    "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=\"false\")",
                )
            },
        )
    }
}

pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut f64,
) -> fmi2Status {
    unsafe {
        call::<M>(
            c,
            "fmi2GetRealOutputDerivatives",
            mask::GET_OUTPUT_DERIVATIVES,
            |inst| {
                inst.error(
                    "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=\"0\")",
                )
            },
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Stepping
// ---------------------------------------------------------------------------------------------

/// `fmi2DoStep`: checks `current` against the FMU's time (relative tolerance
/// [`TIME_REL_TOL`]), `h > 0`, the stop time and the work limit ([`max_internal_steps`]),
/// then advances the model; afterwards the FMU's time is `current + h` (the host's
/// communication points are trusted within the tolerance, so no rounding accumulates here).
/// After the step every Real output is checked to be finite, then [`Model::check_state`]:
/// a non-finite value is `fmi2Error` (Error state) with a message naming the variable and
/// the time.
///
/// The checks that depend on `h` (h itself, the work limit, the stop time plus its
/// tolerance) run in full for a step size larger than every one that passed them, which is
/// remembered until a change that can alter them (any set other than of a Real input, a
/// state restore, a reset, a mode change). A step no larger (a master's `t_{n+1} - t_n`
/// varies in its last bits) checks `h > 0`, the time and the stop time in a few compares,
/// with the same outcome: the work limit holds for it (the internal steps do not decrease
/// with h, see [`Model::internal_steps`]), and the stop time's tolerance is the same
/// (remembered only while h <= |stopTime|, so that max(|stopTime|, h) = |stopTime|).
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current: f64,
    h: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2DoStep", mask::DO_STEP, |inst| {
            // false for h <= 0, for a NaN h and while no step size passed (NaN step_h)
            if !(h > 0.0 && h <= inst.step_h) {
                return do_step_new_size(inst, current, h);
            }
            // |current - time| <= tol, false for a NaN or an infinite current (h > 0 and
            // finite here, time finite or +-inf, so tol is never NaN); equal times need no
            // tolerance.
            let d = current - inst.time;
            if d != 0.0 {
                let a = inst.time.abs();
                let tol = TIME_REL_TOL * if a > h { a } else { h };
                let within = d.abs() <= tol;
                if !within {
                    return time_mismatch(inst, current, tol);
                }
            }
            if current + h > inst.stop_limit {
                return past_stop(inst, current, h);
            }
            if inst.tracing() {
                trace_step(inst, current, h);
            }
            step_now(inst, current, h)
        })
    }
}

/// `fmi2DoStep` with a step size not covered by one checked before: every entry check, in
/// order, then the step; remembers `h` when they pass (and it is no larger than |stopTime|).
#[inline(never)]
fn do_step_new_size<M: Model>(inst: &mut Instance<M>, current: f64, h: f64) -> fmi2Status {
    // `h < INFINITY` rather than is_finite(): the same test once h > 0 (NaN fails both).
    if !(h > 0.0 && h < f64::INFINITY) {
        return inst.error(&format!(
            "fmi2DoStep: communicationStepSize must be > 0 and finite, got {h}"
        ));
    }
    let tol = TIME_REL_TOL * inst.time.abs().max(h);
    if !current.is_finite() || (current - inst.time).abs() > tol {
        return time_mismatch(inst, current, tol);
    }
    let stop_limit = match inst.stop_time {
        Some(stop) => stop + TIME_REL_TOL * stop.abs().max(h),
        None => f64::INFINITY,
    };
    if current + h > stop_limit {
        return past_stop(inst, current, h);
    }
    if inst.tracing() {
        trace_step(inst, current, h);
    }
    if let Some(n) = inst.model.internal_steps(h) {
        if n.is_nan() || n > inst.max_internal_steps {
            return inst.error(&format!(
                "fmi2DoStep: a step of h = {h:e} s needs {n:.3e} internal steps, more than the limit of {:e} per step ({MAX_INTERNAL_STEPS_ENV} overrides it); refused, the FMU is unchanged at t = {current} s: use a smaller communication step",
                inst.max_internal_steps
            ));
        }
    }
    if inst.stop_time.is_none_or(|stop| h <= stop.abs()) {
        // every h' <= h passes the work limit and has this stop limit (see do_step)
        inst.step_h = h;
        inst.stop_limit = stop_limit;
    }
    step_now(inst, current, h)
}

#[cold]
#[inline(never)]
fn time_mismatch<M: Model>(inst: &Instance<M>, current: f64, tol: f64) -> fmi2Status {
    inst.error(&format!(
        "fmi2DoStep: currentCommunicationPoint {current} does not match the FMU's time {} (tolerance {tol:e})",
        inst.time
    ))
}

#[cold]
#[inline(never)]
fn past_stop<M: Model>(inst: &Instance<M>, current: f64, h: f64) -> fmi2Status {
    let stop = inst.stop_time.unwrap_or(f64::INFINITY);
    inst.error(&format!(
        "fmi2DoStep: step from {current} by {h} ends after the stopTime {stop}"
    ))
}

#[cold]
#[inline(never)]
fn trace_step<M: Model>(inst: &Instance<M>, current: f64, h: f64) {
    inst.log(
        fmi2OK,
        CAT_CALLS,
        &format!("fmi2DoStep: t = {current}, h = {h}"),
    );
}

/// The step itself, after the entry checks, and the checks of its results.
#[inline]
fn step_now<M: Model>(inst: &mut Instance<M>, current: f64, h: f64) -> fmi2Status {
    if let Err(e) = inst.model.do_step(current, h) {
        return model_failed(inst, "fmi2DoStep", &e);
    }
    let bad = inst.non_finite_output();
    if let Some(b) = bad.or_else(|| inst.model.check_state().err()) {
        return step_result_refused(inst, &b, current, h);
    }
    inst.time = current + h;
    fmi2OK
}

#[cold]
#[inline(never)]
fn step_result_refused<M: Model>(
    inst: &mut Instance<M>,
    bad: &str,
    current: f64,
    h: f64,
) -> fmi2Status {
    let msg = format!(
        "{bad} after the step from t = {current} s to t = {} s; likely cause: the model went numerically unstable (a parameter outside its physical range, e.g. a stiffness or gain too high for the step, or an input far out of range)",
        current + h
    );
    model_failed(inst, "fmi2DoStep", &msg)
}

/// `fmi2CancelStep`: steps are synchronous, so no step is ever in progress and the call is
/// always illegal.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, "fmi2CancelStep", mask::CANCEL_STEP, |_| fmi2OK) }
}

fn status_kind_name(k: c_int) -> String {
    match k {
        fmi2DoStepStatus => "fmi2DoStepStatus".into(),
        fmi2PendingStatus => "fmi2PendingStatus".into(),
        fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime".into(),
        fmi2Terminated => "fmi2Terminated".into(),
        k => format!("unknown status kind {k}"),
    }
}

pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    _value: *mut c_int,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetStatus", mask::STATUS, |inst| {
            inst.error(&format!(
                "fmi2GetStatus: {} not provided (steps are synchronous: fmi2DoStep never returns fmi2Pending)",
                status_kind_name(kind)
            ))
        })
    }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the FMU's current time.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetRealStatus", mask::STATUS, |inst| {
            if kind != fmi2LastSuccessfulTime {
                return inst.error(&format!(
                    "fmi2GetRealStatus: {} not provided (only fmi2LastSuccessfulTime)",
                    status_kind_name(kind)
                ));
            }
            if value.is_null() {
                return inst.error("fmi2GetRealStatus: value pointer is NULL");
            }
            *value = inst.time;
            fmi2OK
        })
    }
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    _value: *mut c_int,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetIntegerStatus", mask::STATUS, |inst| {
            inst.error(&format!(
                "fmi2GetIntegerStatus: {} not provided (no Integer status is defined by FMI 2.0)",
                status_kind_name(kind)
            ))
        })
    }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the models never ask the master
/// to stop).
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetBooleanStatus", mask::STATUS, |inst| {
            if kind != fmi2Terminated {
                return inst.error(&format!(
                    "fmi2GetBooleanStatus: {} not provided (only fmi2Terminated)",
                    status_kind_name(kind)
                ));
            }
            if value.is_null() {
                return inst.error("fmi2GetBooleanStatus: value pointer is NULL");
            }
            *value = fmi2False;
            fmi2OK
        })
    }
}

pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: c_int,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2GetStringStatus", mask::STATUS, |inst| {
            inst.error(&format!(
                "fmi2GetStringStatus: {} not provided (no asynchronous step is ever pending)",
                status_kind_name(kind)
            ))
        })
    }
}
