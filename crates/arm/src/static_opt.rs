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
    /// Reserve weight relative to the mean squared column norm: W = 1 / (rel * mean |A_i|^2).
    /// Small = nearly hard torque constraint (default 1e-10: feasible torques to ~1e-9).
    pub reserve_rel: f64,
    pub max_iterations: u32,
}

impl Default for StaticOptimizer {
    fn default() -> Self {
        StaticOptimizer {
            y: [0.0; 2],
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

    /// Solve for the activations `a` (written into `a`, length n) given the columns
    /// `cols[i]` = torque (N m) per unit activation of muscle i, the wanted muscle torque `b`
    /// (N m) and bounds. Requires lb <= ub.
    pub fn solve(
        &mut self,
        cols: &[[f64; 2]],
        b: [f64; 2],
        lb: &[f64],
        ub: &[f64],
        a: &mut [f64],
    ) -> SoResult {
        let eps = self.epsilon(cols);
        let tol = 1e-12 * (1.0 + b[0].abs() + b[1].abs());
        let mut y = if self.y[0].is_finite() && self.y[1].is_finite() {
            self.y
        } else {
            [0.0; 2]
        };
        let mut it = 0;
        let mut converged = false;
        loop {
            // Residual G(y) - b and the generalised Hessian on the free set.
            let mut g = [eps * y[0] - b[0], eps * y[1] - b[1]];
            let mut h = [[eps, 0.0], [0.0, eps]];
            for (i, c) in cols.iter().enumerate() {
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
            if g[0].abs() + g[1].abs() <= tol {
                converged = true;
                break;
            }
            if it >= self.max_iterations {
                break;
            }
            it += 1;
            let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
            let d = [
                -(h[1][1] * g[0] - h[0][1] * g[1]) / det,
                -(h[0][0] * g[1] - h[1][0] * g[0]) / det,
            ];
            let slope = g[0] * d[0] + g[1] * d[1];
            let f0 = Self::objective(cols, lb, ub, b, eps, y);
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..40 {
                let yt = [y[0] + t * d[0], y[1] + t * d[1]];
                if Self::objective(cols, lb, ub, b, eps, yt) <= f0 + 1e-4 * t * slope {
                    y = yt;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                // Fall back to a gradient step of length 1/L, L = sum |A_i|^2 + eps (a Lipschitz
                // bound of the dual gradient): it always decreases the dual objective.
                let l: f64 = cols.iter().map(|c| c[0] * c[0] + c[1] * c[1]).sum::<f64>() + eps;
                let yt = [y[0] - g[0] / l, y[1] - g[1] / l];
                if Self::objective(cols, lb, ub, b, eps, yt) >= f0 {
                    // No decrease possible at double precision: y is optimal to rounding.
                    converged = true;
                    break;
                }
                y = yt;
            }
        }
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
