//! The first Newton iteration of the batched fibre solve, four fibres per AVX2 instruction.
//!
//! Bitwise the scalar arithmetic of [`super::residual`]: the same IEEE operations in the same
//! order (no fused multiply-add; division and square root are correctly rounded in both), the
//! branches of the force-velocity, parallel, series and pennation terms as lane selects with
//! the scalar comparisons (a NaN lane takes the scalar's branch too), and the inlined
//! [`crate::exp::exp`] with its table read by a gather. Its argument here is -z^2 with
//! z = (x - 1)/W and x clamped to [x_min, 3], so the library fallback of the scalar exp
//! (|arg| >= 708) is never taken. `tests/hot_path.rs` checks the results against the
//! one-muscle solve bit for bit.

use super::{
    FibreSolve, MuscleSoa, Plan, A_FV, BETA, C3, G_MAX, INVERT_STEP_TOL, INV_W, MAX_FIBRE_LENGTH,
    V_MAX,
};
use crate::exp::{INV_LN2_N, LN2_N_HI, LN2_N_LO, POW2_FRAC, ROUND};
use std::arch::x86_64::*;

pub(crate) mod step;
pub(crate) mod tick;

/// A fibre the vector first iteration left unfinished: its muscle `i`, the clamped start `x`,
/// the residual `r`, its slope `dr`, the tendon force `f4` and its slope `df4` (normalised),
/// for [`super::Balance::decide`] to go on from.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Pending {
    pub i: usize,
    pub x: f64,
    pub r: f64,
    pub dr: f64,
    pub f4: f64,
    pub df4: f64,
}

/// Whether [`first_eval`] runs: the CPU has AVX2 (checked once; std caches the answer) and
/// [`crate::cpu::set_scalar_only`] did not switch it off.
#[inline]
pub(super) fn available() -> bool {
    crate::cpu::vector_paths()
}

#[inline(always)]
unsafe fn exp4(x: __m256d) -> __m256d {
    let kd = _mm256_add_pd(
        _mm256_mul_pd(x, _mm256_set1_pd(INV_LN2_N)),
        _mm256_set1_pd(ROUND),
    );
    let ki = _mm256_castpd_si256(kd);
    let kd = _mm256_sub_pd(kd, _mm256_set1_pd(ROUND));
    let r = _mm256_sub_pd(
        _mm256_sub_pd(x, _mm256_mul_pd(kd, _mm256_set1_pd(LN2_N_HI))),
        _mm256_mul_pd(kd, _mm256_set1_pd(LN2_N_LO)),
    );
    // (k >> 7) << 52: the bits a logical and an arithmetic shift differ in are shifted out.
    let top = _mm256_slli_epi64::<52>(_mm256_srli_epi64::<7>(ki));
    let idx = _mm256_and_si256(ki, _mm256_set1_epi64x(127));
    let tab = _mm256_i64gather_pd::<8>(POW2_FRAC.as_ptr(), idx);
    let scale = _mm256_castsi256_pd(_mm256_add_epi64(_mm256_castpd_si256(tab), top));
    let r2 = _mm256_mul_pd(r, r);
    let p = _mm256_add_pd(
        r,
        _mm256_mul_pd(
            r2,
            _mm256_add_pd(
                _mm256_add_pd(
                    _mm256_set1_pd(0.5),
                    _mm256_mul_pd(r, _mm256_set1_pd(1.0 / 6.0)),
                ),
                _mm256_mul_pd(
                    r2,
                    _mm256_add_pd(
                        _mm256_set1_pd(1.0 / 24.0),
                        _mm256_mul_pd(r, _mm256_set1_pd(1.0 / 120.0)),
                    ),
                ),
            ),
        ),
    );
    _mm256_add_pd(scale, _mm256_mul_pd(scale, p))
}

/// Exact negation (sign flip), as the scalar unary minus.
#[inline(always)]
unsafe fn neg(a: __m256d) -> __m256d {
    _mm256_xor_pd(a, _mm256_set1_pd(-0.0))
}

/// `k1 e + k2 e^2` and `k1 + 2 k2 e` where e > 0, `k1 e` and `k1` elsewhere (the elastic
/// elements of [`super::pee_force`] and [`super::see_force`]).
#[inline(always)]
unsafe fn elastic(k1: __m256d, k2: __m256d, e: __m256d) -> (__m256d, __m256d) {
    let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(e, _mm256_setzero_pd());
    let lin = _mm256_mul_pd(k1, e);
    let f = _mm256_blendv_pd(
        lin,
        _mm256_add_pd(lin, _mm256_mul_pd(_mm256_mul_pd(k2, e), e)),
        pos,
    );
    let df = _mm256_blendv_pd(
        k1,
        _mm256_add_pd(k1, _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0), k2), e)),
        pos,
    );
    (f, df)
}

/// The first Newton iteration of the fibre solves of muscles `start..end` (a multiple of four
/// long), four at a time: activation `act`, contractile scale `fce`, musculotendon length
/// `l_mtu` (m), previous fibre length `x_prev` and warm start `guess` (L_CEopt), `inv_h` = 1/h.
/// Where the Newton step is already below `tol` (most fibres) the solve ends as
/// [`super::Balance::decide`] ends it: the fibre length goes to `x_out[i]` and the tendon force
/// (N) to `force_out[i]`. The other fibres go to `pending` (in muscle order), which goes on
/// from there; a solve it ends too is stored. Returns the number of fibres the first iteration
/// finished.
///
/// # Safety
/// The CPU must have AVX2 ([`available`]); every slice must hold index `end - 1`.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn first_evals(
    k: &MuscleSoa,
    start: usize,
    end: usize,
    act: &[f64],
    fce: &[f64],
    l_mtu: &[f64],
    x_prev: &[f64],
    guess: &[f64],
    inv_h: f64,
    tol: f64,
    x_out: &mut [f64],
    force_out: &mut [f64],
    mut pending: impl FnMut(Pending) -> Option<FibreSolve>,
) -> u32 {
    debug_assert!(end <= k.n && end <= act.len() && end <= guess.len() && end <= x_out.len());
    debug_assert!((end - start).is_multiple_of(4));
    let mut finished = 0u32;
    let mut i = start;
    while i < end {
        let (done, e) = first_eval(
            &Consts4::of(k, i),
            i,
            act,
            fce,
            l_mtu,
            x_prev,
            guess,
            inv_h,
            tol,
            x_out,
            force_out,
        );
        finished += done.count_ones();
        if done != 0b1111 {
            let mut lanes = [[0.0; 4]; 5];
            for (o, v) in lanes.iter_mut().zip([e.x, e.r, e.dr, e.f4, e.ndf4]) {
                _mm256_storeu_pd(o.as_mut_ptr(), v);
            }
            for l in 0..4 {
                if done & (1 << l) == 0 {
                    let p = Pending {
                        i: i + l,
                        x: lanes[0][l],
                        r: lanes[1][l],
                        dr: lanes[2][l],
                        f4: lanes[3][l],
                        df4: lanes[4][l],
                    };
                    if let Some(s) = pending(p) {
                        x_out[i + l] = s.x;
                        force_out[i + l] = s.force_n;
                    }
                }
            }
        }
        i += 4;
    }
    finished
}

/// The vectors of one first iteration.
#[derive(Clone, Copy)]
struct Eval {
    x: __m256d,
    r: __m256d,
    dr: __m256d,
    f4: __m256d,
    /// -df4 dproj: the slope of the tendon force in x.
    ndf4: __m256d,
}

/// The fibre-solve constants of four muscles as vectors (see [`MuscleSoa`]).
#[derive(Clone, Copy)]
pub(super) struct Consts4 {
    pub x_min: __m256d,
    pub pee_k1: __m256d,
    pub pee_k2: __m256d,
    pub pee_slack: __m256d,
    pub sin_p0_sq: __m256d,
    pub lceopt: __m256d,
    pub see_slack: __m256d,
    pub see_k1: __m256d,
    pub see_k2: __m256d,
    pub fmax: __m256d,
}

/// The number of [`Consts4`] vectors, in its field order.
pub(super) const CONSTS4: usize = 10;

impl Consts4 {
    /// Muscles `i..i + 4` of `k` (the CPU must have AVX2; `i + 3 < k.n`).
    #[inline(always)]
    pub(super) unsafe fn of(k: &MuscleSoa, i: usize) -> Consts4 {
        debug_assert!(i + 4 <= k.n);
        macro_rules! ld {
            ($v:expr) => {
                _mm256_loadu_pd($v.as_ptr().add(i))
            };
        }
        Consts4 {
            x_min: ld!(k.x_min),
            pee_k1: ld!(k.pee_k1),
            pee_k2: ld!(k.pee_k2),
            pee_slack: ld!(k.pee_slack),
            sin_p0_sq: ld!(k.sin_p0_sq),
            lceopt: ld!(k.lceopt),
            see_slack: ld!(k.see_slack),
            see_k1: ld!(k.see_k1),
            see_k2: ld!(k.see_k2),
            fmax: ld!(k.fmax),
        }
    }

    /// The [`CONSTS4`] vectors stored from `p` on, in field order (the CPU must have AVX2;
    /// `p` must hold `4 * CONSTS4` values).
    #[inline(always)]
    pub(super) unsafe fn at(p: *const f64) -> Consts4 {
        macro_rules! ld {
            ($f:expr) => {
                _mm256_loadu_pd(p.add(4 * $f))
            };
        }
        Consts4 {
            x_min: ld!(0),
            pee_k1: ld!(1),
            pee_k2: ld!(2),
            pee_slack: ld!(3),
            sin_p0_sq: ld!(4),
            lceopt: ld!(5),
            see_slack: ld!(6),
            see_k1: ld!(7),
            see_k2: ld!(8),
            fmax: ld!(9),
        }
    }

    /// The values of `k`'s muscles `i..i + 4` in [`Consts4::at`]'s order.
    pub(super) fn values(k: &MuscleSoa, i: usize) -> [[f64; 4]; CONSTS4] {
        let col = |v: &[f64]| [v[i], v[i + 1], v[i + 2], v[i + 3]];
        [
            col(&k.x_min),
            col(&k.pee_k1),
            col(&k.pee_k2),
            col(&k.pee_slack),
            col(&k.sin_p0_sq),
            col(&k.lceopt),
            col(&k.see_slack),
            col(&k.see_k1),
            col(&k.see_k2),
            col(&k.fmax),
        ]
    }
}

/// One first iteration of muscles `i..i + 4`: the finished lanes' results stored into `x_out`
/// and `force_out`; returns the mask of those lanes and the iteration's values.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn first_eval(
    kc: &Consts4,
    i: usize,
    act: &[f64],
    fce: &[f64],
    l_mtu: &[f64],
    x_prev: &[f64],
    guess: &[f64],
    inv_h: f64,
    tol: f64,
    x_out: &mut [f64],
    force_out: &mut [f64],
) -> (u32, Eval) {
    let e = eval(kc, i, act, fce, l_mtu, x_prev, guess, inv_h);
    let Eval { x, r, dr, f4, ndf4 } = e;
    let zero = _mm256_setzero_pd();
    // Balance::decide's first exit: dr > 0 and |r / dr| < tol.
    let step = _mm256_div_pd(r, dr);
    let abs_step = _mm256_andnot_pd(_mm256_set1_pd(-0.0), step);
    let done = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_GT_OQ>(dr, zero),
        _mm256_cmp_pd::<_CMP_LT_OQ>(abs_step, _mm256_set1_pd(tol)),
    );
    let x_end = _mm256_sub_pd(x, step);
    let force_n = _mm256_mul_pd(_mm256_sub_pd(f4, _mm256_mul_pd(ndf4, step)), kc.fmax);
    let m = _mm256_castpd_si256(done);
    _mm256_maskstore_pd(x_out.as_mut_ptr().add(i), m, x_end);
    _mm256_maskstore_pd(force_out.as_mut_ptr().add(i), m, force_n);
    (_mm256_movemask_pd(done) as u32, e)
}

/// The residual of the first iteration of muscles `i..i + 4` (see [`first_evals`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn eval(
    k: &Consts4,
    i: usize,
    act: &[f64],
    fce: &[f64],
    l_mtu: &[f64],
    x_prev: &[f64],
    guess: &[f64],
    inv_h: f64,
) -> Eval {
    debug_assert!(i + 4 <= act.len() && i + 4 <= guess.len());
    // Macros rather than closures: the intrinsics inline into this function's features.
    macro_rules! ld {
        ($v:expr) => {
            _mm256_loadu_pd($v.as_ptr().add(i))
        };
    }
    macro_rules! set {
        ($v:expr) => {
            _mm256_set1_pd($v)
        };
    }
    let zero = _mm256_setzero_pd();
    // NewtonState::start: the warm start clamped as f64::clamp does it.
    let (lo, hi) = (k.x_min, set!(MAX_FIBRE_LENGTH));
    let g = ld!(guess);
    let x = _mm256_blendv_pd(g, lo, _mm256_cmp_pd::<_CMP_LT_OQ>(g, lo));
    let x = _mm256_blendv_pd(x, hi, _mm256_cmp_pd::<_CMP_GT_OQ>(x, hi));
    let inv_h = set!(inv_h);
    let af = _mm256_mul_pd(ld!(act), ld!(fce));
    // v = (x - x_prev) * inv_h + v_fixed, v_fixed = 0.
    let v = _mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(x, ld!(x_prev)), inv_h), zero);
    // force_length
    let z = _mm256_mul_pd(_mm256_sub_pd(x, set!(1.0)), set!(INV_W));
    let f1 = exp4(_mm256_mul_pd(neg(z), z));
    let df1 = _mm256_mul_pd(_mm256_mul_pd(set!(-2.0 * INV_W), z), f1);
    // force_velocity: one division for both branches.
    let shortening = _mm256_cmp_pd::<_CMP_LE_OQ>(v, zero);
    let den = _mm256_blendv_pd(
        _mm256_add_pd(v, set!(C3)),
        _mm256_sub_pd(set!(V_MAX), _mm256_mul_pd(v, set!(1.0 / A_FV))),
        shortening,
    );
    let num = _mm256_blendv_pd(
        _mm256_add_pd(_mm256_mul_pd(set!(G_MAX), v), set!(C3)),
        _mm256_add_pd(set!(V_MAX), v),
        shortening,
    );
    let inv = _mm256_div_pd(set!(1.0), den);
    let f2 = _mm256_mul_pd(num, inv);
    let dnum = _mm256_blendv_pd(
        _mm256_sub_pd(_mm256_mul_pd(set!(G_MAX), den), num),
        _mm256_add_pd(den, _mm256_mul_pd(num, set!(1.0 / A_FV))),
        shortening,
    );
    let df2 = _mm256_mul_pd(_mm256_mul_pd(dnum, inv), inv);
    // pee_force
    let (f3, df3) = elastic(k.pee_k1, k.pee_k2, _mm256_sub_pd(x, k.pee_slack));
    // fibre_geometry (parallel-fibred lanes take the exact 1 and 0)
    let s = k.sin_p0_sq;
    let lceopt = k.lceopt;
    let parallel = _mm256_cmp_pd::<_CMP_EQ_OQ>(s, zero);
    let rr = _mm256_sqrt_pd(_mm256_sub_pd(_mm256_mul_pd(x, x), s));
    let inv_xr = _mm256_div_pd(set!(1.0), _mm256_mul_pd(x, rr));
    let inv_x = _mm256_mul_pd(rr, inv_xr);
    let proj = _mm256_blendv_pd(
        _mm256_mul_pd(lceopt, rr),
        _mm256_mul_pd(lceopt, x),
        parallel,
    );
    let cosp = _mm256_blendv_pd(_mm256_mul_pd(rr, inv_x), set!(1.0), parallel);
    let dproj = _mm256_blendv_pd(
        _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(lceopt, x), x), inv_xr),
        lceopt,
        parallel,
    );
    let dcosp = _mm256_blendv_pd(
        _mm256_mul_pd(_mm256_mul_pd(s, inv_xr), inv_x),
        zero,
        parallel,
    );
    // see_force at the tendon elongation
    let e = _mm256_sub_pd(_mm256_sub_pd(ld!(l_mtu), proj), k.see_slack);
    let (f4, df4) = elastic(k.see_k1, k.see_k2, e);
    // residual
    let fib = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(af, f1), f2), f3),
        _mm256_mul_pd(set!(BETA), v),
    );
    let dfib = _mm256_add_pd(
        _mm256_add_pd(
            _mm256_mul_pd(
                af,
                _mm256_add_pd(
                    _mm256_mul_pd(df1, f2),
                    _mm256_mul_pd(_mm256_mul_pd(f1, df2), inv_h),
                ),
            ),
            df3,
        ),
        _mm256_mul_pd(set!(BETA), inv_h),
    );
    let r = _mm256_sub_pd(_mm256_mul_pd(fib, cosp), f4);
    let dr = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(dfib, cosp), _mm256_mul_pd(fib, dcosp)),
        _mm256_mul_pd(df4, dproj),
    );
    let ndf4 = _mm256_mul_pd(neg(df4), dproj);
    Eval { x, r, dr, f4, ndf4 }
}

/// [`super::activation_decays_cached`]: every four muscles in one vector evaluation, the
/// rest (and any four [`decays4`] declines) by the scalar code.
///
/// # Safety
/// The CPU must have AVX2 ([`available`]); all slices must have the length of `u`.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn decays(
    c1: &[f64],
    c2: &[f64],
    u: &[f64],
    h: f64,
    decay: &mut [f64],
    decay_u: &mut [f64],
) {
    let n = u.len();
    let (c1, c2, decay, decay_u) = (&c1[..n], &c2[..n], &mut decay[..n], &mut decay_u[..n]);
    let mut i = 0;
    while i + 4 <= n {
        if !decays4(c1, c2, i, u, h, decay, decay_u) {
            for j in i..i + 4 {
                super::decay_scalar(c1[j], c2[j], u[j], h, &mut decay[j], &mut decay_u[j]);
            }
        }
        i += 4;
    }
    for j in i..n {
        super::decay_scalar(c1[j], c2[j], u[j], h, &mut decay[j], &mut decay_u[j]);
    }
}

/// The cached activation decays of muscles `i..i + 4` (see
/// [`super::activation_decays_cached`]): exp(-(c1 u + c2) h) where `u` differs from
/// `decay_u` (`!=`, so a NaN always counts as changed). Returns false, having written nothing,
/// when a changed lane's argument would send the scalar exp to the library (|x| >= 708 or
/// NaN); the caller then runs the scalar code for the four.
///
/// # Safety
/// The CPU must have AVX2 and every slice must hold index `i + 3`.
#[inline(always)]
unsafe fn decays4(
    c1: &[f64],
    c2: &[f64],
    i: usize,
    u: &[f64],
    h: f64,
    decay: &mut [f64],
    decay_u: &mut [f64],
) -> bool {
    debug_assert!(i + 4 <= c1.len() && i + 4 <= c2.len());
    decays4v(
        _mm256_loadu_pd(c1.as_ptr().add(i)),
        _mm256_loadu_pd(c2.as_ptr().add(i)),
        i,
        u,
        h,
        decay,
        decay_u,
    )
}

/// [`decays4`] with the four muscles' c1 and c2 as vectors.
///
/// # Safety
/// The CPU must have AVX2 and every slice must hold index `i + 3`.
#[inline(always)]
pub(super) unsafe fn decays4v(
    c1: __m256d,
    c2: __m256d,
    i: usize,
    u: &[f64],
    h: f64,
    decay: &mut [f64],
    decay_u: &mut [f64],
) -> bool {
    debug_assert!(i + 4 <= u.len());
    debug_assert!(i + 4 <= decay.len() && i + 4 <= decay_u.len());
    let uv = _mm256_loadu_pd(u.as_ptr().add(i));
    let du = _mm256_loadu_pd(decay_u.as_ptr().add(i));
    let changed = _mm256_cmp_pd::<_CMP_NEQ_UQ>(uv, du);
    let mask = _mm256_movemask_pd(changed);
    if mask == 0 {
        return true;
    }
    let k = _mm256_add_pd(_mm256_mul_pd(c1, uv), c2);
    let arg = _mm256_mul_pd(neg(k), _mm256_set1_pd(h));
    let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), arg);
    // Ordered compare: false for NaN, as the scalar exp's `!(|x| >= 708 || x.is_nan())`.
    let in_range = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(abs, _mm256_set1_pd(708.0)));
    if in_range & mask != mask {
        return false;
    }
    let e = exp4(arg);
    let old = _mm256_loadu_pd(decay.as_ptr().add(i));
    _mm256_storeu_pd(decay.as_mut_ptr().add(i), _mm256_blendv_pd(old, e, changed));
    _mm256_storeu_pd(
        decay_u.as_mut_ptr().add(i),
        _mm256_blendv_pd(du, uv, changed),
    );
    true
}

/// The cosine of the pennation at fibre length `x` as [`super::fibre_geometry`] computes it
/// (`s` = sin^2 of the pennation at optimal length; parallel-fibred lanes, s = 0, take 1).
#[inline(always)]
unsafe fn cos_pennation(x: __m256d, s: __m256d) -> __m256d {
    let parallel = _mm256_cmp_pd::<_CMP_EQ_OQ>(s, _mm256_setzero_pd());
    let r = _mm256_sqrt_pd(_mm256_sub_pd(_mm256_mul_pd(x, x), s));
    let inv_xr = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(x, r));
    let inv_x = _mm256_mul_pd(r, inv_xr);
    _mm256_blendv_pd(_mm256_mul_pd(r, inv_x), _mm256_set1_pd(1.0), parallel)
}

/// [`super::planned_forces`] for muscles `i..i + 4`. Returns false, having written nothing,
/// when a lane's force-length exponent is NaN (the scalar exp hands NaN to the library); the
/// caller then runs the scalar code for the four. (Elsewhere the clamped fibre length keeps
/// the exponent within [-13, 0], inside the inlined exp's range.)
///
/// # Safety
/// The CPU must have AVX2 ([`available`]) and every slice must hold index `i + 3`.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn planned4(
    k: &MuscleSoa,
    i: usize,
    p: &Plan,
    fa: &mut [f64],
    fp: &mut [f64],
) -> bool {
    debug_assert!(i + 4 <= k.n && i + 4 <= p.x.len() && i + 4 <= fa.len() && i + 4 <= fp.len());
    macro_rules! ld {
        ($v:expr) => {
            _mm256_loadu_pd($v.as_ptr().add(i))
        };
    }
    macro_rules! set {
        ($v:expr) => {
            _mm256_set1_pd($v)
        };
    }
    let zero = _mm256_setzero_pd();
    let (s, lceopt) = (ld!(&k.sin_p0_sq), ld!(&k.lceopt));
    let x0 = ld!(p.x);
    let cosp0 = cos_pennation(x0, s);
    // x = (x0 + (lam - len) / (lceopt cosp0)).clamp(x_min, MAX_FIBRE_LENGTH)
    let x = _mm256_add_pd(
        x0,
        _mm256_div_pd(
            _mm256_sub_pd(ld!(p.lam), ld!(p.len)),
            _mm256_mul_pd(lceopt, cosp0),
        ),
    );
    let (lo, hi) = (ld!(&k.x_min), set!(MAX_FIBRE_LENGTH));
    let x = _mm256_blendv_pd(x, lo, _mm256_cmp_pd::<_CMP_LT_OQ>(x, lo));
    let x = _mm256_blendv_pd(x, hi, _mm256_cmp_pd::<_CMP_GT_OQ>(x, hi));
    let cosp = cos_pennation(x, s);
    let v = _mm256_div_pd(ld!(p.lam_dot), _mm256_mul_pd(lceopt, cosp));
    // force_length
    let z = _mm256_mul_pd(_mm256_sub_pd(x, set!(1.0)), set!(INV_W));
    let arg = _mm256_mul_pd(neg(z), z);
    if _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_UNORD_Q>(arg, arg)) != 0 {
        return false;
    }
    let f1 = exp4(arg);
    // force_velocity (value only)
    let shortening = _mm256_cmp_pd::<_CMP_LE_OQ>(v, zero);
    let den = _mm256_blendv_pd(
        _mm256_add_pd(v, set!(C3)),
        _mm256_sub_pd(set!(V_MAX), _mm256_mul_pd(v, set!(1.0 / A_FV))),
        shortening,
    );
    let num = _mm256_blendv_pd(
        _mm256_add_pd(_mm256_mul_pd(set!(G_MAX), v), set!(C3)),
        _mm256_add_pd(set!(V_MAX), v),
        shortening,
    );
    let f2 = _mm256_mul_pd(num, _mm256_div_pd(set!(1.0), den));
    // pee_force (value only)
    let (f3, _) = elastic(
        ld!(&k.pee_k1),
        ld!(&k.pee_k2),
        _mm256_sub_pd(x, ld!(&k.pee_slack)),
    );
    let fmax = ld!(&k.fmax);
    // fibre_force_split_cos
    let a = _mm256_mul_pd(
        _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(ld!(p.fce_scale), f1), f2), cosp),
        fmax,
    );
    let b = _mm256_mul_pd(
        _mm256_mul_pd(_mm256_add_pd(f3, _mm256_mul_pd(set!(BETA), v)), cosp),
        fmax,
    );
    _mm256_storeu_pd(fa.as_mut_ptr().add(i), a);
    _mm256_storeu_pd(fp.as_mut_ptr().add(i), b);
    true
}

/// [`super::invert_activations`] for every four muscles `0..n / 4 * 4` in one call (four at a
/// time with [`invert4`], the scalar solve for any four it declines); returns where the
/// caller's scalar loop goes on.
///
/// # Safety
/// The CPU must have AVX2 ([`available`]); `c1`, `c2`, `a0`, `a_target`, `decays`, `u_out`
/// and `consts` must all have the same length n.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn inverts(
    consts: &[super::MuscleConsts],
    c1: &[f64],
    c2: &[f64],
    a0: &[f64],
    a_target: &[f64],
    tau: f64,
    decays: &[(f64, f64)],
    u_out: &mut [f64],
) -> usize {
    let n = consts.len();
    let (c1, c2, a0, a_target) = (&c1[..n], &c2[..n], &a0[..n], &a_target[..n]);
    let (decays, u_out) = (&decays[..n], &mut u_out[..n]);
    let mut i = 0;
    while i + 4 <= n {
        if !invert4(c1, c2, i, a0, a_target, tau, decays, u_out) {
            for j in i..i + 4 {
                u_out[j] =
                    super::invert_activation_with(&consts[j], a0[j], a_target[j], tau, decays[j]);
            }
        }
        i += 4;
    }
    i
}

/// [`super::invert_activations`] for muscles `i..i + 4`: the safeguarded Newton of
/// [`super::invert_activation_with`] in lockstep, each lane updated only while its own solve
/// runs, so every lane ends after the iterations and with the bits the scalar solve gives.
/// Returns false, having written nothing, when a lane's exp argument is NaN (the scalar exp
/// hands it to the library); the caller then runs the scalar code for the four. (Otherwise
/// the argument -(c1 u + c2) tau lies in [-(c1 + c2) tau, 0] for u in [0, 1], within the
/// inlined exp's range for any `tau` below about 7 s; a longer one also returns false.)
///
/// # Safety
/// The CPU must have AVX2 ([`available`]) and every slice must hold index `i + 3`.
#[target_feature(enable = "avx2")]
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn invert4(
    c1: &[f64],
    c2: &[f64],
    i: usize,
    a0: &[f64],
    a_target: &[f64],
    tau: f64,
    decays: &[(f64, f64)],
    u_out: &mut [f64],
) -> bool {
    debug_assert!(i + 4 <= c1.len() && i + 4 <= a0.len() && i + 4 <= decays.len());
    macro_rules! ld {
        ($v:expr) => {
            _mm256_loadu_pd($v.as_ptr().add(i))
        };
    }
    macro_rules! set {
        ($v:expr) => {
            _mm256_set1_pd($v)
        };
    }
    let (c1v, c2v, a0v, at) = (ld!(c1), ld!(c2), ld!(a0), ld!(a_target));
    let d = &decays[i..i + 4];
    let d0 = _mm256_setr_pd(d[0].0, d[1].0, d[2].0, d[3].0);
    let d1 = _mm256_setr_pd(d[0].1, d[1].1, d[2].1, d[3].1);
    let (zero, one) = (_mm256_setzero_pd(), set!(1.0));
    let tauv = set!(tau);
    // The two ends: u = 0 and u = 1 held for tau.
    let at_zero = _mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_sub_pd(_mm256_mul_pd(a0v, d0), at), zero);
    let at_one = _mm256_cmp_pd::<_CMP_LE_OQ>(
        _mm256_sub_pd(
            _mm256_add_pd(one, _mm256_mul_pd(_mm256_sub_pd(a0v, one), d1)),
            at,
        ),
        zero,
    );
    // a_target.clamp(0, 1)
    let u0 = _mm256_blendv_pd(at, zero, _mm256_cmp_pd::<_CMP_LT_OQ>(at, zero));
    let mut u = _mm256_blendv_pd(u0, one, _mm256_cmp_pd::<_CMP_GT_OQ>(u0, one));
    let (mut lo, mut hi) = (zero, one);
    // Lanes still iterating: neither end applies (at_one is only asked when at_zero is not).
    let mut live = _mm256_andnot_pd(
        _mm256_or_pd(at_zero, at_one),
        _mm256_castsi256_pd(_mm256_set1_epi64x(-1)),
    );
    let mut it = 0;
    while it < 30 && _mm256_movemask_pd(live) != 0 {
        let k = _mm256_add_pd(_mm256_mul_pd(c1v, u), c2v);
        let arg = _mm256_mul_pd(neg(k), tauv);
        let abs = _mm256_andnot_pd(set!(-0.0), arg);
        let in_range = _mm256_cmp_pd::<_CMP_LT_OQ>(abs, set!(708.0));
        if _mm256_movemask_pd(_mm256_andnot_pd(in_range, live)) != 0 {
            return false;
        }
        let e = exp4(arg);
        let a0u = _mm256_sub_pd(a0v, u);
        let gu = _mm256_sub_pd(_mm256_add_pd(u, _mm256_mul_pd(a0u, e)), at);
        let abs_gu = _mm256_andnot_pd(set!(-0.0), gu);
        // |gu| < 1e-13: the lane ends with u as it is.
        let converged = _mm256_cmp_pd::<_CMP_LT_OQ>(abs_gu, set!(1e-13));
        live = _mm256_andnot_pd(converged, live);
        let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(gu, zero);
        hi = _mm256_blendv_pd(hi, u, _mm256_and_pd(live, pos));
        lo = _mm256_blendv_pd(lo, u, _mm256_andnot_pd(pos, live));
        let dg = _mm256_sub_pd(
            _mm256_sub_pd(one, e),
            _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(a0u, e), c1v), tauv),
        );
        let mid = _mm256_mul_pd(set!(0.5), _mm256_add_pd(lo, hi));
        let newton = _mm256_sub_pd(u, _mm256_div_pd(gu, dg));
        let un = _mm256_blendv_pd(mid, newton, _mm256_cmp_pd::<_CMP_GT_OQ>(dg, zero));
        let inside = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GT_OQ>(un, lo),
            _mm256_cmp_pd::<_CMP_LT_OQ>(un, hi),
        );
        let un = _mm256_blendv_pd(mid, un, inside);
        let small = _mm256_cmp_pd::<_CMP_LT_OQ>(
            _mm256_andnot_pd(set!(-0.0), _mm256_sub_pd(un, u)),
            set!(INVERT_STEP_TOL),
        );
        u = _mm256_blendv_pd(u, un, live);
        live = _mm256_andnot_pd(small, live);
        it += 1;
    }
    let u = _mm256_blendv_pd(u, one, at_one);
    let u = _mm256_blendv_pd(u, zero, at_zero);
    _mm256_storeu_pd(u_out.as_mut_ptr().add(i), u);
    true
}
