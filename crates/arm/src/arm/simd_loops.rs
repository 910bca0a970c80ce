//! The branch-free per-muscle loops of a step, written over arrays so that they vectorise, and
//! compiled twice: for AVX2 (chosen at run time) and for the baseline x86-64 (or any other
//! target). Neither contracts to fused multiply-adds, and vector IEEE arithmetic rounds as the
//! scalar does, so both give the values of the one-muscle-at-a-time loops bit for bit.

use crate::impedance::{muscle_force, reflex_excitation, Impedance};
use crate::path::PathSoa;

use crate::cpu::dispatch;

dispatch!(
    /// Activations `a` over the step with the excitations `u` held and the decay factors
    /// `decay`: a = u + (a - u) decay.
    pub(super) follow => follow_body(u: &[f64], decay: &[f64], a: &mut [f64]));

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
    pub(super) before_solve => before_solve_body(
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
    /// The stretch signal's velocity weight (s) and L_CEopt (m) (the signal as [`stretch`]
    /// computes it; `dt` is the time since the plan at the end of the step).
    pub w: f64,
    pub lceopt: &'a [f64],
}

/// What it writes: the fibre velocities (L_CEopt/s), the forces (N), the lengthening rates
/// (m/s), the moment arms (m) about the shoulder and the elbow, each muscle's torques about
/// them (N m, r0 F and r1 F, to be summed in the muscles' order) and the stretch signal
/// (L_CEopt).
pub(super) struct AfterOut<'a> {
    pub vfib: &'a mut [f64],
    pub force: &'a mut [f64],
    pub tq0: &'a mut [f64],
    pub tq1: &'a mut [f64],
    pub stretch: &'a mut [f64],
    pub ldot: &'a mut [f64],
    pub r0: &'a mut [f64],
    pub r1: &'a mut [f64],
}

dispatch!(
    /// The fibre velocities, moment arms, lengthening rates, the total muscle forces, their
    /// torques and the stretch signal.
    pub(super) after_solve => after_solve_body(a: &AfterSolve, o: AfterOut));

#[inline(always)]
fn after_solve_body(a: &AfterSolve, o: AfterOut) {
    let n = a.x.len();
    let (x, x_prev) = (&a.x[..n], &a.x_prev[..n]);
    let vfib = &mut o.vfib[..n];
    let h = a.h;
    for i in 0..n {
        vfib[i] = (x[i] - x_prev[i]) / h;
    }
    a.paths.moment_arms(a.q, &mut o.r0[..n], &mut o.r1[..n]);
    let n = a.x.len();
    let f = Forces {
        z: a.impedance.unwrap_or_default(),
        qd: a.qd,
        dt: a.dt,
        w: a.w,
    };
    let (r0, r1, fh) = (&o.r0[..n], &o.r1[..n], &a.force_hill[..n]);
    let (len, lam, lam_dot, lceopt) = (&a.len[..n], &a.lam[..n], &a.lam_dot[..n], &a.lceopt[..n]);
    let (force, ldot, e) = (&mut o.force[..n], &mut o.ldot[..n], &mut o.stretch[..n]);
    let (tq0, tq1) = (&mut o.tq0[..n], &mut o.tq1[..n]);
    if a.impedance.is_some() {
        forces::<true>(
            &f, r0, r1, fh, len, lam, lam_dot, lceopt, force, ldot, e, tq0, tq1,
        )
    } else {
        forces::<false>(
            &f, r0, r1, fh, len, lam, lam_dot, lceopt, force, ldot, e, tq0, tq1,
        )
    }
}

/// The scalars of [`forces`].
struct Forces {
    z: Impedance,
    qd: [f64; 2],
    dt: f64,
    w: f64,
}

/// The rest of [`after_solve_body`] once the moment arms `r0`, `r1` are known, with the
/// impedance on (`IMP`) or off: lengthening rates, forces, the stretch signal `e` and the
/// torques `tq0`, `tq1`. (The slices are arguments, not fields, so that the compiler knows
/// that they do not overlap, and vectorises.)
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn forces<const IMP: bool>(
    f: &Forces,
    r0: &[f64],
    r1: &[f64],
    force_hill: &[f64],
    len: &[f64],
    lam: &[f64],
    lam_dot: &[f64],
    lceopt: &[f64],
    force: &mut [f64],
    ldot: &mut [f64],
    e: &mut [f64],
    tq0: &mut [f64],
    tq1: &mut [f64],
) {
    let n = r0.len();
    let (r1, force_hill) = (&r1[..n], &force_hill[..n]);
    let (len, lam, lam_dot, lceopt) = (&len[..n], &lam[..n], &lam_dot[..n], &lceopt[..n]);
    let (force, ldot, e) = (&mut force[..n], &mut ldot[..n], &mut e[..n]);
    let (tq0, tq1) = (&mut tq0[..n], &mut tq1[..n]);
    let (z, qd, dt, w) = (&f.z, f.qd, f.dt, f.w);
    for i in 0..n {
        ldot[i] = -(r0[i] * qd[0] + r1[i] * qd[1]);
        // length and rate errors against the plan (the impedance's and the spindles')
        let dl = len[i] - (lam[i] + lam_dot[i] * dt);
        let dv = ldot[i] - lam_dot[i];
        let fi = if IMP {
            muscle_force(z, force_hill[i], dl, dv)
        } else {
            force_hill[i]
        };
        force[i] = fi;
        tq0[i] = r0[i] * fi;
        tq1[i] = r1[i] * fi;
        e[i] = (dl + w * dv) / lceopt[i];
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
    pub(super) stretch => stretch_body(a: &Stretch, out: &mut [f64]));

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
    pub(super) add_reflex_clamp => add_reflex_clamp_body(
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

dispatch!(
    /// [`add_reflex_clamp`] with the stretch signals read between two history samples each:
    /// e_short = as + ss (bs - as) and e_long = al + sl (bl - al), as the history's
    /// interpolation forms them.
    pub(super) add_reflex_lerp_clamp => add_reflex_lerp_clamp_body(
        z: &Impedance,
        a_cmd: &[f64],
        short_a: &[f64],
        short_b: &[f64],
        short_s: f64,
        long_a: &[f64],
        long_b: &[f64],
        long_s: f64,
        exc: &mut [f64],
    )
);

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_reflex_lerp_clamp_body(
    z: &Impedance,
    a_cmd: &[f64],
    short_a: &[f64],
    short_b: &[f64],
    short_s: f64,
    long_a: &[f64],
    long_b: &[f64],
    long_s: f64,
    exc: &mut [f64],
) {
    let n = exc.len();
    let a_cmd = &a_cmd[..n];
    let (sa, sb, la, lb) = (&short_a[..n], &short_b[..n], &long_a[..n], &long_b[..n]);
    for i in 0..n {
        let e_s = sa[i] + short_s * (sb[i] - sa[i]);
        let e_l = la[i] + long_s * (lb[i] - la[i]);
        exc[i] = (exc[i] + reflex_excitation(z, a_cmd[i], e_s, e_l)).clamp(0.0, 1.0);
    }
}

dispatch!(
    /// The plan's paths: musculotendon lengths `lam` (m) and moment arms `r0`, `r1` (m) at the
    /// feed-forward posture, the lengths' rates `lam_dot` (m/s) for its joint velocities, and
    /// the lengths `len` (m) at the current posture; `q` = [feed-forward posture (rad), its
    /// velocities (rad/s), current posture (rad)].
    pub(super) plan_paths => plan_paths_body(
        paths: &PathSoa,
        q: [[f64; 2]; 3],
        lam: &mut [f64],
        lam_dot: &mut [f64],
        r0: &mut [f64],
        r1: &mut [f64],
        len: &mut [f64],
    )
);

#[inline(always)]
fn plan_paths_body(
    paths: &PathSoa,
    q: [[f64; 2]; 3],
    lam: &mut [f64],
    lam_dot: &mut [f64],
    r0: &mut [f64],
    r1: &mut [f64],
    len: &mut [f64],
) {
    let n = lam.len();
    let [q_ff, qd_ff, q_now] = q;
    paths.lengths(q_ff, lam);
    paths.moment_arms(q_ff, &mut r0[..n], &mut r1[..n]);
    paths.lengths(q_now, &mut len[..n]);
    let (r0, r1, lam_dot) = (&r0[..n], &r1[..n], &mut lam_dot[..n]);
    for i in 0..n {
        lam_dot[i] = -(r0[i] * qd_ff[0] + r1[i] * qd_ff[1]);
    }
}

dispatch!(
    /// The static optimisation's columns (N m per unit activation: moment arms `r` times the
    /// active force per unit activation `f.0`), bounds [`floor`, 1], and each muscle's passive
    /// torques `p0`, `p1` (N m: moment arms times the passive force `f.1`).
    pub(super) columns => columns_body(
        r: (&[f64], &[f64]),
        f: (&[f64], &[f64]),
        floor: f64,
        cols: &mut [[f64; 2]],
        lb: &mut [f64],
        ub: &mut [f64],
        p0: &mut [f64],
        p1: &mut [f64],
    )
);

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn columns_body(
    (r0, r1): (&[f64], &[f64]),
    (fa, fp): (&[f64], &[f64]),
    floor: f64,
    cols: &mut [[f64; 2]],
    lb: &mut [f64],
    ub: &mut [f64],
    p0: &mut [f64],
    p1: &mut [f64],
) {
    let n = cols.len();
    let (r0, r1, fa, fp) = (&r0[..n], &r1[..n], &fa[..n], &fp[..n]);
    let (lb, ub, p0, p1) = (&mut lb[..n], &mut ub[..n], &mut p0[..n], &mut p1[..n]);
    for i in 0..n {
        cols[i] = [r0[i] * fa[i], r1[i] * fa[i]];
        p0[i] = r0[i] * fp[i];
        p1[i] = r1[i] * fp[i];
        lb[i] = floor;
        ub[i] = 1.0;
    }
}
