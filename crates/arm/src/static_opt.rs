//! Static optimisation: muscle activations minimising sum a_i^2 subject to muscle moments =
//! requested joint torques and lb_i <= a_i <= ub_i (OpenSim's criterion), with a heavily
//! weighted torque reserve so that an infeasible torque (a weak subject) degrades into least
//! squares on the torque error and reports the shortfall.
//!
//! Primal: min_a sum a_i^2 + W |b - A a|^2, lb <= a <= ub, A = [A_1 .. A_n] (2 x n, N m per
//! unit activation). Its KKT conditions are a_i = clip(A_i . y, lb_i, ub_i) with the dual
//! y = W (b - A a) in R^2, i.e. the 2-D monotone piecewise-linear equation
//! G(y) = sum_i A_i clip(A_i . y) + y / W = b: the gradient of a convex piecewise-quadratic
//! function. It is solved by an exact active-set (semismooth) Newton method with a backtracking
//! line search: once the active set is right the Newton step lands on the exact solution.
//! With two joints every iteration costs O(n) and a 2x2 solve; nothing allocates.

use crate::cpu::dispatch;
use serde::{Deserialize, Serialize};

/// Outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoResult {
    /// b - A a: the torque (N m) the muscles cannot make (the reserve's share).
    pub shortfall: [f64; 2],
    /// Newton iterations.
    pub iterations: u32,
    /// False when the iteration cap was hit (the activations are still within bounds).
    pub converged: bool,
}

/// The solver, holding its warm start (the last dual vector).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StaticOptimizer {
    y: [f64; 2],
    /// Per-muscle scratch of [`StaticOptimizer::solve`] (sized at the first solve).
    #[serde(skip)]
    work: Work,
    /// Reserve weight relative to the mean squared column norm: W = 1 / (rel * mean |A_i|^2).
    /// Small = nearly hard torque constraint (default 1e-10: feasible torques to ~1e-9).
    pub reserve_rel: f64,
    pub max_iterations: u32,
}

impl Default for StaticOptimizer {
    fn default() -> Self {
        StaticOptimizer {
            y: [0.0; 2],
            work: Work::default(),
            reserve_rel: 1e-10,
            max_iterations: 60,
        }
    }
}

#[inline]
fn clip(z: f64, lo: f64, hi: f64) -> f64 {
    z.max(lo).min(hi)
}

#[inline]
fn psi(z: f64, lo: f64, hi: f64) -> f64 {
    if z < lo {
        lo * z - 0.5 * lo * lo
    } else if z > hi {
        hi * z - 0.5 * hi * hi
    } else {
        0.5 * z * z
    }
}

impl StaticOptimizer {
    /// The reserve's regularisation eps = 1 / W for these columns.
    pub fn epsilon(&self, cols: &[[f64; 2]]) -> f64 {
        let s: f64 =
            cols.iter().map(|c| c[0] * c[0] + c[1] * c[1]).sum::<f64>() / cols.len().max(1) as f64;
        (self.reserve_rel * s).max(1e-300)
    }

    /// Forget the warm start.
    pub fn reset(&mut self) {
        self.y = [0.0; 2];
    }

    /// Solve for the activations `a` (written into `a`, length n) given the columns
    /// `cols[i]` = torque (N m) per unit activation of muscle i, the wanted muscle torque `b`
    /// (N m) and bounds. Requires lb <= ub.
    ///
    /// The per-muscle arithmetic runs in vector passes over arrays and only the sums run one
    /// muscle at a time, in the muscles' order, so the result is [`Self::solve_reference`]'s
    /// bit for bit. (A muscle off the free set adds +0.0 to the Hessian sums instead of
    /// nothing: the same value, since those sums are never -0.0.)
    pub fn solve(
        &mut self,
        cols: &[[f64; 2]],
        b: [f64; 2],
        lb: &[f64],
        ub: &[f64],
        a: &mut [f64],
    ) -> SoResult {
        let n = cols.len();
        let (lb, ub, a) = (&lb[..n], &ub[..n], &mut a[..n]);
        let w = &mut self.work;
        w.resize(n);
        let k = &mut w.k;
        load(
            cols, &mut k.c0, &mut k.c1, &mut k.c00, &mut k.c01, &mut k.c11, &mut k.sq,
        );
        // epsilon(): the same sum of the same squares
        let sq_sum = w.k.sq.iter().sum::<f64>();
        let eps = (self.reserve_rel * (sq_sum / n.max(1) as f64)).max(1e-300);
        let tol = 1e-12 * (1.0 + b[0].abs() + b[1].abs());
        let y = if self.y[0].is_finite() && self.y[1].is_finite() {
            self.y
        } else {
            [0.0; 2]
        };
        // `a` and the products c_i a_i are left at the final y: the iteration ends right
        // after a residual pass there.
        let mut dual = ArrayDual {
            w,
            lb,
            ub,
            a,
            b,
            eps,
        };
        let (y, it, converged) = dual_newton(&mut dual, y, tol, self.max_iterations, sq_sum + eps);
        let w = dual.w;
        let mut made = [0.0; 2];
        for (p0, p1) in w.p0[..n].iter().zip(&w.p1[..n]) {
            made[0] += p0;
            made[1] += p1;
        }
        self.y = y;
        SoResult {
            shortfall: [b[0] - made[0], b[1] - made[1]],
            iterations: it,
            converged,
        }
    }

    fn objective(
        cols: &[[f64; 2]],
        lb: &[f64],
        ub: &[f64],
        b: [f64; 2],
        eps: f64,
        y: [f64; 2],
    ) -> f64 {
        let mut f = 0.5 * eps * (y[0] * y[0] + y[1] * y[1]) - b[0] * y[0] - b[1] * y[1];
        for (i, c) in cols.iter().enumerate() {
            f += psi(c[0] * y[0] + c[1] * y[1], lb[i], ub[i]);
        }
        f
    }

    /// [`StaticOptimizer::solve`] one muscle at a time, as first written: the reference its
    /// array passes reproduce bit for bit (tests/static_opt.rs).
    pub fn solve_reference(
        &mut self,
        cols: &[[f64; 2]],
        b: [f64; 2],
        lb: &[f64],
        ub: &[f64],
        a: &mut [f64],
    ) -> SoResult {
        let eps = self.epsilon(cols);
        let tol = 1e-12 * (1.0 + b[0].abs() + b[1].abs());
        let y = if self.y[0].is_finite() && self.y[1].is_finite() {
            self.y
        } else {
            [0.0; 2]
        };
        let lipschitz = cols.iter().map(|c| c[0] * c[0] + c[1] * c[1]).sum::<f64>() + eps;
        let mut dual = ReferenceDual {
            cols,
            lb,
            ub,
            b,
            eps,
        };
        let (y, it, converged) = dual_newton(&mut dual, y, tol, self.max_iterations, lipschitz);
        let mut made = [0.0; 2];
        for (i, c) in cols.iter().enumerate() {
            let ai = clip(c[0] * y[0] + c[1] * y[1], lb[i], ub[i]);
            a[i] = ai;
            made[0] += c[0] * ai;
            made[1] += c[1] * ai;
        }
        self.y = y;
        SoResult {
            shortfall: [b[0] - made[0], b[1] - made[1]],
            iterations: it,
            converged,
        }
    }
}

/// The dual problem of one solve, as [`dual_newton`] queries it.
trait Dual {
    /// The residual G(y) - b and the generalised Hessian on the free set at `y`.
    fn residual(&mut self, y: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]);
    /// The dual objective at `y`.
    fn objective(&mut self, y: [f64; 2]) -> f64;
}

/// Semismooth Newton on the dual from `y` with a backtracking (Armijo) line search, falling
/// back to a gradient step of length 1 / `lipschitz` (L = sum |A_i|^2 + eps, a Lipschitz
/// bound of the dual gradient, so that step always decreases the objective). Returns the
/// final y, the Newton iterations and whether the residual met `tol`. The last call on
/// `dual` is a residual at the returned y.
fn dual_newton(
    dual: &mut impl Dual,
    mut y: [f64; 2],
    tol: f64,
    max_iterations: u32,
    lipschitz: f64,
) -> ([f64; 2], u32, bool) {
    let mut it = 0;
    loop {
        let (g, h) = dual.residual(y);
        if g[0].abs() + g[1].abs() <= tol {
            return (y, it, true);
        }
        if it >= max_iterations {
            return (y, it, false);
        }
        it += 1;
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        let d = [
            -(h[1][1] * g[0] - h[0][1] * g[1]) / det,
            -(h[0][0] * g[1] - h[1][0] * g[0]) / det,
        ];
        let slope = g[0] * d[0] + g[1] * d[1];
        let f0 = dual.objective(y);
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            let yt = [y[0] + t * d[0], y[1] + t * d[1]];
            if dual.objective(yt) <= f0 + 1e-4 * t * slope {
                y = yt;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            let yt = [y[0] - g[0] / lipschitz, y[1] - g[1] / lipschitz];
            if dual.objective(yt) >= f0 {
                // No decrease possible at double precision: y is optimal to rounding.
                return (y, it, true);
            }
            y = yt;
        }
    }
}

/// [`StaticOptimizer::solve`]'s dual: vector passes over the column arrays; a residual pass
/// also leaves the clipped activations in `a` and the products c_i a_i in `w.p0`, `w.p1`.
struct ArrayDual<'a> {
    w: &'a mut Work,
    lb: &'a [f64],
    ub: &'a [f64],
    a: &'a mut [f64],
    b: [f64; 2],
    eps: f64,
}

impl Dual for ArrayDual<'_> {
    fn residual(&mut self, y: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
        let (w, n, eps, b) = (&mut *self.w, self.a.len(), self.eps, self.b);
        grad(
            &w.k.cols(self.lb, self.ub),
            y,
            self.a,
            &mut w.p0,
            &mut w.p1,
            &mut w.q00,
            &mut w.q01,
            &mut w.q11,
        );
        let mut g = [eps * y[0] - b[0], eps * y[1] - b[1]];
        let mut h = [[eps, 0.0], [0.0, eps]];
        let (p0, p1) = (&w.p0[..n], &w.p1[..n]);
        let (q00, q01, q11) = (&w.q00[..n], &w.q01[..n], &w.q11[..n]);
        for i in 0..n {
            g[0] += p0[i];
            g[1] += p1[i];
            h[0][0] += q00[i];
            h[0][1] += q01[i];
            h[1][1] += q11[i];
        }
        h[1][0] = h[0][1];
        (g, h)
    }
    fn objective(&mut self, y: [f64; 2]) -> f64 {
        self.w.objective(self.lb, self.ub, self.b, self.eps, y)
    }
}

/// [`StaticOptimizer::solve_reference`]'s dual: one muscle at a time.
struct ReferenceDual<'a> {
    cols: &'a [[f64; 2]],
    lb: &'a [f64],
    ub: &'a [f64],
    b: [f64; 2],
    eps: f64,
}

impl Dual for ReferenceDual<'_> {
    fn residual(&mut self, y: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
        let (eps, b, lb, ub) = (self.eps, self.b, self.lb, self.ub);
        let mut g = [eps * y[0] - b[0], eps * y[1] - b[1]];
        let mut h = [[eps, 0.0], [0.0, eps]];
        for (i, c) in self.cols.iter().enumerate() {
            let z = c[0] * y[0] + c[1] * y[1];
            let ai = clip(z, lb[i], ub[i]);
            g[0] += c[0] * ai;
            g[1] += c[1] * ai;
            // A muscle exactly at a bound counts as free: a valid element of the generalised
            // Jacobian, and it keeps the first step from y = 0 (every z = 0 = lb) finite.
            if z >= lb[i] && z <= ub[i] {
                h[0][0] += c[0] * c[0];
                h[0][1] += c[0] * c[1];
                h[1][1] += c[1] * c[1];
            }
        }
        h[1][0] = h[0][1];
        (g, h)
    }
    fn objective(&mut self, y: [f64; 2]) -> f64 {
        StaticOptimizer::objective(self.cols, self.lb, self.ub, self.b, self.eps, y)
    }
}

/// The columns split into arrays, their products, and the per-pass results (one value per
/// muscle each).
#[derive(Debug, Clone, Default)]
struct Work {
    k: Columns,
    p0: Vec<f64>,
    p1: Vec<f64>,
    q00: Vec<f64>,
    q01: Vec<f64>,
    q11: Vec<f64>,
    psi: Vec<f64>,
}

/// The columns as arrays and their products.
#[derive(Debug, Clone, Default)]
struct Columns {
    c0: Vec<f64>,
    c1: Vec<f64>,
    c00: Vec<f64>,
    c01: Vec<f64>,
    c11: Vec<f64>,
    sq: Vec<f64>,
}

impl Columns {
    fn cols<'a>(&'a self, lb: &'a [f64], ub: &'a [f64]) -> ColsRef<'a> {
        ColsRef {
            c0: &self.c0,
            c1: &self.c1,
            c00: &self.c00,
            c01: &self.c01,
            c11: &self.c11,
            lb,
            ub,
        }
    }
}

/// What a gradient or objective pass reads.
struct ColsRef<'a> {
    c0: &'a [f64],
    c1: &'a [f64],
    c00: &'a [f64],
    c01: &'a [f64],
    c11: &'a [f64],
    lb: &'a [f64],
    ub: &'a [f64],
}

impl Work {
    /// n values in every array (allocates only when n changes).
    fn resize(&mut self, n: usize) {
        for v in [
            &mut self.k.c0,
            &mut self.k.c1,
            &mut self.k.c00,
            &mut self.k.c01,
            &mut self.k.c11,
            &mut self.k.sq,
            &mut self.p0,
            &mut self.p1,
            &mut self.q00,
            &mut self.q01,
            &mut self.q11,
            &mut self.psi,
        ] {
            v.resize(n, 0.0);
        }
    }

    /// [`StaticOptimizer::objective`]: the terms in a vector pass, summed in order.
    fn objective(&mut self, lb: &[f64], ub: &[f64], b: [f64; 2], eps: f64, y: [f64; 2]) -> f64 {
        psi_pass(&self.k.cols(lb, ub), y, &mut self.psi);
        let mut f = 0.5 * eps * (y[0] * y[0] + y[1] * y[1]) - b[0] * y[0] - b[1] * y[1];
        for p in &self.psi {
            f += p;
        }
        f
    }
}

dispatch!(
    /// The columns as arrays and their products c0^2, c0 c1, c1^2 and c0^2 + c1^2.
    load => load_body(
        cols: &[[f64; 2]],
        c0: &mut [f64],
        c1: &mut [f64],
        c00: &mut [f64],
        c01: &mut [f64],
        c11: &mut [f64],
        sq: &mut [f64],
    )
);

#[inline(always)]
fn load_body(
    cols: &[[f64; 2]],
    c0: &mut [f64],
    c1: &mut [f64],
    c00: &mut [f64],
    c01: &mut [f64],
    c11: &mut [f64],
    sq: &mut [f64],
) {
    let n = cols.len();
    let (c0, c1, c00, c01, c11, sq) = (
        &mut c0[..n],
        &mut c1[..n],
        &mut c00[..n],
        &mut c01[..n],
        &mut c11[..n],
        &mut sq[..n],
    );
    for i in 0..n {
        let c = cols[i];
        c0[i] = c[0];
        c1[i] = c[1];
        c00[i] = c[0] * c[0];
        c01[i] = c[0] * c[1];
        c11[i] = c[1] * c[1];
        sq[i] = c[0] * c[0] + c[1] * c[1];
    }
}

dispatch!(
    /// One muscle at a time of the gradient loop, without the sums: the clipped activation
    /// into `a`, its moments `p0`, `p1`, and the Hessian terms `q..` of the free muscles (+0.0
    /// for the others).
    grad => grad_body(
        c: &ColsRef,
        y: [f64; 2],
        a: &mut [f64],
        p0: &mut [f64],
        p1: &mut [f64],
        q00: &mut [f64],
        q01: &mut [f64],
        q11: &mut [f64],
    )
);

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn grad_body(
    c: &ColsRef,
    y: [f64; 2],
    a: &mut [f64],
    p0: &mut [f64],
    p1: &mut [f64],
    q00: &mut [f64],
    q01: &mut [f64],
    q11: &mut [f64],
) {
    let n = c.c0.len();
    let (c0, c1, c00, c01, c11) = (
        &c.c0[..n],
        &c.c1[..n],
        &c.c00[..n],
        &c.c01[..n],
        &c.c11[..n],
    );
    let (lb, ub, a) = (&c.lb[..n], &c.ub[..n], &mut a[..n]);
    let (p0, p1, q00, q01, q11) = (
        &mut p0[..n],
        &mut p1[..n],
        &mut q00[..n],
        &mut q01[..n],
        &mut q11[..n],
    );
    for i in 0..n {
        let z = c0[i] * y[0] + c1[i] * y[1];
        let ai = clip(z, lb[i], ub[i]);
        a[i] = ai;
        p0[i] = c0[i] * ai;
        p1[i] = c1[i] * ai;
        let free = z >= lb[i] && z <= ub[i];
        q00[i] = if free { c00[i] } else { 0.0 };
        q01[i] = if free { c01[i] } else { 0.0 };
        q11[i] = if free { c11[i] } else { 0.0 };
    }
}

dispatch!(
    /// The objective's per-muscle terms psi(A_i . y) into `out`.
    psi_pass => psi_body(c: &ColsRef, y: [f64; 2], out: &mut [f64]));

#[inline(always)]
fn psi_body(c: &ColsRef, y: [f64; 2], out: &mut [f64]) {
    let n = c.c0.len();
    let (c0, c1, lb, ub, out) = (
        &c.c0[..n],
        &c.c1[..n],
        &c.lb[..n],
        &c.ub[..n],
        &mut out[..n],
    );
    for i in 0..n {
        out[i] = psi(c0[i] * y[0] + c1[i] * y[1], lb[i], ub[i]);
    }
}
