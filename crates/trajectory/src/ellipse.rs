//! Arc-length parameterisation of an ellipse.
//!
//! Local frame: major axis along x. The parametric point is q(θ) = (a cos θ, b sin θ); the
//! arc length s(θ) = ∫ g, g(θ) = |q'(θ)| = sqrt(a² sin²θ + b² cos²θ), has no closed-form
//! inverse. At construction s(θ) is integrated (8-point Gauss-Legendre on a fine θ grid) and
//! θ is solved by Newton at N + 1 equally spaced arc lengths, storing θ, dθ/ds = 1/g and
//! d²θ/ds² = -g'/g³ there. Evaluation interpolates θ(s) with a quintic Hermite on the
//! node interval (error ~1e-14 rad for N = 2048 at e = 0.94), then takes position, velocity
//! (speed × unit tangent) and acceleration (q'' θ'² + q' θ'') exactly at that θ.

use std::f64::consts::TAU;
use std::sync::{Arc, Mutex, OnceLock};

/// Number of arc-length intervals of the table.
const N_NODES: usize = 2048;
/// Number of θ intervals of the arc-length integration.
const N_THETA: usize = 2048;

/// Gauss-Legendre nodes and weights on [-1, 1], 8 points (Abramowitz & Stegun, table 25.4).
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Tables kept per process, keyed by the bits of (a, e), oldest first.
const CACHED_TABLES: usize = 8;
type TableCache = Mutex<Vec<((u64, u64), Ellipse)>>;
static TABLES: OnceLock<TableCache> = OnceLock::new();

/// An ellipse with its arc-length table (shared between clones).
#[derive(Debug, Clone)]
pub struct Ellipse {
    a: f64,
    b: f64,
    perimeter: f64,
    ds: f64,
    /// (θ, dθ/ds, d²θ/ds²) at s_k = k ds, k = 0..=N.
    nodes: Arc<[[f64; 3]]>,
}

impl Ellipse {
    /// Ellipse with semi-major axis `a` (m) and eccentricity `e` (0 <= e < 1), checked by the
    /// caller. The table is a pure function of (a, e) and costs ~10^7 instructions, about
    /// what 400 steps of a trial cost: the last few are kept per process and shared (every
    /// trial of an experiment, and every instance in an FMU's process, uses the same one).
    pub fn new(a: f64, e: f64) -> Ellipse {
        let key = (a.to_bits(), e.to_bits());
        let cache = TABLES.get_or_init(Default::default);
        // A poisoned lock only means another thread panicked mid-lookup: the Vec is intact.
        let mut tables = cache.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((_, el)) = tables.iter().find(|(k, _)| *k == key) {
            return el.clone();
        }
        let el = Self::compute(a, e);
        if tables.len() == CACHED_TABLES {
            tables.remove(0);
        }
        tables.push((key, el.clone()));
        el
    }

    fn compute(a: f64, e: f64) -> Ellipse {
        let b = a * (1.0 - e * e).sqrt();
        let g = |th: f64| {
            let (s, c) = th.sin_cos();
            (a * a * s * s + b * b * c * c).sqrt()
        };
        let gl = |t0: f64, t1: f64| {
            let (m, h) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
            let mut sum = 0.0;
            for i in 0..4 {
                sum += GL_W[i] * (g(m - h * GL_X[i]) + g(m + h * GL_X[i]));
            }
            sum * h
        };
        let dth = TAU / N_THETA as f64;
        let mut cum = Vec::with_capacity(N_THETA + 1);
        cum.push(0.0);
        for j in 0..N_THETA {
            let next = cum[j] + gl(j as f64 * dth, (j + 1) as f64 * dth);
            cum.push(next);
        }
        let perimeter = cum[N_THETA];
        let ds = perimeter / N_NODES as f64;
        let mut nodes = Vec::with_capacity(N_NODES + 1);
        let mut j = 0;
        for k in 0..=N_NODES {
            let s = k as f64 * ds;
            let th = if k == 0 {
                0.0
            } else if k == N_NODES {
                TAU
            } else {
                while j + 1 < N_THETA && cum[j + 1] <= s {
                    j += 1;
                }
                let t0 = j as f64 * dth;
                let mut th = t0 + (s - cum[j]) / g(t0);
                for _ in 0..50 {
                    let f = cum[j] + gl(t0, th) - s;
                    let step = f / g(th);
                    th -= step;
                    // Converged to rounding: steps of an ulp or two (an absolute 1e-16 is
                    // below one ulp of theta > 0.5 and never reached, which ran all 50
                    // iterations and made the table cost ~7 ms).
                    if step.abs() <= 4.0 * f64::EPSILON * th.abs().max(1.0) {
                        break;
                    }
                }
                th
            };
            let (sn, cs) = th.sin_cos();
            let gv = g(th);
            let dg = (a * a - b * b) * sn * cs / gv;
            nodes.push([th, 1.0 / gv, -dg / (gv * gv * gv)]);
        }
        Ellipse {
            a,
            b,
            perimeter,
            ds,
            nodes: nodes.into(),
        }
    }

    /// Perimeter (m).
    pub fn perimeter(&self) -> f64 {
        self.perimeter
    }

    /// Semi-minor axis (m).
    pub fn semi_minor(&self) -> f64 {
        self.b
    }

    /// Parametric angle θ at the arc length `phase × perimeter` (phase in [0, 1)).
    #[inline]
    pub fn theta(&self, phase: f64) -> f64 {
        let u = phase * N_NODES as f64;
        // the signed conversion is one instruction, the unsigned one a sequence; the same
        // index for every u (NaN and negatives give 0)
        let k = (u as i64).clamp(0, N_NODES as i64 - 1) as usize;
        let t = u - k as f64;
        let [y0, d0, c0] = self.nodes[k];
        let [y1, d1, c1] = self.nodes[k + 1];
        let (h, h2) = (self.ds, self.ds * self.ds);
        let t2 = t * t;
        let t3 = t2 * t;
        let t4 = t3 * t;
        let t5 = t4 * t;
        let h00 = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5;
        let h10 = t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5;
        let h20 = 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5);
        let h01 = 10.0 * t3 - 15.0 * t4 + 6.0 * t5;
        let h11 = -4.0 * t3 + 7.0 * t4 - 3.0 * t5;
        let h21 = 0.5 * (t3 - 2.0 * t4 + t5);
        y0 * h00 + h * d0 * h10 + h2 * c0 * h20 + y1 * h01 + h * d1 * h11 + h2 * c1 * h21
    }

    /// Position, velocity and acceleration in the local frame (major axis along x) at `phase`
    /// for travel at `speed` (m/s); `sign` -1 mirrors the direction of travel.
    #[inline]
    pub fn local(&self, phase: f64, speed: f64, sign: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let th = self.theta(phase);
        let (sn, cs) = th.sin_cos();
        let (a, b) = (self.a, self.b * sign);
        let q = [a * cs, b * sn];
        let dq = [-a * sn, b * cs];
        let ddq = [-a * cs, -b * sn];
        let g2 = dq[0] * dq[0] + dq[1] * dq[1];
        let g = g2.sqrt();
        let inv_g = 1.0 / g;
        // d²q/ds² = q'' θ'² + q' θ'', θ' = 1/g, θ'' = -g'/g³, g' = (q'·q'')/g.
        let dg = (dq[0] * ddq[0] + dq[1] * ddq[1]) * inv_g;
        let th1 = inv_g;
        let th2 = -dg * inv_g * inv_g * inv_g;
        let v2 = speed * speed;
        (
            q,
            [speed * dq[0] * th1, speed * dq[1] * th1],
            [
                v2 * (ddq[0] * th1 * th1 + dq[0] * th2),
                v2 * (ddq[1] * th1 * th1 + dq[1] * th2),
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cached table is the one a fresh computation gives, bit for bit, and is shared; other
    /// parameters get their own table, also after the cache has cycled.
    #[test]
    fn cached_tables_equal_fresh_ones_and_are_keyed_by_both_parameters() {
        let fresh = Ellipse::compute(0.11, 0.94);
        let (a, b) = (Ellipse::new(0.11, 0.94), Ellipse::new(0.11, 0.94));
        assert!(Arc::ptr_eq(&a.nodes, &b.nodes));
        let bits =
            |e: &Ellipse| -> Vec<u64> { e.nodes.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&a), bits(&fresh));
        assert_eq!(a.perimeter.to_bits(), fresh.perimeter.to_bits());
        let other_e = Ellipse::new(0.11, 0.5);
        let other_a = Ellipse::new(0.12, 0.94);
        assert!(other_e.perimeter > a.perimeter && other_a.perimeter > a.perimeter);
        for k in 0..2 * CACHED_TABLES {
            let _ = Ellipse::new(0.05 + 0.001 * k as f64, 0.3);
        }
        assert_eq!(bits(&Ellipse::new(0.11, 0.94)), bits(&fresh));
        assert_eq!(
            Ellipse::new(0.11, 0.5).perimeter.to_bits(),
            Ellipse::compute(0.11, 0.5).perimeter.to_bits()
        );
    }
}
