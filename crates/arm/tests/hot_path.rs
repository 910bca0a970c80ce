//! The hot path's guarantees: a communication step and a control tick allocate nothing, the
//! batched fibre solve is the one-muscle solve (bitwise), and the delayed-history lookup finds
//! the same samples as a plain backward walk.
use pulsr_arm::history::History;
use pulsr_arm::muscle::{self, FibreSolve, MuscleSoa};
use pulsr_arm::task::Ellipse;
use pulsr_arm::{ArmModel, Subject, VirtualArm, DEFAULT_SHOULDER, ELLIPSE_CENTRE_FROM_SHOULDER};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the allocations of the current thread (tests run on several threads).
struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCS.with(|c| c.get())
}

#[test]
fn stepping_every_subject_allocates_nothing() {
    let mut m = ArmModel::default_model();
    m.skeleton.shoulder = DEFAULT_SHOULDER;
    let e = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    let targets: Vec<_> = (0..400).map(|k| e.target(k as f64 * 1e-3)).collect();
    // The counter is live: an allocation on this thread shows.
    let probe = allocations();
    drop(std::hint::black_box(vec![1u8; 10]));
    assert!(allocations() > probe);
    for s in Subject::ALL {
        let mut a = VirtualArm::new(m.clone(), s.params(), 3).unwrap();
        a.initialize(0.0, targets[0], [0.0; 2], 0.0);
        let before = allocations();
        let mut ticks = 0;
        for (k, tg) in targets.iter().enumerate() {
            // A nonzero force and FES so that every branch of the step runs.
            a.set_inputs(*tg, [1.0, -0.5], if k > 200 { 0.3 } else { 0.0 });
            a.step(1e-3);
            ticks += 1;
        }
        // A longer communication step (internal sub-steps) and a prescribed motion too.
        a.step(2.5e-3);
        a.step_prescribed(a.q(), [0.0; 2], 1e-3);
        let n = allocations() - before;
        assert_eq!(n, 0, "{}: {n} allocations in {ticks} steps", s.name());
        // The cached trigonometry is that of the current posture: the hand outputs equal the
        // skeleton's direct evaluation bitwise.
        let sk = &a.model.skeleton;
        assert_eq!(a.hand(), sk.hand(a.q()), "{}", s.name());
        assert_eq!(
            a.hand_velocity(),
            sk.hand_velocity(a.q(), a.qd()),
            "{}",
            s.name()
        );
        assert!(a.hand()[0].is_finite() && a.newton_iterations() > 0);
    }
}

#[test]
fn batched_fibre_solve_equals_the_one_muscle_solve() {
    // Both batched solves (scalar lockstep, and the vector first iteration where the CPU has
    // AVX2) against the one-muscle solve, bit for bit: rest, slow and fast stretch and
    // shortening, slack and taut tendons, warm starts far off (several Newton iterations and
    // bisection) and clamped at either bound, activations from 0 to 1.
    let m = ArmModel::default_model();
    let q = m.reference_posture;
    let n = m.len();
    let soa = MuscleSoa::new(&m.consts);
    let mut cases = vec![
        (0.0, 0.0, 0.0),
        (0.05, 2e-3, 1e-3),
        (0.7, -3e-3, -2e-3),
        (1.0, 1e-2, 5e-2),
        (0.3, -2e-2, 0.4),
        (0.02, 3e-2, -0.5),
        (0.5, 0.0, 5.0),
        (0.9, -5e-2, -5.0),
    ];
    for k in 0..40 {
        let t = k as f64;
        cases.push((
            0.5 + 0.5 * (1.3 * t).sin(),
            8e-3 * (0.7 * t).cos(),
            2e-2 * (2.1 * t).sin(),
        ));
    }
    for (a, dl, dx) in cases {
        let act: Vec<f64> = (0..n).map(|i| (a + 0.01 * i as f64).min(1.0)).collect();
        let fce = vec![0.8; n];
        let l: Vec<f64> = m.paths.iter().map(|p| p.length(q) + dl).collect();
        let x0: Vec<f64> = m
            .consts
            .iter()
            .zip(&l)
            .map(|(c, l)| muscle::equilibrium_fibre_length(c, a, 0.8, *l - dl, 0.0).x)
            .collect();
        let guess: Vec<f64> = x0.iter().map(|x| x + dx).collect();
        let mut out = vec![FibreSolve::default(); n];
        let (mut x_soa, mut f_soa) = (vec![f64::NAN; n], vec![f64::NAN; n]);
        let it =
            muscle::implicit_fibre_steps(&m.consts, &act, &fce, &l, &x0, &guess, 1e-3, &mut out);
        let it_soa = muscle::implicit_fibre_steps_soa(
            &soa, &m.consts, &act, &fce, &l, &x0, &guess, 1e-3, &mut x_soa, &mut f_soa,
        );
        // A model whose size is not a multiple of four: the vector groups and a scalar tail.
        let k = n - 3;
        let soa_k = MuscleSoa::new(&m.consts[..k]);
        let (mut x_k, mut f_k) = (vec![f64::NAN; k], vec![f64::NAN; k]);
        let it_k = muscle::implicit_fibre_steps_soa(
            &soa_k,
            &m.consts[..k],
            &act,
            &fce,
            &l,
            &x0,
            &guess,
            1e-3,
            &mut x_k,
            &mut f_k,
        );
        let mut total_k = 0;
        for i in 0..k {
            let s = out[i];
            assert_eq!(s.x.to_bits(), x_k[i].to_bits(), "{} of {k}", m.names[i]);
            assert_eq!(
                s.force_n.to_bits(),
                f_k[i].to_bits(),
                "{} of {k}",
                m.names[i]
            );
            total_k += s.iterations as u64;
        }
        assert_eq!(it_k, total_k);
        let mut total = 0;
        for i in 0..n {
            let s =
                muscle::implicit_fibre_step(&m.consts[i], act[i], 0.8, l[i], x0[i], guess[i], 1e-3);
            assert_eq!(s, out[i], "{} a {a} dl {dl} dx {dx}", m.names[i]);
            assert_eq!(
                s.x.to_bits(),
                x_soa[i].to_bits(),
                "{} a {a} dl {dl} dx {dx}",
                m.names[i]
            );
            assert_eq!(
                s.force_n.to_bits(),
                f_soa[i].to_bits(),
                "{} a {a} dl {dl} dx {dx}",
                m.names[i]
            );
            total += s.iterations as u64;
        }
        assert_eq!(it, total);
        assert_eq!(it_soa, total);
    }
}

#[test]
fn delayed_lookup_matches_a_backward_walk() {
    // Reference: walk back from the newest sample to the newest one not after t.
    fn reference(times: &[f64], data: &[f64], t: f64) -> f64 {
        let mut i = times.len() - 1;
        while i > 0 && times[i] > t {
            i -= 1;
        }
        if times[i] > t || i == times.len() - 1 {
            return data[i];
        }
        let (ti, tj) = (times[i], times[i + 1]);
        let s = if tj > ti {
            ((t - ti) / (tj - ti)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        data[i] + s * (data[i + 1] - data[i])
    }
    let cap = 16;
    let mut h = History::new(1, cap);
    let (mut times, mut data) = (vec![], vec![]);
    let mut t = 0.0;
    // One remembered slot per delay for the hinted read, plus a hint that is always wrong.
    let mut hints = [0usize; 9];
    for k in 0..60 {
        // Uneven spacing with a repeated time now and then.
        t += if k % 7 == 3 {
            0.0
        } else {
            1e-3 * (1.0 + (k % 3) as f64)
        };
        let v = (k as f64 * 0.37).sin();
        h.push(t, &[v]);
        times.push(t);
        data.push(v);
        let keep = times.len().min(cap);
        let (tw, dw) = (&times[times.len() - keep..], &data[data.len() - keep..]);
        for (c, dt) in [-1.0, 0.0, 1e-4, 1e-3, 2.5e-3, 7e-3, 0.02, 0.05, 1.0]
            .into_iter()
            .enumerate()
        {
            let mut out = [f64::NAN];
            h.at(t - dt, &mut out);
            let want = reference(tw, dw, t - dt);
            assert_eq!(out[0], want, "k {k} dt {dt}");
            let mut hinted = [f64::NAN];
            h.at_hinted(t - dt, &mut hints[c], &mut hinted);
            assert_eq!(hinted[0].to_bits(), want.to_bits(), "hinted, k {k} dt {dt}");
            let mut wrong = (k * 5 + c * 3) % (cap + 3);
            h.at_hinted(t - dt, &mut wrong, &mut hinted);
            assert_eq!(
                hinted[0].to_bits(),
                want.to_bits(),
                "bad hint, k {k} dt {dt}"
            );
        }
    }
}

#[test]
fn delayed_lookup_at_even_spacing_finds_the_bisection_sample() {
    // The reflex delays at 1 ms (and 0.1 ms) steps: the time a delay back lands within
    // rounding of a sample time, where the fast path's prediction is off by one either way.
    for (h, cap) in [(1e-3, 64), (1e-4, 608)] {
        let mut hist = History::new(2, cap);
        let (mut times, mut data) = (vec![], vec![]);
        let mut t = 0.0;
        let mut hints = [0usize; 8];
        for k in 0..(3 * cap) {
            t += h;
            let v = [(k as f64 * 0.11).sin(), k as f64];
            hist.push(t, &v);
            times.push(t);
            data.push(v);
            let keep = times.len().min(cap);
            let (tw, dw) = (&times[times.len() - keep..], &data[data.len() - keep..]);
            for (c, d) in [0.0, 0.025, 0.030, 0.060, 1e9, -1.0, 0.5 * h, 0.025 + 1e-17]
                .into_iter()
                .enumerate()
            {
                let tq = t - d;
                let mut out = [f64::NAN; 2];
                hist.at(tq, &mut out);
                // The hinted read (as the arm makes it, one per delay) finds the same.
                let mut hinted = [f64::NAN; 2];
                hist.at_hinted(tq, &mut hints[c], &mut hinted);
                assert_eq!(
                    hinted.map(f64::to_bits),
                    out.map(f64::to_bits),
                    "h {h} k {k} d {d}"
                );
                // Reference: the newest sample not after tq, interpolated towards the next.
                let mut i = tw.len() - 1;
                while i > 0 && tw[i] > tq {
                    i -= 1;
                }
                for c in 0..2 {
                    let want = if tw[i] > tq || i == tw.len() - 1 {
                        dw[i][c]
                    } else {
                        let s = ((tq - tw[i]) / (tw[i + 1] - tw[i])).clamp(0.0, 1.0);
                        dw[i][c] + s * (dw[i + 1][c] - dw[i][c])
                    };
                    assert_eq!(out[c], want, "h {h} k {k} d {d}");
                }
                // The split read: the two samples and the weight exactly when the reference
                // interpolates, forming the same values.
                let mut hint = hints[c];
                let interpolates = !(tw[i] > tq || i == tw.len() - 1);
                match hist.between_hinted(tq, &mut hint) {
                    Some(b) => {
                        assert!(interpolates, "h {h} k {k} d {d}");
                        for (c, o) in out.iter().enumerate() {
                            let v = b.a[c] + b.s * (b.b[c] - b.a[c]);
                            assert_eq!(v.to_bits(), o.to_bits(), "h {h} k {k} d {d}");
                        }
                    }
                    None => assert!(!interpolates, "h {h} k {k} d {d}"),
                }
            }
        }
    }
}

#[test]
fn vector_and_scalar_paths_step_to_the_same_bits() {
    // Every subject, with an interaction force and FES so that every branch runs: a trial on
    // the vector paths (where the CPU has AVX2) and the same trial on the scalar ones agree
    // bit for bit at every step.
    let mut m = ArmModel::default_model();
    m.skeleton.shoulder = DEFAULT_SHOULDER;
    let e = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    let targets: Vec<_> = (0..600).map(|k| e.target(k as f64 * 1e-3)).collect();
    let run = |s: Subject, scalar: bool| {
        pulsr_arm::cpu::set_scalar_only(scalar);
        let mut a = VirtualArm::new(m.clone(), s.params(), 5).unwrap();
        a.initialize(0.0, targets[0], [0.0; 2], 0.0);
        let mut trace = Vec::new();
        for (k, tg) in targets.iter().enumerate() {
            let f = [3.0 * (k as f64 * 0.01).sin(), -2.0];
            a.set_inputs(*tg, f, if k > 300 { 0.2 } else { 0.0 });
            a.step(1e-3);
            let h = a.hand();
            trace.push(h[0].to_bits());
            trace.push(h[1].to_bits());
            trace.extend(a.forces().iter().map(|v| v.to_bits()));
            trace.extend(a.fibre_lengths().iter().map(|v| v.to_bits()));
            trace.extend(a.activations().iter().map(|v| v.to_bits()));
        }
        pulsr_arm::cpu::set_scalar_only(false);
        (trace, a.newton_iterations())
    };
    for s in Subject::ALL {
        let (vector, it_v) = run(s, false);
        let (scalar, it_s) = run(s, true);
        assert_eq!(it_v, it_s, "{}", s.name());
        let first = vector.iter().zip(&scalar).position(|(a, b)| a != b);
        assert_eq!(
            first,
            None,
            "{}: first difference at value {first:?}",
            s.name()
        );
    }
}

#[test]
fn batched_activation_decays_are_the_scalar_exp_bit_for_bit() {
    // Every muscle (four per vector where the CPU has AVX2, and the tail), excitations that
    // change, stay (cached: the old factor stays), are NaN, and steps so long that the exp's
    // argument leaves the inlined range (the library's value then, as in the scalar code).
    let m = ArmModel::default_model();
    let n = m.consts.len();
    let soa = MuscleSoa::new(&m.consts);
    let mut decay = vec![0.0; n];
    let mut decay_u = vec![-1.0; n];
    let mut u = vec![0.0; n];
    for (round, h) in [1e-3, 1e-3, 5e-3, 40.0, 1e-3, 1e4, 1e-3]
        .into_iter()
        .enumerate()
    {
        for (i, v) in u.iter_mut().enumerate() {
            // Half the muscles keep their excitation every other round.
            if round % 2 == 0 || i % 2 == 0 {
                *v = ((i * 7 + round * 3) % 11) as f64 / 10.0;
            }
        }
        if round == 4 {
            u[5] = f64::NAN;
        }
        let (was, was_u) = (decay.clone(), decay_u.clone());
        muscle::activation_decays_cached(&soa, &u, h, &mut decay, &mut decay_u);
        for (i, c) in m.consts.iter().enumerate() {
            let want = if u[i] != was_u[i] {
                pulsr_arm::exp::exp(-(c.c1 * u[i] + c.c2) * h)
            } else {
                was[i]
            };
            assert_eq!(
                decay[i].to_bits(),
                want.to_bits(),
                "muscle {i}, round {round}, u {}, h {h}",
                u[i]
            );
            assert_eq!(
                decay_u[i].to_bits(),
                if u[i] != was_u[i] { u[i] } else { was_u[i] }.to_bits()
            );
        }
    }
}

#[test]
fn batched_planned_forces_are_the_scalar_model_bit_for_bit() {
    // The static optimisation's muscle model on a plan for every muscle (pennate and
    // parallel-fibred), with planned length changes that clamp the fibre at either end,
    // shortening and lengthening rates, and a NaN plan (scalar path for its four).
    let m = ArmModel::default_model();
    let n = m.consts.len();
    let soa = MuscleSoa::new(&m.consts);
    let q = m.reference_posture;
    let len: Vec<f64> = m.paths.iter().map(|p| p.length(q)).collect();
    let (mut fa, mut fp) = (vec![0.0; n], vec![0.0; n]);
    for case in 0..60 {
        let t = case as f64;
        let x: Vec<f64> = (0..n)
            .map(|i| 0.6 + 0.01 * ((i * 5 + case) % 70) as f64)
            .collect();
        let dl = 0.002 * (0.7 * t).sin() * if case % 10 == 3 { 100.0 } else { 1.0 };
        let mut lam: Vec<f64> = len.iter().map(|l| l + dl).collect();
        if case == 17 {
            lam[6] = f64::NAN;
        }
        let lam_dot: Vec<f64> = (0..n).map(|i| 0.05 * (t + i as f64).cos()).collect();
        let fce: Vec<f64> = (0..n).map(|i| 0.5 + 0.05 * i as f64).collect();
        let plan = muscle::Plan {
            x: &x,
            len: &len,
            lam: &lam,
            lam_dot: &lam_dot,
            fce_scale: &fce,
        };
        muscle::planned_forces(&soa, &m.consts, &plan, &mut fa, &mut fp);
        for (i, c) in m.consts.iter().enumerate() {
            let (_, cosp0, ..) = muscle::fibre_geometry(c, x[i]);
            let xp = (x[i] + (lam[i] - len[i]) / (c.lceopt * cosp0))
                .clamp(c.x_min, muscle::MAX_FIBRE_LENGTH);
            let (_, cosp, ..) = muscle::fibre_geometry(c, xp);
            let v = lam_dot[i] / (c.lceopt * cosp);
            let (wa, wp) = muscle::fibre_force_split_cos(c, fce[i], xp, v, cosp);
            assert_eq!(
                fa[i].to_bits(),
                wa.to_bits(),
                "active, muscle {i}, case {case}"
            );
            assert_eq!(
                fp[i].to_bits(),
                wp.to_bits(),
                "passive, muscle {i}, case {case}"
            );
        }
    }
}

#[test]
fn batched_activation_inversion_is_the_one_muscle_solve_bit_for_bit() {
    // Targets out of reach at either end, within reach, equal to the start, a NaN target, and
    // lead times from short to long (a long one leaves the vector exp's range: scalar path).
    let m = ArmModel::default_model();
    let n = m.consts.len();
    let soa = MuscleSoa::new(&m.consts);
    let mut u = vec![0.0; n];
    for tau in [0.005, 0.03, 0.1, 2.0, 10.0] {
        let decays: Vec<_> = m
            .consts
            .iter()
            .map(|c| muscle::activation_decays(c, tau))
            .collect();
        for case in 0..40 {
            let a0: Vec<f64> = (0..n)
                .map(|i| ((i * 3 + case) % 10) as f64 / 10.0)
                .collect();
            let mut target: Vec<f64> = (0..n)
                .map(|i| ((i * 7 + case * 5) % 23) as f64 / 20.0 - 0.05)
                .collect();
            target[case % n] = a0[case % n];
            if case == 11 {
                target[9] = f64::NAN;
            }
            muscle::invert_activations(&soa, &m.consts, &a0, &target, tau, &decays, &mut u);
            for (i, c) in m.consts.iter().enumerate() {
                let want = muscle::invert_activation_with(c, a0[i], target[i], tau, decays[i]);
                assert_eq!(
                    u[i].to_bits(),
                    want.to_bits(),
                    "muscle {i}, tau {tau}, case {case}: a0 {} target {}",
                    a0[i],
                    target[i]
                );
            }
        }
    }
}

#[test]
fn one_pass_step_equals_the_separate_loops_for_any_muscle_count() {
    // The vector step (four muscles per lane group, the rest one at a time) against the
    // scalar loops on models of 16 to 19 muscles (tails of 0 to 3), every subject, with an
    // interaction force, FES from the middle on, a communication step that is not a whole
    // number of 1 ms steps on the odd models, and a relaxed arm (no command, no impedance)
    // at the end of the even ones.
    let base: pulsr_arm::model::ModelFile =
        serde_json::from_str(pulsr_arm::model::DEFAULT_MODEL_JSON).unwrap();
    let e = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    let targets: Vec<_> = (0..400).map(|k| e.target(k as f64 * 1.3e-3)).collect();
    for extra in 0..4 {
        let mut f = base.clone();
        for k in 0..extra {
            let mut m = f.muscles[(5 * k + 3) % base.muscles.len()].clone();
            m.name = format!("{}_copy{k}", m.name);
            m.fmax_n *= 0.7;
            m.pennation_deg = if k == 1 { 0.0 } else { m.pennation_deg + 4.0 };
            f.muscles.push(m);
        }
        let mut model = ArmModel::from_file(&f).unwrap();
        assert_eq!(model.len(), 16 + extra);
        model.skeleton.shoulder = DEFAULT_SHOULDER;
        let h = if extra % 2 == 1 { 1.3e-3 } else { 1e-3 };
        let run = |s: Subject, scalar: bool| {
            pulsr_arm::cpu::set_scalar_only(scalar);
            let mut a = VirtualArm::new(model.clone(), s.params(), 9).unwrap();
            a.initialize(0.0, targets[0], [0.0; 2], 0.0);
            let mut trace = Vec::new();
            for (k, tg) in targets.iter().enumerate() {
                if k == 330 && extra % 2 == 0 {
                    a.relax();
                }
                let f = [2.0 * (k as f64 * 0.02).cos(), 1.5];
                a.set_inputs(*tg, f, if k > 200 { 0.3 } else { 0.0 });
                a.step(h);
                let p = a.hand();
                trace.extend([p[0].to_bits(), p[1].to_bits()]);
                for v in [
                    a.forces(),
                    a.hill_forces(),
                    a.fibre_lengths(),
                    a.activations(),
                ] {
                    trace.extend(v.iter().map(|v| v.to_bits()));
                }
                trace.extend(a.excitations().iter().map(|v| v.to_bits()));
                let t = a.muscle_torque();
                trace.extend([t[0].to_bits(), t[1].to_bits()]);
            }
            pulsr_arm::cpu::set_scalar_only(false);
            (trace, a.newton_iterations())
        };
        for s in Subject::ALL {
            let (vector, it_v) = run(s, false);
            let (scalar, it_s) = run(s, true);
            assert_eq!(it_v, it_s, "{} muscles, {}", 16 + extra, s.name());
            let first = vector.iter().zip(&scalar).position(|(a, b)| a != b);
            assert_eq!(
                first,
                None,
                "{} muscles, {}: first difference at value {first:?}",
                16 + extra,
                s.name()
            );
        }
    }
}

/// A step no longer than `max_step` (run without the split's arithmetic) is the single internal
/// step the split gives: bitwise the state of an arm whose `max_step` lies just below the step,
/// which takes the split (1 + 5e-10 less 1e-9 rounds up to one step of h / 1).
#[test]
fn a_step_up_to_max_step_is_the_split_s_single_step() {
    let mut m = ArmModel::default_model();
    m.skeleton.shoulder = DEFAULT_SHOULDER;
    let e = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    for h in [1e-3, 0.4e-3, 0.7e-3] {
        let mut a = VirtualArm::new(m.clone(), Subject::Unimpaired.params(), 5).unwrap();
        a.initialize(0.0, e.target(0.0), [0.0; 2], 0.0);
        let mut b = a.clone();
        b.max_step = h / (1.0 + 5e-10);
        assert!(b.max_step < h);
        for k in 0..300 {
            let tg = e.target(k as f64 * h);
            a.set_inputs(tg, [0.5, -0.2], 0.0);
            b.set_inputs(tg, [0.5, -0.2], 0.0);
            assert_eq!(a.step(h), 1);
            assert_eq!(b.step(h), 1);
        }
        assert_eq!(a.q(), b.q(), "h = {h}");
        assert_eq!(a.qd(), b.qd(), "h = {h}");
        assert_eq!(a.forces(), b.forces(), "h = {h}");
        assert_eq!(a.activations(), b.activations(), "h = {h}");
        assert_eq!(a.time(), b.time(), "h = {h}");
        // Longer steps split into equal internal steps of at most max_step.
        assert_eq!(a.step(2.5 * a.max_step), 3);
    }
}
