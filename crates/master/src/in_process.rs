//! A model driven directly through its `fmi_export::Model` implementation, without the C ABI.
//!
//! Same variable table and same call sequence as the FMU built from the same adapter, so a
//! system gives the same numbers with or without FMI; the difference in run time is the FMI
//! overhead.

use crate::error::{MasterError, Result};
use crate::unit::{Causality, ScalarKind, Unit, Variability, VariableInfo};
use fmi_export::{InstantiateContext, Model, VarType};

/// Converts a model's variable table to the master's view.
pub fn variable_infos<M: Model>() -> Vec<VariableInfo> {
    M::variables()
        .iter()
        .map(|v| VariableInfo {
            name: v.name.clone(),
            value_reference: v.value_reference,
            kind: match &v.ty {
                VarType::Real { .. } => ScalarKind::Real,
                VarType::Integer { .. } => ScalarKind::Integer,
                VarType::Boolean { .. } => ScalarKind::Boolean,
                VarType::String { .. } => ScalarKind::String,
                VarType::Enumeration { items, .. } => ScalarKind::Enumeration {
                    items: items
                        .iter()
                        .zip(1..)
                        .map(|(s, value)| (s.to_string(), value))
                        .collect(),
                },
            },
            causality: causality(v.causality),
            variability: variability(v.variability),
        })
        .collect()
}

/// The master's causality for an exporting model's (the two crates stay independent: the
/// master reads FMUs that fmi-export never built).
fn causality(c: fmi_export::Causality) -> Causality {
    use fmi_export::Causality as C;
    match c {
        C::Parameter => Causality::Parameter,
        C::CalculatedParameter => Causality::CalculatedParameter,
        C::Input => Causality::Input,
        C::Output => Causality::Output,
        C::Local => Causality::Local,
        C::Independent => Causality::Independent,
    }
}

fn variability(v: fmi_export::Variability) -> Variability {
    use fmi_export::Variability as V;
    match v {
        V::Constant => Variability::Constant,
        V::Fixed => Variability::Fixed,
        V::Tunable => Variability::Tunable,
        V::Discrete => Variability::Discrete,
        V::Continuous => Variability::Continuous,
    }
}

/// An in-process co-simulation unit wrapping one `M`.
pub struct InProcessUnit<M: Model> {
    name: String,
    variables: Vec<VariableInfo>,
    model: M,
    saved: Option<M>,
    start_time: f64,
}

impl<M: Model> InProcessUnit<M> {
    /// Instantiates `M` with no resources directory.
    pub fn new(instance_name: &str) -> Result<Self> {
        Self::with_context(InstantiateContext {
            instance_name: instance_name.to_string(),
            resources_dir: None,
        })
    }

    /// Instantiates `M` with the given context (e.g. a resources directory).
    pub fn with_context(ctx: InstantiateContext) -> Result<Self> {
        let model = M::instantiate(&ctx)
            .map_err(|e| MasterError::unit(&ctx.instance_name, "instantiate", e))?;
        Ok(InProcessUnit {
            name: ctx.instance_name,
            variables: variable_infos::<M>(),
            model,
            saved: None,
            start_time: 0.0,
        })
    }

    /// The wrapped model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The wrapped model, mutably (bypasses the FMI call sequence: use with care).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }

    fn err(&self, call: &'static str, e: String) -> MasterError {
        MasterError::unit(&self.name, call, e)
    }
}

impl<M: Model> Unit for InProcessUnit<M> {
    fn name(&self) -> &str {
        &self.name
    }
    fn variables(&self) -> &[VariableInfo] {
        &self.variables
    }
    fn can_get_set_state(&self) -> bool {
        true
    }
    fn setup_experiment(&mut self, t0: f64, _stop: Option<f64>) -> Result<()> {
        self.start_time = t0;
        Ok(())
    }
    fn enter_initialization(&mut self) -> Result<()> {
        self.model
            .enter_initialization(self.start_time)
            .map_err(|e| self.err("enter_initialization", e))
    }
    fn exit_initialization(&mut self) -> Result<()> {
        self.model
            .exit_initialization()
            .map_err(|e| self.err("exit_initialization", e))
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        if h.is_nan() || h <= 0.0 {
            return Err(self.err("do_step", format!("step size {h} s is not positive")));
        }
        self.model.do_step(t, h).map_err(|e| self.err("do_step", e))
    }
    fn terminate(&mut self) -> Result<()> {
        Ok(())
    }
    #[inline]
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        self.model
            .get_reals(vrs, out)
            .map_err(|e| self.err("get_real", e))
    }
    #[inline]
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        // One model call for a batch of finite values (as the FMI layer's fast path);
        // otherwise value by value, so that the values before a refused one are set.
        if crate::simulation::all_finite(values) {
            return self
                .model
                .set_reals(vrs, values)
                .map_err(|e| self.err("set_real", e));
        }
        for (vr, v) in vrs.iter().zip(values.iter()) {
            // As the FMI layer does: refuse NaN and infinities, keep the previous value.
            if !v.is_finite() {
                return Err(self.err(
                    "set_real",
                    format!("value {v} for value reference {vr} is not finite"),
                ));
            }
            self.model
                .set_real(*vr, *v)
                .map_err(|e| self.err("set_real", e))?;
        }
        Ok(())
    }
    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        self.model
            .get_integer(vr)
            .map_err(|e| self.err("get_integer", e))
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<()> {
        self.model
            .set_integer(vr, value)
            .map_err(|e| self.err("set_integer", e))
    }
    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        self.model
            .get_boolean(vr)
            .map_err(|e| self.err("get_boolean", e))
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<()> {
        self.model
            .set_boolean(vr, value)
            .map_err(|e| self.err("set_boolean", e))
    }
    fn get_string(&mut self, vr: u32) -> Result<String> {
        self.model
            .get_string(vr)
            .map_err(|e| self.err("get_string", e))
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<()> {
        self.model
            .set_string(vr, value)
            .map_err(|e| self.err("set_string", e))
    }
    fn get_state(&mut self) -> Result<()> {
        match &mut self.saved {
            Some(saved) => saved.clone_from(&self.model),
            None => self.saved = Some(self.model.clone()),
        }
        Ok(())
    }
    fn set_state(&mut self) -> Result<()> {
        match &self.saved {
            Some(saved) => {
                self.model.clone_from(saved);
                Ok(())
            }
            None => Err(self.err("set_state", "no state was saved".to_string())),
        }
    }
}
