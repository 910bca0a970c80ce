//! The contract between the generic FMI 2.0 Co-Simulation layer and one model.
//!
//! A model (an FMU adapter in `pulsr-fmu-models`) implements [`Model`]: it declares its
//! variable table (the single source of truth from which `modelDescription/NAME.xml` is
//! generated and checked), and answers get/set by value reference and `do_step`. The layer
//! owns everything FMI: the C ABI, the state machine, logging, panics, FMU state handles and
//! their by-value serialisation. The same `Model` value can be driven in-process, without the
//! C ABI, by the co-simulation master (that is how FMI overhead is measured).

use serde::{de::DeserializeOwned, Serialize};
use std::path::PathBuf;

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// Type and start value of a variable.
///
/// `Enumeration` is a choice among named items, exported as an FMI **Integer** code
/// (1 = the first item) with min = 1 and max = the number of items, its codes listed in
/// the description ("Integer code: 1 = fml, 2 = tc") and its items in the
/// modelDescription's `VendorAnnotations/Tool[@name="pulsr"]/Choices`, from which a pulsr
/// master sets it by item name. Not an FMI Enumeration: libcosim ignores those, while every
/// host (fmpy, libcosim, Simulink's FMU block) sets an Integer.
#[derive(Debug, Clone, PartialEq)]
pub enum VarType {
    Real {
        start: Option<f64>,
        /// SI unit string written to the XML (e.g. "m", "N", "rad/s"); `None` for dimensionless.
        unit: Option<&'static str>,
        /// Declared range (the XML's min/max), checked at initialization.
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    String {
        start: Option<String>,
    },
    Enumeration {
        type_name: &'static str,
        /// Item names, value = index + 1.
        items: &'static [&'static str],
        start: Option<i32>,
    },
}

/// One scalar variable of an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub ty: VarType,
    pub description: String,
    /// For an InitialUnknown (output or calculated parameter): the knowns (inputs and
    /// parameters, by name) its value in Initialization Mode depends on, written as the
    /// modelDescription's `dependencies` (`dependenciesKind` "dependent"); `Some(&[])`:
    /// on none. `None`: not declared, which FMI 2.0 reads as "on every known". See
    /// [`crate::deps`].
    pub initial_dependencies: Option<&'static [&'static str]>,
}

/// Static facts about a model written to its modelDescription.xml.
#[derive(Debug, Clone)]
pub struct ModelInfo {
    /// Also the FMU file stem, the .so name (without `lib`) and the export prefix-free identifier.
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    pub description: &'static str,
    /// Default experiment step size (s) written to DefaultExperiment.
    pub default_step: f64,
    /// Default stop time (s) written to DefaultExperiment.
    pub default_stop: f64,
    /// True when an output may change as soon as an input is set, before the next
    /// `do_step`: the modelDescription's Outputs then list no dependencies (FMI 2.0 reads
    /// that as "on every input"). False: outputs change only in `do_step` (they depend on
    /// the inputs of earlier communication points only), written as `dependencies=""` so
    /// that a host sees there is no algebraic loop through the FMU; tested with
    /// [`crate::deps::check_no_feedthrough`].
    pub direct_feedthrough: bool,
}

/// What `fmi2Instantiate` gives a model.
#[derive(Debug, Clone)]
pub struct InstantiateContext {
    pub instance_name: String,
    /// Decoded filesystem path of the FMU's `resources/` directory, when the host gave one.
    pub resources_dir: Option<PathBuf>,
}

/// Result type of every model call: the error text is logged by the layer and turned into
/// `fmi2Error`.
pub type ModelResult<T> = Result<T, String>;

/// A co-simulation model behind the FMI layer.
///
/// Life cycle (the layer enforces the order): `instantiate` -> parameters and start values
/// set -> `enter_initialization` -> inputs set -> `exit_initialization` -> repeated
/// (set inputs, `do_step`, get outputs) -> drop. `Clone` is used for `fmi2GetFMUstate`;
/// `Serialize`/`DeserializeOwned` for `fmi2SerializeFMUstate` (by value, no pointers).
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// Static description of the model.
    fn info() -> ModelInfo;
    /// The variable table; value references must be unique. Built once per process.
    fn variables() -> &'static [Variable];
    /// The value reference of the variable called `name`.
    fn value_reference(name: &str) -> Option<u32> {
        Self::variables()
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.value_reference)
    }
    /// Create an instance with all variables at their start values.
    fn instantiate(ctx: &InstantiateContext) -> ModelResult<Self>;

    /// Called by `fmi2EnterInitializationMode`, after parameters were set.
    fn enter_initialization(&mut self, _start_time: f64) -> ModelResult<()> {
        Ok(())
    }
    /// Called by `fmi2ExitInitializationMode`: outputs must be valid afterwards.
    fn exit_initialization(&mut self) -> ModelResult<()> {
        Ok(())
    }
    /// Advance from `t` by `h` (s), with inputs held as last set.
    fn do_step(&mut self, t: f64, h: f64) -> ModelResult<()>;
    /// The number of internal steps `do_step(t, h)` would take (for models that sub-step), so
    /// that the layer can refuse a step that would exceed its work limit instead of hanging
    /// (see [`crate::abi::max_internal_steps`]). `None`: the work does not grow with `h`.
    ///
    /// Must not decrease as `h` grows, and may depend on `h` and on what parameter sets,
    /// state restores and resets change, not on the inputs or on what stepping changes: the
    /// layer asks for a step size larger than every one that passed, and again after any
    /// set other than of a Real input, a state restore, a reset or a mode change.
    fn internal_steps(&self, _h: f64) -> Option<f64> {
        None
    }
    /// Checked by the layer after every successful `do_step` (after the scan of the Real
    /// outputs): `Err` names the internal quantity that is no longer valid (e.g. a non-finite
    /// state) and becomes `fmi2Error`. Nothing to check by default.
    fn check_state(&self) -> ModelResult<()> {
        Ok(())
    }
    /// Whether every Real output is finite, answered from the model's own fields (a fast
    /// path of the layer's scan after each step). `Some(true)` must mean that every output
    /// read through [`Model::get_real`] is finite; anything else (`None`, the default, or
    /// `Some(false)`) makes the layer read every output through [`Model::get_real`] to name
    /// the first non-finite one.
    fn outputs_finite(&self) -> Option<bool> {
        None
    }
    /// Called by `fmi2Terminate` (after the last step); nothing to do by default.
    fn terminate(&mut self) -> ModelResult<()> {
        Ok(())
    }

    fn get_real(&self, vr: u32) -> ModelResult<f64>;
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()>;
    /// True when [`Model::get_reals`] returns `Err` for every value reference that is not a
    /// Real variable of [`Model::variables`] (unknown, or of another type): `fmi2GetReal`
    /// then hands the host's references to it unchecked and checks them (naming the bad one)
    /// only when it fails. False (the default): the layer checks every reference first.
    /// [`crate::delegate_variables!`] sets it (the derive's blocks answer only their Reals).
    const GET_REALS_REFUSES_NON_REALS: bool = false;
    /// Reads the Real variables `vrs` into `out` (same length) in order, stopping at the
    /// first error: one call per `fmi2GetReal` (and per batch of an in-process host). The
    /// default calls [`Model::get_real`] for each; [`crate::delegate_variables!`] reads the
    /// `f64` fields through the block's flat [`crate::vars::RealTable`].
    fn get_reals(&self, vrs: &[u32], out: &mut [f64]) -> ModelResult<()> {
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            *o = self.get_real(vr)?;
        }
        Ok(())
    }
    /// Writes the Real variables `vrs` from `values` in order, stopping at the first error:
    /// exactly what [`Model::set_real`] for each does (the default), in one call.
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> ModelResult<()> {
        for (&vr, &v) in vrs.iter().zip(values) {
            self.set_real(vr, v)?;
        }
        Ok(())
    }
    /// The hot path of `fmi2SetReal`: stores `values` into the Real inputs `vrs` in order, as
    /// [`Model::set_real`] would, and stops at the first reference that is not a Real input
    /// (causality input, not constant) or whose value is not finite, leaving it unset.
    /// Returns how many were set. The layer sets the rest, from that one, through its checked
    /// path (which explains a refusal). The default sets none, so every value goes through
    /// the checked path.
    fn set_inputs(&mut self, _vrs: &[u32], _values: &[f64]) -> usize {
        0
    }
    fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        Err(format!("no Integer variable with value reference {vr}"))
    }
    fn set_integer(&mut self, vr: u32, _value: i32) -> ModelResult<()> {
        Err(format!("no Integer variable with value reference {vr}"))
    }
    fn get_boolean(&self, vr: u32) -> ModelResult<bool> {
        Err(format!("no Boolean variable with value reference {vr}"))
    }
    fn set_boolean(&mut self, vr: u32, _value: bool) -> ModelResult<()> {
        Err(format!("no Boolean variable with value reference {vr}"))
    }
    fn get_string(&self, vr: u32) -> ModelResult<String> {
        Err(format!("no String variable with value reference {vr}"))
    }
    fn set_string(&mut self, vr: u32, _value: &str) -> ModelResult<()> {
        Err(format!("no String variable with value reference {vr}"))
    }
}
