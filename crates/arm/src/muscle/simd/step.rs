//! The muscle part of one step of [`crate::VirtualArm`] as one AVX2 pass, four muscles at a
//! time: efference copy, excitation, activation decays and activation, warm start, lengths, the
//! fibre solve (first Newton iteration in the vector; the few unfinished lanes go on in scalar
//! code right away), fibre velocities, moment arms, forces, torques and the stretch signal.
//!
//! The arithmetic of every value is that of the separate loops of the step (which remain the
//! scalar path, and the path for spastic and FES excitations): the same operations in the same
//! order, no fused multiply-add, and f64::max / f64::clamp as the lane operations LLVM lowers
//! them to. The torques are summed in the muscles' order. Muscles past the last multiple of
//! four run the same pipeline in scalar code. `tests/hot_path.rs` compares the two paths bit
//! for bit.

use super::super::{decay_scalar, Balance, MuscleConsts, MuscleSoa, NewtonState, NEWTON_MAX};
use super::super::{FibreSolve, NEWTON_TOL};
use super::{decays4v, first_eval, neg, Consts4, CONSTS4};
use crate::impedance::{muscle_force, reflex_excitation, Impedance};
use crate::path::PathSoa;
use std::arch::x86_64::*;

/// How the step forms the excitations `exc` from the descending command `u_neural`.
#[derive(Clone, Copy)]
pub(crate) enum Excite<'a> {
    /// The caller has formed them (spastic reflexes, FES, or stretch signals read by copy).
    Given,
    /// exc = u_neural clipped to [0, 1] (no healthy reflexes).
    Clip,
    /// exc = (u_neural + reflex_excitation(z, a_cmd, e_s, e_l)).clamp(0, 1) with the stretch
    /// signals between two history samples each: e_s = sa + ss (sb - sa), e_l = la + ls (lb - la).
    Lerp {
        z: &'a Impedance,
        a_cmd: &'a [f64],
        sa: &'a [f64],
        sb: &'a [f64],
        ss: f64,
        la: &'a [f64],
        lb: &'a [f64],
        ls: f64,
    },
}

/// The step's read-only constants of each four muscles in one block (one base pointer and
/// fixed offsets in the pass, so that its loop does not run out of registers for array
/// pointers): the fibre solve's ([`Consts4`]'s order), then the paths' a0, c1, c2 and offsets
/// (shoulder, elbow each), then the activation constants c1 and c2. Muscles past the last
/// multiple of four have no block.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct StepBlocks {
    n: usize,
    data: Vec<f64>,
}

/// Where the paths' vectors start in a block, and a block's width in vectors.
const PATH0: usize = CONSTS4;
const BLOCK: usize = CONSTS4 + 9;
/// Where the activation constants c1 and c2 are.
const ACT0: usize = CONSTS4 + 7;

impl StepBlocks {
    /// The blocks of the muscles of `soa` with the paths `paths` (as many).
    pub fn new(soa: &MuscleSoa, paths: &PathSoa) -> StepBlocks {
        let n = soa.n;
        let mut data = Vec::with_capacity(n / 4 * 4 * BLOCK);
        for i in (0..n / 4 * 4).step_by(4) {
            for v in Consts4::values(soa, i) {
                data.extend_from_slice(&v);
            }
            let p = paths;
            for col in [
                &p.a0,
                &p.c1[0],
                &p.c1[1],
                &p.c2[0],
                &p.c2[1],
                &p.offset[0],
                &p.offset[1],
            ] {
                data.extend_from_slice(&col[i..i + 4]);
            }
            data.extend_from_slice(&soa.c1[i..i + 4]);
            data.extend_from_slice(&soa.c2[i..i + 4]);
        }
        StepBlocks { n, data }
    }
}

/// What the step reads (arrays of the `n` muscles of `soa`).
pub(crate) struct StepIn<'a> {
    pub soa: &'a MuscleSoa,
    /// `soa`'s and `paths`' blocks.
    pub blocks: &'a StepBlocks,
    pub consts: &'a [MuscleConsts],
    pub paths: &'a PathSoa,
    pub excite: Excite<'a>,
    /// Descending command and the efference copy's decay factors.
    pub u_neural: &'a [f64],
    pub decay_hat: &'a [f64],
    pub fce_scale: &'a [f64],
    /// Fibre lengths (L_CEopt) now and one step before.
    pub x: &'a [f64],
    pub x_prev: &'a [f64],
    /// Planned lengths (m) and rates (m/s).
    pub lam: &'a [f64],
    pub lam_dot: &'a [f64],
    /// Posture (rad) and joint velocities (rad/s) at the end of the step.
    pub q: [f64; 2],
    pub qd: [f64; 2],
    /// Step (s), time since the plan's reference time at the end of the step (s).
    pub h: f64,
    pub dt: f64,
    /// The muscles' impedance about the planned lengths (None: Hill force alone).
    pub impedance: Option<&'a Impedance>,
    /// The stretch signal's velocity weight (s).
    pub w: f64,
}

/// What it writes: the efference copy, excitations, decay caches, activations, lengths (m),
/// warm starts and new fibre lengths (L_CEopt), Hill forces (N), fibre velocities
/// (L_CEopt/s), total forces (N), lengthening rates (m/s) and, when given, the stretch signal.
pub(crate) struct StepOut<'a> {
    pub a_hat: &'a mut [f64],
    pub exc: &'a mut [f64],
    pub decay: &'a mut [f64],
    pub decay_u: &'a mut [f64],
    pub act: &'a mut [f64],
    pub len: &'a mut [f64],
    pub guess: &'a mut [f64],
    pub x_new: &'a mut [f64],
    pub force_hill: &'a mut [f64],
    pub vfib: &'a mut [f64],
    pub force: &'a mut [f64],
    pub ldot: &'a mut [f64],
    pub stretch: Option<&'a mut [f64]>,
}

/// The step (see the module doc). Returns the Newton iterations and the muscle torque (N m)
/// about the shoulder and the elbow.
///
/// # Safety
/// The CPU must have AVX2 ([`super::available`]). Every array is sliced to the
/// `inp.soa.len()` muscles before the first load (a shorter one panics there), so the vector
/// loads and stores below stay inside them.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn step(inp: &StepIn, o: StepOut) -> (u64, [f64; 2]) {
    let k = inp.soa;
    let n = k.n;
    let StepOut {
        a_hat,
        exc,
        decay,
        decay_u,
        act,
        len,
        guess,
        x_new,
        force_hill,
        vfib,
        force,
        ldot,
        stretch,
    } = o;
    macro_rules! ld {
        ($v:expr, $i:expr) => {
            _mm256_loadu_pd($v.as_ptr().add($i))
        };
    }
    macro_rules! st {
        ($v:expr, $i:expr, $x:expr) => {
            _mm256_storeu_pd($v.as_mut_ptr().add($i), $x)
        };
    }
    macro_rules! set {
        ($v:expr) => {
            _mm256_set1_pd($v)
        };
    }
    let zero = _mm256_setzero_pd();
    let one = set!(1.0);
    let two = set!(2.0);
    let n4 = n / 4 * 4;
    // Every block the loop reads is there.
    assert!(inp.blocks.n == n && inp.blocks.data.len() == n4 * BLOCK);
    let blocks = inp.blocks.data.as_ptr();
    let (u_neural, decay_hat) = (&inp.u_neural[..n], &inp.decay_hat[..n]);
    let (fce, x, x_prev) = (&inp.fce_scale[..n], &inp.x[..n], &inp.x_prev[..n]);
    let (lam, lam_dot) = (&inp.lam[..n], &inp.lam_dot[..n]);
    let consts = &inp.consts[..n];
    let (a_hat, exc, decay, decay_u) = (
        &mut a_hat[..n],
        &mut exc[..n],
        &mut decay[..n],
        &mut decay_u[..n],
    );
    let (act, len, guess) = (&mut act[..n], &mut len[..n], &mut guess[..n]);
    let (x_new, force_hill, vfib) = (&mut x_new[..n], &mut force_hill[..n], &mut vfib[..n]);
    let (force, ldot) = (&mut force[..n], &mut ldot[..n]);
    // Not Option::map: its closure was left out of line here (no AVX2 features of its own).
    #[allow(clippy::manual_map)]
    let mut stretch = match stretch {
        Some(e) => Some(&mut e[..n]),
        None => None,
    };
    let lerp = match inp.excite {
        Excite::Lerp {
            z,
            a_cmd,
            sa,
            sb,
            ss,
            la,
            lb,
            ls,
        } => Some((
            z,
            &a_cmd[..n],
            &sa[..n],
            &sb[..n],
            ss,
            &la[..n],
            &lb[..n],
            ls,
        )),
        _ => None,
    };
    let clip = matches!(inp.excite, Excite::Clip);
    let (q, qd, h, dt, w) = (inp.q, inp.qd, inp.h, inp.dt, inp.w);
    let inv_h = 1.0 / h;
    let z = inp.impedance.copied().unwrap_or_default();
    let imp = inp.impedance.is_some();
    let mut iterations = 0u64;
    let mut tau = [0.0f64; 2];
    let mut i = 0;
    while i < n4 {
        // This four's block, and a load of its vector `f`.
        let b = blocks.add(i * BLOCK);
        macro_rules! lb {
            ($f:expr) => {
                _mm256_loadu_pd(b.add(4 * ($f)))
            };
        }
        // The efference copy follows the descending command alone.
        let u = ld!(u_neural, i);
        st!(
            a_hat,
            i,
            _mm256_add_pd(
                u,
                _mm256_mul_pd(_mm256_sub_pd(ld!(a_hat, i), u), ld!(decay_hat, i))
            )
        );
        // Excitation: clamp(x, 0, 1) is min(1, max(0, x)) with the bound first (a NaN stays).
        if let Some((z, a_cmd, sa, sb, ss, la, lb, ls)) = lerp {
            let (va, vb) = (ld!(sa, i), ld!(sb, i));
            let e_s = _mm256_add_pd(va, _mm256_mul_pd(set!(ss), _mm256_sub_pd(vb, va)));
            let (va, vb) = (ld!(la, i), ld!(lb, i));
            let e_l = _mm256_add_pd(va, _mm256_mul_pd(set!(ls), _mm256_sub_pd(vb, va)));
            // f64::max(e, 0.0): e > 0 ? e : 0 (0 for NaN), as maxpd(e, 0).
            let r = _mm256_mul_pd(
                ld!(a_cmd, i),
                _mm256_add_pd(
                    _mm256_mul_pd(set!(z.reflex_short_gain), _mm256_max_pd(e_s, zero)),
                    _mm256_mul_pd(set!(z.reflex_long_gain), _mm256_max_pd(e_l, zero)),
                ),
            );
            let e = _mm256_add_pd(u, r);
            st!(exc, i, _mm256_min_pd(one, _mm256_max_pd(zero, e)));
        } else if clip {
            st!(exc, i, _mm256_min_pd(one, _mm256_max_pd(zero, u)));
        }
        // Activation decays (cached) and the activation over the step.
        if !decays4v(lb!(ACT0), lb!(ACT0 + 1), i, exc, h, decay, decay_u) {
            for j in i..i + 4 {
                decay_scalar(k.c1[j], k.c2[j], exc[j], h, &mut decay[j], &mut decay_u[j]);
            }
        }
        let e = ld!(exc, i);
        st!(
            act,
            i,
            _mm256_add_pd(
                e,
                _mm256_mul_pd(_mm256_sub_pd(ld!(act, i), e), ld!(decay, i))
            )
        );
        // Warm start and musculotendon lengths at the end of the step.
        let x0 = ld!(x, i);
        st!(
            guess,
            i,
            _mm256_sub_pd(_mm256_mul_pd(two, x0), ld!(x_prev, i))
        );
        let d0 = _mm256_sub_pd(set!(q[0]), lb!(PATH0 + 5));
        let d1 = _mm256_sub_pd(set!(q[1]), lb!(PATH0 + 6));
        let (k10, k11, k20, k21) = (
            lb!(PATH0 + 1),
            lb!(PATH0 + 2),
            lb!(PATH0 + 3),
            lb!(PATH0 + 4),
        );
        let l = _mm256_add_pd(
            _mm256_add_pd(
                lb!(PATH0),
                _mm256_mul_pd(_mm256_add_pd(k10, _mm256_mul_pd(k20, d0)), d0),
            ),
            _mm256_mul_pd(_mm256_add_pd(k11, _mm256_mul_pd(k21, d1)), d1),
        );
        st!(len, i, l);
        // The fibre solve: its previous length is the current one.
        let (done, ev) = first_eval(
            &Consts4::at(b),
            i,
            act,
            fce,
            len,
            x,
            guess,
            inv_h,
            NEWTON_TOL,
            x_new,
            force_hill,
        );
        iterations += done.count_ones() as u64;
        if done != 0b1111 {
            let mut lanes = [[0.0; 4]; 4];
            for (out, v) in lanes.iter_mut().zip([ev.r, ev.dr, ev.f4, ev.ndf4]) {
                _mm256_storeu_pd(out.as_mut_ptr(), v);
            }
            for l in 0..4 {
                if done & (1 << l) != 0 {
                    continue;
                }
                let lane = i + l;
                let s = finish_lane(
                    &consts[lane],
                    act[lane] * fce[lane],
                    len[lane],
                    x[lane],
                    guess[lane],
                    inv_h,
                    [lanes[0][l], lanes[1][l], lanes[2][l], lanes[3][l]],
                );
                iterations += s.iterations as u64;
                x_new[lane] = s.x;
                force_hill[lane] = s.force_n;
            }
        }
        // Fibre velocities, moment arms, lengthening rates, forces, torques, stretch.
        st!(
            vfib,
            i,
            _mm256_div_pd(_mm256_sub_pd(ld!(x_new, i), x0), set!(h))
        );
        let r0 = neg(_mm256_add_pd(
            k10,
            _mm256_mul_pd(_mm256_mul_pd(two, k20), d0),
        ));
        let r1 = neg(_mm256_add_pd(
            k11,
            _mm256_mul_pd(_mm256_mul_pd(two, k21), d1),
        ));
        let ld_ = neg(_mm256_add_pd(
            _mm256_mul_pd(r0, set!(qd[0])),
            _mm256_mul_pd(r1, set!(qd[1])),
        ));
        st!(ldot, i, ld_);
        let ldt = ld!(lam_dot, i);
        let dl = _mm256_sub_pd(l, _mm256_add_pd(ld!(lam, i), _mm256_mul_pd(ldt, set!(dt))));
        let dv = _mm256_sub_pd(ld_, ldt);
        let fh = ld!(force_hill, i);
        let fi = if imp {
            let kk = _mm256_mul_pd(set!(z.stiffness_per_force), _mm256_max_pd(fh, zero));
            let t = _mm256_add_pd(
                fh,
                _mm256_mul_pd(
                    kk,
                    _mm256_add_pd(dl, _mm256_mul_pd(set!(z.damping_per_stiffness), dv)),
                ),
            );
            _mm256_max_pd(t, zero)
        } else {
            fh
        };
        st!(force, i, fi);
        let mut t0 = [0.0; 4];
        let mut t1 = [0.0; 4];
        _mm256_storeu_pd(t0.as_mut_ptr(), _mm256_mul_pd(r0, fi));
        _mm256_storeu_pd(t1.as_mut_ptr(), _mm256_mul_pd(r1, fi));
        for l in 0..4 {
            tau[0] += t0[l];
            tau[1] += t1[l];
        }
        if let Some(e) = stretch.as_deref_mut() {
            st!(
                e,
                i,
                _mm256_div_pd(_mm256_add_pd(dl, _mm256_mul_pd(set!(w), dv)), lb!(5))
            );
        }
        i += 4;
    }
    // The last muscles (fewer than four): the same pipeline one muscle at a time.
    let (p, lceopt) = (inp.paths, &k.lceopt);
    let (a0, c10, c11, c20, c21, o0, o1) = (
        &p.a0,
        &p.c1[0],
        &p.c1[1],
        &p.c2[0],
        &p.c2[1],
        &p.offset[0],
        &p.offset[1],
    );
    for j in n4..n {
        let u = u_neural[j];
        a_hat[j] = u + (a_hat[j] - u) * decay_hat[j];
        if let Some((z, a_cmd, sa, sb, ss, la, lb, ls)) = lerp {
            let e_s = sa[j] + ss * (sb[j] - sa[j]);
            let e_l = la[j] + ls * (lb[j] - la[j]);
            exc[j] = (u + reflex_excitation(z, a_cmd[j], e_s, e_l)).clamp(0.0, 1.0);
        } else if clip {
            exc[j] = u.clamp(0.0, 1.0);
        }
        decay_scalar(k.c1[j], k.c2[j], exc[j], h, &mut decay[j], &mut decay_u[j]);
        let e = exc[j];
        act[j] = e + (act[j] - e) * decay[j];
        guess[j] = 2.0 * x[j] - x_prev[j];
        let d0 = q[0] - o0[j];
        let d1 = q[1] - o1[j];
        let l = a0[j] + (c10[j] + c20[j] * d0) * d0 + (c11[j] + c21[j] * d1) * d1;
        len[j] = l;
        let s = Balance {
            c: &consts[j],
            af: act[j] * fce[j],
            l_mtu: l,
            x_prev: x[j],
            inv_h,
            v_fixed: 0.0,
            tol: NEWTON_TOL,
            max_it: NEWTON_MAX,
        }
        .solve(guess[j]);
        iterations += s.iterations as u64;
        x_new[j] = s.x;
        force_hill[j] = s.force_n;
        vfib[j] = (s.x - x[j]) / h;
        let r0 = -(c10[j] + 2.0 * c20[j] * (q[0] - o0[j]));
        let r1 = -(c11[j] + 2.0 * c21[j] * (q[1] - o1[j]));
        let ld_ = -(r0 * qd[0] + r1 * qd[1]);
        ldot[j] = ld_;
        let dl = l - (lam[j] + lam_dot[j] * dt);
        let dv = ld_ - lam_dot[j];
        let fh = s.force_n;
        let fi = if imp {
            muscle_force(&z, fh, dl, dv)
        } else {
            fh
        };
        force[j] = fi;
        tau[0] += r0 * fi;
        tau[1] += r1 * fi;
        if let Some(e) = stretch.as_deref_mut() {
            e[j] = (dl + w * dv) / lceopt[j];
        }
    }
    (iterations, tau)
}

/// The rest of the solve of a fibre the vector first iteration left unfinished, as
/// [`Balance::decide`] and then [`Balance::iterate`] go on with it: constants `c`, activation
/// times contractile scale `af`, musculotendon length `l_mtu` (m), previous fibre length
/// `x_prev` and warm start `guess` (L_CEopt); `first` = the first iteration's residual, its
/// slope, the tendon force and its slope.
#[inline(never)]
fn finish_lane(
    c: &MuscleConsts,
    af: f64,
    l_mtu: f64,
    x_prev: f64,
    guess: f64,
    inv_h: f64,
    first: [f64; 4],
) -> FibreSolve {
    let b = Balance {
        c,
        af,
        l_mtu,
        x_prev,
        inv_h,
        v_fixed: 0.0,
        tol: NEWTON_TOL,
        max_it: NEWTON_MAX,
    };
    let mut st = NewtonState::start(c, guess);
    let [r, dr, f4, df4] = first;
    if let Some(s) = b.decide(&mut st, r, dr, f4, df4) {
        return s;
    }
    loop {
        if let Some(s) = b.iterate(&mut st) {
            return s;
        }
    }
}
