//! The hot path of the master's batched reads and writes: a run of `f64` fields at
//! consecutive value references, looked up by one subtraction and one compare per value.
//!
//! [`fmi_export::vars::RealTable`] serves any value reference (a bounds check, a load of
//! the table's pointer and length, an empty-slot check per value); the pulsr and trajectory
//! adapters move the same few outputs and inputs every step, all inside one run of their
//! variable table, so those go through a [`RealRun`] whose offsets are compile-time
//! constants, and anything else through the general path from the first reference outside
//! the run.

use std::marker::PhantomData;

/// An adapter whose master-set Real inputs are one [`RealRun`] of its variable block, with a
/// hook after every accepted set (what Initialization Mode needs). Its
/// [`fmi_export::Model::set_inputs`] and [`fmi_export::Model::set_reals`] are
/// [`RunInputs::run_set_inputs`] and [`RunInputs::run_set_reals`].
pub(crate) trait RunInputs {
    type Vars: fmi_export::vars::VariableBlock + 'static;
    /// Stores the leading values of `vrs` that are in the inputs' run ([`RealRun::set`]).
    fn store_run(&mut self, vrs: &[u32], values: &[f64]) -> usize;
    fn vars_mut(&mut self) -> &mut Self::Vars;
    /// In Initialization Mode every set goes through [`RunInputs::input_set_hook`].
    fn in_init(&self) -> bool;
    /// Called after every accepted set, in any mode.
    fn input_set_hook(&mut self);

    /// [`fmi_export::Model::set_inputs`]: outside Initialization Mode a set of an input has
    /// no hook, so the run's plain stores serve; then the general path.
    #[inline]
    fn run_set_inputs(&mut self, vrs: &[u32], values: &[f64]) -> usize {
        if !self.in_init() {
            let k = self.store_run(vrs, values);
            if k == vrs.len().min(values.len()) {
                return k;
            }
            return self.set_inputs_from(vrs, values, k);
        }
        self.set_inputs_from(vrs, values, 0)
    }

    /// [`fmi_export::Model::set_reals`]: the inputs' run first outside Initialization Mode
    /// (no hook there); then Real inputs by a plain store through the flat table, anything
    /// else as `set_real` does, with the hook after every accepted value, as `set_real` runs
    /// it.
    fn run_set_reals(&mut self, vrs: &[u32], values: &[f64]) -> fmi_export::ModelResult<()> {
        let mut k = 0;
        if !self.in_init() {
            k = self.store_run(vrs, values);
            if k == vrs.len().min(values.len()) {
                return Ok(());
            }
        }
        let table = fmi_export::vars::real_table_of(self.vars_mut());
        for (&vr, &value) in vrs.iter().zip(values).skip(k) {
            let vars = self.vars_mut();
            if !table.is_some_and(|t| t.set_input(vars, vr, value)) {
                fmi_export::vars::put_real_slow(vars, vr, value)?;
            }
            self.input_set_hook();
        }
        Ok(())
    }

    /// [`fmi_export::Model::set_inputs`] from the `k`-th value on, through the block's
    /// table, with the hook after every value (out of line: the run serves the master's
    /// sets).
    #[inline(never)]
    fn set_inputs_from(&mut self, vrs: &[u32], values: &[f64], mut k: usize) -> usize {
        let Some(table) = fmi_export::vars::real_table_of(self.vars_mut()) else {
            return k;
        };
        for (&vr, &value) in vrs.iter().zip(values).skip(k) {
            if !table.set_input(self.vars_mut(), vr, value) {
                return k;
            }
            self.input_set_hook();
            k += 1;
        }
        k
    }
}

/// `N` `f64` fields of a block `B` at the value references `first..first + N`: their byte
/// offsets in `B`.
pub(crate) struct RealRun<B, const N: usize> {
    first: u32,
    offsets: [u32; N],
    /// The offset of the first field when the fields are consecutive `f64` slots in the
    /// run's order (then the index alone places a field: no table load).
    start: Option<u32>,
    _block: PhantomData<fn(&B)>,
}

impl<B, const N: usize> RealRun<B, N> {
    /// The run whose value reference `first + i` is the `f64` field at byte `offsets[i]`.
    ///
    /// # Safety
    /// Every `offsets[i]` must be `core::mem::offset_of!` of an `f64` field of `B`, and that
    /// field must be the variable with value reference `first + i` (for [`RealRun::set`]:
    /// a Real input, whose set is a plain store of a finite value).
    pub(crate) const unsafe fn new(first: u32, offsets: [usize; N]) -> Self {
        let mut o = [0u32; N];
        let mut consecutive = N > 0;
        let mut i = 0;
        while i < N {
            assert!(offsets[i] + 8 <= std::mem::size_of::<B>());
            o[i] = offsets[i] as u32;
            consecutive &= offsets[i] == offsets[0] + 8 * i;
            i += 1;
        }
        RealRun {
            first,
            offsets: o,
            start: if consecutive { Some(o[0]) } else { None },
            _block: PhantomData,
        }
    }

    /// The field's index in the run, if `vr` is in it.
    #[inline(always)]
    fn index(&self, vr: u32) -> Option<usize> {
        // in 64 bits: a reference below `first` wraps far beyond N
        let i = (vr as usize).wrapping_sub(self.first as usize);
        (i < N).then_some(i)
    }

    /// The byte offset of field `i` (< N). The runs are constants, so the choice folds away.
    #[inline(always)]
    fn offset(&self, i: usize) -> usize {
        match self.start {
            Some(s) => s as usize + 8 * i,
            None => self.offsets[i] as usize,
        }
    }

    /// Reads the values of `vrs` into `out` (same length) in order while they are in the
    /// run; returns how many were read (the first one not in the run is left).
    #[inline]
    pub(crate) fn get(&self, block: &B, vrs: &[u32], out: &mut [f64]) -> usize {
        let n = vrs.len().min(out.len());
        for (k, (&vr, o)) in vrs.iter().zip(out.iter_mut()).enumerate() {
            let Some(i) = self.index(vr) else {
                return k;
            };
            // SAFETY: offsets[i] is the offset of an f64 field inside B (`new`'s contract;
            // the bound is checked there).
            *o = unsafe {
                (block as *const B)
                    .cast::<u8>()
                    .add(self.offset(i))
                    .cast::<f64>()
                    .read_unaligned()
            };
        }
        n
    }

    /// Stores `values` into the inputs `vrs` in order while they are in the run and finite;
    /// returns how many were stored (the first one refused is left unset).
    #[inline]
    pub(crate) fn set(&self, block: &mut B, vrs: &[u32], values: &[f64]) -> usize {
        let n = vrs.len().min(values.len());
        for (k, (&vr, &v)) in vrs.iter().zip(values).enumerate() {
            // `abs <= MAX` is `is_finite` in one compare (false for NaN)
            let (Some(i), true) = (self.index(vr), v.abs() <= f64::MAX) else {
                return k;
            };
            self.store(block, i, v);
        }
        n
    }

    /// Stores `v` into field `i` (< N).
    #[inline(always)]
    fn store(&self, block: &mut B, i: usize, v: f64) {
        // SAFETY: as in `get`; the field is a Real input, whose set is this store.
        unsafe {
            (block as *mut B)
                .cast::<u8>()
                .add(self.offset(i))
                .cast::<f64>()
                .write_unaligned(v)
        };
    }
}

/// A [`RealRun`] of the block `$block` from the value reference `$first`: each entry is the
/// absolute value reference of a field and the field's path in `$block`; the references are
/// checked at compile time to count up from `$first` and the fields to be `f64`.
macro_rules! real_run {
    ($block:ty, $first:expr; $($vr:expr => $($f:ident).+;)*) => {{
        const VRS: &[u32] = &[$($vr),*];
        let mut i = 0;
        while i < VRS.len() {
            assert!(VRS[i] == $first + i as u32, "the run's value references are not consecutive");
            i += 1;
        }
        // every field is an f64
        $(let _ = |b: &$block| -> f64 { b.$($f).+ };)*
        // SAFETY: offset_of! of f64 fields (checked above) of the block, at the value
        // references first + i (checked above); the caller vouches they are Real inputs
        // where the run is used to set.
        unsafe { $crate::fast_io::RealRun::<$block, { VRS.len() }>::new($first, [$(::core::mem::offset_of!($block, $($f).+)),*]) }
    }};
}
pub(crate) use real_run;

#[cfg(test)]
mod tests {
    use crate::arm::ArmFmu;
    use crate::pulsr::PulsrFmu;
    use crate::trajectory::TrajectoryFmu;
    use fmi_export::{Causality, InstantiateContext, Model, VarType};

    fn instance<M: Model>() -> M {
        M::instantiate(&InstantiateContext {
            instance_name: "t".into(),
            resources_dir: None,
        })
        .unwrap()
    }

    fn reals<M: Model>(pick: impl Fn(Causality) -> bool) -> Vec<u32> {
        M::variables()
            .iter()
            .filter(|v| matches!(v.ty, VarType::Real { .. }) && pick(v.causality))
            .map(|v| v.value_reference)
            .collect()
    }

    /// Every Real, one at a time through the plain path, as bits.
    fn snapshot<M: Model>(m: &M) -> Vec<(u32, u64)> {
        reals::<M>(|_| true)
            .into_iter()
            .map(|vr| (vr, m.get_real(vr).unwrap().to_bits()))
            .collect()
    }

    /// A batch of every output, in a scrambled order with parameters (outside the run) in
    /// between, reads what `get_real` reads, bit for bit.
    fn check_reads<M: Model>(m: &M) {
        let outs = reals::<M>(|c| c == Causality::Output);
        let params = reals::<M>(|c| c == Causality::Parameter);
        let mut vrs: Vec<u32> = outs.iter().rev().copied().collect();
        vrs.extend(outs.iter().step_by(3));
        vrs.insert(vrs.len() / 2, params[0]);
        vrs.push(params[params.len() - 1]);
        vrs.extend(outs.iter().copied());
        let mut got = vec![0.0; vrs.len()];
        m.get_reals(&vrs, &mut got).unwrap();
        for (vr, x) in vrs.iter().zip(&got) {
            assert_eq!(x.to_bits(), m.get_real(*vr).unwrap().to_bits(), "vr {vr}");
        }
    }

    #[test]
    fn output_runs_read_what_the_plain_path_reads() {
        let mut p: PulsrFmu = instance();
        p.enter_initialization(0.0).unwrap();
        p.exit_initialization().unwrap();
        for k in 0..20 {
            p.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        check_reads(&p);
        let mut t: TrajectoryFmu = instance();
        t.enter_initialization(0.0).unwrap();
        t.do_step(0.0, 0.37).unwrap();
        check_reads(&t);
        // the arm: joint outputs in the run, muscle outputs live or published
        let mut a: ArmFmu = instance();
        a.enter_initialization(0.0).unwrap();
        check_reads(&a);
        a.exit_initialization().unwrap();
        check_reads(&a);
        for k in 0..20 {
            a.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        check_reads(&a);
    }

    /// The inputs' run stores what `set_real` one at a time stores, in any order, and
    /// stops at a non-finite value (that one and the rest unset) or a reference outside the
    /// run; in Initialization Mode every value goes through the hook (B is placed again).
    #[test]
    fn the_input_run_sets_what_the_plain_path_sets() {
        let mut m: PulsrFmu = instance();
        m.enter_initialization(0.0).unwrap();
        m.exit_initialization().unwrap();
        let mut inputs = reals::<PulsrFmu>(|c| c == Causality::Input);
        assert_eq!(inputs.len(), 13);
        inputs.reverse();
        inputs.swap(2, 9);
        let values: Vec<f64> = (0..13).map(|k| 0.01 * k as f64 - 0.031).collect();
        let mut plain = m.clone();
        for (&vr, &v) in inputs.iter().zip(&values) {
            plain.set_real(vr, v).unwrap();
        }
        let mut fast = m.clone();
        assert_eq!(fast.set_inputs(&inputs, &values), 13);
        assert_eq!(snapshot(&fast), snapshot(&plain));
        let mut batch = m.clone();
        batch.set_reals(&inputs, &values).unwrap();
        assert_eq!(snapshot(&batch), snapshot(&plain));
        // stepping from there gives the same outputs
        plain.do_step(0.0, 1e-3).unwrap();
        fast.do_step(0.0, 1e-3).unwrap();
        assert_eq!(snapshot(&fast), snapshot(&plain));
        for bad_at in 0..13 {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut vals = values.clone();
                vals[bad_at] = bad;
                let mut plain = m.clone();
                for (&vr, &v) in inputs.iter().zip(&vals).take(bad_at) {
                    plain.set_real(vr, v).unwrap();
                }
                let mut fast = m.clone();
                assert_eq!(fast.set_inputs(&inputs, &vals), bad_at);
                assert_eq!(snapshot(&fast), snapshot(&plain), "{bad} at {bad_at}");
            }
        }
        // a parameter in the batch: the run stops there, the parameter is not an input
        let param = reals::<PulsrFmu>(|c| c == Causality::Parameter)[0];
        let mut vrs = inputs.clone();
        vrs.insert(5, param);
        let mut fast = m.clone();
        assert_eq!(fast.set_inputs(&vrs, &[0.5; 14]), 5);
        // in Initialization Mode: the hook places B on the new hand each time
        let mut init: PulsrFmu = instance();
        init.enter_initialization(0.0).unwrap();
        let mut plain = init.clone();
        let hand = [
            PulsrFmu::value_reference("hand_x").unwrap(),
            PulsrFmu::value_reference("hand_y").unwrap(),
        ];
        let pos = [-0.33, 0.47];
        for (&vr, &v) in hand.iter().zip(&pos) {
            plain.set_real(vr, v).unwrap();
        }
        assert_eq!(init.set_inputs(&hand, &pos), 2);
        assert_eq!(snapshot(&init), snapshot(&plain));
        let ee_x = PulsrFmu::value_reference("ee_x").unwrap();
        assert!((init.get_real(ee_x).unwrap() - pos[0]).abs() < 1e-12);
    }
}
