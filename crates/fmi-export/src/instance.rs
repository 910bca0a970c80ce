//! One FMU instance behind an `fmi2Component` pointer: the model, its lifecycle phase, the
//! host's callbacks and the per-instance lookup of value references. Nothing is global: every
//! instance owns all it uses, so instances in different threads are independent.

use crate::ffi::*;
use crate::model::{Causality, InstantiateContext, Model, VarType, Variability, Variable};
use crate::state::Phase;
use std::any::TypeId;
use std::ffi::{c_int, CStr, CString};

/// Log category indices (bit positions), matching [`crate::xml::LOG_CATEGORIES`].
pub(crate) const CAT_ERROR: u32 = 0;
pub(crate) const CAT_WARNING: u32 = 1;
pub(crate) const CAT_CALLS: u32 = 2;
const CATEGORY_NAMES: [&CStr; 3] = [c"logStatusError", c"logStatusWarning", c"logCalls"];

/// The base type of a variable as seen by the get/set functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Real,
    Integer,
    Boolean,
    String,
    /// Read and written through the Integer functions; holds the number of items.
    Enumeration(i32),
}

impl Kind {
    fn of(t: &VarType) -> Kind {
        match t {
            VarType::Real { .. } => Kind::Real,
            VarType::Integer { .. } => Kind::Integer,
            VarType::Boolean { .. } => Kind::Boolean,
            VarType::String { .. } => Kind::String,
            VarType::Enumeration { items, .. } => Kind::Enumeration(items.len() as i32),
        }
    }
    /// Whether a variable of this kind is read and written through `api`'s functions
    /// (Enumerations through the Integer ones).
    #[inline]
    fn same_api(self, api: Kind) -> bool {
        matches!(
            (self, api),
            (Kind::Real, Kind::Real)
                | (
                    Kind::Integer | Kind::Enumeration(_),
                    Kind::Integer | Kind::Enumeration(_)
                )
                | (Kind::Boolean, Kind::Boolean)
                | (Kind::String, Kind::String)
        )
    }
    fn api_name(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer | Kind::Enumeration(_) => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
    fn type_name(self) -> &'static str {
        match self {
            Kind::Enumeration(_) => "Enumeration",
            k => k.api_name(),
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct VarMeta {
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub index: u32,
}

/// Value reference -> variable metadata. Dense table when the references are small (the
/// usual case), sorted list with binary search otherwise.
pub(crate) struct VarLookup {
    meta: Vec<VarMeta>,
    dense: Vec<u32>, // vr -> index + 1, 0 = none
    /// vr -> `FAST_*` bits (dense case only): the hot get/set paths test one byte and fall
    /// back to the full checks (and their messages) when the bit is not set.
    fast: Vec<u8>,
    sorted: Vec<(u32, u32)>,
}

/// A Real variable: `fmi2GetReal` may read it whenever getting is legal.
const FAST_GET_REAL: u8 = 1;
/// A non-constant Real input: `fmi2SetReal` may write it whenever setting is legal.
const FAST_SET_REAL: u8 = 2;

impl VarLookup {
    pub fn new(vars: &[Variable]) -> VarLookup {
        let meta: Vec<VarMeta> = vars
            .iter()
            .enumerate()
            .map(|(i, v)| VarMeta {
                kind: Kind::of(&v.ty),
                causality: v.causality,
                variability: v.variability,
                index: i as u32,
            })
            .collect();
        let max = vars.iter().map(|v| v.value_reference).max().unwrap_or(0);
        let mut dense = Vec::new();
        let mut fast = Vec::new();
        let mut sorted = Vec::new();
        if max < 65536 {
            dense = vec![0; max as usize + 1];
            fast = vec![0; max as usize + 1];
            for (i, v) in vars.iter().enumerate() {
                dense[v.value_reference as usize] = i as u32 + 1;
                let m = &meta[i];
                if m.kind == Kind::Real {
                    let mut f = FAST_GET_REAL;
                    if m.causality == Causality::Input && m.variability != Variability::Constant {
                        f |= FAST_SET_REAL;
                    }
                    fast[v.value_reference as usize] = f;
                }
            }
        } else {
            sorted = vars
                .iter()
                .enumerate()
                .map(|(i, v)| (v.value_reference, i as u32))
                .collect();
            sorted.sort_unstable();
        }
        VarLookup {
            meta,
            dense,
            fast,
            sorted,
        }
    }

    /// Whether `vr` is a Real variable (false also when unknown or not in the dense table).
    #[inline]
    pub fn fast_get_real(&self, vr: u32) -> bool {
        self.fast
            .get(vr as usize)
            .is_some_and(|&f| f & FAST_GET_REAL != 0)
    }

    /// Whether `vr` is a non-constant Real input (false otherwise, or when not in the dense
    /// table).
    #[inline]
    pub fn fast_set_real(&self, vr: u32) -> bool {
        self.fast
            .get(vr as usize)
            .is_some_and(|&f| f & FAST_SET_REAL != 0)
    }

    #[inline]
    pub fn get(&self, vr: u32) -> Option<&VarMeta> {
        if !self.dense.is_empty() {
            match self.dense.get(vr as usize) {
                Some(&i) if i > 0 => Some(&self.meta[i as usize - 1]),
                _ => None,
            }
        } else {
            self.sorted
                .binary_search_by_key(&vr, |e| e.0)
                .ok()
                .map(|k| &self.meta[self.sorted[k].1 as usize])
        }
    }
}

/// The model type of an instance, as one word: the address of [`type_id_of`] for `M`, which
/// is a function of its own per type (each returns its type's `TypeId`, so no two have the
/// same code to be merged). One compare per call instead of a 128-bit `TypeId`'s; it also
/// tells apart instances of the same model from another copy of the binary. It is the
/// instance's only tag: a word that a foreign object holds by chance no more often than a
/// 64-bit magic number, and never 0 (what [`Instance::invalidate`] leaves).
#[inline]
fn type_tag<M: 'static>() -> usize {
    type_id_of::<M> as fn() -> TypeId as usize
}

#[inline(never)]
fn type_id_of<M: 'static>() -> TypeId {
    TypeId::of::<M>()
}

/// Snapshot of everything an FMU state restores (model and lifecycle).
#[derive(Clone)]
pub(crate) struct Saved<M> {
    pub phase: Phase,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub model: M,
}

pub(crate) struct Instance<M: Model> {
    /// [`type_tag`] of the model type (in this binary), checked before a component pointer
    /// is used; 0 once freed.
    type_tag: usize,
    pub name: CString,
    pub ctx: InstantiateContext,
    pub guid: &'static str,
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    logging_on: bool,
    /// Enabled categories (bit per category) while `logging_on`.
    categories: u32,
    pub phase: Phase,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub model: M,
    pub lookup: VarLookup,
    /// Value references of the Real outputs, scanned for non-finite values after each step.
    pub real_outputs: Vec<u32>,
    /// Work limit of one `fmi2DoStep` in internal steps (see [`crate::abi::max_internal_steps`]).
    pub max_internal_steps: f64,
    /// The largest step size that passed the entry checks of `fmi2DoStep` that depend on
    /// it (finite, within the work limit, no larger than |stopTime|): every step size in
    /// (0, step_h] passes them too. NaN when none did since the last change that can alter
    /// them (see [`Instance::step_checks_stale`]).
    pub step_h: f64,
    /// For every h in (0, step_h]: the latest end of a step, stopTime plus its tolerance
    /// TIME_REL_TOL * |stopTime| (+inf without a stopTime), computed as the check does.
    pub stop_limit: f64,
    /// Whether `logCalls` messages are delivered ([`Instance::tracing`], kept up to date).
    trace_calls: bool,
    /// Backing store of the strings handed out by the last `fmi2GetString`.
    pub strings: Vec<CString>,
}

impl<M: Model> Instance<M> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: CString,
        ctx: InstantiateContext,
        guid: &'static str,
        logger: fmi2CallbackLogger,
        env: fmi2ComponentEnvironment,
        logging_on: bool,
        model: M,
    ) -> Self {
        Instance {
            type_tag: type_tag::<M>(),
            name,
            ctx,
            guid,
            logger,
            env,
            logging_on,
            categories: u32::MAX,
            phase: Phase::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            model,
            lookup: VarLookup::new(M::variables()),
            real_outputs: M::variables()
                .iter()
                .filter(|v| {
                    v.causality == Causality::Output && matches!(v.ty, VarType::Real { .. })
                })
                .map(|v| v.value_reference)
                .collect(),
            max_internal_steps: crate::abi::DEFAULT_MAX_INTERNAL_STEPS,
            step_h: f64::NAN,
            stop_limit: f64::INFINITY,
            trace_calls: false,
            strings: Vec::new(),
        }
        .with_trace_flag()
    }

    fn with_trace_flag(mut self) -> Self {
        self.set_logging(self.logging_on, self.categories);
        self
    }

    /// Debug logging on or off, with the enabled categories (bit per category).
    pub fn set_logging(&mut self, on: bool, categories: u32) {
        self.logging_on = on;
        self.categories = categories;
        self.trace_calls = on && categories & (1 << CAT_CALLS) != 0 && self.logger.is_some();
    }

    /// Forget the step size whose checks passed: the next `fmi2DoStep` checks it (and asks
    /// the model for its internal steps) again. Called on every change that can alter them:
    /// any set other than of a Real input, a state restore, a reset, a mode change.
    #[inline]
    pub fn step_checks_stale(&mut self) {
        self.step_h = f64::NAN;
    }

    /// Reinterpret a component pointer. `None` for NULL, for a misaligned pointer and for a
    /// pointer that is not a live instance of this model type (its tag is not this type's:
    /// another model, a foreign object or a freed instance).
    ///
    /// # Safety
    /// `c` must be NULL or point to readable memory of at least an `Instance<M>`'s size that
    /// was returned by `instantiate::<M>` and not freed.
    #[inline]
    pub unsafe fn from_ptr<'a>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
        if c.is_null() || !c.cast::<Instance<M>>().is_aligned() {
            return None;
        }
        let inst = unsafe { &mut *(c as *mut Instance<M>) };
        (inst.type_tag == type_tag::<M>()).then_some(inst)
    }

    /// The first Real output that is not finite, as "'name' (vr N) = value": the model's
    /// one-pass answer ([`Model::outputs_finite`]) first, the reads that name the variable
    /// only when it does not say "all finite".
    #[inline]
    pub fn non_finite_output(&self) -> Option<String> {
        if self.model.outputs_finite() == Some(true) {
            return None;
        }
        self.find_non_finite_output()
    }

    #[cold]
    #[inline(never)]
    fn find_non_finite_output(&self) -> Option<String> {
        self.real_outputs
            .iter()
            .find_map(|&vr| match self.model.get_real(vr) {
                Ok(v) if v.is_finite() => None,
                Ok(v) => Some(format!("output '{}' (vr {vr}) is {v}", self.var_name(vr))),
                Err(e) => Some(format!("output vr {vr} cannot be read: {e}")),
            })
    }

    /// Name of a known value reference (empty when unknown).
    pub fn var_name(&self, vr: u32) -> &'static str {
        self.lookup
            .get(vr)
            .map_or("", |m| M::variables()[m.index as usize].name.as_str())
    }

    pub fn invalidate(&mut self) {
        self.type_tag = 0;
    }

    pub fn saved(&self) -> Saved<M> {
        Saved {
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            model: self.model.clone(),
        }
    }

    pub fn restore(&mut self, s: &Saved<M>) {
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.model.clone_from(&s.model);
    }

    fn enabled(&self, status: fmi2Status, category: u32) -> bool {
        status >= fmi2Status::fmi2Error
            || (self.logging_on && self.categories & (1 << category) != 0)
    }

    /// Whether a `logCalls` message would be delivered (check before formatting one).
    #[inline]
    pub fn tracing(&self) -> bool {
        self.trace_calls
    }

    pub fn log(&self, status: fmi2Status, category: u32, msg: &str) {
        if self.enabled(status, category) {
            emit(
                self.logger,
                self.env,
                &self.name,
                status,
                CATEGORY_NAMES[category as usize],
                msg,
            );
        }
    }

    pub fn error(&self, msg: &str) -> fmi2Status {
        self.log(fmi2Status::fmi2Error, CAT_ERROR, msg);
        fmi2Status::fmi2Error
    }

    pub fn warning(&self, msg: &str) {
        self.log(fmi2Status::fmi2Warning, CAT_WARNING, msg);
    }

    /// Check that `fname` may be called now; log and refuse otherwise.
    #[inline]
    pub fn allowed(&self, fname: &str, mask: u16) -> bool {
        if mask & self.phase.bit() != 0 {
            return true;
        }
        self.refuse(fname, mask)
    }

    #[cold]
    #[inline(never)]
    fn refuse(&self, fname: &str, mask: u16) -> bool {
        self.error(&format!(
            "{fname}: illegal call in state {} (allowed in: {})",
            self.phase.name(),
            Phase::names_in(mask)
        ));
        false
    }

    /// Metadata of `vr` for reading through the `api` functions ("Real", "Integer", ...).
    /// The success path is a table lookup and an enum compare; the messages are built only
    /// on failure.
    #[inline]
    pub fn readable(&self, fname: &str, vr: u32, api: Kind) -> Result<VarMeta, String> {
        match self.lookup.get(vr) {
            Some(m) if m.kind.same_api(api) => Ok(*m),
            Some(m) => Err(self.wrong_kind(fname, vr, *m, api)),
            None => Err(unknown_vr(fname, vr)),
        }
    }

    #[cold]
    #[inline(never)]
    fn wrong_kind(&self, fname: &str, vr: u32, m: VarMeta, api: Kind) -> String {
        format!(
            "{fname}: value reference {vr} ('{}') is a {} variable, not a {}",
            M::variables()[m.index as usize].name,
            m.kind.type_name(),
            api.api_name()
        )
    }

    /// Metadata of `vr` for writing now: right type, and a causality/variability that may be
    /// set in the current phase (parameters and inputs before initialisation ends; inputs and
    /// tunable parameters afterwards; never outputs, locals, calculated parameters, constants).
    #[inline]
    pub fn writable(&self, fname: &str, vr: u32, api: Kind) -> Result<VarMeta, String> {
        let m = self.readable(fname, vr, api)?;
        let ok = m.variability != Variability::Constant
            && match m.causality {
                Causality::Input => true,
                Causality::Parameter => {
                    self.phase != Phase::StepComplete || m.variability == Variability::Tunable
                }
                _ => false,
            };
        if ok {
            Ok(m)
        } else {
            Err(self.not_writable(fname, vr, m))
        }
    }

    #[cold]
    #[inline(never)]
    fn not_writable(&self, fname: &str, vr: u32, m: VarMeta) -> String {
        let name = M::variables()[m.index as usize].name.as_str();
        if m.variability == Variability::Constant {
            return format!("{fname}: '{name}' (vr {vr}) is a constant");
        }
        match m.causality {
            Causality::Parameter => format!(
                "{fname}: '{name}' (vr {vr}) is a fixed parameter; it can only be set before fmi2ExitInitializationMode"
            ),
            c => format!("{fname}: '{name}' (vr {vr}) has causality {c:?} and cannot be set"),
        }
    }
}

#[cold]
#[inline(never)]
fn unknown_vr(fname: &str, vr: u32) -> String {
    format!("{fname}: unknown value reference {vr}")
}

/// Send one message to the host's logger as `logger(env, name, status, category, "%s", msg)`.
pub(crate) fn emit(
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    category: &CStr,
    msg: &str,
) {
    let Some(f) = logger else { return };
    let text = CString::new(msg.replace('\0', "\\0")).unwrap_or_default();
    // SAFETY: the host promised a valid logger; every pointer passed is a live C string and
    // the format "%s" consumes exactly the one argument given.
    unsafe {
        f(
            env,
            name.as_ptr(),
            status as c_int,
            category.as_ptr(),
            c"%s".as_ptr(),
            text.as_ptr(),
        )
    }
}

/// Index of a log category name.
pub(crate) fn category_index(name: &str) -> Option<u32> {
    CATEGORY_NAMES
        .iter()
        .position(|c| c.to_str() == Ok(name))
        .map(|i| i as u32)
}

pub(crate) fn category_names() -> String {
    CATEGORY_NAMES
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(", ")
}
