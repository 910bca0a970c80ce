//! The virtual human: the musculoskeletal plant plus the neural controller, advanced in fixed
//! internal steps (at most `max_step`, 1 ms by default).

use crate::history::History;
use crate::impedance::Impedance;
use crate::model::ArmModel;
use crate::muscle::{self, MuscleSoa, V_MAX};
use crate::path::PathSoa;

mod simd_loops;
use crate::rng::Rng;
use crate::skeleton::{solve2, Marker, Trig};
use crate::static_opt::StaticOptimizer;
use crate::subject::SubjectParams;
use serde::{Deserialize, Serialize};

/// What the subject sees: the target point and its motion (table frame, m, m/s, m/s^2), given
/// at time `t`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Target {
    pub pos: [f64; 2],
    pub vel: [f64; 2],
    pub acc: [f64; 2],
}

impl Target {
    /// The target extrapolated `dt` seconds ahead with constant acceleration.
    #[inline]
    pub fn ahead(&self, dt: f64) -> Target {
        Target {
            pos: [
                self.pos[0] + dt * (self.vel[0] + 0.5 * dt * self.acc[0]),
                self.pos[1] + dt * (self.vel[1] + 0.5 * dt * self.acc[1]),
            ],
            vel: [
                self.vel[0] + dt * self.acc[0],
                self.vel[1] + dt * self.acc[1],
            ],
            acc: self.acc,
        }
    }
}

// Layout of a sensed-history sample.
const H_Q: usize = 0; // q0, q1, qd0, qd1
const H_T: usize = 4; // target pos, vel, acc (6)
const H_F: usize = 10; // interaction force (2)
const H_W: usize = 12;

/// Error building a virtual arm from bad settings: names the setting and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsError(pub String);

impl std::fmt::Display for SettingsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for SettingsError {}

/// Eq 8 (docs/model-data.md's form): reflex excitation from the delayed normalised fibre length
/// `x` (L_CEopt) and velocity `v` (L_CEopt/s, > 0 stretching).
#[inline]
pub fn spastic_excitation(sp: &crate::subject::Spasticity, x: f64, v: f64) -> f64 {
    let ll = sp.lambda_l;
    let lv = sp.lambda_v * V_MAX;
    sp.gain * (sp.w_slow * (x - ll).max(0.0) / ll + (1.0 - sp.w_slow) * (v - lv).max(0.0) / lv)
}

/// The complete virtual human.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VirtualArm {
    /// The model. Its skeleton may be moved (the shoulder position); its muscle constants
    /// (`consts`) are copied into the fibre solve's arrays at [`VirtualArm::new`] and must not
    /// be changed afterwards.
    pub model: ArmModel,
    pub subject: SubjectParams,
    /// Largest internal step (s).
    pub max_step: f64,
    seed: u64,
    // --- plant state
    t: f64,
    q: [f64; 2],
    qd: [f64; 2],
    /// Sines and cosines of `q`, updated with it: the hand outputs and the next skeleton step
    /// read them instead of calling libm again.
    trig: Trig,
    /// Fibre lengths (L_CEopt), previous fibre lengths, activations, applied excitations.
    x: Vec<f64>,
    x_prev: Vec<f64>,
    /// Fibre velocities (L_CEopt/s) over the last step.
    vfib: Vec<f64>,
    act: Vec<f64>,
    exc: Vec<f64>,
    /// The activation the descending command alone produces (the controller's efference
    /// copy): the activation-dynamics inversion starts from it, not from the actual
    /// activation, so that the neural command does not cancel reflexes, FES or noise.
    a_hat: Vec<f64>,
    /// Decay factor of `a_hat` over one step for the command it was made with.
    decay_hat: Vec<f64>,
    decay_hat_u: Vec<f64>,
    /// Whether `u_neural` (or `decay_hat_u`) may have changed since `decay_hat` was brought up
    /// to date: between control ticks it has not, and the cached update would find every
    /// factor current.
    hat_stale: bool,
    /// Muscle forces (N): Hill force plus the impedance force of [`crate::impedance`].
    force: Vec<f64>,
    /// Hill (tendon) forces (N), the force the intrinsic stiffness is proportional to.
    force_hill: Vec<f64>,
    /// Planned musculotendon lengths (m) and their rates (m/s) at time `lam_t`: the muscles'
    /// lengths at the controller's feed-forward posture.
    lam: Vec<f64>,
    lam_dot: Vec<f64>,
    lam_t: f64,
    /// Musculotendon lengthening rates (m/s) at the current state.
    ldot: Vec<f64>,
    /// Contractile Fmax scale per muscle (eq 7).
    fce_scale: Vec<f64>,
    /// Cached activation decay factors for the excitation and step they were made with.
    decay: Vec<f64>,
    decay_u: Vec<f64>,
    decay_h: f64,
    // --- inputs
    target: Target,
    target_time: f64,
    f_ext: [f64; 2],
    fes: f64,
    // --- neural controller state
    next_tick: f64,
    u_neural: Vec<f64>,
    a_cmd: Vec<f64>,
    /// Static optimisation's activations at the last tick (before synergy and noise).
    a_so: Vec<f64>,
    tick_phi: f64,
    controller_on: bool,
    noise: Vec<f64>,
    rng: Rng,
    so: StaticOptimizer,
    /// Static optimisation of the holding pattern, and its activations.
    so_hold: StaticOptimizer,
    a_hold: Vec<f64>,
    cols: Vec<[f64; 2]>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    /// Slot of each muscle in the spastic group (usize::MAX if not spastic).
    sp_slot: Vec<usize>,
    /// How many times each muscle is listed in the FES group.
    fes_count: Vec<u32>,
    /// Activation decays of [`muscle::activation_decays`] for `decays_tau`.
    inv_decays: Vec<(f64, f64)>,
    decays_tau: f64,
    /// Step scratch: musculotendon lengths (m), Newton warm starts, fibre solves.
    scratch_l: Vec<f64>,
    scratch_guess: Vec<f64>,
    /// Moment arms (m) about the shoulder and the elbow at the current state.
    scratch_r0: Vec<f64>,
    scratch_r1: Vec<f64>,
    /// Each muscle's torques (N m) about the shoulder and the elbow, summed in order.
    scratch_tq0: Vec<f64>,
    scratch_tq1: Vec<f64>,
    scratch_stretch: Vec<f64>,
    /// The model's paths as arrays (built with the arm, as `soa`).
    path_soa: PathSoa,
    /// Control-tick scratch: moment arms (m) at the feed-forward posture, musculotendon
    /// lengths (m) now, active force per unit activation and passive force (N) on the plan.
    tick_r0: Vec<f64>,
    tick_r1: Vec<f64>,
    tick_len: Vec<f64>,
    tick_fa: Vec<f64>,
    tick_fp: Vec<f64>,
    /// Step scratch: the fibre solve's new fibre lengths (L_CEopt); swapped with `x` after it.
    x_new: Vec<f64>,
    /// The model's muscle constants as arrays, for the vector fibre solve (built with the arm:
    /// `model.consts` is not changed after [`VirtualArm::new`]).
    soa: MuscleSoa,
    /// `soa` and `path_soa` four muscles to a block, for the step pass.
    step_blocks: muscle::StepBlocks,
    sensed: History,
    reflex: History,
    /// Spindle-like stretch signals of every muscle (L_CEopt) for the healthy reflexes.
    stretch: History,
    /// The slots the delayed reads of the histories found last time (see
    /// [`History::at_hinted`]): sensory, force, spastic reflex, short and long stretch reflex.
    hints: [usize; 5],
    scratch_h: Vec<f64>,
    scratch_r: Vec<f64>,
    scratch_es: Vec<f64>,
    scratch_el: Vec<f64>,
    // --- outputs
    tau_req: [f64; 2],
    shortfall: [f64; 2],
    tau_muscle: [f64; 2],
    so_iterations: u32,
    newton_iterations: u64,
}

fn check(v: f64, name: &str, lo: f64, hi: f64) -> Result<(), SettingsError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(SettingsError(format!(
            "{name} must be in [{lo}, {hi}], got {v}"
        )))
    }
}

impl VirtualArm {
    /// Build a subject from a model (its skeleton's `shoulder` is the shoulder position in the
    /// table frame), the subject's parameters and a seed.
    pub fn new(
        model: ArmModel,
        subject: SubjectParams,
        seed: u64,
    ) -> Result<VirtualArm, SettingsError> {
        let c = &subject.controller;
        check(c.control_interval, "control_interval (s)", 1e-4, 0.1)?;
        check(c.sensory_delay, "sensory_delay (s)", 0.0, 0.5)?;
        check(c.force_delay, "force_delay (s)", 0.0, 0.5)?;
        check(
            c.feedback_frequency,
            "feedback_frequency (rad/s)",
            0.0,
            200.0,
        )?;
        check(c.feedback_damping, "feedback_damping", 0.0, 10.0)?;
        check(c.activation_lead, "activation_lead (s)", 1e-4, 0.1)?;
        check(c.force_feedback_gain, "force_feedback_gain", 0.0, 1.0)?;
        check(c.load_mass, "load_mass (kg)", 0.0, 100.0)?;
        check(c.load_damping, "load_damping (N s/m)", 0.0, 1e4)?;
        check(c.load_model_error, "load_model_error", -0.99, 10.0)?;
        check(c.limb_model_error, "limb_model_error", -0.99, 10.0)?;
        let e = &subject.error;
        check(e.noise_coefficient, "noise_coefficient", 0.0, 10.0)?;
        check(
            e.noise_correlation_time,
            "noise_correlation_time (s)",
            0.0,
            10.0,
        )?;
        check(e.cocontraction, "cocontraction", 0.0, 1.0)?;
        let im = &subject.impairment;
        check(im.weakness_mu, "weakness_mu", 1e-4, 1.0)?;
        let s = &im.spasticity;
        check(s.gain, "spasticity_gain", 0.0, 100.0)?;
        check(s.w_slow, "spasticity_w_slow", 0.0, 1.0)?;
        check(s.lambda_l, "spasticity_lambda_l", 1e-3, 10.0)?;
        check(s.lambda_v, "spasticity_lambda_v", 1e-4, 10.0)?;
        check(s.reflex_delay, "reflex_delay (s)", 0.0, 0.5)?;
        let z = &subject.impedance;
        check(
            z.stiffness_per_force,
            "stiffness_per_force (1/m)",
            0.0,
            300.0,
        )?;
        check(
            z.damping_per_stiffness,
            "damping_per_stiffness (s)",
            0.0,
            1.0,
        )?;
        check(z.reflex_short_gain, "reflex_short_gain", 0.0, 40.0)?;
        check(z.reflex_long_gain, "reflex_long_gain", 0.0, 40.0)?;
        check(z.reflex_short_delay, "reflex_short_delay (s)", 0.0, 0.3)?;
        check(z.reflex_long_delay, "reflex_long_delay (s)", 0.0, 0.3)?;
        check(
            z.reflex_velocity_weight,
            "reflex_velocity_weight (s)",
            0.0,
            1.0,
        )?;
        for (syn, n) in [
            (&im.flexion_synergy, "flexion_synergy"),
            (&im.extension_synergy, "extension_synergy"),
        ] {
            check(syn.zeta, &format!("{n}_zeta"), 0.0, 100.0)?;
            if !(syn.phi_min.is_finite() && syn.phi_max.is_finite() && syn.phi_min < syn.phi_max) {
                return Err(SettingsError(format!(
                    "{n}: phi_min must be below phi_max, got {} and {}",
                    syn.phi_min, syn.phi_max
                )));
            }
        }
        let n = model.len();
        let max_step = 1e-3;
        let max_delay = c
            .sensory_delay
            .max(c.force_delay)
            .max(s.reflex_delay)
            .max(z.reflex_short_delay)
            .max(z.reflex_long_delay);
        // Capacity for the longest delay at steps down to 0.1 ms, plus margin.
        let cap = ((max_delay / 1e-4).ceil() as usize + 8).max(64);
        let mut sp_slot = vec![usize::MAX; n];
        for (k, &i) in model.groups.spastic.iter().enumerate() {
            sp_slot[i] = k;
        }
        let n_sp = model.groups.spastic.len();
        let mut fes_count = vec![0u32; n];
        for &i in &model.groups.fes {
            fes_count[i] += 1;
        }
        let mut arm = VirtualArm {
            subject,
            max_step,
            seed,
            t: 0.0,
            q: model.reference_posture,
            qd: [0.0; 2],
            trig: Trig::new(model.reference_posture),
            x: vec![1.0; n],
            x_prev: vec![1.0; n],
            vfib: vec![0.0; n],
            act: vec![0.0; n],
            exc: vec![0.0; n],
            a_hat: vec![0.0; n],
            decay_hat: vec![1.0; n],
            decay_hat_u: vec![-1.0; n],
            hat_stale: true,
            force: vec![0.0; n],
            force_hill: vec![0.0; n],
            lam: vec![0.0; n],
            lam_dot: vec![0.0; n],
            lam_t: 0.0,
            ldot: vec![0.0; n],
            fce_scale: vec![im.weakness_mu; n],
            decay: vec![1.0; n],
            decay_u: vec![-1.0; n],
            decay_h: 0.0,
            target: Target::default(),
            target_time: 0.0,
            f_ext: [0.0; 2],
            fes: 0.0,
            next_tick: 0.0,
            u_neural: vec![0.0; n],
            a_cmd: vec![0.0; n],
            a_so: vec![0.0; n],
            tick_phi: 0.0,
            controller_on: true,
            noise: vec![0.0; n],
            rng: Rng::new(seed),
            so: StaticOptimizer::default(),
            so_hold: StaticOptimizer::default(),
            a_hold: vec![0.0; n],
            cols: vec![[0.0; 2]; n],
            lb: vec![0.0; n],
            ub: vec![1.0; n],
            sp_slot,
            fes_count,
            inv_decays: vec![(1.0, 1.0); n],
            decays_tau: f64::NAN,
            scratch_l: vec![0.0; n],
            scratch_guess: vec![0.0; n],
            scratch_r0: vec![0.0; n],
            scratch_r1: vec![0.0; n],
            scratch_tq0: vec![0.0; n],
            scratch_tq1: vec![0.0; n],
            scratch_stretch: vec![0.0; n],
            path_soa: PathSoa::new(&model.paths),
            tick_r0: vec![0.0; n],
            tick_r1: vec![0.0; n],
            tick_len: vec![0.0; n],
            tick_fa: vec![0.0; n],
            tick_fp: vec![0.0; n],
            x_new: vec![0.0; n],
            soa: MuscleSoa::new(&model.consts),
            step_blocks: muscle::StepBlocks::new(
                &MuscleSoa::new(&model.consts),
                &PathSoa::new(&model.paths),
            ),
            sensed: History::new(H_W, cap),
            reflex: History::new(2 * n_sp, cap),
            stretch: History::new(n, cap),
            hints: [0; 5],
            scratch_h: vec![0.0; H_W],
            scratch_r: vec![0.0; 2 * n_sp],
            scratch_es: vec![0.0; n],
            scratch_el: vec![0.0; n],
            tau_req: [0.0; 2],
            shortfall: [0.0; 2],
            tau_muscle: [0.0; 2],
            so_iterations: 0,
            newton_iterations: 0,
            model,
        };
        arm.set_posture(arm.q, [0.0; 2], &vec![0.0; n]);
        Ok(arm)
    }

    /// Time (s).
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Joint angles (rad) [shoulder, elbow].
    pub fn q(&self) -> [f64; 2] {
        self.q
    }
    /// Joint velocities (rad/s).
    pub fn qd(&self) -> [f64; 2] {
        self.qd
    }
    /// Hand position (m, table frame).
    pub fn hand(&self) -> [f64; 2] {
        self.model.skeleton.hand_trig(&self.trig)
    }
    /// Hand velocity (m/s, table frame).
    pub fn hand_velocity(&self) -> [f64; 2] {
        self.model.skeleton.hand_velocity_trig(&self.trig, self.qd)
    }
    /// Muscle activations.
    pub fn activations(&self) -> &[f64] {
        &self.act
    }
    /// Applied excitations over the last step.
    pub fn excitations(&self) -> &[f64] {
        &self.exc
    }
    /// The activations the controller last commanded (after synergy and noise).
    pub fn commanded_activations(&self) -> &[f64] {
        &self.a_cmd
    }
    /// The static optimisation's activations at the last control tick (before synergy and
    /// noise), and the elbow angle (rad) at that tick.
    pub fn so_activations(&self) -> (&[f64], f64) {
        (&self.a_so, self.tick_phi)
    }
    /// The activations that would hold the planned posture still at the last control tick
    /// (computed for synergy subjects only; eq 9 couples the command above them).
    pub fn holding_activations(&self) -> &[f64] {
        &self.a_hold
    }
    /// Muscle forces (N): the Hill force plus the impedance force of [`crate::impedance`].
    pub fn forces(&self) -> &[f64] {
        &self.force
    }
    /// Hill (tendon) forces (N) alone.
    pub fn hill_forces(&self) -> &[f64] {
        &self.force_hill
    }
    /// Whether the neural controller runs (false after [`VirtualArm::relax`]).
    pub fn controller_on(&self) -> bool {
        self.controller_on
    }
    /// Normalised fibre lengths (L_CEopt).
    pub fn fibre_lengths(&self) -> &[f64] {
        &self.x
    }
    /// The torque (N m) the controller last asked of the muscles (eq 6's inverse dynamics).
    pub fn requested_torque(&self) -> [f64; 2] {
        self.tau_req
    }
    /// The torque (N m) the muscles make now.
    pub fn muscle_torque(&self) -> [f64; 2] {
        self.tau_muscle
    }
    /// Requested minus achievable muscle torque (N m) at the last static optimisation.
    pub fn shortfall(&self) -> [f64; 2] {
        self.shortfall
    }
    /// Newton iterations of the last static optimisation.
    pub fn so_iterations(&self) -> u32 {
        self.so_iterations
    }
    /// Total Newton iterations of the fibre solves so far (a cost diagnostic).
    pub fn newton_iterations(&self) -> u64 {
        self.newton_iterations
    }
    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Set the inputs: the target (valid at the current time), the interaction force on the hand
    /// (N, table frame) and the FES level (0..1, clipped) for the triceps.
    pub fn set_inputs(&mut self, target: Target, force: [f64; 2], fes: f64) {
        self.target = target;
        self.target_time = self.t;
        self.f_ext = force;
        self.fes = if fes.is_finite() {
            fes.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }

    /// Musculotendon lengths -> moment arms -> muscle torque at the current state.
    fn update_muscle_torque(&mut self) {
        let mut tau = [0.0; 2];
        for (p, f) in self.model.paths.iter().zip(&self.force) {
            let r = p.moment_arms(self.q);
            tau[0] += r[0] * f;
            tau[1] += r[1] * f;
        }
        self.tau_muscle = tau;
    }

    /// Put the arm at a posture with given joint velocities and activations, every fibre in
    /// force balance at the fibre velocity the joint motion implies (rigid-tendon estimate).
    pub fn set_posture(&mut self, q: [f64; 2], qd: [f64; 2], act: &[f64]) {
        self.q = q;
        self.trig = Trig::new(q);
        self.qd = qd;
        for i in 0..self.model.len() {
            let c = &self.model.consts[i];
            let p = &self.model.paths[i];
            let r = p.moment_arms(q);
            let ldot = -(r[0] * qd[0] + r[1] * qd[1]);
            let a = act[i].clamp(0.0, 1.0);
            let l = p.length(q);
            let mut s = muscle::equilibrium_fibre_length(c, a, self.fce_scale[i], l, 0.0);
            let (_, cosp, ..) = muscle::fibre_geometry(c, s.x);
            let v = ldot / (c.lceopt * cosp);
            if v != 0.0 {
                s = muscle::equilibrium_fibre_length(c, a, self.fce_scale[i], l, v);
            }
            self.x[i] = s.x;
            // Previous length consistent with the velocity at a 1 ms step (warm start only).
            self.x_prev[i] = s.x - v * self.max_step;
            self.vfib[i] = v;
            self.act[i] = a;
            self.a_hat[i] = a;
            self.exc[i] = a;
            self.force[i] = s.force_n;
            self.force_hill[i] = s.force_n;
            // Until the controller plans, the planned length is the length itself.
            self.scratch_l[i] = l;
            self.ldot[i] = ldot;
            self.lam[i] = l;
            self.lam_dot[i] = ldot;
        }
        self.lam_t = self.t;
        self.update_muscle_torque();
    }

    /// Start a trial at time `t0`: the hand on the target with the target's velocity, the
    /// activations the controller wants there, histories filled with this state, the noise
    /// drawn from its stationary distribution. (The FMU's exit_initialization.)
    pub fn initialize(&mut self, t0: f64, target: Target, force: [f64; 2], fes: f64) {
        let n = self.model.len();
        self.t = t0;
        self.rng = Rng::new(self.seed);
        self.so.reset();
        self.so_hold.reset();
        self.sensed.clear();
        self.reflex.clear();
        self.stretch.clear();
        self.set_inputs(target, force, fes);
        let sk = &self.model.skeleton;
        let q = sk.ik_hand(target.pos);
        let qd = solve2(&sk.jacobian(q), target.vel);
        for v in self.noise.iter_mut() {
            *v = 0.0;
        }
        self.set_posture(q, qd, &vec![self.subject.error.cocontraction; n]);
        self.push_histories(true);
        // Two passes: the first finds the wanted activations, the second starts from them.
        self.control_tick();
        let a0 = self.a_cmd.clone();
        self.set_posture(q, qd, &a0);
        self.sensed.clear();
        self.reflex.clear();
        self.stretch.clear();
        self.push_histories(true);
        for i in 0..n {
            self.noise[i] = self.rng.normal();
        }
        self.decay_u.iter_mut().for_each(|v| *v = -1.0);
        self.decay_hat_u.iter_mut().for_each(|v| *v = -1.0);
        self.hat_stale = true;
        self.controller_on = true;
        self.control_tick();
        self.next_tick = t0 + self.subject.controller.control_interval;
    }

    /// Append the current sample to the histories; the stretch signal's only when `stretch`
    /// (a step writes it from its own loop).
    fn push_histories(&mut self, stretch: bool) {
        self.push_sensed();
        // Spindle-like stretch of every muscle against its planned length (healthy reflexes).
        let z = &self.subject.impedance;
        if stretch && (z.reflex_short_gain > 0.0 || z.reflex_long_gain > 0.0) {
            let n = self.model.len();
            simd_loops::stretch(
                &simd_loops::Stretch {
                    len: &self.scratch_l[..n],
                    lam: &self.lam[..n],
                    lam_dot: &self.lam_dot[..n],
                    ldot: &self.ldot[..n],
                    lceopt: self.soa.lceopt(),
                    dt: self.t - self.lam_t,
                    w: z.reflex_velocity_weight,
                },
                self.stretch.push_slot(self.t),
            );
        }
    }

    /// Append the current sample to the sensed and spastic-reflex histories (every step;
    /// inlined into it, apart from the stretch signal's loop above).
    #[inline(always)]
    fn push_sensed(&mut self) {
        let tg = self.target.ahead(self.t - self.target_time);
        let (q, qd, f) = (self.q, self.qd, self.f_ext);
        #[rustfmt::skip]
        let sample: [f64; H_W] = [
            q[0], q[1], qd[0], qd[1], // H_Q
            tg.pos[0], tg.pos[1], tg.vel[0], tg.vel[1], tg.acc[0], tg.acc[1], // H_T
            f[0], f[1], // H_F
        ];
        const _: () = assert!(H_Q == 0 && H_T == 4 && H_F == 10 && H_W == 12);
        self.sensed.push_slot(self.t)[..H_W].copy_from_slice(&sample);
        let spastic = &self.model.groups.spastic[..];
        let n_sp = spastic.len();
        if n_sp > 0 {
            // Slices taken once: the slot's writes cannot alias them.
            let (x, vfib) = (&self.x[..], &self.vfib[..]);
            let (rx, rv) = self.reflex.push_slot(self.t).split_at_mut(n_sp);
            for ((a, b), &i) in rx.iter_mut().zip(rv.iter_mut()).zip(spastic) {
                *a = x[i];
                *b = vfib[i];
            }
        }
    }

    /// The internal model's force of the load on the hand (N) for a hand motion.
    #[inline]
    fn load_model(&self, vel: [f64; 2], acc: [f64; 2]) -> [f64; 2] {
        let c = &self.subject.controller;
        let k = 1.0 + c.load_model_error;
        let (m, b) = (c.load_mass * k, c.load_damping * k);
        [-(m * acc[0] + b * vel[0]), -(m * acc[1] + b * vel[1])]
    }

    /// One pass of the neural controller (the paper's pipeline): IK (eq 13), inverse dynamics
    /// (eq 6) with delayed feedback and the internal load model, static optimisation, synergy,
    /// noise, excitations by inverting activation dynamics.
    fn control_tick(&mut self) {
        let c = &self.subject.controller;
        let sk = &self.model.skeleton;
        let hand = [Marker::hand(sk)];
        // 1. Feed-forward: the target `activation_lead` ahead, by weighted IK (hand marker).
        let tg = self
            .target
            .ahead(self.t - self.target_time + c.activation_lead);
        let q_ff = sk.ik_weighted(&hand, &[tg.pos], &[1.0], self.q);
        let j_ff = sk.jacobian(q_ff);
        let qd_ff = solve2(&j_ff, tg.vel);
        let jdqd = sk.jdot_qdot(q_ff, qd_ff);
        let qdd_ff = solve2(&j_ff, [tg.acc[0] - jdqd[0], tg.acc[1] - jdqd[1]]);
        // 2. Optional joint-space delayed PD feedback on the sensed error (off by default).
        let mut qdd = qdd_ff;
        if c.feedback_frequency > 0.0 {
            self.sensed.at_hinted(
                self.t - c.sensory_delay,
                &mut self.hints[0],
                &mut self.scratch_h,
            );
            let h = &self.scratch_h;
            let q_s = [h[H_Q], h[H_Q + 1]];
            let qd_s = [h[H_Q + 2], h[H_Q + 3]];
            let q_d = sk.ik_weighted(&hand, &[[h[H_T], h[H_T + 1]]], &[1.0], q_s);
            let qd_d = solve2(&sk.jacobian(q_d), [h[H_T + 2], h[H_T + 3]]);
            let (kp, kd) = (
                c.feedback_frequency * c.feedback_frequency,
                2.0 * c.feedback_damping * c.feedback_frequency,
            );
            qdd[0] += kp * (q_d[0] - q_s[0]) + kd * (qd_d[0] - qd_s[0]);
            qdd[1] += kp * (q_d[1] - q_s[1]) + kd * (qd_d[1] - qd_s[1]);
        }
        // Interaction force the subject expects: internal load model now, corrected by the
        // delayed error of that model.
        let mut f_hat = self.load_model(tg.vel, tg.acc);
        if c.force_feedback_gain > 0.0 {
            self.sensed.at_hinted(
                self.t - c.force_delay,
                &mut self.hints[1],
                &mut self.scratch_h,
            );
            let h = &self.scratch_h;
            let f_then = self.load_model([h[H_T + 2], h[H_T + 3]], [h[H_T + 4], h[H_T + 5]]);
            f_hat[0] += c.force_feedback_gain * (h[H_F] - f_then[0]);
            f_hat[1] += c.force_feedback_gain * (h[H_F + 1] - f_then[1]);
        }
        let k_limb = 1.0 + c.limb_model_error;
        let id = sk.inverse_dynamics(q_ff, qd_ff, qdd);
        let pas = sk.passive_moments(q_ff, qd_ff);
        let fx = sk.hand_force_torques(q_ff, f_hat);
        let tau = [
            k_limb * id[0] - pas[0] - fx[0],
            k_limb * id[1] - pas[1] - fx[1],
        ];
        self.tau_req = tau;
        // 3. Static optimisation on the plan: each muscle's moment arms and force-length-
        // velocity at the feed-forward posture (its fibre moved from the current length by the
        // planned change of musculotendon length), so that the command is feed-forward and
        // the response to a perturbation is left to the muscles' impedance and reflexes. The
        // planned lengths are also the reference of that impedance, valid `activation_lead`
        // ahead and extrapolated linearly from there.
        let floor = self.subject.error.cocontraction;
        let n = self.model.len();
        // One AVX2 pass for all of it where the CPU has it (muscle/simd/tick.rs).
        #[cfg(target_arch = "x86_64")]
        let fused = crate::cpu::avx2().map(|avx2| {
            let inp = muscle::TickIn {
                soa: &self.soa,
                consts: &self.model.consts,
                paths: &self.path_soa,
                q: [q_ff, qd_ff, self.q],
                x: &self.x,
                fce_scale: &self.fce_scale,
                floor,
            };
            let out = muscle::TickOut {
                lam: &mut self.lam,
                lam_dot: &mut self.lam_dot,
                len: &mut self.tick_len,
                fa: &mut self.tick_fa,
                fp: &mut self.tick_fp,
                cols: &mut self.cols,
                lb: &mut self.lb,
                ub: &mut self.ub,
            };
            muscle::fused_tick(avx2, &inp, out)
        });
        #[cfg(not(target_arch = "x86_64"))]
        let fused: Option<[f64; 2]> = None;
        let tau_pass = if let Some(tau_pass) = fused {
            tau_pass
        } else {
            let mut tau_pass = [0.0; 2];
            // Planned lengths and rates at the feed-forward posture, lengths now.
            let (r0, r1) = (&mut self.tick_r0[..n], &mut self.tick_r1[..n]);
            simd_loops::plan_paths(
                &self.path_soa,
                [q_ff, qd_ff, self.q],
                &mut self.lam[..n],
                &mut self.lam_dot[..n],
                r0,
                r1,
                &mut self.tick_len[..n],
            );
            muscle::planned_forces(
                &self.soa,
                &self.model.consts[..n],
                &muscle::Plan {
                    x: &self.x[..n],
                    len: &self.tick_len[..n],
                    lam: &self.lam[..n],
                    lam_dot: &self.lam_dot[..n],
                    fce_scale: &self.fce_scale[..n],
                },
                &mut self.tick_fa[..n],
                &mut self.tick_fp[..n],
            );
            // The columns, the bounds and the passive torques (the step's torque scratch holds
            // each muscle's, summed here in the muscles' order).
            let (p0, p1) = (&mut self.scratch_tq0[..n], &mut self.scratch_tq1[..n]);
            simd_loops::columns(
                (&self.tick_r0[..n], &self.tick_r1[..n]),
                (&self.tick_fa[..n], &self.tick_fp[..n]),
                floor,
                &mut self.cols[..n],
                &mut self.lb[..n],
                &mut self.ub[..n],
                p0,
                p1,
            );
            for (p0, p1) in p0.iter().zip(p1.iter()) {
                tau_pass[0] += p0;
                tau_pass[1] += p1;
            }
            tau_pass
        };
        let res = self.so.solve(
            &self.cols,
            [tau[0] - tau_pass[0], tau[1] - tau_pass[1]],
            &self.lb,
            &self.ub,
            &mut self.a_cmd,
        );
        self.lam_t = self.t + c.activation_lead;
        self.shortfall = res.shortfall;
        self.so_iterations = res.iterations;
        self.a_so.copy_from_slice(&self.a_cmd);
        self.tick_phi = self.q[1];
        // The pattern that holds the planned posture still (co-contraction floor plus what
        // balances it and the passive moments): the voluntary activation eq 9 couples is the
        // command above it. Only a synergy subject needs it.
        let im = &self.subject.impairment;
        if im.flexion_synergy.zeta > 0.0 || im.extension_synergy.zeta > 0.0 {
            let pas0 = sk.passive_moments(q_ff, [0.0; 2]);
            self.so_hold.solve(
                &self.cols,
                [-pas0[0] - tau_pass[0], -pas0[1] - tau_pass[1]],
                &self.lb,
                &self.ub,
                &mut self.a_hold,
            );
        }
        // 4. Impairment of the neural command: abnormal synergies (eq 9).
        self.apply_synergies();
        // 5. Signal-dependent noise with a correlation time (OU process), clipped at 0 and 1.
        let (c, e) = (&self.subject.controller, &self.subject.error);
        let rho = if e.noise_correlation_time > 0.0 {
            (-c.control_interval / e.noise_correlation_time).exp()
        } else {
            0.0
        };
        let sig = (1.0 - rho * rho).sqrt();
        let tau_lead = c.activation_lead;
        if tau_lead != self.decays_tau {
            self.decays_tau = tau_lead;
            for (d, mc) in self.inv_decays.iter_mut().zip(&self.model.consts) {
                *d = muscle::activation_decays(mc, tau_lead);
            }
        }
        let (noise, a_cmd, rng) = (&mut self.noise[..n], &mut self.a_cmd[..n], &mut self.rng);
        for (v, a_cmd) in noise.iter_mut().zip(a_cmd.iter_mut()) {
            *v = rho * *v + sig * rng.normal();
            // Signal-dependent noise on the voluntary (task) part of the command; the tonic
            // co-contraction floor is held steady.
            let task = (*a_cmd - floor).max(0.0);
            *a_cmd = (floor + task * (1.0 + e.noise_coefficient * *v)).clamp(0.0, 1.0);
        }
        // 6. Excitations reaching the wanted activations `activation_lead` ahead.
        muscle::invert_activations(
            &self.soa,
            &self.model.consts[..n],
            &self.a_hat[..n],
            &self.a_cmd[..n],
            tau_lead,
            &self.inv_decays[..n],
            &mut self.u_neural[..n],
        );
        self.hat_stale = true;
    }

    /// Eq 9 on the voluntary activation: the driver's command above the holding pattern
    /// (`a_hold`) recruits the synergy muscles; co-contraction and holding still recruit nothing.
    fn apply_synergies(&mut self) {
        let phi = self.q[1];
        let im = self.subject.impairment;
        let g = &self.model.groups;
        for (syn, driver, recruited) in [
            (im.flexion_synergy, &g.biceps, &g.flexion_synergy),
            (im.extension_synergy, &g.triceps, &g.extension_synergy),
        ] {
            if syn.zeta <= 0.0 {
                continue;
            }
            let s = syn.shape(phi);
            if s <= 0.0 {
                continue;
            }
            let am = driver
                .iter()
                .map(|&i| (self.a_cmd[i] - self.a_hold[i]).max(0.0))
                .sum::<f64>()
                / driver.len() as f64;
            for &i in recruited {
                self.a_cmd[i] = (self.a_cmd[i] + syn.zeta * am * s).min(1.0);
            }
        }
    }

    /// Advance by `h` seconds (split into equal internal steps of at most `max_step`) with the
    /// inputs held. Returns the number of internal steps.
    pub fn step(&mut self, h: f64) -> usize {
        if h.is_nan() || h <= 0.0 {
            return 0;
        }
        // One internal step of h itself: the split below gives n = 1 and h / 1 = h whenever
        // h <= max_step (h / max_step <= 1 then, so its ceiling less 1e-9 is at most 1).
        if h <= self.max_step {
            self.internal_step(h);
            return 1;
        }
        let n = ((h / self.max_step) - 1e-9).ceil().max(1.0) as usize;
        let hs = h / n as f64;
        for _ in 0..n {
            self.internal_step(hs);
        }
        n
    }

    /// Relax the subject: the neural controller stops and its command drops to zero (reflexes
    /// and FES still act). For passive-stretch and strength tests.
    pub fn relax(&mut self) {
        self.controller_on = false;
        self.u_neural.iter_mut().for_each(|u| *u = 0.0);
        self.hat_stale = true;
        self.a_cmd.iter_mut().for_each(|u| *u = 0.0);
    }

    /// Advance the muscles by `h` along a prescribed joint motion (the examiner moves the arm):
    /// the joint angles become `q` (rad) with velocities `qd` at the end of the step.
    pub fn step_prescribed(&mut self, q: [f64; 2], qd: [f64; 2], h: f64) {
        self.muscle_step(h, Some((q, qd)));
    }

    fn internal_step(&mut self, h: f64) {
        self.muscle_step(h, None);
    }

    fn muscle_step(&mut self, h: f64, prescribed: Option<([f64; 2], [f64; 2])>) {
        let ci = self.subject.controller.control_interval;
        if self.controller_on && self.t + 1e-9 >= self.next_tick {
            self.control_tick();
            while self.next_tick <= self.t + 1e-9 {
                self.next_tick += ci;
            }
        }
        // Skeleton first: it moves under the muscle torque of the previous step, so the fibres
        // below see the musculotendon lengths at the end of this step.
        if let Some((q, qd)) = prescribed {
            self.q = q;
            self.qd = qd;
        } else {
            // Semi-implicit Euler under muscle, passive and interaction torques.
            let sk = &self.model.skeleton;
            let pas = sk.passive_moments(self.q, self.qd);
            let tau = [self.tau_muscle[0] + pas[0], self.tau_muscle[1] + pas[1]];
            (self.q, self.qd) = sk.step_semi_implicit_hand_force_trig(
                self.q, self.qd, tau, self.f_ext, h, &self.trig,
            );
        }
        self.trig = Trig::new(self.q);
        let q = self.q;
        // Excitation = neural command + stretch reflex (eq 8, delayed) + FES on the triceps;
        // activation by the exact update with the excitation held; the Newton warm start.
        let sp = &self.subject.impairment.spasticity;
        let n_sp = self.model.groups.spastic.len();
        let reflex_on = sp.gain > 0.0 && n_sp > 0;
        if reflex_on {
            self.reflex.at_hinted(
                self.t - sp.reflex_delay,
                &mut self.hints[2],
                &mut self.scratch_r,
            );
        }
        // Healthy stretch reflexes scale with the descending command, so a relaxed arm has none.
        let z = &self.subject.impedance;
        let stretch_on =
            self.controller_on && (z.reflex_short_gain > 0.0 || z.reflex_long_gain > 0.0);
        if h != self.decay_h {
            self.decay_h = h;
            self.decay_u.iter_mut().for_each(|v| *v = -1.0);
            self.decay_hat_u.iter_mut().for_each(|v| *v = -1.0);
            self.hat_stale = true;
        }
        let fes = self.fes;
        // The efference copy follows the descending command alone (its decay factors change
        // only when the command does).
        if self.hat_stale {
            let (d, du) = (&mut self.decay_hat[..], &mut self.decay_hat_u[..]);
            muscle::activation_decays_cached(&self.soa, &self.u_neural, h, d, du);
            self.hat_stale = false;
        }
        // Whether the stretch sample at the end of the step is pushed (the step's loop writes
        // it).
        let stretch_push = z.reflex_short_gain > 0.0 || z.reflex_long_gain > 0.0;
        let t_new = self.t + h;
        let (ts, tl) = (self.t - z.reflex_short_delay, self.t - z.reflex_long_delay);
        // The vector path: the muscles' whole step in one pass (see muscle/simd/step.rs).
        #[cfg(target_arch = "x86_64")]
        let vector = crate::cpu::avx2();
        // Builds the pass's arrays and runs it: its Newton iterations and torque.
        #[cfg(target_arch = "x86_64")]
        macro_rules! fused {
            ($self:ident, $avx2:expr, $excite:expr, $slot:expr) => {{
                let inp = muscle::StepIn {
                    soa: &$self.soa,
                    blocks: &$self.step_blocks,
                    consts: &$self.model.consts,
                    paths: &$self.path_soa,
                    excite: $excite,
                    u_neural: &$self.u_neural,
                    decay_hat: &$self.decay_hat,
                    fce_scale: &$self.fce_scale,
                    x: &$self.x,
                    x_prev: &$self.x_prev,
                    lam: &$self.lam,
                    lam_dot: &$self.lam_dot,
                    q,
                    qd: $self.qd,
                    h,
                    dt: t_new - $self.lam_t,
                    impedance: $self.controller_on.then_some(z),
                    w: z.reflex_velocity_weight,
                };
                let out = muscle::StepOut {
                    a_hat: &mut $self.a_hat,
                    exc: &mut $self.exc,
                    decay: &mut $self.decay,
                    decay_u: &mut $self.decay_u,
                    act: &mut $self.act,
                    len: &mut $self.scratch_l,
                    guess: &mut $self.scratch_guess,
                    x_new: &mut $self.x_new,
                    force_hill: &mut $self.force_hill,
                    vfib: &mut $self.vfib,
                    force: &mut $self.force,
                    ldot: &mut $self.ldot,
                    stretch: $slot,
                };
                muscle::fused_step($avx2, &inp, out)
            }};
        }
        // The rest of the step after the pass.
        #[cfg(target_arch = "x86_64")]
        macro_rules! finish {
            ($self:ident, $done:expr) => {{
                let (iterations, tau) = $done;
                $self.newton_iterations += iterations;
                // The new lengths become the state and the old ones the previous state.
                std::mem::swap(&mut $self.x_prev, &mut $self.x);
                std::mem::swap(&mut $self.x, &mut $self.x_new);
                $self.tau_muscle = tau;
                $self.t = t_new;
                $self.push_sensed();
                return;
            }};
        }
        // Without spastic reflexes and FES the pass forms the excitations itself, and writes
        // the stretch sample straight into its slot.
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = vector.filter(|_| !reflex_on && fes <= 0.0) {
            if !stretch_on {
                let slot = match stretch_push {
                    true => Some(self.stretch.push_slot(t_new)),
                    false => None,
                };
                finish!(self, fused!(self, avx2, muscle::Excite::Clip, slot));
            } else if let Some((bs, bl, slot)) = {
                let [_, _, _, hs, hl] = &mut self.hints;
                self.stretch.between2_push((ts, hs), (tl, hl), t_new)
            } {
                let excite = muscle::Excite::Lerp {
                    z,
                    a_cmd: &self.a_cmd,
                    sa: bs.a,
                    sb: bs.b,
                    ss: bs.s,
                    la: bl.a,
                    lb: bl.b,
                    ls: bl.s,
                };
                finish!(self, fused!(self, avx2, excite, Some(slot)));
            }
        }
        // The two delayed stretch signals: as the samples they interpolate between (the
        // reflex loop below forms them), or, when a read copies a sample (early in a trial),
        // read into scratch.
        let stretch_between = if stretch_on {
            let bs = self.stretch.between_hinted(ts, &mut self.hints[3]);
            let bl = self.stretch.between_hinted(tl, &mut self.hints[4]);
            match (bs, bl) {
                (Some(bs), Some(bl)) => Some((bs, bl)),
                _ => {
                    let st = &self.stretch;
                    st.at_hinted(ts, &mut self.hints[3], &mut self.scratch_es);
                    st.at_hinted(tl, &mut self.hints[4], &mut self.scratch_el);
                    None
                }
            }
        } else {
            None
        };
        let spastic = reflex_on.then_some(Spastic {
            sp,
            slot: &self.sp_slot,
            delayed: &self.scratch_r,
        });
        let fes_count = (fes > 0.0).then_some((fes, &self.fes_count[..]));
        // Excitations the pass cannot form (spastic reflexes, FES, copied stretch signals).
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = vector {
            form_excitations(
                &mut self.exc,
                &self.u_neural,
                spastic,
                stretch_between,
                Reads {
                    z: stretch_on.then_some(z),
                    a_cmd: &self.a_cmd,
                    e_s: &self.scratch_es,
                    e_l: &self.scratch_el,
                },
                fes_count,
            );
            let slot = match stretch_push {
                true => Some(self.stretch.push_slot(t_new)),
                false => None,
            };
            finish!(self, fused!(self, avx2, muscle::Excite::Given, slot));
        }
        let consts = &self.model.consts[..];
        let u_neural = &self.u_neural[..];
        let (exc, act) = (&mut self.exc[..], &mut self.act[..]);
        let (decay, decay_u) = (&mut self.decay[..], &mut self.decay_u[..]);
        let (a_hat, decay_hat) = (&mut self.a_hat[..], &self.decay_hat[..]);
        let (x, x_prev) = (&mut self.x[..], &mut self.x_prev[..]);
        let (len, guess) = (&mut self.scratch_l[..], &mut self.scratch_guess[..]);
        simd_loops::follow(u_neural, decay_hat, a_hat);
        form_excitations(
            exc,
            u_neural,
            spastic,
            stretch_between,
            Reads {
                z: stretch_on.then_some(z),
                a_cmd: &self.a_cmd,
                e_s: &self.scratch_es,
                e_l: &self.scratch_el,
            },
            fes_count,
        );
        muscle::activation_decays_cached(&self.soa, exc, h, decay, decay_u);
        // The branch-free rest, vectorised.
        simd_loops::before_solve(&self.path_soa, q, exc, decay, act, x, x_prev, len, guess);
        // Fibres: implicit Euler on the force balance at the new musculotendon lengths (the
        // Hill forces straight into `force_hill`).
        self.newton_iterations += muscle::implicit_fibre_steps_soa(
            &self.soa,
            consts,
            act,
            &self.fce_scale[..],
            len,
            x,
            guess,
            h,
            &mut self.x_new[..],
            &mut self.force_hill[..],
        );
        // The new lengths become the state and the old ones the previous state (x_prev's old
        // values, the warm start's input, become scratch).
        std::mem::swap(&mut self.x_prev, &mut self.x);
        std::mem::swap(&mut self.x, &mut self.x_new);
        // Planned lengths at the end of this step; a relaxed arm plans nothing, so its muscles
        // show only their Hill force. The stretch signal of the sample at the end of the step
        // (push_histories' for it) comes from the same loop.
        let after = simd_loops::AfterSolve {
            paths: &self.path_soa,
            q,
            qd: self.qd,
            h,
            dt: t_new - self.lam_t,
            impedance: self.controller_on.then_some(*z),
            x: &self.x[..],
            x_prev: &self.x_prev[..],
            force_hill: &self.force_hill[..],
            len: &self.scratch_l[..],
            lam: &self.lam[..],
            lam_dot: &self.lam_dot[..],
            w: z.reflex_velocity_weight,
            lceopt: self.soa.lceopt(),
        };
        let out = simd_loops::AfterOut {
            vfib: &mut self.vfib[..],
            force: &mut self.force[..],
            tq0: &mut self.scratch_tq0[..],
            tq1: &mut self.scratch_tq1[..],
            stretch: if stretch_push {
                self.stretch.push_slot(t_new)
            } else {
                &mut self.scratch_stretch[..]
            },
            ldot: &mut self.ldot[..],
            r0: &mut self.scratch_r0[..],
            r1: &mut self.scratch_r1[..],
        };
        simd_loops::after_solve(&after, out);
        // The torque in the muscles' order (a sequential sum, as before vectorising).
        let mut tau_m = [0.0; 2];
        for (t0, t1) in self.scratch_tq0[..].iter().zip(&self.scratch_tq1[..]) {
            tau_m[0] += t0;
            tau_m[1] += t1;
        }
        self.tau_muscle = tau_m;
        self.t = t_new;
        self.push_sensed();
    }
}

/// The spastic reflexes' inputs: parameters, each muscle's slot in the spastic group
/// (usize::MAX if not spastic) and the delayed fibre lengths and velocities of the group.
#[derive(Clone, Copy)]
struct Spastic<'a> {
    sp: &'a crate::subject::Spasticity,
    slot: &'a [usize],
    delayed: &'a [f64],
}

/// The healthy reflexes' inputs when their stretch signals were read into arrays: the
/// impedance (None: reflexes off), the descending command and the short and long signals.
#[derive(Clone, Copy)]
struct Reads<'a> {
    z: Option<&'a Impedance>,
    a_cmd: &'a [f64],
    e_s: &'a [f64],
    e_l: &'a [f64],
}

/// Each muscle's excitation, summed in the order u_neural + spastic + healthy reflex, then
/// clipped, then FES (level, and how often each muscle is listed) added.
fn form_excitations(
    exc: &mut [f64],
    u_neural: &[f64],
    spastic: Option<Spastic>,
    between: Option<(crate::history::Between, crate::history::Between)>,
    reads: Reads,
    fes: Option<(f64, &[u32])>,
) {
    let n = exc.len();
    exc.copy_from_slice(&u_neural[..n]);
    if let Some(s) = spastic {
        let n_sp = s.delayed.len() / 2;
        for i in 0..n {
            let k = s.slot[i];
            if k != usize::MAX {
                let (xl, vl) = (s.delayed[k], s.delayed[n_sp + k]);
                exc[i] += spastic_excitation(s.sp, xl, vl);
            }
        }
    }
    match (between, reads.z) {
        (Some((bs, bl)), Some(z)) => simd_loops::add_reflex_lerp_clamp(
            z,
            reads.a_cmd,
            bs.a,
            bs.b,
            bs.s,
            bl.a,
            bl.b,
            bl.s,
            exc,
        ),
        _ => simd_loops::add_reflex_clamp(reads.z, reads.a_cmd, reads.e_s, reads.e_l, exc),
    }
    if let Some((fes, count)) = fes {
        for i in 0..n {
            for _ in 0..count[i] {
                exc[i] = (exc[i] + fes).min(1.0);
            }
        }
    }
}
