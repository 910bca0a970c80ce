//! The branch-free per-muscle loops of a step, written over arrays so that they vectorise, and
//! compiled twice: for AVX2 (chosen at run time) and for the baseline x86-64 (or any other
//! target). Neither contracts to fused multiply-adds, and vector IEEE arithmetic rounds as the
//! scalar does, so both give the values of the one-muscle-at-a-time loops bit for bit.

use crate::impedance::{muscle_force, reflex_excitation, Impedance};
use crate::path::PathSoa;

/// `pub(super) fn NAME(ARGS)`: runs `BODY(ARGS)` compiled for AVX2 when
/// [`crate::cpu::vector_paths`] says so, else as compiled for the baseline target. The body is
/// `#[inline(always)]`, so each path is the same source compiled twice.
macro_rules! dispatch {
    ($(#[$doc:meta])* $name:ident => $body:ident($($arg:ident: $ty:ty),* $(,)?)) => {
        $(#[$doc])*
        #[inline]
        #[allow(clippy::too_many_arguments)]
        pub(super) fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::vector_paths() {
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn avx2($($arg: $ty),*) {
                    $body($($arg),*)
                }
                // SAFETY: vector_paths checked that the CPU has AVX2.
                unsafe { avx2($($arg),*) };
                return;
            }
            $body($($arg),*)
        }
    };
}

dispatch!(
    /// Activations `a` over the step with the excitations `u` held and the decay factors
    /// `decay`: a = u + (a - u) decay.
    follow => follow_body(u: &[f64], decay: &[f64], a: &mut [f64]));

#[inline(always)]
fn follow_body(u: &[f64], decay: &[f64], a: &mut [f64]) {
    let n = u.len();
    let (decay, a) = (&decay[..n], &mut a[..n]);
    for i in 0..n {
        a[i] = u[i] + (a[i] - u[i]) * decay[i];
    }
}

dispatch!(
    /// Activations over the step with the excitation held (`act` from `exc` and the decay factors
    /// `decay`), the Newton warm starts `guess` = 2 x - x_prev (L_CEopt) and the musculotendon
    /// lengths `len` (m) at the posture `q` at the end of the step.
    before_solve => before_solve_body(
        paths: &PathSoa,
        q: [f64; 2],
        exc: &[f64],
        decay: &[f64],
        act: &mut [f64],
        x: &[f64],
        x_prev: &[f64],
        len: &mut [f64],
        guess: &mut [f64],
    )
);

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn before_solve_body(
    paths: &PathSoa,
    q: [f64; 2],
    exc: &[f64],
    decay: &[f64],
    act: &mut [f64],
    x: &[f64],
    x_prev: &[f64],
    len: &mut [f64],
    guess: &mut [f64],
) {
    let n = exc.len();
    let (decay, act) = (&decay[..n], &mut act[..n]);
    let (x, x_prev, guess) = (&x[..n], &x_prev[..n], &mut guess[..n]);
    for i in 0..n {
        let u = exc[i];
        act[i] = u + (act[i] - u) * decay[i];
        guess[i] = 2.0 * x[i] - x_prev[i];
    }
    paths.lengths(q, &mut len[..n]);
}

/// What the loop after the fibre solve reads.
pub(super) struct AfterSolve<'a> {
    pub paths: &'a PathSoa,
    /// Posture (rad) and joint velocities (rad/s) at the end of the step.
    pub q: [f64; 2],
    pub qd: [f64; 2],
    /// Step (s) and time since the plan's reference time (s).
    pub h: f64,
    pub dt: f64,
    /// The muscles' impedance about the planned lengths (None: Hill force alone).
    pub impedance: Option<Impedance>,
    /// Fibre lengths (L_CEopt) at the end of the step and before it, Hill (tendon) forces (N).
    pub x: &'a [f64],
    pub x_prev: &'a [f64],
    pub force_hill: &'a [f64],
    /// Musculotendon lengths (m), planned lengths (m) and their rates (m/s).
    pub len: &'a [f64],
    pub lam: &'a [f64],
    pub lam_dot: &'a [f64],
}

/// What it writes: the fibre velocities (L_CEopt/s), the forces (N), the lengthening rates
/// (m/s) and the moment arms (m) about the shoulder and the elbow.
pub(super) struct AfterOut<'a> {
    pub vfib: &'a mut [f64],
    pub force: &'a mut [f64],
    pub ldot: &'a mut [f64],
    pub r0: &'a mut [f64],
    pub r1: &'a mut [f64],
}

dispatch!(
    /// The fibre velocities, moment arms, lengthening rates and the total muscle forces.
    after_solve => after_solve_body(a: &AfterSolve, o: AfterOut));

#[inline(always)]
fn after_solve_body(a: &AfterSolve, o: AfterOut) {
    let n = a.x.len();
    let (x, x_prev, force_hill) = (&a.x[..n], &a.x_prev[..n], &a.force_hill[..n]);
    let (vfib, force, ldot) = (&mut o.vfib[..n], &mut o.force[..n], &mut o.ldot[..n]);
    let (r0, r1) = (&mut o.r0[..n], &mut o.r1[..n]);
    let (len, lam, lam_dot) = (&a.len[..n], &a.lam[..n], &a.lam_dot[..n]);
    let h = a.h;
    for i in 0..n {
        vfib[i] = (x[i] - x_prev[i]) / h;
    }
    a.paths.moment_arms(a.q, r0, r1);
    let qd = a.qd;
    for i in 0..n {
        ldot[i] = -(r0[i] * qd[0] + r1[i] * qd[1]);
    }
    match a.impedance {
        Some(z) => {
            let dt = a.dt;
            for i in 0..n {
                let dl = len[i] - (lam[i] + lam_dot[i] * dt);
                force[i] = muscle_force(&z, force_hill[i], dl, ldot[i] - lam_dot[i]);
            }
        }
        None => force.copy_from_slice(force_hill),
    }
}

/// What the spindle-like stretch signal reads: musculotendon lengths (m), planned lengths (m)
/// and rates (m/s), lengthening rates (m/s), L_CEopt (m), the time since the plan's reference
/// (s) and the velocity weight (s).
pub(super) struct Stretch<'a> {
    pub len: &'a [f64],
    pub lam: &'a [f64],
    pub lam_dot: &'a [f64],
    pub ldot: &'a [f64],
    pub lceopt: &'a [f64],
    pub dt: f64,
    pub w: f64,
}

dispatch!(
    /// The stretch signal of every muscle (L_CEopt) into `out`:
    /// (l - (lambda + lambda' dt) + w (l' - lambda')) / L_CEopt.
    stretch => stretch_body(a: &Stretch, out: &mut [f64]));

#[inline(always)]
fn stretch_body(a: &Stretch, out: &mut [f64]) {
    let n = a.len.len();
    let (lam, lam_dot, ldot, lceopt) = (&a.lam[..n], &a.lam_dot[..n], &a.ldot[..n], &a.lceopt[..n]);
    let out = &mut out[..n];
    for i in 0..n {
        let dl = a.len[i] - (lam[i] + lam_dot[i] * a.dt);
        let dv = ldot[i] - lam_dot[i];
        out[i] = (dl + a.w * dv) / lceopt[i];
    }
}

dispatch!(
    /// The healthy stretch reflexes added to the excitations and the result clipped to [0, 1]:
    /// `exc[i] = (exc[i] + reflex_excitation(z, a_cmd[i], e_short[i], e_long[i])).clamp(0, 1)`,
    /// or only the clip when `z` is None (reflexes off).
    add_reflex_clamp => add_reflex_clamp_body(
        z: Option<&Impedance>,
        a_cmd: &[f64],
        e_short: &[f64],
        e_long: &[f64],
        exc: &mut [f64],
    )
);

#[inline(always)]
fn add_reflex_clamp_body(
    z: Option<&Impedance>,
    a_cmd: &[f64],
    e_short: &[f64],
    e_long: &[f64],
    exc: &mut [f64],
) {
    let n = exc.len();
    match z {
        Some(z) => {
            let (a_cmd, e_s, e_l) = (&a_cmd[..n], &e_short[..n], &e_long[..n]);
            for i in 0..n {
                exc[i] = (exc[i] + reflex_excitation(z, a_cmd[i], e_s[i], e_l[i])).clamp(0.0, 1.0);
            }
        }
        None => exc.iter_mut().for_each(|u| *u = u.clamp(0.0, 1.0)),
    }
}
