//! Typed variable blocks: an FMU's parameters, inputs and outputs declared as plain struct
//! fields.
//!
//! `#[derive(VariableBlock)]` (crate `fmi-export-derive`, re-exported here) turns a struct
//! into a block of FMI variables: each field is one variable (`f64` Real, `i32` Integer or
//! Enumeration, `bool` Boolean, `String` String) named after the field, described by its doc
//! comment, with unit, start, min/max, causality and variability from its `#[fmu(...)]`
//! attribute. A field marked `#[fmu(flatten)]` embeds another block. Value references are
//! offsets from the block's base: consecutive in field order (a flattened block takes as
//! many as its [`VariableBlock::LEN`]), or set with `vr = N` (a constant expression), after which counting goes on.
//! The same block can therefore sit at different bases in different FMUs (the controller
//! FMUs share the robot-model parameters with pulsr.fmu).
//!
//! Struct attribute: `#[fmu(causality = "parameter", variability = "fixed")]`, the default
//! of every field. Field attributes: `name = "..."`, `unit = "..."`, `start = EXPR`,
//! `init = EXPR` (the value before the model computes it, not declared: outputs and
//! calculated parameters), `min = EXPR`, `max = EXPR`, `vr = N`, `causality = "..."`, `variability = "..."`,
//! `items = EXPR` (a `&[&str]`, makes an `i32` a choice with codes 1..=n),
//! `type_name = "..."` (the choice's type name), `depends = EXPR` (a `&[&str]` of input and
//! parameter names: an InitialUnknown's Initialization Mode dependencies, see
//! [`crate::deps`]; also a struct attribute, the default of every field), `flatten`.
//!
//! Settable Reals refuse NaN and inf at once. Fields without `start` begin at `Default::default()` (outputs before their first
//! computation). Outputs and calculated parameters cannot be set: a set returns an error
//! naming the variable.

use crate::model::{ModelResult, Variable};
use std::marker::PhantomData;

pub use fmi_export_derive::VariableBlock;

/// A block of FMI variables (see the [module documentation](self)). Every method takes the
/// block's base value reference; `None` means "not a variable of this block".
pub trait VariableBlock: Sized {
    /// Value references the block occupies (offsets 0..LEN from its base).
    const LEN: u32;
    /// Appends the block's variables, with value references from `base`.
    fn declare(base: u32, out: &mut Vec<Variable>);
    /// The block with every variable at its start value.
    fn start_values() -> Self;
    /// Checks every declared range (min/max) and returns the first violation, naming the
    /// variable as the modelDescription does and giving its range.
    fn check_ranges(&self) -> ModelResult<()>;

    fn get_real(&self, base: u32, vr: u32) -> Option<f64>;
    fn set_real(&mut self, base: u32, vr: u32, value: f64) -> Option<ModelResult<()>>;
    fn get_integer(&self, base: u32, vr: u32) -> Option<i32>;
    fn set_integer(&mut self, base: u32, vr: u32, value: i32) -> Option<ModelResult<()>>;
    fn get_boolean(&self, base: u32, vr: u32) -> Option<bool>;
    fn set_boolean(&mut self, base: u32, vr: u32, value: bool) -> Option<ModelResult<()>>;
    fn get_string(&self, base: u32, vr: u32) -> Option<&str>;
    fn set_string(&mut self, base: u32, vr: u32, value: &str) -> Option<ModelResult<()>>;
    /// Whether every Real output of the block is finite: the layer's check after each step
    /// without a lookup per output. `None`: not known here (the layer then reads each output
    /// by value reference); the derive always answers.
    fn outputs_finite(&self) -> Option<bool> {
        None
    }
    /// Appends the block's `f64` fields (value references from base 0) for the flat lookup
    /// of [`RealTable`]. The derive lists every one; the default lists none, so that every
    /// get and set of the block goes through [`VariableBlock::get_real`] and
    /// [`VariableBlock::set_real`].
    fn real_fields(_out: &mut Vec<RealField<Self>>) {}
    /// The block's [`RealTable`], built once per process (the derive, for a struct without
    /// generics); `None` by default.
    fn real_table() -> Option<&'static RealTable<Self>> {
        None
    }
}

/// One `f64` field of a block `B`: its value reference (offset from the block's base),
/// its byte offset in `B`, and whether it is a Real input (continuous or discrete: the host
/// may write it whenever fmi2SetReal is legal, and a write is a plain store of a finite
/// value). Made by the derive, which takes the offsets from `core::mem::offset_of!`.
pub struct RealField<B> {
    vr: u32,
    offset: u32,
    input: bool,
    _block: PhantomData<fn(&B)>,
}

impl<B> Clone for RealField<B> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<B> Copy for RealField<B> {}

impl<B> RealField<B> {
    /// The field at byte `offset` with value reference `vr`.
    ///
    /// # Safety
    /// `offset` must be the byte offset (`core::mem::offset_of!`) of an `f64` field of `B`,
    /// and, with `input`, a store of any finite value there must be what setting the
    /// variable `vr` does.
    #[doc(hidden)]
    pub unsafe fn new(vr: u32, offset: usize, input: bool) -> Self {
        RealField {
            vr,
            offset: u32::try_from(offset).unwrap_or(u32::MAX),
            input,
            _block: PhantomData,
        }
    }

    /// The same field seen from a block `O` that embeds the `B` at byte `offset`, with
    /// its value references from `vr_base`.
    ///
    /// # Safety
    /// `offset` must be the byte offset of a field of type `B` in `O`.
    #[doc(hidden)]
    pub unsafe fn within<O>(self, vr_base: u32, offset: usize) -> RealField<O> {
        RealField {
            vr: self.vr.wrapping_add(vr_base),
            offset: u32::try_from(offset)
                .ok()
                .and_then(|o| o.checked_add(self.offset))
                .unwrap_or(u32::MAX),
            input: self.input,
            _block: PhantomData,
        }
    }
}

/// Value reference -> `f64` field of a block `B`: the get/set hot path reads and writes the
/// field directly, one table load per value instead of a walk through the nested blocks.
/// Value references beyond [`RealTable::MAX_VR`], or claimed by two fields, are left out
/// (they go through the block's methods).
pub struct RealTable<B> {
    /// Per value reference: the byte offset of its `f64` field, or [`NO_FIELD`].
    reads: Box<[u32]>,
    /// The same for the Real inputs only (settable by a plain store of a finite value).
    inputs: Box<[u32]>,
    _block: PhantomData<fn(&B)>,
}

/// A slot of no plain `f64` field.
const NO_FIELD: u32 = u32::MAX;

impl<B: VariableBlock> RealTable<B> {
    /// Largest value reference held in the dense table.
    pub const MAX_VR: u32 = 65_535;

    /// The table of `B`'s [`VariableBlock::real_fields`].
    pub fn new() -> Self {
        let mut fields = Vec::new();
        B::real_fields(&mut fields);
        let fits = |f: &RealField<B>| {
            f.vr <= Self::MAX_VR
                && f.offset != NO_FIELD
                && (f.offset as usize).saturating_add(std::mem::size_of::<f64>())
                    <= std::mem::size_of::<B>()
        };
        let n = fields
            .iter()
            .filter(|f| fits(f))
            .map(|f| f.vr as usize + 1)
            .max()
            .unwrap_or(0);
        let mut reads = vec![NO_FIELD; n];
        let mut inputs = vec![NO_FIELD; n];
        let mut taken = vec![false; n];
        for f in fields.iter().filter(|f| fits(f)) {
            let k = f.vr as usize;
            if taken[k] {
                // two fields claim one reference: leave it to the methods
                reads[k] = NO_FIELD;
                inputs[k] = NO_FIELD;
                continue;
            }
            taken[k] = true;
            reads[k] = f.offset;
            if f.input {
                inputs[k] = f.offset;
            }
        }
        RealTable {
            reads: reads.into(),
            inputs: inputs.into(),
            _block: PhantomData,
        }
    }

    /// The `f64` field of `vr` in `block`, or `None` when `vr` is not one.
    #[inline]
    pub fn get(&self, block: &B, vr: u32) -> Option<f64> {
        let off = *self.reads.get(vr as usize)?;
        if off == NO_FIELD {
            return None;
        }
        // SAFETY: `off` is the offset of an f64 field of B, inside B (RealField::new's
        // contract, and checked against B's size in `new`).
        Some(unsafe {
            (block as *const B)
                .cast::<u8>()
                .add(off as usize)
                .cast::<f64>()
                .read_unaligned()
        })
    }

    /// Stores `value` into the Real input `vr` of `block`: true when `vr` is a Real input of
    /// the table and `value` is finite; false (nothing written) otherwise.
    #[inline]
    pub fn set_input(&self, block: &mut B, vr: u32, value: f64) -> bool {
        let off = match self.inputs.get(vr as usize) {
            Some(&off) if off != NO_FIELD => off,
            _ => return false,
        };
        // `abs <= MAX` is `is_finite` in one compare (false for NaN).
        let finite = value.abs() <= f64::MAX;
        if !finite {
            return false;
        }
        // SAFETY: as in `get`; the field is a Real input, whose set is this store
        // (RealField::new's contract).
        unsafe {
            (block as *mut B)
                .cast::<u8>()
                .add(off as usize)
                .cast::<f64>()
                .write_unaligned(value)
        };
        true
    }
}

impl<B: VariableBlock> Default for RealTable<B> {
    fn default() -> Self {
        Self::new()
    }
}

/// The block's flat table, for a block whose type is inferred (the adapters' macros).
#[inline]
pub fn real_table_of<B: VariableBlock + 'static>(_block: &B) -> Option<&'static RealTable<B>> {
    B::real_table()
}

/// Reads the Real variables `vrs` of `block` (at base 0) into `out`: the `f64` fields through
/// the flat table, any other through [`Access::real`]; stops at the first error.
#[inline]
pub fn get_reals<B: VariableBlock + 'static>(
    block: &B,
    vrs: &[u32],
    out: &mut [f64],
) -> ModelResult<()> {
    let Some(table) = B::real_table() else {
        return get_reals_slow(block, vrs, out);
    };
    for (k, (&vr, o)) in vrs.iter().zip(out.iter_mut()).enumerate() {
        match table.get(block, vr) {
            Some(v) => *o = v,
            // Out of line: inlined, the walk through the nested blocks had its addresses
            // computed before the loop, on every call.
            None => return get_reals_slow(block, &vrs[k..], &mut out[k..]),
        }
    }
    Ok(())
}

/// [`get_reals`] for references the flat table does not hold (also the table's own ones).
#[cold]
#[inline(never)]
fn get_reals_slow<B: VariableBlock + 'static>(
    block: &B,
    vrs: &[u32],
    out: &mut [f64],
) -> ModelResult<()> {
    let table = B::real_table();
    for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
        *o = match table.and_then(|t| t.get(block, vr)) {
            Some(v) => v,
            None => Access::real(block, vr)?,
        };
    }
    Ok(())
}

/// [`Access::put_real`] out of line: the fallback of the adapters' batched set for a
/// reference that is not a Real input of the flat table (the error path included).
#[doc(hidden)]
#[cold]
#[inline(never)]
pub fn put_real_slow<B: VariableBlock>(block: &mut B, vr: u32, value: f64) -> ModelResult<()> {
    Access::put_real(block, vr, value)
}

/// The sum of `xs` in four interleaved partial sums (two vector registers; no dependency
/// chain through every value). Finite exactly when every value is finite and the sum does
/// not overflow: a NaN or an infinity makes every sum that contains it non-finite. (The
/// sums start at -0.0, the identity of addition, so that the first addition folds away.)
#[inline]
pub fn lane_sum(xs: &[f64]) -> f64 {
    let mut acc = [-0.0f64; 4];
    let mut chunks = xs.chunks_exact(4);
    for c in &mut chunks {
        for j in 0..4 {
            acc[j] += c[j];
        }
    }
    for (a, &x) in acc.iter_mut().zip(chunks.remainder()) {
        *a += x;
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3])
}

/// Whether every value of `xs` is finite: one pass of additions ([`lane_sum`]), and a
/// value-by-value test only when the sum is not finite (a non-finite value, or finite values
/// whose sum overflows).
#[inline]
pub fn all_finite(xs: &[f64]) -> bool {
    lane_sum(xs).is_finite() || each_finite(xs)
}

/// Whether every value of `xs` is finite, value by value and out of line: the exact test
/// behind [`all_finite`] and the derive's output check, for when the one-pass sum is not
/// finite.
#[cold]
#[inline(never)]
pub fn each_finite(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

/// The start of the run of bytes that `f64` fields at byte offsets `offsets` tile, in a
/// struct of alignment `align`: `Some(min offset)` when the offsets are distinct, aligned
/// for `f64` and exactly cover `[min, min + 8 n)`, so that the fields can be read as one
/// `[f64]`; `None` otherwise (and for no offsets). For the derive's output check, at compile
/// time.
#[doc(hidden)]
pub const fn contiguous_run(offsets: &[usize], align: usize) -> Option<usize> {
    const W: usize = std::mem::size_of::<f64>();
    let n = offsets.len();
    if n == 0 || align < std::mem::align_of::<f64>() {
        return None;
    }
    let (mut min, mut max, mut i) = (usize::MAX, 0, 0);
    while i < n {
        let o = offsets[i];
        if !o.is_multiple_of(std::mem::align_of::<f64>()) {
            return None;
        }
        if o < min {
            min = o;
        }
        if o > max {
            max = o;
        }
        let mut j = 0;
        while j < i {
            if offsets[j] == o {
                return None;
            }
            j += 1;
        }
        i += 1;
    }
    // n distinct multiples of 8 within a span of 8 (n - 1): exactly the run's slots
    if max - min == W * (n - 1) {
        Some(min)
    } else {
        None
    }
}

/// The variable table of a block at base 0 (what [`crate::Model::variables`] returns).
pub fn table<B: VariableBlock>() -> Vec<Variable> {
    let mut v = Vec::new();
    B::declare(0, &mut v);
    v
}

/// Get/set by value reference on a block at base 0, with the layer's error texts: the
/// adapters' `Model` methods are one call each.
pub trait Access: VariableBlock {
    fn real(&self, vr: u32) -> ModelResult<f64> {
        self.get_real(0, vr).ok_or_else(|| missing("Real", vr))
    }
    fn put_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.set_real(0, vr, value)
            .unwrap_or_else(|| Err(missing("Real", vr)))
    }
    fn integer(&self, vr: u32) -> ModelResult<i32> {
        self.get_integer(0, vr)
            .ok_or_else(|| missing("Integer", vr))
    }
    fn put_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.set_integer(0, vr, value)
            .unwrap_or_else(|| Err(missing("Integer", vr)))
    }
    fn boolean(&self, vr: u32) -> ModelResult<bool> {
        self.get_boolean(0, vr)
            .ok_or_else(|| missing("Boolean", vr))
    }
    fn put_boolean(&mut self, vr: u32, value: bool) -> ModelResult<()> {
        self.set_boolean(0, vr, value)
            .unwrap_or_else(|| Err(missing("Boolean", vr)))
    }
    fn string(&self, vr: u32) -> ModelResult<String> {
        self.get_string(0, vr)
            .map(str::to_string)
            .ok_or_else(|| missing("String", vr))
    }
    fn put_string(&mut self, vr: u32, value: &str) -> ModelResult<()> {
        self.set_string(0, vr, value)
            .unwrap_or_else(|| Err(missing("String", vr)))
    }
}

impl<B: VariableBlock> Access for B {}

/// The eight get/set methods of [`crate::Model`], delegated to the variable block in
/// `self.$field`. With a second argument, `self.$after()` runs after every accepted set
/// (adapters that recompute their outputs in Initialization Mode). Use inside `impl Model`.
#[macro_export]
macro_rules! delegate_variables {
    ($field:ident) => {
        $crate::delegate_variables!(@impl $field, |_m: &mut Self| {});
    };
    ($field:ident, $after:ident) => {
        $crate::delegate_variables!(@impl $field, |m: &mut Self| m.$after());
    };
    (@impl $field:ident, $after:expr) => {
        fn get_real(&self, vr: u32) -> $crate::ModelResult<f64> {
            $crate::Access::real(&self.$field, vr)
        }
        fn set_real(&mut self, vr: u32, value: f64) -> $crate::ModelResult<()> {
            $crate::Access::put_real(&mut self.$field, vr, value)?;
            ($after)(self);
            Ok(())
        }
        fn get_integer(&self, vr: u32) -> $crate::ModelResult<i32> {
            $crate::Access::integer(&self.$field, vr)
        }
        fn set_integer(&mut self, vr: u32, value: i32) -> $crate::ModelResult<()> {
            $crate::Access::put_integer(&mut self.$field, vr, value)?;
            ($after)(self);
            Ok(())
        }
        fn get_boolean(&self, vr: u32) -> $crate::ModelResult<bool> {
            $crate::Access::boolean(&self.$field, vr)
        }
        fn set_boolean(&mut self, vr: u32, value: bool) -> $crate::ModelResult<()> {
            $crate::Access::put_boolean(&mut self.$field, vr, value)?;
            ($after)(self);
            Ok(())
        }
        fn get_string(&self, vr: u32) -> $crate::ModelResult<::std::string::String> {
            $crate::Access::string(&self.$field, vr)
        }
        fn set_string(&mut self, vr: u32, value: &str) -> $crate::ModelResult<()> {
            $crate::Access::put_string(&mut self.$field, vr, value)?;
            ($after)(self);
            Ok(())
        }
        fn outputs_finite(&self) -> ::core::option::Option<bool> {
            $crate::VariableBlock::outputs_finite(&self.$field)
        }
        const GET_REALS_REFUSES_NON_REALS: bool = true;
        fn get_reals(&self, vrs: &[u32], out: &mut [f64]) -> $crate::ModelResult<()> {
            $crate::vars::get_reals(&self.$field, vrs, out)
        }
        fn set_inputs(&mut self, vrs: &[u32], values: &[f64]) -> usize {
            let ::core::option::Option::Some(table) = $crate::vars::real_table_of(&self.$field)
            else {
                return 0;
            };
            for (k, (&vr, &value)) in vrs.iter().zip(values).enumerate() {
                if !table.set_input(&mut self.$field, vr, value) {
                    return k;
                }
                ($after)(self);
            }
            vrs.len().min(values.len())
        }
        fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> $crate::ModelResult<()> {
            // Real inputs by a plain store through the flat table, anything else as
            // set_real does; the hook after every accepted value, as set_real runs it.
            let table = $crate::vars::real_table_of(&self.$field);
            for (&vr, &value) in vrs.iter().zip(values) {
                if !table.is_some_and(|t| t.set_input(&mut self.$field, vr, value)) {
                    $crate::vars::put_real_slow(&mut self.$field, vr, value)?;
                }
                ($after)(self);
            }
            Ok(())
        }
    };
}

fn missing(kind: &str, vr: u32) -> String {
    format!("no {kind} variable with value reference {vr}")
}

/// A number as an error message shows it: the shortest text that reads back to the same
/// value, in exponent form when long (`1e300`, `0.001`, `3000`), never 150 digits.
pub fn fmt_num(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// The range error every block reports: names the variable as the modelDescription does,
/// gives the value and the valid range (with the unit, when it has one).
pub fn range_error(
    name: &str,
    value: f64,
    min: Option<f64>,
    max: Option<f64>,
    unit: &str,
) -> String {
    let u = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let range = match (min, max) {
        (Some(lo), Some(hi)) => format!("{} <= {name} <= {}", fmt_num(lo), fmt_num(hi)),
        (Some(lo), None) => format!("{name} >= {}", fmt_num(lo)),
        (None, Some(hi)) => format!("{name} <= {}", fmt_num(hi)),
        (None, None) => format!("{name} finite"),
    };
    format!(
        "{name} = {}{u} is out of range: expected {range}{u}",
        fmt_num(value)
    )
}

/// Checks one Real against its declared range (NaN is always out of range).
pub fn check_real(
    name: &str,
    value: f64,
    min: Option<f64>,
    max: Option<f64>,
    unit: &str,
) -> ModelResult<()> {
    let ok =
        !value.is_nan() && min.is_none_or(|lo| value >= lo) && max.is_none_or(|hi| value <= hi);
    if ok {
        Ok(())
    } else {
        Err(range_error(name, value, min, max, unit))
    }
}

/// Checks an Integer against its declared range.
pub fn check_integer(
    name: &str,
    value: i32,
    min: Option<i32>,
    max: Option<i32>,
) -> ModelResult<()> {
    if min.is_none_or(|lo| value >= lo) && max.is_none_or(|hi| value <= hi) {
        Ok(())
    } else {
        Err(range_error(
            name,
            value as f64,
            min.map(f64::from),
            max.map(f64::from),
            "",
        ))
    }
}

/// Checks a choice's code (1..=items.len()) and names the items in the error.
pub fn check_choice(name: &str, value: i32, items: &[&str]) -> ModelResult<()> {
    if value >= 1 && value as usize <= items.len() {
        return Ok(());
    }
    let list: Vec<String> = items
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{} ({n})", i + 1))
        .collect();
    Err(format!(
        "{name} = {value}: expected one of {}",
        list.join(", ")
    ))
}

/// The error for a non-finite value set on a Real (refused: no NaN or inf enters a model).
pub fn not_finite(name: &str, value: f64) -> String {
    format!("{name}: value must be finite, got {value}")
}

/// The error for a set of a variable the host may not set.
pub fn not_settable(name: &str, causality: &str) -> String {
    format!("{name} is {causality} and cannot be set")
}

/// Maximum of two offsets (for [`VariableBlock::LEN`] in const context).
pub const fn max_u32(a: u32, b: u32) -> u32 {
    if a > b {
        a
    } else {
        b
    }
}
