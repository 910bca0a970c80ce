//! A configured system of units and the stepping algorithms.

use crate::error::{MasterError, Result};
use crate::plan::{name_index, resolve, Algo, Inputs, Plan, Reads};
use crate::recording::Recording;
use crate::summary::{IterationStats, RunSummary};
use crate::system::{InputHold, SystemDescription};
use crate::unit::{Causality, ExchangeError, ScalarKind, Unit};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// True when every value in `v` is finite, with no branch per value: adding one to the exponent field carries into the sign bit exactly
/// when the exponent is all ones (infinity or NaN).
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    const EXP_ONE: u64 = 0x0010_0000_0000_0000;
    let acc = v
        .iter()
        .fold(0u64, |acc, x| acc | ((x.to_bits() & EXP) + EXP_ONE));
    acc >> 63 == 0
}

/// Checks the layout invariant of [`Simulation`] (which [`Plan::build`] establishes) for
/// `n_units` units stepped in `order`.
fn check_layout(n_units: usize, order: &[usize], layout: &crate::plan::Layout) -> Result<()> {
    let n = layout.n_reads;
    let ok = layout.reads.len() == n_units
        && layout.inputs.len() == n_units
        && order.iter().all(|&u| u < n_units)
        && layout
            .reads
            .iter()
            .all(|r| r.off.checked_add(r.vrs.len()).is_some_and(|end| end <= n))
        && layout.inputs.iter().all(|i| {
            i.vals.len() == i.vrs.len()
                && i.src.len() == i.vrs.len()
                && i.src.iter().all(|&s| s < n)
        })
        && layout.recorded.iter().all(|&c| c < n);
    if ok {
        Ok(())
    } else {
        Err(MasterError::config(
            "internal error: the simulation's buffer layout is inconsistent",
        ))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Configured,
    Stepping,
    Finished,
}

/// A system ready to run: units instantiated, parameters set, connections resolved.
///
/// Layout invariant (checked by [`Simulation::new`], relied on by the unchecked indexing of
/// the Gauss-Seidel step and the recording): `units`, `reads` and `inputs` have one entry
/// per unit, every entry of `order` is a unit index, and every index into `now` (each
/// input's `src`, each unit's read range `off..off + vrs.len()`, each `recorded` column) lies
/// within it; `inputs[u].vals` has the length of `inputs[u].vrs` and `src`.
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
    /// `time_of(step)`, kept with `step` (the step's start is the last step's end).
    t_step: f64,
    /// Steps left until the next recorded row (a countdown instead of a division per step).
    until_record: u64,
    phase: Phase,
    iter: IterationStats,
    unit_time: Vec<Duration>,
    wall: Duration,
}

impl Simulation {
    /// Builds a simulation from a description and one unit per `desc.fmus` entry (matched
    /// by name, any order). Sets parameters, resolves connections, the order and the
    /// recorded variables, and allocates every buffer the run needs.
    pub fn new(desc: &SystemDescription, units: Vec<Box<dyn Unit>>) -> Result<Self> {
        let Plan {
            desc,
            units,
            order,
            algo,
            grid,
            layout,
        } = Plan::build(desc, units)?;
        let rows = (grid.n_steps / desc.record_every as u64) as usize + 2;
        let recording = Recording::with_capacity(desc.record.clone(), rows);
        let n_units = units.len();
        check_layout(n_units, &order, &layout)?;
        let until_record = desc.record_every as u64;
        Ok(Simulation {
            desc,
            units,
            order,
            algo,
            reads: layout.reads,
            now: vec![0.0; layout.n_reads],
            start: vec![0.0; layout.n_reads],
            inputs: layout.inputs,
            recorded: layout.recorded,
            recording,
            t0: grid.t0,
            h: grid.h,
            n_steps: grid.n_steps,
            step: 0,
            t_step: grid.t0 + 0.0 * grid.h,
            until_record,
            phase: Phase::Configured,
            iter: IterationStats::default(),
            unit_time: vec![Duration::ZERO; n_units],
            wall: Duration::ZERO,
        })
    }

    /// The communication point `t0 + n h` (s), computed from n, never accumulated.
    #[inline]
    pub fn time_of(&self, n: u64) -> f64 {
        // n < 2^63 always (at most 1e8 steps): the one-instruction signed conversion
        let n = if n <= i64::MAX as u64 {
            n as i64 as f64
        } else {
            n as f64
        };
        self.t0 + n * self.h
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
        let index = name_index(&self.desc);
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

    /// Gauss-Seidel's part of a step for the `k`-th unit of the order in one call to the
    /// unit: its inputs from the current values, its step, its reads into its slice of
    /// `now`, checked finite. The same calls, in the same order, with the same errors as
    /// `apply_inputs` then `step_unit`. Indexes without bounds checks (the layout invariant
    /// of [`Simulation`]; `k` must be below `order.len()`).
    #[inline]
    fn exchange(&mut self, k: usize, t: f64, h: f64) -> Result<()> {
        debug_assert!(k < self.order.len());
        // SAFETY: the caller's `k` indexes `order`; the layout invariant (checked by
        // `Simulation::new`, never changed after): `u` indexes `inputs`, `reads` and
        // `units`, every `src` index and the read range lie within `now`.
        let u = unsafe { *self.order.get_unchecked(k) };
        // SAFETY: as above
        let (inp, r, unit) = unsafe {
            (
                self.inputs.get_unchecked_mut(u),
                self.reads.get_unchecked(u),
                self.units.get_unchecked_mut(u),
            )
        };
        for (val, &i) in inp.vals.iter_mut().zip(&inp.src) {
            // SAFETY: as above
            *val = unsafe { *self.now.get_unchecked(i) };
        }
        // SAFETY: as above
        let now = unsafe { self.now.get_unchecked_mut(r.off..r.off + r.vrs.len()) };
        if let Err(e) = unit.exchange(&inp.vrs, &inp.vals, t, h, &r.vrs, now) {
            return Err(self.exchange_failure(u, t + h, e));
        }
        if !all_finite(now) {
            return Err(self.non_finite_read(u, t + h));
        }
        Ok(())
    }

    /// The error of a failed [`Unit::exchange`] of unit `u` ending at `t_end`.
    #[cold]
    #[inline(never)]
    fn exchange_failure(&mut self, u: usize, t_end: f64, e: ExchangeError) -> MasterError {
        match e {
            ExchangeError::Set(e) | ExchangeError::Get(e) => e,
            ExchangeError::Step(e) => self.step_failure(u, t_end, e),
        }
    }

    /// Steps unit `u` and reads its values into its slice of `now`, checked finite.
    #[inline]
    fn step_unit(&mut self, u: usize, t: f64, h: f64) -> Result<()> {
        let unit = &mut self.units[u];
        let r = if self.desc.profile_units {
            let start = Instant::now();
            let r = unit.do_step(t, h);
            self.unit_time[u] += start.elapsed();
            r
        } else {
            unit.do_step(t, h)
        };
        if let Err(e) = r {
            return Err(self.step_failure(u, t + h, e));
        }
        let r = &self.reads[u];
        let now = &mut self.now[r.off..r.off + r.vrs.len()];
        if !r.vrs.is_empty() {
            self.units[u].get_reals(&r.vrs, now)?;
        }
        if !all_finite(now) {
            return Err(self.non_finite_read(u, t + h));
        }
        Ok(())
    }

    /// A failed step of unit `u` ending at `t_end`: a divergence when one of its Real outputs
    /// is now non-finite (read back, as FMI allows in the Error state), else a step failure
    /// naming the unit and the time.
    #[cold]
    fn step_failure(&mut self, u: usize, t_end: f64, e: MasterError) -> MasterError {
        let unit = &mut self.units[u];
        let outputs: Vec<(u32, String)> = unit
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Output && v.kind == ScalarKind::Real)
            .map(|v| (v.value_reference, v.name.clone()))
            .collect();
        let mut x = [0.0];
        let bad = outputs
            .into_iter()
            .find(|(vr, _)| unit.get_reals(&[*vr], &mut x).is_ok() && !x[0].is_finite());
        let text = e.to_string();
        match bad {
            Some((_, name)) => MasterError::Diverged {
                instance: unit.name().to_string(),
                variable: Some(name),
                time: t_end,
                message: text,
            },
            None if text.contains("not finite") || text.contains("is NaN") => {
                MasterError::Diverged {
                    instance: unit.name().to_string(),
                    variable: None,
                    time: t_end,
                    message: text,
                }
            }
            None => MasterError::StepFailed {
                instance: unit.name().to_string(),
                time: t_end,
                message: text,
            },
        }
    }

    /// A value read from unit `u` after a successful step is not finite (a unit that does
    /// not check its own outputs).
    #[cold]
    fn non_finite_read(&self, u: usize, t_end: f64) -> MasterError {
        let r = &self.reads[u];
        let unit = &self.units[u];
        let (vr, v) = r
            .vrs
            .iter()
            .zip(&self.now[r.off..r.off + r.vrs.len()])
            .find(|(_, v)| !v.is_finite())
            .map(|(&vr, &v)| (vr, v))
            .unwrap_or((0, f64::NAN));
        let name = unit
            .variables()
            .iter()
            .find(|x| x.value_reference == vr && x.kind == ScalarKind::Real)
            .map_or_else(|| format!("vr {vr}"), |x| x.name.clone());
        MasterError::Diverged {
            instance: unit.name().to_string(),
            variable: Some(name.clone()),
            time: t_end,
            message: format!(
                "'{name}' = {v} after the step to t = {t_end} s, although the unit returned OK"
            ),
        }
    }

    fn record_row(&mut self, t: f64) {
        // SAFETY: every recorded column indexes `now` (the layout invariant)
        unsafe {
            self.recording
                .push_gathered_unchecked(t, &self.now, &self.recorded)
        };
    }

    /// The units whose values read in Initialization Mode (before any unit exits) are used:
    /// the sources of an input set before the source itself exits (from its own inputs or
    /// those of a unit before it in the order). The values of any other unit are read again
    /// after its exit before they are used, so reading them in the mode would only make it
    /// compute outputs early (the arm's placement at t0 is the bulk of a trial's setup).
    fn read_in_initialization(&self) -> Vec<usize> {
        let mut position = vec![0; self.units.len()];
        for (k, &u) in self.order.iter().enumerate() {
            position[u] = k;
        }
        let mut used = vec![false; self.units.len()];
        for (k, &u) in self.order.iter().enumerate() {
            for &su in &self.inputs[u].src_unit {
                used[su] |= position[su] >= k;
            }
        }
        (0..self.units.len()).filter(|&u| used[u]).collect()
    }

    /// setup_experiment and the initialization protocol: all units enter initialization and
    /// those whose values are used before their exit are read there;
    /// then, in the algorithm's order, each gets its inputs from the current outputs, exits
    /// initialization and is read. Records the row at start_time.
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
        for u in self.read_in_initialization() {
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
        let t = self.t_step;
        let t_next = self.time_of(self.step + 1);
        let h = t_next - t;
        match self.algo {
            Algo::GaussSeidel if !self.desc.profile_units => {
                for k in 0..self.order.len() {
                    self.exchange(k, t, h)?;
                }
            }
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
        self.t_step = t_next;
        self.until_record -= 1;
        if self.until_record == 0 || self.step == self.n_steps {
            if self.until_record == 0 {
                self.until_record = self.desc.record_every as u64;
            }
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

    /// Initializes (if not yet), steps to stop_time, terminates and summarises. On an error
    /// the simulation stays as it was at the failed step: [`Simulation::recording`] holds the
    /// rows up to it and [`Simulation::summary`] (with [`RunSummary::stopped_by`]) says why.
    /// A diverging unit is [`MasterError::Diverged`] (unit, variable, time); an
    /// [`crate::interrupt::request`] is [`MasterError::Interrupted`] at the next step.
    pub fn run(&mut self) -> Result<RunSummary> {
        if self.phase == Phase::Configured {
            self.initialize()?;
        }
        let start = Instant::now();
        while self.step < self.n_steps {
            if crate::interrupt::requested() {
                self.wall += start.elapsed();
                return Err(MasterError::Interrupted { time: self.time() });
            }
            if let Err(e) = self.do_step() {
                self.wall += start.elapsed();
                return Err(e);
            }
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
            status: if self.step == self.n_steps {
                "completed"
            } else {
                "incomplete"
            }
            .into(),
            divergence: None,
            failed_step: None,
            error: None,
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

#[cfg(test)]
mod tests {
    use super::{all_finite, check_layout};
    use crate::plan::{Inputs, Layout, Reads};

    #[test]
    fn check_layout_refuses_every_index_outside_the_buffers() {
        // two units reading 2 + 1 values into a buffer of 3; unit 0 has one input (from
        // unit 1's value), two columns are recorded
        let good = || Layout {
            reads: vec![
                Reads {
                    vrs: vec![1, 2],
                    off: 0,
                },
                Reads {
                    vrs: vec![3],
                    off: 2,
                },
            ],
            inputs: vec![
                Inputs {
                    vrs: vec![7],
                    vals: vec![0.0],
                    src: vec![2],
                    src_unit: vec![1],
                },
                Inputs::default(),
            ],
            recorded: vec![0, 2],
            n_reads: 3,
        };
        assert!(check_layout(2, &[1, 0], &good()).is_ok());
        let bad: [&dyn Fn(&mut Layout); 6] = [
            &|l| l.inputs[0].src[0] = 3,
            &|l| l.reads[1].off = 3,
            &|l| l.reads[0].off = usize::MAX,
            &|l| l.recorded.push(3),
            &|l| l.inputs[0].vals.clear(),
            &|l| l.n_reads = 2,
        ];
        for (k, spoil) in bad.iter().enumerate() {
            let mut l = good();
            spoil(&mut l);
            assert!(check_layout(2, &[1, 0], &l).is_err(), "case {k}");
        }
        // a unit index outside the units, or a unit without its entries
        assert!(check_layout(2, &[2, 0], &good()).is_err());
        assert!(check_layout(3, &[0, 1, 2], &good()).is_err());
    }

    #[test]
    fn all_finite_refuses_exactly_nan_and_infinities() {
        let finite = [
            0.0,
            -0.0,
            1.0,
            -3.5e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
        ];
        assert!(all_finite(&finite));
        assert!(all_finite(&[]));
        for bad in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for k in 0..finite.len() {
                let mut v = finite.to_vec();
                v.insert(k, bad);
                assert!(!all_finite(&v), "{bad} at {k}");
            }
        }
        // every exponent below the all-ones one is finite
        for e in 0..0x7ffu64 {
            assert!(all_finite(&[f64::from_bits(e << 52 | 0xf_ffff_ffff_ffff)]));
        }
    }
}
