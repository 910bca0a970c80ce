//! The hot paths of the layer (batched get and set without a check per reference, the
//! one-pass output check after each step, the step checks remembered per step size) give
//! the same outcome as the checked paths: every non-finite value, at every position, is
//! found and named; every reference that is not a Real, or not settable, is refused.
mod common;

use common::*;
use fmi_export::ffi::fmi2Status::*;
use fmi_export::ffi::*;
use fmi_export::vars::{all_finite, contiguous_run, lane_sum, table};
use fmi_export::{abi, InstantiateContext, Model, ModelInfo, ModelResult, Variable, VariableBlock};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

const N_OUT: usize = 7;

/// Parameters: a fixed gain, a tunable offset, and the poison to inject after a step.
#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "parameter", variability = "fixed")]
struct Params {
    /// Gain
    #[fmu(start = 2.0)]
    gain: f64,
    /// Offset
    #[fmu(variability = "tunable", start = 0.0)]
    offset: f64,
    /// What the next step writes into output `poison_at`: 0 nothing, 1 NaN, 2 +inf, 3 -inf
    #[fmu(variability = "tunable", start = 0, min = 0, max = 3)]
    poison: i32,
    /// Which output the poison goes to
    #[fmu(variability = "tunable", start = 0, min = 0, max = 6)]
    poison_at: i32,
    /// Sub-steps per second of step size (the work limit)
    #[fmu(variability = "tunable", start = 1000.0)]
    rate: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "input", variability = "continuous")]
struct Inputs {
    /// u0
    #[fmu(start = 0.0)]
    u0: f64,
    /// u1
    #[fmu(start = 0.0)]
    u1: f64,
    /// u2
    #[fmu(start = 0.0)]
    u2: f64,
}

/// Seven Real outputs and nothing else: the derive checks them as one run of f64s.
#[derive(Debug, Clone, Default, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "output", variability = "continuous")]
struct Outputs {
    /// y0
    y0: f64,
    /// y1
    y1: f64,
    /// y2
    y2: f64,
    /// y3
    y3: f64,
    /// y4
    y4: f64,
    /// y5
    y5: f64,
    /// y6
    y6: f64,
}

/// Real outputs among other types, laid out in declaration order (so not one run of
/// f64s): the derive's field-by-field sums.
#[derive(Debug, Clone, Default, PartialEq, VariableBlock)]
#[fmu(causality = "output", variability = "continuous")]
#[repr(C)]
struct Mixed {
    /// a
    a: f64,
    /// count
    count: i32,
    /// b
    b: f64,
    /// flag
    #[fmu(variability = "discrete")]
    flag: bool,
    /// c
    c: f64,
    /// d
    d: f64,
    /// e
    e: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
struct Vars {
    #[fmu(flatten)]
    params: Params,
    #[fmu(flatten, vr = 20)]
    inputs: Inputs,
    #[fmu(flatten, vr = 40)]
    out: Outputs,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct Lin {
    vars: Vars,
}

impl Lin {
    fn outputs_mut(&mut self) -> [&mut f64; N_OUT] {
        let o = &mut self.vars.out;
        [
            &mut o.y0, &mut o.y1, &mut o.y2, &mut o.y3, &mut o.y4, &mut o.y5, &mut o.y6,
        ]
    }
}

impl Model for Lin {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "lin",
            model_name: "lin",
            description: "test model of the hot paths",
            default_step: 0.001,
            default_stop: 1.0,
            direct_feedthrough: false,
        }
    }
    fn variables() -> &'static [Variable] {
        static T: OnceLock<Vec<Variable>> = OnceLock::new();
        T.get_or_init(table::<Vars>)
    }
    fn instantiate(_: &InstantiateContext) -> ModelResult<Self> {
        Ok(Lin {
            vars: Vars::start_values(),
        })
    }
    fn internal_steps(&self, h: f64) -> Option<f64> {
        Some((h * self.vars.params.rate).ceil())
    }
    fn do_step(&mut self, t: f64, h: f64) -> ModelResult<()> {
        let p = self.vars.params.clone();
        let u = [
            self.vars.inputs.u0,
            self.vars.inputs.u1,
            self.vars.inputs.u2,
        ];
        for (k, y) in self.outputs_mut().into_iter().enumerate() {
            *y = p.gain * u[k % 3] + p.offset + t + h + k as f64;
        }
        let bad = match p.poison {
            1 => f64::NAN,
            2 => f64::INFINITY,
            3 => f64::NEG_INFINITY,
            _ => return Ok(()),
        };
        *self.outputs_mut()[p.poison_at as usize] = bad;
        Ok(())
    }
    fmi_export::delegate_variables!(vars);
}

fn vr(name: &str) -> u32 {
    Lin::value_reference(name).unwrap()
}

fn set_reals(f: &Fmu<Lin>, vrs: &[u32], vals: &[f64]) -> fmi2Status {
    unsafe { abi::set_real::<Lin>(f.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
}

#[test]
fn lane_sums_find_every_non_finite_value_at_every_position() {
    for n in 0..40 {
        let xs: Vec<f64> = (0..n).map(|k| (k as f64 - 7.5) * 1e3).collect();
        assert!(all_finite(&xs), "n = {n}");
        let direct: f64 = xs.iter().sum();
        assert!((lane_sum(&xs) - direct).abs() <= 1e-9 * direct.abs().max(1.0));
        for k in 0..n {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut ys = xs.clone();
                ys[k] = bad;
                assert!(!all_finite(&ys), "n = {n}, {bad} at {k}");
                assert!(!lane_sum(&ys).is_finite(), "n = {n}, {bad} at {k}");
            }
        }
        // finite values whose sum overflows are still all finite
        if n >= 2 {
            let big = vec![f64::MAX; n];
            assert!(!lane_sum(&big).is_finite());
            assert!(all_finite(&big), "n = {n}");
        }
    }
}

#[test]
fn contiguous_runs_are_recognised_exactly() {
    assert_eq!(contiguous_run(&[8, 0, 16], 8), Some(0));
    assert_eq!(contiguous_run(&[24, 32, 40], 8), Some(24));
    assert_eq!(contiguous_run(&[0, 16], 8), None, "a gap");
    assert_eq!(contiguous_run(&[0, 8, 8], 8), None, "a repeat");
    assert_eq!(contiguous_run(&[4, 12], 8), None, "misaligned");
    assert_eq!(
        contiguous_run(&[0, 8], 4),
        None,
        "struct alignment below f64's"
    );
    assert_eq!(contiguous_run(&[], 8), None);
}

/// The derive's check, both forms (one run of f64 fields, fields among other types),
/// against a NaN, +inf and -inf in every output, and finite values whose sum overflows.
#[test]
fn derived_output_checks_find_every_non_finite_field() {
    use std::mem::{align_of, offset_of};
    // the two forms are the ones under test
    let run = [
        offset_of!(Outputs, y0),
        offset_of!(Outputs, y1),
        offset_of!(Outputs, y2),
        offset_of!(Outputs, y3),
        offset_of!(Outputs, y4),
        offset_of!(Outputs, y5),
        offset_of!(Outputs, y6),
    ];
    assert!(contiguous_run(&run, align_of::<Outputs>()).is_some());
    let mixed = [
        offset_of!(Mixed, a),
        offset_of!(Mixed, b),
        offset_of!(Mixed, c),
        offset_of!(Mixed, d),
        offset_of!(Mixed, e),
    ];
    assert_eq!(contiguous_run(&mixed, align_of::<Mixed>()), None);

    let mut o = Outputs::default();
    assert_eq!(o.outputs_finite(), Some(true));
    let fields = |o: &mut Outputs| -> [*mut f64; N_OUT] {
        [
            &mut o.y0, &mut o.y1, &mut o.y2, &mut o.y3, &mut o.y4, &mut o.y5, &mut o.y6,
        ]
    };
    for k in 0..N_OUT {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut p = o.clone();
            unsafe { *fields(&mut p)[k] = bad };
            assert_eq!(p.outputs_finite(), Some(false), "{bad} in y{k}");
        }
    }
    for p in fields(&mut o) {
        unsafe { *p = f64::MAX };
    }
    assert_eq!(
        o.outputs_finite(),
        Some(true),
        "an overflowing sum of finite values"
    );

    let m = Mixed {
        count: 3,
        flag: true,
        ..Default::default()
    };
    assert_eq!(m.outputs_finite(), Some(true));
    for k in 0..5 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut p = m.clone();
            *[&mut p.a, &mut p.b, &mut p.c, &mut p.d, &mut p.e][k] = bad;
            assert_eq!(p.outputs_finite(), Some(false), "{bad} in field {k}");
        }
    }
    let mut big = m.clone();
    for x in [&mut big.a, &mut big.b, &mut big.c, &mut big.d, &mut big.e] {
        *x = -f64::MAX;
    }
    assert_eq!(big.outputs_finite(), Some(true));
}

/// A NaN, +inf or -inf in any output after a step is fmi2Error naming that output, its
/// value and the step; the instance is then in the Error state.
#[test]
fn every_output_position_and_kind_of_non_finite_value_is_named_after_a_step() {
    let names = ["y0", "y1", "y2", "y3", "y4", "y5", "y6"];
    for (k, name) in names.iter().enumerate() {
        for (code, text) in [(1, "NaN"), (2, "inf"), (3, "-inf")] {
            let f = Fmu::<Lin>::new("poison");
            f.init();
            let h = 1e-3;
            for n in 0..3 {
                assert_eq!(f.step(n as f64 * h, h), fmi2OK);
            }
            assert_eq!(f.set_integer(vr("poison_at"), k as i32), fmi2OK);
            assert_eq!(f.set_integer(vr("poison"), code), fmi2OK);
            assert_eq!(f.step(3.0 * h, h), fmi2Error, "{text} in {name}");
            let expect = format!(
                "output '{name}' (vr {}) is {text} after the step from t = 0.003 s to t = ",
                vr(name)
            );
            assert!(f.has_error(&expect), "{expect}: {:?}", f.sink.errors());
            assert_eq!(f.step(4.0 * h, h), fmi2Error, "Error state");
        }
    }
}

/// fmi2GetReal without a check per reference still refuses every reference that is not a
/// Real, alone or at any place of a batch, with the checked path's message.
#[test]
fn batched_gets_refuse_non_reals_at_every_position() {
    let f = Fmu::<Lin>::new("get");
    f.init();
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    let reals: Vec<u32> = Lin::variables()
        .iter()
        .filter(|v| matches!(v.ty, fmi_export::VarType::Real { .. }))
        .map(|v| v.value_reference)
        .collect();
    let all = f.get_reals(&reals).unwrap();
    for (&r, &v) in reals.iter().zip(&all) {
        assert_eq!(f.get_real(r).unwrap().to_bits(), v.to_bits());
    }
    let poison = vr("poison");
    for (bad, msg) in [
        (poison, "is a Integer variable, not a Real".to_string()),
        (17, "unknown value reference 17".to_string()),
        (9999, "unknown value reference 9999".to_string()),
        (u32::MAX, format!("unknown value reference {}", u32::MAX)),
    ] {
        for k in 0..=reals.len() {
            let mut batch = reals.clone();
            batch.insert(k, bad);
            f.sink.clear();
            assert_eq!(f.get_reals(&batch), Err(fmi2Error), "{bad} at {k}");
            assert!(f.has_error(&msg), "{msg}: {:?}", f.sink.errors());
        }
    }
}

/// fmi2SetReal's store-as-you-go path: in a batch, the values before a refused one are set,
/// the refused one (NaN, an infinity, an output, a fixed parameter after initialization)
/// keeps its value and is named, the ones after it are not set.
#[test]
fn batched_sets_stop_at_the_refused_value_at_every_position() {
    let good = [vr("u0"), vr("u2")];
    let refusals: [(u32, f64, &str); 5] = [
        (vr("u1"), f64::NAN, "refused: not a finite number"),
        (vr("u1"), f64::INFINITY, "refused: not a finite number"),
        (vr("u1"), f64::NEG_INFINITY, "refused: not a finite number"),
        (vr("y2"), 1.0, "cannot be set"),
        (vr("gain"), 1.0, "is a fixed parameter"),
    ];
    for (bad_vr, bad_value, msg) in refusals {
        for k in 0..=good.len() {
            let f = Fmu::<Lin>::new("set");
            f.init();
            assert_eq!(f.step(0.0, 1e-3), fmi2OK);
            let before = f.get_reals(&[bad_vr]).unwrap()[0];
            let mut vrs = good.to_vec();
            let mut vals = vec![10.0, 30.0];
            vrs.insert(k, bad_vr);
            vals.insert(k, bad_value);
            assert_eq!(set_reals(&f, &vrs, &vals), fmi2Error, "{msg} at {k}");
            assert!(f.has_error(msg), "{msg}: {:?}", f.sink.errors());
            let now = f.get_reals(&good).unwrap();
            for (j, &v) in now.iter().enumerate() {
                let expected = if j < k { [10.0, 30.0][j] } else { 0.0 };
                assert_eq!(v, expected, "input {j} after a refusal at {k}");
            }
            let after = f.get_reals(&[bad_vr]).unwrap()[0];
            assert_eq!(after.to_bits(), before.to_bits(), "{msg} at {k}");
        }
    }
    // a tunable parameter in a batch of inputs is set, by the checked path
    let f = Fmu::<Lin>::new("tunable");
    f.init();
    let vrs = [vr("u0"), vr("offset"), vr("u2")];
    assert_eq!(set_reals(&f, &vrs, &[1.0, 0.5, 3.0]), fmi2OK);
    assert_eq!(f.get_reals(&vrs).unwrap(), [1.0, 0.5, 3.0]);
}

/// The step checks remembered per step size: steps no larger than one that passed are
/// accepted or refused exactly as before (time, stop time); a larger one, or one after a
/// parameter change, is checked against the work limit again.
#[test]
fn remembered_step_checks_give_the_checked_outcomes() {
    let f = Fmu::<Lin>::new("steps");
    assert_eq!(f.setup(0.0, Some(0.01)), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    let h = 1e-3;
    assert_eq!(f.step(0.0, h), fmi2OK);
    // a smaller step, a step off in its last bits, a wrong time, a zero and a NaN step
    assert_eq!(f.step(h, 0.5 * h), fmi2OK);
    assert_eq!(f.step(1.5 * h, h * (1.0 - f64::EPSILON)), fmi2OK);
    let t = 1.5 * h + h * (1.0 - f64::EPSILON);
    assert_eq!(f.step(t + 1e-7, h), fmi2Error);
    assert!(f.has_error("does not match the FMU's time"));
    assert_eq!(f.step(t, 0.0), fmi2Error);
    assert_eq!(f.step(t, -h), fmi2Error);
    assert_eq!(f.step(t, f64::NAN), fmi2Error);
    assert!(f.has_error("communicationStepSize must be > 0"));
    assert_eq!(f.step(f64::NAN, h), fmi2Error);
    assert_eq!(f.step(f64::INFINITY, h), fmi2Error);
    // up to the stop time, not beyond
    assert_eq!(f.step(t, 0.01 - t), fmi2OK);
    assert_eq!(f.step(0.01, h), fmi2Error);
    assert!(f.has_error("stopTime"));

    // the work limit (1e5 internal steps) at rate 1000 per second: h = 100 s passes, and
    // after the rate is raised tenfold the same h is checked again and refused
    let g = Fmu::<Lin>::new("work");
    g.init();
    assert_eq!(g.step(0.0, 100.0), fmi2OK);
    assert_eq!(g.step(100.0, 50.0), fmi2OK);
    assert_eq!(g.set_real(vr("rate"), 1e4), fmi2OK);
    g.sink.clear();
    assert_eq!(g.step(150.0, 50.0), fmi2Error);
    assert!(
        g.has_error("internal steps, more than the limit"),
        "{:?}",
        g.sink.errors()
    );
    assert_eq!(g.set_real(vr("rate"), 1000.0), fmi2OK);
    assert_eq!(g.step(150.0, 50.0), fmi2OK);
    assert_eq!(
        g.step(200.0, 100.0 + 1e-9),
        fmi2Error,
        "larger than every passed h"
    );
    // a restored state is checked afresh too
    let st = g.get_state();
    assert_eq!(g.set_real(vr("rate"), 1e6), fmi2OK);
    assert_eq!(g.set_state(st), fmi2OK);
    assert_eq!(g.step(200.0, 100.0), fmi2OK);
    g.free_state(st);
}

/// The component check: NULL, a misaligned pointer, an instance of another model type and
/// foreign objects are refused before anything is read through them (besides the tag); the
/// instance itself works.
#[test]
fn foreign_misaligned_and_null_components_are_refused() {
    let f = Fmu::<Lin>::new("own");
    f.init();
    let other = Fmu::<Osc>::new("other");
    other.init();
    let misaligned = (f.c as usize + 1) as fmi2Component;
    // foreign objects, aligned and large enough to hold an instance: zeroed (what a freed
    // instance's tag becomes) and filled with a byte pattern
    let mut zeroed = vec![0u64; 1 << 13];
    let mut pattern = vec![0x5a5a_5a5a_5a5a_5a5au64; 1 << 13];
    let foreign = [zeroed.as_mut_ptr(), pattern.as_mut_ptr()].map(|p| p as fmi2Component);
    for c in [
        std::ptr::null_mut(),
        misaligned,
        other.c,
        foreign[0],
        foreign[1],
    ] {
        assert_eq!(unsafe { abi::do_step::<Lin>(c, 0.0, 1e-3, 0) }, fmi2Error);
        let (vr, mut v) = (vr("y0"), 0.0);
        assert_eq!(
            unsafe { abi::get_real::<Lin>(c, &vr, 1, &mut v) },
            fmi2Error
        );
        let u = self::vr("u0");
        assert_eq!(unsafe { abi::set_real::<Lin>(c, &u, 1, &1.0) }, fmi2Error);
    }
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    assert_eq!(other.step(0.0, 1e-3), fmi2OK);
}
