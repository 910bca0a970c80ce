//! The paper's tracking task as the arm's own reference harness: the ellipse traversed at
//! constant speed, a free-moving-load (FML) stand-in for the robot, and the two error metrics.
//! (The product's trajectory and robot live in pulsr-trajectory and pulsr-robot; these exist
//! so the arm can be calibrated and tested on its own.)

use crate::arm::{Target, VirtualArm};

/// An ellipse traversed at constant speed (arc-length parameterised), counter-clockwise seen
/// from above, starting at the point nearest the subject (min y).
#[derive(Debug, Clone)]
pub struct Ellipse {
    /// Centre (m, table frame).
    pub centre: [f64; 2],
    /// Semi-axis along y (m) (the paper: 0.11, the major axis pointing away from the subject).
    pub semi_y: f64,
    /// Semi-axis along x (m).
    pub semi_x: f64,
    /// Lap time (s).
    pub period: f64,
    theta: Vec<f64>,
    arc: Vec<f64>,
}

const N_TABLE: usize = 4096;

impl Ellipse {
    /// The paper's ellipse: eccentricity 0.94, semi-major axis 0.11 m along y, lap 5 s.
    pub fn paper(centre: [f64; 2]) -> Ellipse {
        let a = 0.11;
        Ellipse::new(centre, a, a * (1.0f64 - 0.94 * 0.94).sqrt(), 5.0)
    }

    /// An ellipse with the given semi-axes (m) and lap time (s).
    pub fn new(centre: [f64; 2], semi_y: f64, semi_x: f64, period: f64) -> Ellipse {
        let mut theta = Vec::with_capacity(N_TABLE + 1);
        let mut arc = Vec::with_capacity(N_TABLE + 1);
        let t0 = -std::f64::consts::FRAC_PI_2;
        let speed =
            |t: f64| (semi_x * semi_x * t.sin().powi(2) + semi_y * semi_y * t.cos().powi(2)).sqrt();
        let dt = 2.0 * std::f64::consts::PI / N_TABLE as f64;
        let mut s = 0.0;
        for k in 0..=N_TABLE {
            let t = t0 + k as f64 * dt;
            if k > 0 {
                // Simpson on each interval.
                s += dt / 6.0 * (speed(t - dt) + 4.0 * speed(t - 0.5 * dt) + speed(t));
            }
            theta.push(t);
            arc.push(s);
        }
        Ellipse {
            centre,
            semi_y,
            semi_x,
            period,
            theta,
            arc,
        }
    }

    /// Perimeter (m).
    pub fn perimeter(&self) -> f64 {
        self.arc[N_TABLE]
    }

    fn point(&self, t: f64) -> [f64; 2] {
        [
            self.centre[0] + self.semi_x * t.cos(),
            self.centre[1] + self.semi_y * t.sin(),
        ]
    }

    /// Target position, velocity and acceleration at time `time` (s) from the start.
    pub fn target(&self, time: f64) -> Target {
        let l = self.perimeter();
        let v = l / self.period;
        let s = (v * time).rem_euclid(l);
        let k = match self
            .arc
            .binary_search_by(|a| a.partial_cmp(&s).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(k) => k,
            Err(k) => k.max(1) - 1,
        }
        .min(N_TABLE - 1);
        let (a, b) = (self.semi_x, self.semi_y);
        let sp = |t: f64| (a * a * t.sin().powi(2) + b * b * t.cos().powi(2)).sqrt();
        let mut t = self.theta[k] + (s - self.arc[k]) / sp(self.theta[k]);
        // Newton on s(theta) = s with the table as the start.
        for _ in 0..2 {
            let mut sk = self.arc[k];
            let (t0, n) = (self.theta[k], 2);
            let h = (t - t0) / n as f64;
            for j in 0..n {
                let x = t0 + j as f64 * h;
                sk += h / 6.0 * (sp(x) + 4.0 * sp(x + 0.5 * h) + sp(x + h));
            }
            t -= (sk - s) / sp(t);
        }
        let (st, ct) = t.sin_cos();
        let d1 = [-a * st, b * ct];
        let d2 = [-a * ct, -b * st];
        let g = sp(t);
        let td = v / g;
        // d|r'|/dtheta = (r' . r'') / |r'|, so theta_dd = -v (r'.r'') / |r'|^3 * theta_d
        let tdd = -(d1[0] * d2[0] + d1[1] * d2[1]) / (g * g) * td * td;
        Target {
            pos: self.point(t),
            vel: [d1[0] * td, d1[1] * td],
            acc: [d2[0] * td * td + d1[0] * tdd, d2[1] * td * td + d1[1] * tdd],
        }
    }

    /// Distance (m) from a point to the ellipse: nearest table vertex by a coarse scan, then the
    /// nearest point on the dense polyline around it (chord error below 1e-7 m).
    pub fn path_distance(&self, p: [f64; 2]) -> f64 {
        const COARSE: usize = 32;
        let d2 = |k: usize| {
            let c = self.point(self.theta[k % N_TABLE]);
            (c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)
        };
        let mut kbest = 0;
        for k in (0..N_TABLE).step_by(COARSE) {
            if d2(k) < d2(kbest) {
                kbest = k;
            }
        }
        let mut best = f64::INFINITY;
        for j in 0..4 * COARSE {
            let k = (kbest + N_TABLE - 2 * COARSE + j) % N_TABLE;
            let a = self.point(self.theta[k]);
            let b = self.point(self.theta[k + 1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let w = [p[0] - a[0], p[1] - a[1]];
            let s = ((w[0] * d[0] + w[1] * d[1]) / (d[0] * d[0] + d[1] * d[1])).clamp(0.0, 1.0);
            best = best.min((w[0] - s * d[0]).powi(2) + (w[1] - s * d[1]).powi(2));
        }
        best.sqrt()
    }
}

/// A free-moving load in the robot's place (paper FML mode): a point mass in a viscous medium
/// (1.5 kg, 30 N s/m), coupled to the hand by a strap spring-damper. It is stepped after the
/// arm and returns the mean strap force over its step (action = reaction, FINDINGS.md).
#[derive(Debug, Clone)]
pub struct FmlLoad {
    pub mass: f64,
    pub damping: f64,
    pub strap_stiffness: f64,
    pub strap_damping: f64,
    pub pos: [f64; 2],
    pub vel: [f64; 2],
    pub substeps: usize,
}

impl FmlLoad {
    /// The paper's FML load (1.5 kg, 30 N s/m) on a 3000 N/m, 20 N s/m strap, at rest on the hand.
    pub fn paper(hand: [f64; 2], hand_vel: [f64; 2]) -> FmlLoad {
        FmlLoad {
            mass: 1.5,
            damping: 30.0,
            strap_stiffness: 3000.0,
            strap_damping: 20.0,
            pos: hand,
            vel: hand_vel,
            substeps: 10,
        }
    }

    /// Advance by `h` with the hand moving at constant velocity from `hand`; returns the mean
    /// force (N) on the hand over the step.
    pub fn step(&mut self, hand: [f64; 2], hand_vel: [f64; 2], h: f64) -> [f64; 2] {
        let dt = h / self.substeps as f64;
        let mut imp = [0.0; 2];
        for k in 0..self.substeps {
            let tau = k as f64 * dt;
            for j in 0..2 {
                let xh = hand[j] + hand_vel[j] * tau;
                let fs = self.strap_stiffness * (xh - self.pos[j])
                    + self.strap_damping * (hand_vel[j] - self.vel[j]);
                let acc = (fs - self.damping * self.vel[j]) / self.mass;
                self.vel[j] += dt * acc;
                self.pos[j] += dt * self.vel[j];
                imp[j] -= fs * dt;
            }
        }
        [imp[0] / h, imp[1] / h]
    }
}

/// Errors of one trial (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialErrors {
    /// Time-aligned RMSE: sqrt(mean |hand(t) - target(t)|^2).
    pub rmse: f64,
    /// Path error: RMS distance to the nearest point of the path.
    pub path_rmse: f64,
    /// Largest time-aligned error.
    pub max_error: f64,
    /// Mean offset of the hand from the target.
    pub hand: Vec2Stats,
}

/// Mean hand position offset over a trial (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec2Stats {
    pub mean_dx: f64,
    pub mean_dy: f64,
}

/// Run the arm on an ellipse for `duration` seconds at communication step `h`, alone
/// (`load` None: zero interaction force) or with the FML load; errors are taken after
/// `skip` seconds. Calls `each(arm, target)` after every step.
pub fn run_trial(
    arm: &mut VirtualArm,
    ellipse: &Ellipse,
    duration: f64,
    h: f64,
    with_load: bool,
    skip: f64,
    mut each: impl FnMut(&VirtualArm, &Target),
) -> TrialErrors {
    let tg0 = ellipse.target(0.0);
    arm.initialize(0.0, tg0, [0.0; 2], 0.0);
    let mut load = if with_load {
        Some(FmlLoad::paper(arm.hand(), arm.hand_velocity()))
    } else {
        None
    };
    let mut f = [0.0; 2];
    let steps = (duration / h).round() as usize;
    let (mut se, mut sp, mut mx, mut n) = (0.0, 0.0, 0.0f64, 0usize);
    let (mut dx, mut dy) = (0.0, 0.0);
    for k in 0..steps {
        let t = k as f64 * h;
        arm.set_inputs(ellipse.target(t), f, 0.0);
        arm.step(h);
        if let Some(l) = load.as_mut() {
            f = l.step(arm.hand(), arm.hand_velocity(), h);
        }
        let tg = ellipse.target(t + h);
        each(arm, &tg);
        if t + h > skip {
            let p = arm.hand();
            let e2 = (p[0] - tg.pos[0]).powi(2) + (p[1] - tg.pos[1]).powi(2);
            se += e2;
            mx = mx.max(e2.sqrt());
            let d = ellipse.path_distance(p);
            sp += d * d;
            dx += p[0] - tg.pos[0];
            dy += p[1] - tg.pos[1];
            n += 1;
        }
    }
    let n = n.max(1) as f64;
    TrialErrors {
        rmse: (se / n).sqrt(),
        path_rmse: (sp / n).sqrt(),
        max_error: mx,
        hand: Vec2Stats {
            mean_dx: dx / n,
            mean_dy: dy / n,
        },
    }
}
