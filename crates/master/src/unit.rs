//! The co-simulation unit: the one interface every algorithm is written against.

use crate::error::{MasterError, Result};

/// FMI 2.0 causality of a variable, as the master reads it from a modelDescription
/// (`causality` attribute) or from an in-process model's table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    /// The modelDescription spelling (`"calculatedParameter"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }

    /// Parses the modelDescription spelling; `None` for anything else.
    pub fn parse(s: &str) -> Option<Self> {
        [
            Causality::Parameter,
            Causality::CalculatedParameter,
            Causality::Input,
            Causality::Output,
            Causality::Local,
            Causality::Independent,
        ]
        .into_iter()
        .find(|c| c.name() == s)
    }
}

/// FMI 2.0 variability of a variable (`variability` attribute).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    /// The modelDescription spelling.
    pub fn name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }

    /// Parses the modelDescription spelling; `None` for anything else.
    pub fn parse(s: &str) -> Option<Self> {
        [
            Variability::Constant,
            Variability::Fixed,
            Variability::Tunable,
            Variability::Discrete,
            Variability::Continuous,
        ]
        .into_iter()
        .find(|c| c.name() == s)
    }
}

/// The FMI type of a scalar variable as the master sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScalarKind {
    Real,
    Integer,
    Boolean,
    String,
    /// Read and written as an FMI Integer: the items as (name, value).
    Enumeration {
        items: Vec<(String, i32)>,
    },
}

impl ScalarKind {
    /// FMI type name used in error messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            ScalarKind::Real => "Real",
            ScalarKind::Integer => "Integer",
            ScalarKind::Boolean => "Boolean",
            ScalarKind::String => "String",
            ScalarKind::Enumeration { .. } => "Enumeration",
        }
    }
}

/// One variable of a unit: what the master needs to connect, set and record it.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableInfo {
    pub name: String,
    pub value_reference: u32,
    pub kind: ScalarKind,
    pub causality: Causality,
    pub variability: Variability,
}

/// One co-simulation unit (an FMI 2.0 CS instance or an in-process model).
///
/// Call order (as FMI 2.0 CS): parameters set -> `setup_experiment` ->
/// `enter_initialization` -> inputs set -> `exit_initialization` -> repeated
/// (set inputs, `do_step`, get outputs) -> `terminate`. Times in s.
///
/// The hot-path calls (`get_reals`, `set_reals`, `do_step`, `get_state`, `set_state`) must
/// not allocate on success.
pub trait Unit: Send {
    /// The instance name (unique within a system).
    fn name(&self) -> &str;
    /// The unit's variables, in modelDescription order.
    fn variables(&self) -> &[VariableInfo];
    /// Looks a variable up by its exact name.
    fn variable(&self, name: &str) -> Option<&VariableInfo> {
        self.variables().iter().find(|v| v.name == name)
    }
    /// Whether `get_state`/`set_state` work (FMI canGetAndSetFMUstate).
    fn can_get_set_state(&self) -> bool;

    /// fmi2SetupExperiment: start time `t0`, optional stop time (both s).
    fn setup_experiment(&mut self, t0: f64, stop: Option<f64>) -> Result<()>;
    fn enter_initialization(&mut self) -> Result<()>;
    fn exit_initialization(&mut self) -> Result<()>;
    /// Advance from communication point `t` by `h` (s) with the inputs as last set.
    fn do_step(&mut self, t: f64, h: f64) -> Result<()>;
    fn terminate(&mut self) -> Result<()>;

    /// Reads the Real variables `vrs` into `out` (same length).
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()>;
    /// Writes the Real variables `vrs` from `values` (same length).
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<()>;
    /// Integer and Enumeration variables.
    fn get_integer(&mut self, vr: u32) -> Result<i32>;
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<()>;
    fn get_boolean(&mut self, vr: u32) -> Result<bool>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<()>;
    fn get_string(&mut self, vr: u32) -> Result<String>;
    fn set_string(&mut self, vr: u32, value: &str) -> Result<()>;

    /// Saves the complete state into the unit's rollback slot (fmi2GetFMUstate, reusing
    /// the slot's memory after the first call).
    fn get_state(&mut self) -> Result<()>;
    /// Restores the state last saved by `get_state` (fmi2SetFMUstate); may be repeated.
    fn set_state(&mut self) -> Result<()>;

    /// Convenience: one Real by value reference.
    fn get_real(&mut self, vr: u32) -> Result<f64> {
        let mut out = [0.0];
        self.get_reals(&[vr], &mut out)?;
        Ok(out[0])
    }
    /// Convenience: one Real by value reference.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<()> {
        self.set_reals(&[vr], &[value])
    }

    /// One unit's part of a Gauss-Seidel macro step in one call: sets the Real inputs
    /// `in_vrs` to `in_vals` (skipped when empty), steps from `t` by `h` (s), reads the Real
    /// variables `out_vrs` into `out` (skipped when empty). The error says which of the
    /// three calls failed. The provided body is compiled for each unit type, so the three
    /// calls are direct (no dispatch between them); `Box<dyn Unit>` forwards it as one call.
    fn exchange(
        &mut self,
        in_vrs: &[u32],
        in_vals: &[f64],
        t: f64,
        h: f64,
        out_vrs: &[u32],
        out: &mut [f64],
    ) -> std::result::Result<(), ExchangeError> {
        if !in_vrs.is_empty() {
            self.set_reals(in_vrs, in_vals)
                .map_err(ExchangeError::Set)?;
        }
        self.do_step(t, h).map_err(ExchangeError::Step)?;
        if !out_vrs.is_empty() {
            self.get_reals(out_vrs, out).map_err(ExchangeError::Get)?;
        }
        Ok(())
    }
}

/// Which call of [`Unit::exchange`] failed, with its error.
#[derive(Debug)]
pub enum ExchangeError {
    Set(MasterError),
    Step(MasterError),
    Get(MasterError),
}

impl<U: Unit + ?Sized> Unit for Box<U> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn variables(&self) -> &[VariableInfo] {
        (**self).variables()
    }
    fn variable(&self, name: &str) -> Option<&VariableInfo> {
        (**self).variable(name)
    }
    fn can_get_set_state(&self) -> bool {
        (**self).can_get_set_state()
    }
    fn setup_experiment(&mut self, t0: f64, stop: Option<f64>) -> Result<()> {
        (**self).setup_experiment(t0, stop)
    }
    fn enter_initialization(&mut self) -> Result<()> {
        (**self).enter_initialization()
    }
    fn exit_initialization(&mut self) -> Result<()> {
        (**self).exit_initialization()
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        (**self).do_step(t, h)
    }
    fn terminate(&mut self) -> Result<()> {
        (**self).terminate()
    }
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        (**self).get_reals(vrs, out)
    }
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        (**self).set_reals(vrs, values)
    }
    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        (**self).get_integer(vr)
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<()> {
        (**self).set_integer(vr, value)
    }
    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        (**self).get_boolean(vr)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<()> {
        (**self).set_boolean(vr, value)
    }
    fn get_string(&mut self, vr: u32) -> Result<String> {
        (**self).get_string(vr)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<()> {
        (**self).set_string(vr, value)
    }
    fn get_state(&mut self) -> Result<()> {
        (**self).get_state()
    }
    fn set_state(&mut self) -> Result<()> {
        (**self).set_state()
    }
    fn exchange(
        &mut self,
        in_vrs: &[u32],
        in_vals: &[f64],
        t: f64,
        h: f64,
        out_vrs: &[u32],
        out: &mut [f64],
    ) -> std::result::Result<(), ExchangeError> {
        (**self).exchange(in_vrs, in_vals, t, h, out_vrs, out)
    }
}
