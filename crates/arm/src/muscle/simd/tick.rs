//! The per-muscle part of a control tick before the static optimisation, as one AVX2 pass
//! over four muscles at a time: the plan's paths (planned lengths, their rates and moment arms
//! at the feed-forward posture, lengths now), the planned forces ([`super::planned4`]), the
//! optimisation's columns and bounds, and the passive torques summed in the muscles' order.
//!
//! The arithmetic is that of the separate loops (`plan_paths`, `planned_forces`, `columns`
//! and the torque sum in `VirtualArm::control_tick`, which remain the scalar path), operation
//! for operation; muscles past the last multiple of four run the same steps in scalar code.

use super::super::{planned_scalar, MuscleConsts, MuscleSoa, Plan};
use super::{neg, planned4};
use crate::path::PathSoa;
use std::arch::x86_64::*;

/// What the pass reads: the muscles' constants and paths, the feed-forward posture (rad), its
/// joint velocities (rad/s) and the posture now (rad), the fibre lengths (L_CEopt), the
/// contractile scales and the co-contraction floor (the activations' lower bound).
pub(crate) struct TickIn<'a> {
    pub soa: &'a MuscleSoa,
    pub consts: &'a [MuscleConsts],
    pub paths: &'a PathSoa,
    pub q: [[f64; 2]; 3],
    pub x: &'a [f64],
    pub fce_scale: &'a [f64],
    pub floor: f64,
}

/// What it writes: planned lengths (m) and rates (m/s), lengths now (m), active force per
/// unit activation and passive force (N), the columns (N m per unit activation) and bounds.
pub(crate) struct TickOut<'a> {
    pub lam: &'a mut [f64],
    pub lam_dot: &'a mut [f64],
    pub len: &'a mut [f64],
    pub fa: &'a mut [f64],
    pub fp: &'a mut [f64],
    pub cols: &'a mut [[f64; 2]],
    pub lb: &'a mut [f64],
    pub ub: &'a mut [f64],
}

/// The pass (see the module doc); returns the passive torques (N m) about the shoulder and
/// the elbow.
///
/// # Safety
/// The CPU must have AVX2 ([`super::available`]). Every array is sliced to the
/// `inp.soa.len()` muscles before the first load (a shorter one panics there).
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn tick(inp: &TickIn, o: TickOut) -> [f64; 2] {
    let k = inp.soa;
    let n = k.n;
    let p = inp.paths;
    let (a0, c10, c11, c20, c21, o0, o1) = (
        &p.a0[..n],
        &p.c1[0][..n],
        &p.c1[1][..n],
        &p.c2[0][..n],
        &p.c2[1][..n],
        &p.offset[0][..n],
        &p.offset[1][..n],
    );
    let (x, fce, consts) = (&inp.x[..n], &inp.fce_scale[..n], &inp.consts[..n]);
    let (lam, lam_dot, len) = (&mut o.lam[..n], &mut o.lam_dot[..n], &mut o.len[..n]);
    let (fa, fp, cols) = (&mut o.fa[..n], &mut o.fp[..n], &mut o.cols[..n]);
    let (lb, ub) = (&mut o.lb[..n], &mut o.ub[..n]);
    let [q_ff, qd_ff, q_now] = inp.q;
    let floor = inp.floor;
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
    let two = set!(2.0);
    let mut tau = [0.0f64; 2];
    let n4 = n / 4 * 4;
    let mut i = 0;
    while i < n4 {
        let (k10, k11, k20, k21) = (ld!(c10, i), ld!(c11, i), ld!(c20, i), ld!(c21, i));
        let (f0, f1, base) = (ld!(o0, i), ld!(o1, i), ld!(a0, i));
        // PathSoa::lengths at a posture (a macro: a closure would not inline here).
        macro_rules! length {
            ($q:expr) => {{
                let d0 = _mm256_sub_pd(set!($q[0]), f0);
                let d1 = _mm256_sub_pd(set!($q[1]), f1);
                _mm256_add_pd(
                    _mm256_add_pd(
                        base,
                        _mm256_mul_pd(_mm256_add_pd(k10, _mm256_mul_pd(k20, d0)), d0),
                    ),
                    _mm256_mul_pd(_mm256_add_pd(k11, _mm256_mul_pd(k21, d1)), d1),
                )
            }};
        }
        st!(lam, i, length!(q_ff));
        // PathSoa::moment_arms at the feed-forward posture.
        let r0 = neg(_mm256_add_pd(
            k10,
            _mm256_mul_pd(_mm256_mul_pd(two, k20), _mm256_sub_pd(set!(q_ff[0]), f0)),
        ));
        let r1 = neg(_mm256_add_pd(
            k11,
            _mm256_mul_pd(_mm256_mul_pd(two, k21), _mm256_sub_pd(set!(q_ff[1]), f1)),
        ));
        st!(len, i, length!(q_now));
        st!(
            lam_dot,
            i,
            neg(_mm256_add_pd(
                _mm256_mul_pd(r0, set!(qd_ff[0])),
                _mm256_mul_pd(r1, set!(qd_ff[1]))
            ))
        );
        let plan = Plan {
            x,
            len: &*len,
            lam: &*lam,
            lam_dot: &*lam_dot,
            fce_scale: fce,
        };
        if !planned4(k, i, &plan, fa, fp) {
            for j in i..i + 4 {
                (fa[j], fp[j]) = planned_scalar(&consts[j], &plan, j);
            }
        }
        // The columns [r0 fa, r1 fa] (interleaved), bounds, passive torques r fp.
        let (va, vp) = (ld!(fa, i), ld!(fp, i));
        let (col0, col1) = (_mm256_mul_pd(r0, va), _mm256_mul_pd(r1, va));
        let lo = _mm256_unpacklo_pd(col0, col1); // muscles i, i + 2
        let hi = _mm256_unpackhi_pd(col0, col1); // muscles i + 1, i + 3
        let dst = cols.as_mut_ptr().add(i) as *mut f64;
        _mm256_storeu_pd(dst, _mm256_permute2f128_pd::<0x20>(lo, hi));
        _mm256_storeu_pd(dst.add(4), _mm256_permute2f128_pd::<0x31>(lo, hi));
        st!(lb, i, set!(floor));
        st!(ub, i, set!(1.0));
        let mut t0 = [0.0; 4];
        let mut t1 = [0.0; 4];
        _mm256_storeu_pd(t0.as_mut_ptr(), _mm256_mul_pd(r0, vp));
        _mm256_storeu_pd(t1.as_mut_ptr(), _mm256_mul_pd(r1, vp));
        for l in 0..4 {
            tau[0] += t0[l];
            tau[1] += t1[l];
        }
        i += 4;
    }
    for j in n4..n {
        let length = |q: [f64; 2]| {
            let d0 = q[0] - o0[j];
            let d1 = q[1] - o1[j];
            a0[j] + (c10[j] + c20[j] * d0) * d0 + (c11[j] + c21[j] * d1) * d1
        };
        lam[j] = length(q_ff);
        let r0 = -(c10[j] + 2.0 * c20[j] * (q_ff[0] - o0[j]));
        let r1 = -(c11[j] + 2.0 * c21[j] * (q_ff[1] - o1[j]));
        len[j] = length(q_now);
        lam_dot[j] = -(r0 * qd_ff[0] + r1 * qd_ff[1]);
        let plan = Plan {
            x,
            len: &*len,
            lam: &*lam,
            lam_dot: &*lam_dot,
            fce_scale: fce,
        };
        (fa[j], fp[j]) = planned_scalar(&consts[j], &plan, j);
        cols[j] = [r0 * fa[j], r1 * fa[j]];
        lb[j] = floor;
        ub[j] = 1.0;
        tau[0] += r0 * fp[j];
        tau[1] += r1 * fp[j];
    }
    tau
}
