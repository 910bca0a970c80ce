//! The DAS3 Hill-type muscle (the paper's eqs 1-5; Chadwick, Blana, van den Bogert and
//! Kirsch's Dynamic Arm Simulator, as given in docs/model-data.md).
//!
//! Units inside this module: fibre length `x` in optimal fibre lengths (L_CEopt), fibre
//! velocity `v` in L_CEopt/s (positive = lengthening), forces normalised by Fmax unless a
//! name says `_n` (newtons). Musculotendon and tendon lengths are in metres.

use crate::exp::exp;
use serde::{Deserialize, Serialize};

#[cfg(target_arch = "x86_64")]
mod simd;
#[cfg(target_arch = "x86_64")]
pub(crate) use simd::step::{Excite, StepBlocks, StepIn, StepOut};
#[cfg(target_arch = "x86_64")]
pub(crate) use simd::tick::{TickIn, TickOut};

/// The per-muscle part of a control tick before the static optimisation in one AVX2 pass
/// (see `muscle/simd/tick.rs`): the passive torques (N m). Every array must hold the
/// `soa.len()` muscles (the pass slices each once and panics before its first load otherwise).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn fused_tick(_avx2: crate::cpu::Avx2, inp: &TickIn, o: TickOut) -> [f64; 2] {
    // SAFETY: the token proves AVX2; the pass checks every array's length before using it.
    unsafe { simd::tick::tick(inp, o) }
}

/// The muscle part of a step in one AVX2 pass (see `muscle/simd/step.rs`): the Newton
/// iterations and the muscle torque (N m). Every array must hold the `soa.len()` muscles (the
/// pass slices each once and panics before its first vector load otherwise).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn fused_step(_avx2: crate::cpu::Avx2, inp: &StepIn, o: StepOut) -> (u64, [f64; 2]) {
    // SAFETY: the token proves AVX2; the pass checks every array's length before using it.
    unsafe { simd::step::step(inp, o) }
}

/// Width of the Gaussian force-length curve (paper eq 4: W = 0.56).
pub const W: f64 = 0.56;
/// 1 / W: the hot path multiplies instead of dividing.
const INV_W: f64 = 1.0 / W;
/// Force-velocity curvature (paper: A = 0.25).
pub const A_FV: f64 = 0.25;
/// Maximal normalised eccentric force (paper: gmax = 1.5).
pub const G_MAX: f64 = 1.5;
/// Maximal shortening velocity in L_CEopt/s (paper: Vmax = 10 L_CEO).
pub const V_MAX: f64 = 10.0;
/// The c3 that makes dF2/dv continuous at v = 0 (DAS3): Vmax A (gmax - 1) / (A + 1).
pub const C3: f64 = V_MAX * A_FV * (G_MAX - 1.0) / (A_FV + 1.0);
/// Linear stiffness of both elastic elements (paper eq 1: k1 = 10 N/m).
pub const K1: f64 = 10.0;
/// Tendon strain at which the series element carries Fmax (paper: 4 %).
pub const U_MAX: f64 = 0.04;
/// Fibre damping in Fmax per (L_CEopt/s) (DAS3: 0.001).
pub const BETA: f64 = 0.001;
/// Floor of (1 + W - PEEslack) in kPEE = 1/(1 + W - PEEslack)^2: DAS3's biceps short head has
/// PEEslack = 1.57 > 1 + W, where the paper's rule has no finite value. Such fibres do not reach
/// their slack length in this task, so the floor only keeps the number finite.
pub const PEE_SPAN_MIN: f64 = 0.1;

/// Parameters of one muscle element (DAS3 group values, docs/model-data.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuscleParams {
    /// Maximal isometric force (N).
    pub fmax: f64,
    /// Optimal fibre length L_CEopt (m).
    pub lceopt: f64,
    /// Series elastic element slack length (m).
    pub see_slack: f64,
    /// Parallel elastic element slack length (in L_CEopt).
    pub pee_slack: f64,
    /// Pennation angle at optimal fibre length (rad).
    pub pennation: f64,
    /// Activation time constant (s).
    pub t_act: f64,
    /// Deactivation time constant (s).
    pub t_deact: f64,
}

/// Constants derived once from [`MuscleParams`] (so the hot path does no divisions by
/// parameters).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MuscleConsts {
    pub fmax: f64,
    pub lceopt: f64,
    pub see_slack: f64,
    pub pee_slack: f64,
    /// sin of the pennation at optimal length: constant thickness L_CE sin(p) = L_CEopt sin(p0).
    pub sin_p0_sq: f64,
    /// Series element: normalised force per metre (k1 / Fmax) and quadratic coefficient
    /// 1 / (umax SEEslack)^2 in 1/m^2.
    pub see_k1: f64,
    pub see_k2: f64,
    /// Parallel element: normalised force per L_CEopt (k1 L_CEopt / Fmax) and kPEE.
    pub pee_k1: f64,
    pub pee_k2: f64,
    /// Activation dynamics: c2 = 1/T_deact, c1 = 1/T_act - c2 (paper eq 2).
    pub c1: f64,
    pub c2: f64,
    /// Smallest admissible fibre length (L_CEopt), see [`min_fibre_length`].
    pub x_min: f64,
}

impl MuscleConsts {
    /// Derive the constants; `fmax_scale` is the weakness factor mu of eq 7 (1 = healthy), which
    /// scales the contractile force only (the elastic elements keep the healthy Fmax).
    pub fn new(p: &MuscleParams) -> Self {
        let span = (1.0 + W - p.pee_slack).max(PEE_SPAN_MIN);
        let c2 = 1.0 / p.t_deact;
        let s0 = p.pennation.sin();
        let sin_p0_sq = s0 * s0;
        MuscleConsts {
            fmax: p.fmax,
            lceopt: p.lceopt,
            see_slack: p.see_slack,
            pee_slack: p.pee_slack,
            sin_p0_sq,
            see_k1: K1 / p.fmax,
            see_k2: 1.0 / (U_MAX * p.see_slack).powi(2),
            pee_k1: K1 * p.lceopt / p.fmax,
            pee_k2: 1.0 / (span * span),
            c1: 1.0 / p.t_act - c2,
            c2,
            x_min: (1.05 * sin_p0_sq.sqrt()).max(0.05),
        }
    }
}

/// Gaussian force-length curve F1(x) (eq 4) and its slope.
#[inline]
pub fn force_length(x: f64) -> (f64, f64) {
    let z = (x - 1.0) * INV_W;
    let f = exp(-z * z);
    (f, (-2.0 * INV_W) * z * f)
}

/// Force-velocity curve F2(v) (eq 5, DAS3 form) and its slope; v in L_CEopt/s, > 0 lengthening.
#[inline]
pub fn force_velocity(v: f64) -> (f64, f64) {
    // One division per call: f = num / den, f' = (num' den - num den') / den^2.
    if v <= 0.0 {
        let den = V_MAX - v * (1.0 / A_FV);
        let num = V_MAX + v;
        let inv = 1.0 / den;
        let f = num * inv;
        // d/dv [(Vmax+v)/(Vmax - v/A)] = (den + (Vmax+v)/A) / den^2
        (f, (den + num * (1.0 / A_FV)) * inv * inv)
    } else {
        let den = v + C3;
        let num = G_MAX * v + C3;
        let inv = 1.0 / den;
        let f = num * inv;
        (f, (G_MAX * den - num) * inv * inv)
    }
}

/// Parallel element force (normalised) and slope at fibre length x (eq 1).
#[inline]
pub fn pee_force(c: &MuscleConsts, x: f64) -> (f64, f64) {
    let d = x - c.pee_slack;
    if d > 0.0 {
        (
            c.pee_k1 * d + c.pee_k2 * d * d,
            c.pee_k1 + 2.0 * c.pee_k2 * d,
        )
    } else {
        (c.pee_k1 * d, c.pee_k1)
    }
}

/// Series element force (normalised) and slope per metre at tendon elongation e (m) (eq 1).
#[inline]
pub fn see_force(c: &MuscleConsts, e: f64) -> (f64, f64) {
    if e > 0.0 {
        (
            c.see_k1 * e + c.see_k2 * e * e,
            c.see_k1 + 2.0 * c.see_k2 * e,
        )
    } else {
        (c.see_k1 * e, c.see_k1)
    }
}

/// Fibre geometry at constant thickness: (projection of the fibre on the tendon line in m,
/// cos of pennation, d(projection)/dx in m, d(cos p)/dx).
#[inline]
pub fn fibre_geometry(c: &MuscleConsts, x: f64) -> (f64, f64, f64, f64) {
    if c.sin_p0_sq == 0.0 {
        // Parallel-fibred muscle: no square root needed.
        return (c.lceopt * x, 1.0, c.lceopt, 0.0);
    }
    let r = (x * x - c.sin_p0_sq).sqrt();
    // One division: 1/x = r/(x r), 1/r = x/(x r).
    let inv_xr = 1.0 / (x * r);
    let inv_x = r * inv_xr;
    (
        c.lceopt * r,
        r * inv_x,
        c.lceopt * x * x * inv_xr,
        c.sin_p0_sq * inv_xr * inv_x,
    )
}

/// Smallest admissible fibre length (L_CEopt): keeps pennation below 90 degrees and the fibre
/// from collapsing when a slack tendon lets it shorten at maximal speed.
#[inline]
pub fn min_fibre_length(c: &MuscleConsts) -> f64 {
    c.x_min
}

/// Result of one fibre solve.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FibreSolve {
    /// New fibre length (L_CEopt).
    pub x: f64,
    /// Tendon force (N) at the new state.
    pub force_n: f64,
    /// Newton iterations used.
    pub iterations: u32,
}

/// Newton tolerance on the fibre-length step (L_CEopt) and the iteration cap. A step below it
/// is applied and ends the solve: Newton's error after it is O(step^2) ~ 1e-10 L_CEopt, four
/// orders below implicit Euler's own error per 1 ms step (~1e-6). (1e-6 cost 1.71 iterations
/// per solve on the ellipse, 1e-5 costs 1.24; the hand moves by 0.2 um over a 5 s lap.)
pub const NEWTON_TOL: f64 = 1e-5;
pub const NEWTON_MAX: u32 = 8;

/// Force-balance residual R(x) = fibre-side force along the tendon - tendon force (normalised)
/// and dR/dx, for activation times contractile scale `af`, musculotendon length `l_mtu` (m) and fibre velocity
/// v = v0 + dv_dx x (so implicit Euler, v = (x - x_prev)/h, and a given velocity, dv_dx = 0,
/// share the code).
#[inline(always)]
fn residual(
    c: &MuscleConsts,
    af: f64,
    l_mtu: f64,
    x: f64,
    v: f64,
    dv_dx: f64,
) -> (f64, f64, f64, f64) {
    let (f1, df1) = force_length(x);
    let (f2, df2) = force_velocity(v);
    let (f3, df3) = pee_force(c, x);
    let (proj, cosp, dproj, dcosp) = fibre_geometry(c, x);
    let (f4, df4) = see_force(c, l_mtu - proj - c.see_slack);
    let fib = af * f1 * f2 + f3 + BETA * v;
    let dfib = af * (df1 * f2 + f1 * df2 * dv_dx) + df3 + BETA * dv_dx;
    let r = fib * cosp - f4;
    let dr = dfib * cosp + fib * dcosp + df4 * dproj;
    (r, dr, f4, -df4 * dproj)
}

/// Largest fibre length (L_CEopt) the solvers consider: far beyond any force-producing length.
pub const MAX_FIBRE_LENGTH: f64 = 3.0;

/// State of one safeguarded Newton solve between iterations: lets a batch of fibres advance in
/// lockstep (independent dependency chains the CPU overlaps) with exactly the scalar algorithm.
#[derive(Debug, Clone, Copy, Default)]
struct NewtonState {
    x: f64,
    lo: f64,
    hi: f64,
    it: u32,
}

impl NewtonState {
    #[inline(always)]
    fn start(c: &MuscleConsts, x_guess: f64) -> NewtonState {
        let (lo, hi) = (c.x_min, MAX_FIBRE_LENGTH);
        NewtonState {
            x: x_guess.clamp(lo, hi),
            lo,
            hi,
            it: 0,
        }
    }
}

/// The problem of one fibre solve: R(x) = 0 with v = (x - x_prev) * inv_h + v_fixed.
#[derive(Debug, Clone, Copy)]
struct Balance<'a> {
    c: &'a MuscleConsts,
    /// Activation times the contractile Fmax scale.
    af: f64,
    l_mtu: f64,
    x_prev: f64,
    inv_h: f64,
    v_fixed: f64,
    tol: f64,
    max_it: u32,
}

impl Balance<'_> {
    /// One iteration of the safeguarded Newton; `Some` when the solve has ended.
    #[inline(always)]
    fn iterate(&self, st: &mut NewtonState) -> Option<FibreSolve> {
        let c = self.c;
        if st.it >= self.max_it {
            return Some(self.finish(st));
        }
        let x = st.x;
        let v = (x - self.x_prev) * self.inv_h + self.v_fixed;
        let (r, dr, f4, df4) = residual(c, self.af, self.l_mtu, x, v, self.inv_h);
        self.decide(st, r, dr, f4, df4)
    }

    /// The rest of an iteration once the residual `r`, its slope `dr`, the tendon force `f4`
    /// and its slope `df4` (normalised, as [`residual`] returns them) are known at `st.x`.
    #[inline(always)]
    fn decide(
        &self,
        st: &mut NewtonState,
        r: f64,
        dr: f64,
        f4: f64,
        df4: f64,
    ) -> Option<FibreSolve> {
        let c = self.c;
        let x = st.x;
        st.it += 1;
        if r < 0.0 {
            st.lo = x;
        } else {
            st.hi = x;
        }
        if dr > 0.0 {
            let step = r / dr;
            if step.abs() < self.tol {
                // The tendon force at the final x, to first order (the error is O(step^2)).
                return Some(FibreSolve {
                    x: x - step,
                    force_n: (f4 - df4 * step) * c.fmax,
                    iterations: st.it,
                });
            }
            let xn = x - step;
            if xn > st.lo && xn < st.hi {
                st.x = xn;
                return None;
            }
        }
        st.x = 0.5 * (st.lo + st.hi);
        if st.hi - st.lo < self.tol {
            return Some(self.finish(st));
        }
        None
    }

    /// End of a solve by bisection or the iteration cap: the tendon force at x.
    #[cold]
    fn finish(&self, st: &NewtonState) -> FibreSolve {
        let c = self.c;
        let (proj, ..) = fibre_geometry(c, st.x);
        let (f, _) = see_force(c, self.l_mtu - proj - c.see_slack);
        FibreSolve {
            x: st.x,
            force_n: f * c.fmax,
            iterations: st.it,
        }
    }

    /// The whole solve from `x_guess`.
    #[inline]
    fn solve(&self, x_guess: f64) -> FibreSolve {
        let mut st = NewtonState::start(self.c, x_guess);
        loop {
            if let Some(s) = self.iterate(&mut st) {
                return s;
            }
        }
    }
}

/// Safeguarded Newton on the force balance R(x) = 0 with v = (x - x_prev) * inv_h + v_fixed
/// (`inv_h` = 1/h for implicit Euler, 0 for a given velocity `v_fixed`). R is negative for
/// short fibres (taut tendon) and positive for long ones (parallel element); Newton steps that
/// leave the bracket, or meet a non-increasing R (the descending force-length limb with a slack
/// tendon), fall back to bisection, so the physical root is always found.
#[inline]
#[allow(clippy::too_many_arguments)]
fn solve_balance(
    c: &MuscleConsts,
    a: f64,
    fce_scale: f64,
    l_mtu: f64,
    x_prev: f64,
    inv_h: f64,
    v_fixed: f64,
    x_guess: f64,
    tol: f64,
    max_it: u32,
) -> FibreSolve {
    Balance {
        c,
        af: a * fce_scale,
        l_mtu,
        x_prev,
        inv_h,
        v_fixed,
        tol,
        max_it,
    }
    .solve(x_guess)
}

/// Fibres a batched solve advances together (stack arrays; larger models go in chunks).
const BATCH: usize = 16;

/// The constants of a set of muscles that the fibre solve reads, one array per constant
/// (struct of arrays), for [`implicit_fibre_steps_soa`]'s vector path. Built from the same
/// [`MuscleConsts`] slice the solve is given.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct MuscleSoa {
    n: usize,
    x_min: Vec<f64>,
    sin_p0_sq: Vec<f64>,
    lceopt: Vec<f64>,
    pee_slack: Vec<f64>,
    pee_k1: Vec<f64>,
    pee_k2: Vec<f64>,
    see_slack: Vec<f64>,
    see_k1: Vec<f64>,
    see_k2: Vec<f64>,
    fmax: Vec<f64>,
    c1: Vec<f64>,
    c2: Vec<f64>,
}

impl MuscleSoa {
    /// The arrays of `consts`.
    pub fn new(consts: &[MuscleConsts]) -> MuscleSoa {
        let col = |f: fn(&MuscleConsts) -> f64| consts.iter().map(f).collect::<Vec<f64>>();
        MuscleSoa {
            n: consts.len(),
            x_min: col(|c| c.x_min),
            sin_p0_sq: col(|c| c.sin_p0_sq),
            lceopt: col(|c| c.lceopt),
            pee_slack: col(|c| c.pee_slack),
            pee_k1: col(|c| c.pee_k1),
            pee_k2: col(|c| c.pee_k2),
            see_slack: col(|c| c.see_slack),
            see_k1: col(|c| c.see_k1),
            see_k2: col(|c| c.see_k2),
            fmax: col(|c| c.fmax),
            c1: col(|c| c.c1),
            c2: col(|c| c.c2),
        }
    }

    /// Number of muscles.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Optimal fibre lengths L_CEopt (m).
    pub fn lceopt(&self) -> &[f64] {
        &self.lceopt
    }

    /// Whether it holds no muscle.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

/// The activation decay factors exp(-(c1 u + c2) h) of [`activation_step`] for every muscle of
/// `soa` with excitation `u[i]` held over `h` (s), cached: `decay[i]` is recomputed only where
/// `u[i]` differs from `decay_u[i]` (the excitation it was computed for), which then becomes
/// `u[i]`. Four muscles per AVX2 evaluation where the CPU has it, bitwise the scalar
/// [`exp`]'s values (the vector exp is its arithmetic; arguments the scalar hands to the
/// library, |x| >= 708 or NaN, take the scalar path). All slices must have `soa.len()` values.
pub fn activation_decays_cached(
    soa: &MuscleSoa,
    u: &[f64],
    h: f64,
    decay: &mut [f64],
    decay_u: &mut [f64],
) {
    let n = soa.n;
    let (c1, c2) = (&soa.c1[..n], &soa.c2[..n]);
    let (u, decay, decay_u) = (&u[..n], &mut decay[..n], &mut decay_u[..n]);
    #[cfg(target_arch = "x86_64")]
    if simd::available() {
        // SAFETY: AVX2 is present; every slice has n values.
        unsafe { simd::decays(c1, c2, u, h, decay, decay_u) };
        return;
    }
    for i in 0..n {
        decay_scalar(c1[i], c2[i], u[i], h, &mut decay[i], &mut decay_u[i]);
    }
}

/// One muscle of [`activation_decays_cached`].
#[inline(always)]
fn decay_scalar(c1: f64, c2: f64, u: f64, h: f64, decay: &mut f64, decay_u: &mut f64) {
    if u != *decay_u {
        *decay = exp(-(c1 * u + c2) * h);
        *decay_u = u;
    }
}

/// What [`planned_forces`] reads for every muscle: fibre lengths `x` (L_CEopt) and
/// musculotendon lengths `len` (m) now, planned musculotendon lengths `lam` (m) and their rates
/// `lam_dot` (m/s), contractile scales `fce_scale` (eq 7's mu).
pub struct Plan<'a> {
    pub x: &'a [f64],
    pub len: &'a [f64],
    pub lam: &'a [f64],
    pub lam_dot: &'a [f64],
    pub fce_scale: &'a [f64],
}

/// The static optimisation's muscle model on a plan, for every muscle of `soa` (constants
/// `consts`, the same): the fibre moved from `x` by the planned change of musculotendon length
/// (along the tendon at the current pennation, clamped to the admissible lengths), its velocity
/// from `lam_dot`, and [`fibre_force_split_cos`] there: active force per unit activation into
/// `fa` and passive force into `fp` (N, along the tendon). Four muscles per AVX2 evaluation
/// where the CPU has it, bitwise the scalar arithmetic.
pub fn planned_forces(
    soa: &MuscleSoa,
    consts: &[MuscleConsts],
    p: &Plan,
    fa: &mut [f64],
    fp: &mut [f64],
) {
    let n = consts.len();
    let (fa, fp) = (&mut fa[..n], &mut fp[..n]);
    let mut i = 0;
    #[cfg(target_arch = "x86_64")]
    if soa.n == n && simd::available() {
        while i + 4 <= n {
            // SAFETY: AVX2 is present and every slice holds index i + 3.
            if !unsafe { simd::planned4(soa, i, p, fa, fp) } {
                for j in i..i + 4 {
                    (fa[j], fp[j]) = planned_scalar(&consts[j], p, j);
                }
            }
            i += 4;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = soa;
    for j in i..n {
        (fa[j], fp[j]) = planned_scalar(&consts[j], p, j);
    }
}

/// One muscle of [`planned_forces`].
#[inline(always)]
fn planned_scalar(c: &MuscleConsts, p: &Plan, i: usize) -> (f64, f64) {
    let (_, cosp0, ..) = fibre_geometry(c, p.x[i]);
    let x = (p.x[i] + (p.lam[i] - p.len[i]) / (c.lceopt * cosp0)).clamp(c.x_min, MAX_FIBRE_LENGTH);
    let (_, cosp, ..) = fibre_geometry(c, x);
    let v = p.lam_dot[i] / (c.lceopt * cosp);
    fibre_force_split_cos(c, p.fce_scale[i], x, v, cosp)
}

/// [`implicit_fibre_step`] for every muscle at once: muscle i has constants `consts[i]`,
/// activation `act[i]`, contractile scale `fce_scale[i]`, musculotendon length `l_mtu[i]` (m),
/// previous fibre length `x_prev[i]` and warm start `x_guess[i]` (L_CEopt); the results go to
/// `out[i]`. Same arithmetic as the one-muscle solve (bitwise the same results), but the
/// fibres iterate in lockstep so that their independent Newton chains overlap in the CPU.
/// Returns the total Newton iterations. All slices must have the length of `consts`.
#[allow(clippy::too_many_arguments)]
pub fn implicit_fibre_steps(
    consts: &[MuscleConsts],
    act: &[f64],
    fce_scale: &[f64],
    l_mtu: &[f64],
    x_prev: &[f64],
    x_guess: &[f64],
    h: f64,
    out: &mut [FibreSolve],
) -> u64 {
    fibre_steps(
        None,
        consts,
        act,
        fce_scale,
        l_mtu,
        x_prev,
        x_guess,
        h,
        &mut out[..],
    )
}

/// [`implicit_fibre_steps`] with the results as arrays: the new fibre length of muscle i to
/// `x_out[i]` (L_CEopt) and its tendon force to `force_out[i]` (N). The first Newton iteration
/// of every four muscles runs in one vector evaluation where the CPU has AVX2, and the fibres
/// it finishes (most) are stored from the vectors (bitwise the same results: the same
/// operations in the same order, four lanes at a time). `soa` must be [`MuscleSoa::new`] of
/// `consts`; a `soa` of another length is ignored (the scalar path runs). Returns the total
/// Newton iterations.
#[allow(clippy::too_many_arguments)]
pub fn implicit_fibre_steps_soa(
    soa: &MuscleSoa,
    consts: &[MuscleConsts],
    act: &[f64],
    fce_scale: &[f64],
    l_mtu: &[f64],
    x_prev: &[f64],
    x_guess: &[f64],
    h: f64,
    x_out: &mut [f64],
    force_out: &mut [f64],
) -> u64 {
    let soa = (soa.n == consts.len()).then_some(soa);
    let mut out = Arrays {
        x: x_out,
        force_n: force_out,
    };
    fibre_steps(
        soa, consts, act, fce_scale, l_mtu, x_prev, x_guess, h, &mut out,
    )
}

/// Where a batched solve puts its results.
trait SolveOut {
    /// Muscle i's result.
    fn put(&mut self, i: usize, s: FibreSolve);
    /// The arrays of fibre lengths and tendon forces, when the results go there (the vector
    /// path stores into them).
    fn arrays(&mut self) -> Option<(&mut [f64], &mut [f64])>;
}

impl SolveOut for [FibreSolve] {
    #[inline(always)]
    fn put(&mut self, i: usize, s: FibreSolve) {
        self[i] = s;
    }
    fn arrays(&mut self) -> Option<(&mut [f64], &mut [f64])> {
        None
    }
}

/// Results as arrays (struct of arrays).
struct Arrays<'a> {
    x: &'a mut [f64],
    force_n: &'a mut [f64],
}

impl SolveOut for Arrays<'_> {
    #[inline(always)]
    fn put(&mut self, i: usize, s: FibreSolve) {
        self.x[i] = s.x;
        self.force_n[i] = s.force_n;
    }
    #[inline(always)]
    fn arrays(&mut self) -> Option<(&mut [f64], &mut [f64])> {
        Some((&mut *self.x, &mut *self.force_n))
    }
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn fibre_steps<O: SolveOut + ?Sized>(
    soa: Option<&MuscleSoa>,
    consts: &[MuscleConsts],
    act: &[f64],
    fce_scale: &[f64],
    l_mtu: &[f64],
    x_prev: &[f64],
    x_guess: &[f64],
    h: f64,
    out: &mut O,
) -> u64 {
    let n = consts.len();
    let (act, fce_scale, l_mtu) = (&act[..n], &fce_scale[..n], &l_mtu[..n]);
    let (x_prev, x_guess) = (&x_prev[..n], &x_guess[..n]);
    let inv_h = 1.0 / h;
    let mut iterations = 0u64;
    let mut base = 0;
    while base < n {
        let m = (n - base).min(BATCH);
        let mut st = [NewtonState::default(); BATCH];
        let mut live = [0u8; BATCH];
        let mut n_live = 0;
        let mut k0 = 0;
        #[cfg(target_arch = "x86_64")]
        if let Some(soa) = soa.filter(|_| simd::available()) {
            if let Some((x_out, f_out)) = out.arrays() {
                // The first iteration of four fibres at a time, the finished ones stored; the
                // rest go on from that iteration as `iterate` would (`decide`), then in the
                // loop below.
                k0 = m / 4 * 4;
                let (x_out, f_out) = (&mut x_out[..n], &mut f_out[..n]);
                let pending = |p: simd::Pending| {
                    let i = p.i;
                    let k = i - base;
                    st[k] = NewtonState::start(&consts[i], x_guess[i]);
                    debug_assert!(st[k].x.to_bits() == p.x.to_bits() || st[k].x.is_nan());
                    let b = Balance {
                        c: &consts[i],
                        af: act[i] * fce_scale[i],
                        l_mtu: l_mtu[i],
                        x_prev: x_prev[i],
                        inv_h,
                        v_fixed: 0.0,
                        tol: NEWTON_TOL,
                        max_it: NEWTON_MAX,
                    };
                    let s = b.decide(&mut st[k], p.r, p.dr, p.f4, p.df4);
                    match s {
                        Some(s) => iterations += s.iterations as u64,
                        None => {
                            live[n_live] = k as u8;
                            n_live += 1;
                        }
                    }
                    s
                };
                // SAFETY: AVX2 is present and every slice holds n >= base + k0 values.
                let finished = unsafe {
                    simd::first_evals(
                        soa,
                        base,
                        base + k0,
                        act,
                        fce_scale,
                        l_mtu,
                        x_prev,
                        x_guess,
                        inv_h,
                        NEWTON_TOL,
                        x_out,
                        f_out,
                        pending,
                    )
                };
                iterations += finished as u64;
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = soa;
        for k in k0..m {
            st[k] = NewtonState::start(&consts[base + k], x_guess[base + k]);
            live[n_live] = k as u8;
            n_live += 1;
        }
        while n_live > 0 {
            let mut kept = 0;
            for j in 0..n_live.min(BATCH) {
                let k = live[j] as usize;
                let i = base + k;
                let b = Balance {
                    c: &consts[i],
                    af: act[i] * fce_scale[i],
                    l_mtu: l_mtu[i],
                    x_prev: x_prev[i],
                    inv_h,
                    v_fixed: 0.0,
                    tol: NEWTON_TOL,
                    max_it: NEWTON_MAX,
                };
                match b.iterate(&mut st[k]) {
                    Some(s) => {
                        iterations += s.iterations as u64;
                        out.put(i, s);
                    }
                    None => {
                        live[kept] = k as u8;
                        kept += 1;
                    }
                }
            }
            n_live = kept;
        }
        base += m;
    }
    iterations
}

/// One implicit-Euler step of the fibre (DAS3 contraction dynamics): find the fibre length x at
/// the end of the step for which tendon force = (CE + PE + damping) force along the tendon, with
/// v = (x - x_prev)/h, activation `a` and musculotendon length `l_mtu` (m) at the end of the step.
/// `x_guess` warm-starts Newton (the previous step's extrapolation). `fce_scale` is eq 7's mu.
/// Stable at any h with no activation floor (docs/findings.md: explicit Euler needs a >= 0.05 at 1 ms).
#[inline]
pub fn implicit_fibre_step(
    c: &MuscleConsts,
    a: f64,
    fce_scale: f64,
    l_mtu: f64,
    x_prev: f64,
    x_guess: f64,
    h: f64,
) -> FibreSolve {
    solve_balance(
        c,
        a,
        fce_scale,
        l_mtu,
        x_prev,
        1.0 / h,
        0.0,
        x_guess,
        NEWTON_TOL,
        NEWTON_MAX,
    )
}

/// Fibre length at which the muscle is in force balance with a given fibre velocity `v`
/// (L_CEopt/s; 0 = isometric), activation `a` and musculotendon length `l_mtu` (m): used for
/// initial states and isometric strength.
pub fn equilibrium_fibre_length(
    c: &MuscleConsts,
    a: f64,
    fce_scale: f64,
    l_mtu: f64,
    v: f64,
) -> FibreSolve {
    // Start from the rigid-tendon fibre length.
    let t = ((l_mtu - c.see_slack) / c.lceopt).max(0.0);
    let x0 = (t * t + c.sin_p0_sq).sqrt();
    solve_balance(c, a, fce_scale, l_mtu, 0.0, 0.0, v, x0, 1e-13, 200)
}

/// Force along the tendon (N) the fibre makes at length x, velocity v (L_CEopt/s), split into
/// (active force per unit activation, passive force): the static optimisation's muscle model at
/// the current state.
#[inline]
pub fn fibre_force_split(c: &MuscleConsts, fce_scale: f64, x: f64, v: f64) -> (f64, f64) {
    let (_, cosp, ..) = fibre_geometry(c, x);
    fibre_force_split_cos(c, fce_scale, x, v, cosp)
}

/// [`fibre_force_split`] with the cosine of the pennation at x already known (from
/// [`fibre_geometry`]).
#[inline]
pub fn fibre_force_split_cos(
    c: &MuscleConsts,
    fce_scale: f64,
    x: f64,
    v: f64,
    cosp: f64,
) -> (f64, f64) {
    let (f1, _) = force_length(x);
    let (f2, _) = force_velocity(v);
    let (f3, _) = pee_force(c, x);
    (
        fce_scale * f1 * f2 * cosp * c.fmax,
        (f3 + BETA * v) * cosp * c.fmax,
    )
}

/// Exact activation update over `h` with excitation `u` held (eq 2 is linear in a for fixed u):
/// a(h) = u + (a0 - u) exp(-(c1 u + c2) h).
#[inline]
pub fn activation_step(c: &MuscleConsts, a0: f64, u: f64, h: f64) -> f64 {
    u + (a0 - u) * exp(-(c.c1 * u + c.c2) * h)
}

/// The excitation in [0, 1] that, held for `tau` seconds, brings activation from `a0` to
/// `a_target` (clipped when out of reach): inverts eq 2 ahead of time.
pub fn invert_activation(c: &MuscleConsts, a0: f64, a_target: f64, tau: f64) -> f64 {
    invert_activation_with(c, a0, a_target, tau, activation_decays(c, tau))
}

/// The activation decay factors over `tau` with the excitation held at 0 and at 1:
/// (exp(-c2 tau), exp(-(c1 + c2) tau)). They depend on the muscle and `tau` only, so a caller
/// inverting every control tick computes them once ([`invert_activation_with`]).
pub fn activation_decays(c: &MuscleConsts, tau: f64) -> (f64, f64) {
    (exp(-c.c2 * tau), exp(-(c.c1 + c.c2) * tau))
}

/// [`invert_activation`] with the decay factors of [`activation_decays`] (c, tau) given.
#[inline]
pub fn invert_activation_with(
    c: &MuscleConsts,
    a0: f64,
    a_target: f64,
    tau: f64,
    decays: (f64, f64),
) -> f64 {
    // The two ends of eq 2's exact update: u = 0 and u = 1 held for tau.
    if a0 * decays.0 - a_target >= 0.0 {
        return 0.0;
    }
    if 1.0 + (a0 - 1.0) * decays.1 - a_target <= 0.0 {
        return 1.0;
    }
    // g is increasing on [0, 1] (a higher held excitation never ends lower); safeguarded Newton.
    // It ends on a residual below 1e-13 or on a step below INVERT_STEP_TOL, which saves the
    // evaluation (an exp) that would only confirm convergence.
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut u = a_target.clamp(0.0, 1.0);
    for _ in 0..30 {
        let k = c.c1 * u + c.c2;
        let e = exp(-k * tau);
        let gu = u + (a0 - u) * e - a_target;
        if gu.abs() < 1e-13 {
            break;
        }
        if gu > 0.0 {
            hi = u;
        } else {
            lo = u;
        }
        let dg = 1.0 - e - (a0 - u) * e * c.c1 * tau;
        let mut un = if dg > 0.0 {
            u - gu / dg
        } else {
            0.5 * (lo + hi)
        };
        if !(un > lo && un < hi) {
            un = 0.5 * (lo + hi);
        }
        let done = (un - u).abs() < INVERT_STEP_TOL;
        u = un;
        if done {
            break;
        }
    }
    u
}

/// [`invert_activation_with`] for every muscle of `soa` (constants `consts`, the same): the
/// excitation `u[i]` that brings activation `a0[i]` to `a_target[i]` in `tau` seconds, with
/// the decay factors `decays[i]` of [`activation_decays`]. Four muscles per AVX2 solve in
/// lockstep where the CPU has it, bitwise the one-muscle solve (each lane iterates exactly as
/// that solve would).
pub fn invert_activations(
    soa: &MuscleSoa,
    consts: &[MuscleConsts],
    a0: &[f64],
    a_target: &[f64],
    tau: f64,
    decays: &[(f64, f64)],
    u: &mut [f64],
) {
    let n = consts.len();
    let (a0, a_target, decays, u) = (&a0[..n], &a_target[..n], &decays[..n], &mut u[..n]);
    let mut i = 0;
    #[cfg(target_arch = "x86_64")]
    if soa.n == n && simd::available() {
        // SAFETY: AVX2 is present and every slice has n values.
        i = unsafe { simd::inverts(consts, &soa.c1, &soa.c2, a0, a_target, tau, decays, u) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = soa;
    for j in i..n {
        u[j] = invert_activation_with(&consts[j], a0[j], a_target[j], tau, decays[j]);
    }
}

/// Step (in excitation) below which [`invert_activation_with`] stops: a Newton step that
/// small leaves an error of order its square (~1e-24); a bisection step that small (u is at
/// an end of the bracket then) leaves the root within it.
const INVERT_STEP_TOL: f64 = 1e-12;
