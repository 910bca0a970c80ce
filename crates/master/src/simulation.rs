//! A configured system of units and the stepping algorithms.

use crate::error::{MasterError, Result};
use crate::recording::Recording;
use crate::suggest::nearest_phrase;
use crate::summary::{IterationStats, RunSummary};
use crate::system::{split_name, AlgorithmSpec, InputHold, ParamValue, SystemDescription};
use crate::unit::{Causality, ScalarKind, Unit, VariableInfo};
use std::collections::{BTreeMap, HashMap};
use std::time::{Duration, Instant};

/// The Real variables read from one unit after each step (connection sources and recorded
/// variables). Their values live in the simulation's flat `now`/`start` buffers at
/// `off..off + vrs.len()`, so that the hot loops index one slice.
#[derive(Debug, Default)]
struct Reads {
    vrs: Vec<u32>,
    off: usize,
}

/// The Real inputs of one unit and where each comes from.
#[derive(Debug, Default)]
struct Inputs {
    vrs: Vec<u32>,
    /// Values last applied.
    vals: Vec<f64>,
    /// Index of each source value in the flat `now`/`start` buffers.
    src: Vec<usize>,
    /// Source unit of each input (initialization needs to know who has exited).
    src_unit: Vec<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Algo {
    GaussSeidel,
    Jacobi,
    Iterative {
        tolerance: f64,
        max_iterations: usize,
        hold: InputHold,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Configured,
    Stepping,
    Finished,
}

/// A system ready to run: units instantiated, parameters set, connections resolved.
pub struct Simulation {
    desc: SystemDescription,
    units: Vec<Box<dyn Unit>>,
    order: Vec<usize>,
    algo: Algo,
    reads: Vec<Reads>,
    /// Every unit's read values now, and at the start of the current macro step.
    now: Vec<f64>,
    start: Vec<f64>,
    inputs: Vec<Inputs>,
    /// Index into `now` of each recorded column.
    recorded: Vec<usize>,
    recording: Recording,
    t0: f64,
    h: f64,
    n_steps: u64,
    step: u64,
    phase: Phase,
    iter: IterationStats,
    unit_time: Vec<Duration>,
    wall: Duration,
}

fn unknown_instance(what: &str, name: &str, units: &[Box<dyn Unit>]) -> MasterError {
    MasterError::config(format!(
        "{what}: unknown instance '{name}'{}",
        nearest_phrase(name, units.iter().map(|u| u.name()))
    ))
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// Resolves "instance.variable" to (unit index, variable).
fn resolve<'a>(
    what: &str,
    full: &str,
    units: &'a [Box<dyn Unit>],
    index: &HashMap<&str, usize>,
    prefer: Option<Causality>,
) -> Result<(usize, &'a VariableInfo)> {
    let (inst, var) = split_name(full).ok_or_else(|| {
        MasterError::config(format!(
            "{what}: '{full}' is not of the form instance.variable"
        ))
    })?;
    let &u = index
        .get(inst)
        .ok_or_else(|| unknown_instance(&format!("{what} '{full}'"), inst, units))?;
    let unit = &units[u];
    match unit.variable(var) {
        Some(v) => Ok((u, v)),
        None => {
            let vars = unit.variables();
            let preferred: Vec<&str> = vars
                .iter()
                .filter(|v| prefer.is_none_or(|c| v.causality == c))
                .map(|v| v.name.as_str())
                .collect();
            let cands = if preferred.is_empty() {
                vars.iter().map(|v| v.name.as_str()).collect()
            } else {
                preferred
            };
            Err(MasterError::config(format!(
                "{what} '{full}': instance '{inst}' has no variable '{var}'{}",
                nearest_phrase(var, cands)
            )))
        }
    }
}

fn names_with(unit: &dyn Unit, c: Causality) -> Vec<&str> {
    unit.variables()
        .iter()
        .filter(|v| v.causality == c)
        .map(|v| v.name.as_str())
        .collect()
}

fn apply_parameter(unit: &mut dyn Unit, var: &str, value: &ParamValue) -> Result<()> {
    let inst = unit.name().to_string();
    let Some(info) = unit.variable(var).cloned() else {
        let mut cands = names_with(unit, Causality::Parameter);
        cands.extend(names_with(unit, Causality::Input));
        return Err(MasterError::config(format!(
            "parameter '{inst}.{var}': instance '{inst}' has no variable '{var}'{}",
            nearest_phrase(var, cands)
        )));
    };
    if !matches!(info.causality, Causality::Parameter | Causality::Input) {
        return Err(MasterError::config(format!(
            "parameter '{inst}.{var}': the variable is {}, only parameters and inputs can be set",
            causality_name(info.causality)
        )));
    }
    let bad = |expected: &str| {
        MasterError::config(format!(
            "parameter '{inst}.{var}': {} expects {expected}, got {}",
            info.kind.type_name(),
            serde_json::to_string(value).unwrap_or_default()
        ))
    };
    let vr = info.value_reference;
    match (&info.kind, value) {
        (ScalarKind::Real, ParamValue::Number(x)) => unit.set_real(vr, *x),
        (ScalarKind::Real, _) => Err(bad("a number")),
        (ScalarKind::Integer, ParamValue::Number(x))
            if x.fract() == 0.0 && x.abs() <= i32::MAX as f64 =>
        {
            unit.set_integer(vr, *x as i32)
        }
        (ScalarKind::Integer, _) => Err(bad("an integer")),
        (ScalarKind::Boolean, ParamValue::Bool(b)) => unit.set_boolean(vr, *b),
        (ScalarKind::Boolean, _) => Err(bad("true or false")),
        (ScalarKind::String, ParamValue::Text(s)) => unit.set_string(vr, s),
        (ScalarKind::String, _) => Err(bad("a string")),
        (ScalarKind::Enumeration { items }, ParamValue::Text(s)) => {
            match items.iter().find(|(n, _)| n == s) {
                Some((_, v)) => unit.set_integer(vr, *v),
                None => Err(MasterError::config(format!(
                    "parameter '{inst}.{var}': '{s}' is not an item of the enumeration (items: {})",
                    items
                        .iter()
                        .map(|(n, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))),
            }
        }
        (ScalarKind::Enumeration { items }, ParamValue::Number(x))
            if items.iter().any(|(_, v)| *v as f64 == *x) =>
        {
            unit.set_integer(vr, *x as i32)
        }
        (ScalarKind::Enumeration { items }, _) => Err(bad(&format!(
            "an item name ({})",
            items
                .iter()
                .map(|(n, _)| n.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

impl Simulation {
    /// Builds a simulation from a description and one unit per `desc.fmus` entry (matched
    /// by name, any order). Sets parameters, resolves connections, the order and the
    /// recorded variables, and allocates every buffer the run needs.
    pub fn new(desc: &SystemDescription, units: Vec<Box<dyn Unit>>) -> Result<Self> {
        let desc = desc.clone();
        // Units in description order.
        let mut pool: Vec<Option<Box<dyn Unit>>> = units.into_iter().map(Some).collect();
        let mut ordered: Vec<Box<dyn Unit>> = Vec::with_capacity(desc.fmus.len());
        let mut seen = HashMap::new();
        for (i, spec) in desc.fmus.iter().enumerate() {
            if spec.name.is_empty() || spec.name.contains('.') {
                return Err(MasterError::config(format!(
                    "unit {}: instance name '{}' must be non-empty and contain no '.'",
                    i + 1,
                    spec.name
                )));
            }
            if seen.insert(spec.name.as_str(), i).is_some() {
                return Err(MasterError::config(format!(
                    "instance name '{}' is used twice",
                    spec.name
                )));
            }
            let pos = pool
                .iter()
                .position(|u| u.as_ref().is_some_and(|u| u.name() == spec.name))
                .ok_or_else(|| {
                    MasterError::config(format!("no unit was given for instance '{}'", spec.name))
                })?;
            ordered.push(pool[pos].take().expect("position found a Some"));
        }
        if let Some(extra) = pool.into_iter().flatten().next() {
            return Err(MasterError::config(format!(
                "unit '{}' was given but the system has no such instance{}",
                extra.name(),
                nearest_phrase(extra.name(), desc.fmus.iter().map(|u| u.name.as_str()))
            )));
        }
        let mut units = ordered;
        let index: HashMap<&str, usize> = desc
            .fmus
            .iter()
            .enumerate()
            .map(|(i, u)| (u.name.as_str(), i))
            .collect();

        // Time grid.
        let h = desc.step_size;
        let t0 = desc.start_time;
        if !(h.is_finite() && h > 0.0) {
            return Err(MasterError::config(format!(
                "step_size {h} s: expected a positive number"
            )));
        }
        if !(t0.is_finite() && desc.stop_time.is_finite() && desc.stop_time > t0) {
            return Err(MasterError::config(format!(
                "stop_time {} s must be finite and greater than start_time {t0} s",
                desc.stop_time
            )));
        }
        let n = (desc.stop_time - t0) / h;
        let n_steps = n.round();
        if (n - n_steps).abs() > 1e-6 || n_steps < 1.0 {
            return Err(MasterError::config(format!(
                "stop_time - start_time = {} s is not a whole number of steps of {h} s ({n} steps)",
                desc.stop_time - t0
            )));
        }
        let n_steps = n_steps as u64;
        if desc.record_every == 0 {
            return Err(MasterError::config("record_every must be at least 1"));
        }

        // Order.
        let order_names = desc.algorithm.order();
        let order: Vec<usize> = if order_names.is_empty() {
            (0..units.len()).collect()
        } else {
            let mut order = Vec::with_capacity(order_names.len());
            for name in order_names {
                let &u = index
                    .get(name.as_str())
                    .ok_or_else(|| unknown_instance("algorithm order", name, &units))?;
                if order.contains(&u) {
                    return Err(MasterError::config(format!(
                        "algorithm order: '{name}' appears twice"
                    )));
                }
                order.push(u);
            }
            let missing: Vec<&str> = (0..units.len())
                .filter(|u| !order.contains(u))
                .map(|u| desc.fmus[u].name.as_str())
                .collect();
            if !missing.is_empty() {
                return Err(MasterError::config(format!(
                    "algorithm order: missing instance(s) {}",
                    missing.join(", ")
                )));
            }
            order
        };
        let algo = match &desc.algorithm {
            AlgorithmSpec::GaussSeidel { .. } => Algo::GaussSeidel,
            AlgorithmSpec::Jacobi { .. } => Algo::Jacobi,
            AlgorithmSpec::IterativeGaussSeidel {
                tolerance,
                max_iterations,
                hold,
                ..
            } => {
                if !(tolerance.is_finite() && *tolerance >= 0.0) || *max_iterations == 0 {
                    return Err(MasterError::config(format!(
                        "iterative_gauss_seidel: tolerance {tolerance} must be >= 0 and max_iterations {max_iterations} >= 1"
                    )));
                }
                if let Some(u) = units.iter().find(|u| !u.can_get_set_state()) {
                    return Err(MasterError::config(format!(
                        "iterative_gauss_seidel needs get/set state, which unit '{}' does not support",
                        u.name()
                    )));
                }
                Algo::Iterative {
                    tolerance: *tolerance,
                    max_iterations: *max_iterations,
                    hold: *hold,
                }
            }
        };

        // Parameters.
        for (spec, unit) in desc.fmus.iter().zip(units.iter_mut()) {
            for (var, value) in &spec.parameters {
                apply_parameter(&mut **unit, var, value)?;
            }
        }

        // Connections and recorded variables become read slots.
        let mut reads: Vec<Reads> = (0..units.len()).map(|_| Reads::default()).collect();
        let mut inputs: Vec<Inputs> = (0..units.len()).map(|_| Inputs::default()).collect();
        // (unit, index into its Reads) of each input's source and each recorded column,
        // made flat once every unit's read list is complete.
        let mut input_src: Vec<Vec<(usize, usize)>> = vec![Vec::new(); units.len()];
        let slot = |reads: &mut Vec<Reads>, u: usize, vr: u32| -> usize {
            let r = &mut reads[u];
            match r.vrs.iter().position(|&x| x == vr) {
                Some(i) => i,
                None => {
                    r.vrs.push(vr);
                    r.vrs.len() - 1
                }
            }
        };
        let mut connected_inputs: HashMap<(usize, u32), String> = HashMap::new();
        for c in &desc.connections {
            let (su, sv) = resolve(
                "connection from",
                &c.from,
                &units,
                &index,
                Some(Causality::Output),
            )?;
            let (du, dv) = resolve(
                "connection to",
                &c.to,
                &units,
                &index,
                Some(Causality::Input),
            )?;
            if sv.causality != Causality::Output {
                return Err(MasterError::config(format!(
                    "connection {} -> {}: '{}' is {}, a connection must start at an output{}",
                    c.from,
                    c.to,
                    c.from,
                    causality_name(sv.causality),
                    nearest_phrase(&sv.name, names_with(&*units[su], Causality::Output))
                        .replace("nearest", "nearest outputs")
                )));
            }
            if dv.causality != Causality::Input {
                return Err(MasterError::config(format!(
                    "connection {} -> {}: '{}' is {}, a connection must end at an input{}",
                    c.from,
                    c.to,
                    c.to,
                    causality_name(dv.causality),
                    nearest_phrase(&dv.name, names_with(&*units[du], Causality::Input))
                        .replace("nearest", "nearest inputs")
                )));
            }
            for (full, v) in [(&c.from, sv), (&c.to, dv)] {
                if v.kind != ScalarKind::Real {
                    return Err(MasterError::config(format!(
                        "connection {} -> {}: '{full}' is {}; connections carry Real variables",
                        c.from,
                        c.to,
                        v.kind.type_name()
                    )));
                }
            }
            if su == du {
                return Err(MasterError::config(format!(
                    "connection {} -> {}: a unit cannot feed itself",
                    c.from, c.to
                )));
            }
            if let Some(prev) = connected_inputs.insert((du, dv.value_reference), c.from.clone()) {
                return Err(MasterError::config(format!(
                    "input '{}' is connected twice (from '{prev}' and from '{}')",
                    c.to, c.from
                )));
            }
            let (svr, dvr) = (sv.value_reference, dv.value_reference);
            let si = slot(&mut reads, su, svr);
            let inp = &mut inputs[du];
            inp.vrs.push(dvr);
            inp.vals.push(0.0);
            input_src[du].push((su, si));
        }
        let mut recorded = Vec::with_capacity(desc.record.len());
        for full in &desc.record {
            let (u, v) = resolve("record", full, &units, &index, None)?;
            if v.kind != ScalarKind::Real {
                return Err(MasterError::config(format!(
                    "record '{full}': the variable is {}; only Real variables are recorded",
                    v.kind.type_name()
                )));
            }
            let vr = v.value_reference;
            recorded.push((u, slot(&mut reads, u, vr)));
        }
        let mut n_reads = 0;
        for r in &mut reads {
            r.off = n_reads;
            n_reads += r.vrs.len();
        }
        for (inp, pairs) in inputs.iter_mut().zip(&input_src) {
            inp.src = pairs.iter().map(|&(u, i)| reads[u].off + i).collect();
            inp.src_unit = pairs.iter().map(|&(u, _)| u).collect();
        }
        let recorded: Vec<usize> = recorded
            .iter()
            .map(|&(u, i): &(usize, usize)| reads[u].off + i)
            .collect();
        let rows = (n_steps / desc.record_every as u64) as usize + 2;
        let recording = Recording::with_capacity(desc.record.clone(), rows);
        let n_units = units.len();
        Ok(Simulation {
            desc,
            units,
            order,
            algo,
            reads,
            now: vec![0.0; n_reads],
            start: vec![0.0; n_reads],
            inputs,
            recorded,
            recording,
            t0,
            h,
            n_steps,
            step: 0,
            phase: Phase::Configured,
            iter: IterationStats::default(),
            unit_time: vec![Duration::ZERO; n_units],
            wall: Duration::ZERO,
        })
    }

    /// The communication point `t0 + n h` (s), computed from n, never accumulated.
    #[inline]
    pub fn time_of(&self, n: u64) -> f64 {
        self.t0 + n as f64 * self.h
    }

    /// Current simulation time (s).
    pub fn time(&self) -> f64 {
        self.time_of(self.step)
    }

    /// Macro steps taken so far.
    pub fn steps_taken(&self) -> u64 {
        self.step
    }

    /// Total macro steps of the run.
    pub fn total_steps(&self) -> u64 {
        self.n_steps
    }

    /// The units, in description order.
    pub fn units(&self) -> &[Box<dyn Unit>] {
        &self.units
    }

    /// A unit by instance name.
    pub fn unit_mut(&mut self, name: &str) -> Option<&mut (dyn Unit + 'static)> {
        self.units
            .iter_mut()
            .find(|u| u.name() == name)
            .map(|u| &mut **u)
    }

    /// Reads a Real variable by "instance.variable" now (not on the hot path).
    pub fn get_real(&mut self, full: &str) -> Result<f64> {
        let index: HashMap<&str, usize> = self
            .desc
            .fmus
            .iter()
            .enumerate()
            .map(|(i, u)| (u.name.as_str(), i))
            .collect();
        let (u, v) = resolve("get_real", full, &self.units, &index, None)?;
        let vr = v.value_reference;
        self.units[u].get_real(vr)
    }

    /// The recorded values so far.
    pub fn recording(&self) -> &Recording {
        &self.recording
    }

    /// Takes the recording out.
    pub fn into_recording(self) -> Recording {
        self.recording
    }

    fn read_unit(&mut self, u: usize) -> Result<()> {
        let r = &self.reads[u];
        if !r.vrs.is_empty() {
            let now = &mut self.now[r.off..r.off + r.vrs.len()];
            self.units[u].get_reals(&r.vrs, now)?;
        }
        Ok(())
    }

    /// Sets unit `u`'s inputs from the sources' current (or start/mean) values.
    #[inline]
    fn apply_inputs(&mut self, u: usize, hold: Option<InputHold>) -> Result<()> {
        let inp = &mut self.inputs[u];
        if inp.vrs.is_empty() {
            return Ok(());
        }
        let (now, start) = (&self.now, &self.start);
        match hold {
            None | Some(InputHold::End) => {
                for (val, &i) in inp.vals.iter_mut().zip(&inp.src) {
                    *val = now[i];
                }
            }
            Some(InputHold::Mean) => {
                for (val, &i) in inp.vals.iter_mut().zip(&inp.src) {
                    *val = 0.5 * (start[i] + now[i]);
                }
            }
        }
        self.units[u].set_reals(&inp.vrs, &inp.vals)
    }

    /// As `apply_inputs` during initialization, except that a value of a source still in
    /// initialization mode that is not finite (outputs not valid before its exit) is not
    /// propagated: the input keeps its start value. Non-finite values of sources that
    /// have exited are errors as always.
    fn apply_initial_inputs(&mut self, u: usize, exited: &[bool]) -> Result<()> {
        let inp = &mut self.inputs[u];
        let mut vrs = Vec::with_capacity(inp.vrs.len());
        let mut vals = Vec::with_capacity(inp.vrs.len());
        for (k, (&i, &su)) in inp.src.iter().zip(&inp.src_unit).enumerate() {
            let v = self.now[i];
            inp.vals[k] = v;
            if v.is_finite() || exited[su] {
                vrs.push(inp.vrs[k]);
                vals.push(v);
            }
        }
        if vrs.is_empty() {
            return Ok(());
        }
        self.units[u].set_reals(&vrs, &vals)
    }

    #[inline]
    fn step_unit(&mut self, u: usize, t: f64, h: f64) -> Result<()> {
        if self.desc.profile_units {
            let start = Instant::now();
            self.units[u].do_step(t, h)?;
            self.unit_time[u] += start.elapsed();
        } else {
            self.units[u].do_step(t, h)?;
        }
        self.read_unit(u)
    }

    fn record_row(&mut self, t: f64) {
        let now = &self.now;
        self.recording
            .push_row(t, self.recorded.iter().map(|&i| now[i]));
    }

    /// setup_experiment and the initialization protocol: all units enter initialization;
    /// then, in the algorithm's order, each gets its inputs from the current outputs and
    /// exits initialization. Records the row at start_time.
    pub fn initialize(&mut self) -> Result<()> {
        if self.phase != Phase::Configured {
            return Err(MasterError::config(
                "initialize: the simulation was already initialized",
            ));
        }
        let start = Instant::now();
        let stop = Some(self.desc.stop_time);
        for u in &mut self.units {
            u.setup_experiment(self.t0, stop)?;
        }
        for u in &mut self.units {
            u.enter_initialization()?;
        }
        for u in 0..self.units.len() {
            self.read_unit(u)?;
        }
        let mut exited = vec![false; self.units.len()];
        for k in 0..self.order.len() {
            let u = self.order[k];
            self.apply_initial_inputs(u, &exited)?;
            self.units[u].exit_initialization()?;
            exited[u] = true;
            self.read_unit(u)?;
        }
        for u in 0..self.units.len() {
            self.read_unit(u)?;
        }
        self.phase = Phase::Stepping;
        self.record_row(self.t0);
        self.wall += start.elapsed();
        Ok(())
    }

    /// One macro step from t_n to t_{n+1} with the configured algorithm.
    pub fn do_step(&mut self) -> Result<()> {
        if self.phase != Phase::Stepping {
            return Err(MasterError::config(
                "do_step: call initialize first (and not after the last step)",
            ));
        }
        if self.step >= self.n_steps {
            return Err(MasterError::config(format!(
                "do_step: the run is complete at stop_time {} s",
                self.desc.stop_time
            )));
        }
        let t = self.time_of(self.step);
        let t_next = self.time_of(self.step + 1);
        let h = t_next - t;
        match self.algo {
            Algo::GaussSeidel => {
                for k in 0..self.order.len() {
                    let u = self.order[k];
                    self.apply_inputs(u, None)?;
                    self.step_unit(u, t, h)?;
                }
            }
            Algo::Jacobi => {
                for k in 0..self.order.len() {
                    self.apply_inputs(self.order[k], None)?;
                }
                for k in 0..self.order.len() {
                    self.step_unit(self.order[k], t, h)?;
                }
            }
            Algo::Iterative {
                tolerance,
                max_iterations,
                hold,
            } => self.iterate_step(t, h, tolerance, max_iterations, hold)?,
        }
        self.step += 1;
        if self.step % self.desc.record_every as u64 == 0 || self.step == self.n_steps {
            self.record_row(t_next);
        }
        Ok(())
    }

    fn iterate_step(
        &mut self,
        t: f64,
        h: f64,
        tolerance: f64,
        max_iterations: usize,
        hold: InputHold,
    ) -> Result<()> {
        self.start.copy_from_slice(&self.now);
        for u in &mut self.units {
            u.get_state()?;
        }
        let mut passes = 0u64;
        let mut residual = f64::INFINITY;
        for pass in 0..max_iterations {
            if pass > 0 {
                for u in &mut self.units {
                    u.set_state()?;
                }
            }
            for k in 0..self.order.len() {
                let u = self.order[k];
                self.apply_inputs(u, Some(hold))?;
                self.step_unit(u, t, h)?;
            }
            passes += 1;
            // Fixed-point residual: inputs applied vs inputs the new outputs call for.
            residual = 0.0;
            for inp in &self.inputs {
                for (val, &i) in inp.vals.iter().zip(&inp.src) {
                    let want = match hold {
                        InputHold::End => self.now[i],
                        InputHold::Mean => 0.5 * (self.start[i] + self.now[i]),
                    };
                    residual = residual.max((val - want).abs() / want.abs().max(1.0));
                }
            }
            if residual <= tolerance {
                break;
            }
        }
        let it = &mut self.iter;
        it.total_passes += passes;
        it.max_passes_per_step = it.max_passes_per_step.max(passes);
        it.max_final_residual = it.max_final_residual.max(residual);
        if residual > tolerance {
            it.steps_not_converged += 1;
        }
        Ok(())
    }

    /// Terminates every unit.
    pub fn terminate(&mut self) -> Result<()> {
        if self.phase == Phase::Finished {
            return Ok(());
        }
        let start = Instant::now();
        self.phase = Phase::Finished;
        for u in &mut self.units {
            u.terminate()?;
        }
        self.wall += start.elapsed();
        Ok(())
    }

    /// Initializes (if not yet), steps to stop_time, terminates and summarises.
    pub fn run(&mut self) -> Result<RunSummary> {
        if self.phase == Phase::Configured {
            self.initialize()?;
        }
        let start = Instant::now();
        while self.step < self.n_steps {
            self.do_step()?;
        }
        self.wall += start.elapsed();
        self.terminate()?;
        Ok(self.summary())
    }

    /// The summary of what has run so far.
    pub fn summary(&self) -> RunSummary {
        let wall = self.wall.as_secs_f64();
        let simulated = self.time() - self.t0;
        let iterations = matches!(self.algo, Algo::Iterative { .. }).then(|| {
            let mut it = self.iter.clone();
            it.mean_passes_per_step = if self.step > 0 {
                it.total_passes as f64 / self.step as f64
            } else {
                0.0
            };
            it
        });
        RunSummary {
            algorithm: self.desc.algorithm.kind().to_string(),
            order: self
                .order
                .iter()
                .map(|&u| self.desc.fmus[u].name.clone())
                .collect(),
            start_time: self.t0,
            stop_time: self.desc.stop_time,
            step_size: self.h,
            steps: self.step,
            wall_time_s: wall,
            real_time_factor: if wall > 0.0 { simulated / wall } else { 0.0 },
            ns_per_step: if self.step > 0 {
                wall * 1e9 / self.step as f64
            } else {
                0.0
            },
            recorded_variables: self.desc.record.clone(),
            recorded_rows: self.recording.len(),
            iterations,
            unit_do_step_s: self.desc.profile_units.then(|| {
                self.desc
                    .fmus
                    .iter()
                    .zip(&self.unit_time)
                    .map(|(s, d)| (s.name.clone(), d.as_secs_f64()))
                    .collect::<BTreeMap<_, _>>()
            }),
        }
    }
}
