//! Isometric strength of a model at a posture: the clinical measure weakness (eq 7) lowers.

use crate::model::ArmModel;
use crate::muscle;
use crate::static_opt::StaticOptimizer;

/// The largest isometric force (N) the hand can push with along the unit direction `dir`
/// (table frame) at posture `q` (rad), every muscle between rest and full activation, its
/// contractile force scaled by `mu` (eq 7). Each muscle's tendon force at rest and at full
/// activation comes from its isometric force balance at the posture's musculotendon length;
/// the best recruitment is found by bisection on the force with the static optimisation's
/// feasibility (a torque the muscles can make leaves no shortfall).
pub fn max_isometric_endpoint_force(model: &ArmModel, mu: f64, q: [f64; 2], dir: [f64; 2]) -> f64 {
    let n = model.len();
    let mut cols = vec![[0.0; 2]; n];
    let mut base = [0.0; 2];
    for i in 0..n {
        let c = &model.consts[i];
        let l = model.paths[i].length(q);
        let rest = muscle::equilibrium_fibre_length(c, 0.0, mu, l, 0.0).force_n;
        let full = muscle::equilibrium_fibre_length(c, 1.0, mu, l, 0.0).force_n;
        let r = model.paths[i].moment_arms(q);
        cols[i] = [r[0] * (full - rest), r[1] * (full - rest)];
        base[0] += r[0] * rest;
        base[1] += r[1] * rest;
    }
    // Joint torque that holds a hand force f against an examiner: tau = -J^T (-f) = J^T f.
    let jt = model.skeleton.hand_force_torques(q, dir);
    let (lb, ub) = (vec![0.0; n], vec![1.0; n]);
    let mut a = vec![0.0; n];
    let mut so = StaticOptimizer::default();
    so.reserve_rel = 1e-12;
    let hi0: f64 = cols.iter().map(|c| c[0].abs() + c[1].abs()).sum::<f64>()
        / (jt[0].abs() + jt[1].abs()).max(1e-9);
    let feasible = |so: &mut StaticOptimizer, a: &mut [f64], lam: f64| {
        let b = [lam * jt[0] - base[0], lam * jt[1] - base[1]];
        so.reset();
        let r = so.solve(&cols, b, &lb, &ub, a);
        r.shortfall[0].abs() + r.shortfall[1].abs() <= 1e-7 * (1.0 + b[0].abs() + b[1].abs())
    };
    let (mut lo, mut hi) = (0.0, hi0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if feasible(&mut so, &mut a, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}
