//! DAS3 muscle curves against the paper's equations, isometric force, element equilibrium,
//! implicit contraction dynamics against a much smaller step, exact activation dynamics.
use pulsr_arm::muscle::*;
use pulsr_arm::ArmModel;

fn fd(f: impl Fn(f64) -> f64, x: f64) -> f64 {
    let h = 1e-6;
    (f(x + h) - f(x - h)) / (2.0 * h)
}

#[test]
fn force_length_is_the_gaussian_of_eq4_with_its_slope() {
    assert_eq!(force_length(1.0).0, 1.0);
    for x in [0.5, 0.8, 1.0, 1.2, 1.56, 1.9] {
        let (f, df) = force_length(x);
        assert!((f - (-((x - 1.0) / 0.56f64).powi(2)).exp()).abs() < 1e-15);
        assert!((df - fd(|x| force_length(x).0, x)).abs() < 1e-8, "x {x}");
    }
    assert!((force_length(1.56).0 - (-1.0f64).exp()).abs() < 1e-12);
}

#[test]
fn force_velocity_follows_eq5_and_its_slope_is_continuous_at_zero() {
    assert_eq!(force_velocity(0.0).0, 1.0);
    assert!(force_velocity(-V_MAX).0.abs() < 1e-15);
    assert!((force_velocity(1e9).0 - G_MAX).abs() < 1e-6);
    for v in [-9.0, -5.0, -1.0, -0.1, 0.1, 1.0, 5.0] {
        let (f, df) = force_velocity(v);
        let expect = if v <= 0.0 {
            (V_MAX + v) / (V_MAX - v / A_FV)
        } else {
            (G_MAX * v + C3) / (v + C3)
        };
        assert!((f - expect).abs() < 1e-15, "v {v}");
        assert!((df - fd(|v| force_velocity(v).0, v)).abs() < 1e-7, "v {v}");
    }
    // c3 makes the one-sided slopes equal: (1 + 1/A)/Vmax on both sides.
    let left = force_velocity(-1e-12).1;
    let right = force_velocity(1e-12).1;
    assert!((left - right).abs() < 1e-9 * left, "{left} {right}");
    assert!((left - (1.0 + 1.0 / A_FV) / V_MAX).abs() < 1e-9);
    // Value continuity too.
    assert!((force_velocity(-1e-9).0 - force_velocity(1e-9).0).abs() < 1e-9);
}

fn one(name: &str) -> MuscleConsts {
    let m = ArmModel::default_model();
    m.consts[m.index_of(name).unwrap()].clone()
}

#[test]
fn elastic_elements_meet_the_papers_calibration_points() {
    for name in [
        "deltoid_scapular",
        "triceps_long",
        "biceps_long",
        "teres_major",
    ] {
        let c = one(name);
        // SE: Fmax at 4 % strain (plus the small linear k1 term).
        let e = 0.04 * c.see_slack;
        let (f, df) = see_force(&c, e);
        assert!((f - (1.0 + c.see_k1 * e)).abs() < 1e-12, "{name}");
        assert!((df - fd(|e| see_force(&c, e).0, e)).abs() < 1e-5 * df);
        // Below slack only k1 acts: k1 = 10 N/m.
        assert!((see_force(&c, -0.001).0 * c.fmax - (-0.01)).abs() < 1e-12);
        // PE: Fmax at the longest force-producing length 1 + W when PEEslack < 1 + W.
        if c.pee_slack < 1.0 + W - PEE_SPAN_MIN {
            let x = 1.0 + W;
            let (f, _) = pee_force(&c, x);
            assert!(
                (f - (1.0 + c.pee_k1 * (x - c.pee_slack))).abs() < 1e-12,
                "{name}"
            );
        }
        let (_, dp) = pee_force(&c, c.pee_slack + 0.1);
        assert!((dp - fd(|x| pee_force(&c, x).0, c.pee_slack + 0.1)).abs() < 1e-6);
    }
}

#[test]
fn isometric_force_is_fmax_at_optimal_length_and_full_activation() {
    for name in ["biceps_short", "triceps_medial", "deltoid_clavicular"] {
        let c = one(name);
        let (fa, _) = fibre_force_split(&c, 1.0, 1.0, 0.0);
        let (_, cosp, ..) = fibre_geometry(&c, 1.0);
        assert!((fa - c.fmax * cosp).abs() < 1e-9, "{name}");
        // The musculotendon length at which a fully active fibre sits at L_CEopt in balance.
        let target = (1.0 + pee_force(&c, 1.0).0) * cosp;
        let mut e = 0.04 * c.see_slack;
        for _ in 0..50 {
            let (f, df) = see_force(&c, e);
            e -= (f - target) / df;
        }
        let l = fibre_geometry(&c, 1.0).0 + c.see_slack + e;
        let s = equilibrium_fibre_length(&c, 1.0, 1.0, l, 0.0);
        assert!((s.x - 1.0).abs() < 1e-9, "{name}: {}", s.x);
        // Tendon force = active Fmax + the parallel element's small k1 term (10 N/m).
        assert!(
            (s.force_n - c.fmax * target).abs() < 1e-6 * c.fmax,
            "{name}: {} vs {}",
            s.force_n,
            c.fmax * target
        );
        assert!((s.force_n - c.fmax * cosp).abs() < 2e-3 * c.fmax);
    }
}

#[test]
fn series_and_parallel_forces_balance_at_equilibrium() {
    let m = ArmModel::default_model();
    for (k, c) in m.consts.iter().enumerate() {
        for a in [0.0, 0.01, 0.3, 1.0] {
            for v in [-2.0, 0.0, 1.0] {
                let l = m.paths[k].length(m.reference_posture) + 0.004;
                let s = equilibrium_fibre_length(c, a, 1.0, l, v);
                let (f1, _) = force_length(s.x);
                let (f2, _) = force_velocity(v);
                let (f3, _) = pee_force(c, s.x);
                let (proj, cosp, ..) = fibre_geometry(c, s.x);
                let fibre = (a * f1 * f2 + f3 + BETA * v) * cosp * c.fmax;
                let tendon = see_force(c, l - proj - c.see_slack).0 * c.fmax;
                assert!(
                    (fibre - tendon).abs() < 1e-7 * c.fmax,
                    "{} a {a} v {v}: {fibre} vs {tendon}",
                    m.names[k]
                );
                assert!((s.force_n - tendon).abs() < 1e-9 * c.fmax);
            }
        }
    }
}

/// Tendon forces along a sinusoidal stretch with implicit Euler at step h.
fn run(c: &MuscleConsts, a: f64, l0: f64, h: f64, t_end: f64) -> Vec<(f64, f64)> {
    let len = |t: f64| l0 + 0.006 * (2.0 * std::f64::consts::PI * 1.5 * t).sin();
    let mut x = equilibrium_fibre_length(c, a, 1.0, len(0.0), 0.0).x;
    let mut xp = x;
    let mut out = vec![];
    let n = (t_end / h).round() as usize;
    for k in 1..=n {
        let t = k as f64 * h;
        let s = implicit_fibre_step(c, a, 1.0, len(t), x, 2.0 * x - xp, h);
        xp = x;
        x = s.x;
        out.push((t, s.force_n));
    }
    out
}

#[test]
fn implicit_contraction_dynamics_at_1ms_matches_a_50_times_smaller_step_with_no_activation_floor() {
    let m = ArmModel::default_model();
    for (k, c) in m.consts.iter().enumerate() {
        let l0 = m.paths[k].length(m.reference_posture);
        for a in [0.0, 0.001, 0.05, 0.5] {
            let coarse = run(c, a, l0, 1e-3, 1.0);
            let fine = run(c, a, l0, 2e-5, 1.0);
            let mut se = 0.0;
            let mut sf = 0.0;
            for (i, (t, f)) in coarse.iter().enumerate() {
                let (tf, ff) = fine[(i + 1) * 50 - 1];
                assert!((tf - t).abs() < 1e-9);
                assert!(
                    f.is_finite() && *f < 2.0 * c.fmax,
                    "{} a {a}: diverged",
                    m.names[k]
                );
                se += (f - ff).powi(2);
                sf += ff * ff;
            }
            let rms_err = (se / coarse.len() as f64).sqrt();
            let rms = (sf / coarse.len() as f64).sqrt();
            assert!(
                rms_err < 0.02 * rms + 0.05,
                "{} a {a}: rms error {rms_err} N of {rms} N",
                m.names[k]
            );
        }
    }
}

#[test]
fn activation_step_is_exact_for_held_excitation() {
    let c = one("biceps_long");
    for (a0, u) in [(0.0, 1.0), (0.8, 0.05), (0.3, 0.3), (0.1, 0.6)] {
        // RK4 reference of eq 2 with 1e-6 s steps.
        let f = |a: f64| (u / 15.9e-3 + (1.0 - u) / 57.2e-3) * (u - a);
        let mut a = a0;
        let h = 1e-6;
        for _ in 0..10_000 {
            let k1 = f(a);
            let k2 = f(a + 0.5 * h * k1);
            let k3 = f(a + 0.5 * h * k2);
            let k4 = f(a + h * k3);
            a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        assert!(
            (activation_step(&c, a0, u, 0.01) - a).abs() < 1e-12,
            "a0 {a0} u {u}"
        );
    }
}

#[test]
fn inverting_activation_dynamics_reaches_the_wanted_activation() {
    let c = one("triceps_lateral");
    for (a0, want) in [(0.02, 0.2), (0.3, 0.27), (0.1, 0.1), (0.0, 0.01)] {
        let u = invert_activation(&c, a0, want, 0.008);
        assert!((0.0..=1.0).contains(&u));
        assert!(
            (activation_step(&c, a0, u, 0.008) - want).abs() < 1e-10,
            "a0 {a0} want {want} u {u}"
        );
    }
    // Out of reach: clipped at 1 and 0.
    assert_eq!(invert_activation(&c, 0.0, 0.9, 0.005), 1.0);
    assert_eq!(invert_activation(&c, 0.9, 0.0, 0.005), 0.0);
}

#[test]
fn moment_arms_are_minus_the_length_gradient() {
    let m = ArmModel::default_model();
    for (k, p) in m.paths.iter().enumerate() {
        for q0 in [0.2, 0.6, 1.2, 2.0] {
            for q1 in [0.3, 1.0, 1.8, 2.5] {
                let r = p.moment_arms([q0, q1]);
                let d0 = fd(|x| p.length([x, q1]), q0);
                let d1 = fd(|x| p.length([q0, x]), q1);
                assert!(
                    (r[0] + d0).abs() < 1e-9 && (r[1] + d1).abs() < 1e-9,
                    "{}",
                    m.names[k]
                );
            }
        }
    }
}
