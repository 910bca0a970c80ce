//! The DAS3 Hill-type muscle (the paper's eqs 1-5; Chadwick, Blana, van den Bogert and
//! Kirsch's Dynamic Arm Simulator, as given in MODEL-DATA.md).
//!
//! Units inside this module: fibre length `x` in optimal fibre lengths (L_CEopt), fibre
//! velocity `v` in L_CEopt/s (positive = lengthening), forces normalised by Fmax unless a
//! name says `_n` (newtons). Musculotendon and tendon lengths are in metres.

use serde::{Deserialize, Serialize};

/// Width of the Gaussian force-length curve (paper eq 4: W = 0.56).
pub const W: f64 = 0.56;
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

/// Parameters of one muscle element (DAS3 group values, MODEL-DATA.md).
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
}

impl MuscleConsts {
    /// Derive the constants; `fmax_scale` is the weakness factor mu of eq 7 (1 = healthy), which
    /// scales the contractile force only (the elastic elements keep the healthy Fmax).
    pub fn new(p: &MuscleParams) -> Self {
        let span = (1.0 + W - p.pee_slack).max(PEE_SPAN_MIN);
        let c2 = 1.0 / p.t_deact;
        let s0 = p.pennation.sin();
        MuscleConsts {
            fmax: p.fmax,
            lceopt: p.lceopt,
            see_slack: p.see_slack,
            pee_slack: p.pee_slack,
            sin_p0_sq: s0 * s0,
            see_k1: K1 / p.fmax,
            see_k2: 1.0 / (U_MAX * p.see_slack).powi(2),
            pee_k1: K1 * p.lceopt / p.fmax,
            pee_k2: 1.0 / (span * span),
            c1: 1.0 / p.t_act - c2,
            c2,
        }
    }
}

/// Gaussian force-length curve F1(x) (eq 4) and its slope.
#[inline]
pub fn force_length(x: f64) -> (f64, f64) {
    let z = (x - 1.0) / W;
    let f = (-z * z).exp();
    (f, -2.0 * z / W * f)
}

/// Force-velocity curve F2(v) (eq 5, DAS3 form) and its slope; v in L_CEopt/s, > 0 lengthening.
#[inline]
pub fn force_velocity(v: f64) -> (f64, f64) {
    if v <= 0.0 {
        let den = V_MAX - v / A_FV;
        let f = (V_MAX + v) / den;
        // d/dv [(Vmax+v)/(Vmax - v/A)] = (den + (Vmax+v)/A) / den^2
        (f, (den + (V_MAX + v) / A_FV) / (den * den))
    } else {
        let den = v + C3;
        let f = (G_MAX * v + C3) / den;
        (f, (G_MAX * den - (G_MAX * v + C3)) / (den * den))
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
    let cosp = r / x;
    (
        c.lceopt * r,
        cosp,
        c.lceopt * x / r,
        c.sin_p0_sq / (x * x * r),
    )
}

/// Smallest admissible fibre length (L_CEopt): keeps pennation below 90 degrees and the fibre
/// from collapsing when a slack tendon lets it shorten at maximal speed.
#[inline]
pub fn min_fibre_length(c: &MuscleConsts) -> f64 {
    (1.05 * c.sin_p0_sq.sqrt()).max(0.05)
}

/// Result of one fibre solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FibreSolve {
    /// New fibre length (L_CEopt).
    pub x: f64,
    /// Tendon force (N) at the new state.
    pub force_n: f64,
    /// Newton iterations used.
    pub iterations: u32,
}

/// Newton tolerance on the fibre-length step (L_CEopt) and the iteration cap. A step below it
/// is applied and ends the solve: Newton's error after it is O(step^2) ~ 1e-12.
pub const NEWTON_TOL: f64 = 1e-6;
pub const NEWTON_MAX: u32 = 8;

/// Force-balance residual R(x) = fibre-side force along the tendon - tendon force (normalised)
/// and dR/dx, for activation `a`, musculotendon length `l_mtu` (m) and fibre velocity
/// v = v0 + dv_dx x (so implicit Euler, v = (x - x_prev)/h, and a given velocity, dv_dx = 0,
/// share the code).
#[inline]
fn residual(
    c: &MuscleConsts,
    a: f64,
    fce_scale: f64,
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
    let af = a * fce_scale;
    let fib = af * f1 * f2 + f3 + BETA * v;
    let dfib = af * (df1 * f2 + f1 * df2 * dv_dx) + df3 + BETA * dv_dx;
    let r = fib * cosp - f4;
    let dr = dfib * cosp + fib * dcosp + df4 * dproj;
    (r, dr, f4, -df4 * dproj)
}

/// Largest fibre length (L_CEopt) the solvers consider: far beyond any force-producing length.
pub const MAX_FIBRE_LENGTH: f64 = 3.0;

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
    let (mut lo, mut hi) = (min_fibre_length(c), MAX_FIBRE_LENGTH);
    let mut x = x_guess.clamp(lo, hi);
    let mut it = 0;
    while it < max_it {
        let v = (x - x_prev) * inv_h + v_fixed;
        let (r, dr, f4, df4) = residual(c, a, fce_scale, l_mtu, x, v, inv_h);
        it += 1;
        if r < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        if dr > 0.0 {
            let step = r / dr;
            if step.abs() < tol {
                // The tendon force at the final x, to first order (the error is O(step^2)).
                return FibreSolve {
                    x: x - step,
                    force_n: (f4 - df4 * step) * c.fmax,
                    iterations: it,
                };
            }
            let xn = x - step;
            if xn > lo && xn < hi {
                x = xn;
                continue;
            }
        }
        x = 0.5 * (lo + hi);
        if hi - lo < tol {
            break;
        }
    }
    let (proj, ..) = fibre_geometry(c, x);
    let (f, _) = see_force(c, l_mtu - proj - c.see_slack);
    FibreSolve {
        x,
        force_n: f * c.fmax,
        iterations: it,
    }
}

/// One implicit-Euler step of the fibre (DAS3 contraction dynamics): find the fibre length x at
/// the end of the step for which tendon force = (CE + PE + damping) force along the tendon, with
/// v = (x - x_prev)/h, activation `a` and musculotendon length `l_mtu` (m) at the end of the step.
/// `x_guess` warm-starts Newton (the previous step's extrapolation). `fce_scale` is eq 7's mu.
/// Stable at any h with no activation floor (FINDINGS.md: explicit Euler needs a >= 0.05 at 1 ms).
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
    let (f1, _) = force_length(x);
    let (f2, _) = force_velocity(v);
    let (f3, _) = pee_force(c, x);
    let (_, cosp, ..) = fibre_geometry(c, x);
    (
        fce_scale * f1 * f2 * cosp * c.fmax,
        (f3 + BETA * v) * cosp * c.fmax,
    )
}

/// Exact activation update over `h` with excitation `u` held (eq 2 is linear in a for fixed u):
/// a(h) = u + (a0 - u) exp(-(c1 u + c2) h).
#[inline]
pub fn activation_step(c: &MuscleConsts, a0: f64, u: f64, h: f64) -> f64 {
    u + (a0 - u) * (-(c.c1 * u + c.c2) * h).exp()
}

/// The excitation in [0, 1] that, held for `tau` seconds, brings activation from `a0` to
/// `a_target` (clipped when out of reach): inverts eq 2 ahead of time.
pub fn invert_activation(c: &MuscleConsts, a0: f64, a_target: f64, tau: f64) -> f64 {
    let g = |u: f64| activation_step(c, a0, u, tau) - a_target;
    if g(0.0) >= 0.0 {
        return 0.0;
    }
    if g(1.0) <= 0.0 {
        return 1.0;
    }
    // g is increasing on [0, 1] (a higher held excitation never ends lower); safeguarded Newton.
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut u = a_target.clamp(0.0, 1.0);
    for _ in 0..30 {
        let k = c.c1 * u + c.c2;
        let e = (-k * tau).exp();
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
        u = un;
    }
    u
}
