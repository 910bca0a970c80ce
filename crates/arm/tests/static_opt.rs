//! Static optimisation: the exact active-set solver against a general QP solver (Clarabel),
//! feasible torques reproduced to 1e-6 relative, bounds never violated, infeasible torques
//! degrading into weighted least squares with the shortfall reported.
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SupportedConeT::*};
use pulsr_arm::rng::Rng;
use pulsr_arm::static_opt::StaticOptimizer;
use pulsr_arm::ArmModel;

/// Clarabel on min sum a^2 + w |s|^2 s.t. A a + s = b, lb <= a <= ub (w = None: s = 0).
fn clarabel(cols: &[[f64; 2]], b: [f64; 2], lb: &[f64], ub: &[f64], w: Option<f64>) -> Vec<f64> {
    let n = cols.len();
    let nv = if w.is_some() { n + 2 } else { n };
    let mut p = vec![vec![0.0; nv]; nv];
    for (i, row) in p.iter_mut().enumerate().take(n) {
        row[i] = 2.0;
    }
    if let Some(w) = w {
        p[n][n] = 2.0 * w;
        p[n + 1][n + 1] = 2.0 * w;
    }
    let mut a = vec![vec![0.0; nv]; 2 + 2 * n];
    let mut rhs = vec![b[0], b[1]];
    for (i, c) in cols.iter().enumerate() {
        a[0][i] = c[0];
        a[1][i] = c[1];
    }
    if w.is_some() {
        a[0][n] = 1.0;
        a[1][n + 1] = 1.0;
    }
    for i in 0..n {
        a[2 + i][i] = 1.0;
        a[2 + n + i][i] = -1.0;
    }
    rhs.extend_from_slice(ub);
    rhs.extend(lb.iter().map(|l| -l));
    let pm = CscMatrix::from(&p);
    let am = CscMatrix::from(&a);
    let q = vec![0.0; nv];
    let cones = [ZeroConeT(2), NonnegativeConeT(2 * n)];
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        ..Default::default()
    };
    let mut s = DefaultSolver::new(&pm, &q, &am, &rhs, &cones, settings).unwrap();
    s.solve();
    assert!(
        matches!(
            s.solution.status,
            clarabel::solver::SolverStatus::Solved | clarabel::solver::SolverStatus::AlmostSolved
        ),
        "clarabel: {:?}",
        s.solution.status
    );
    s.solution.x[..n].to_vec()
}

fn random_cols(rng: &mut Rng, n: usize) -> Vec<[f64; 2]> {
    // Like the arm's: N m per unit activation, mixed signs, some one-joint muscles.
    (0..n)
        .map(|i| {
            let s = 5.0 + 80.0 * rng.uniform();
            let sign = |r: &mut Rng| if r.uniform() < 0.5 { -1.0 } else { 1.0 };
            match i % 3 {
                0 => [sign(rng) * s, 0.0],
                1 => [0.0, sign(rng) * s],
                _ => [sign(rng) * s * rng.uniform(), sign(rng) * s * rng.uniform()],
            }
        })
        .collect()
}

fn objective(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum()
}

#[test]
fn feasible_torques_match_clarabel_and_are_reproduced_to_1e6() {
    let mut rng = Rng::new(7);
    let mut so = StaticOptimizer::default();
    for trial in 0..300 {
        let n = 6 + trial % 11;
        let cols = random_cols(&mut rng, n);
        let lb: Vec<f64> = (0..n)
            .map(|_| {
                if rng.uniform() < 0.5 {
                    0.0
                } else {
                    0.05 * rng.uniform()
                }
            })
            .collect();
        let ub = vec![1.0; n];
        // A torque made by a random admissible activation is feasible.
        let truth: Vec<f64> = (0..n)
            .map(|i| lb[i] + (ub[i] - lb[i]) * rng.uniform().powi(3))
            .collect();
        let b = [0, 1].map(|j| cols.iter().zip(&truth).map(|(c, a)| c[j] * a).sum::<f64>());
        let mut a = vec![0.0; n];
        if trial % 2 == 0 {
            so.reset(); // cold start (y = 0: every muscle exactly at a zero lower bound)
        }
        let r = so.solve(&cols, b, &lb, &ub, &mut a);
        assert!(r.converged, "trial {trial}");
        for i in 0..n {
            assert!(a[i] >= lb[i] && a[i] <= ub[i], "bounds violated");
        }
        let made = [0, 1].map(|j| cols.iter().zip(&a).map(|(c, a)| c[j] * a).sum::<f64>());
        let scale = b[0].abs().max(b[1].abs());
        assert!(
            (made[0] - b[0]).abs().max((made[1] - b[1]).abs()) <= 1e-6 * scale,
            "trial {trial}: {made:?} vs {b:?}"
        );
        let reference = clarabel(&cols, b, &lb, &ub, None);
        let rmade = [0, 1].map(|j| {
            cols.iter()
                .zip(&reference)
                .map(|(c, a)| c[j] * a)
                .sum::<f64>()
        });
        assert!(
            objective(&a) <= objective(&reference) * (1.0 + 1e-6) + 1e-12,
            "trial {trial}: not optimal {} vs {} made {rmade:?} b {b:?}\n{a:?}\n{reference:?}",
            objective(&a),
            objective(&reference)
        );
        for i in 0..n {
            assert!(
                (a[i] - reference[i]).abs() < 1e-5,
                "trial {trial} muscle {i}: {} vs {}",
                a[i],
                reference[i]
            );
        }
    }
}

#[test]
fn infeasible_torques_give_the_weighted_least_squares_solution_and_the_shortfall() {
    let mut rng = Rng::new(11);
    let mut so = StaticOptimizer::default();
    so.reserve_rel = 1e-3; // a moderate weight the reference solver can handle well
    for trial in 0..100 {
        let n = 8 + trial % 8;
        let cols = random_cols(&mut rng, n);
        let lb = vec![0.0; n];
        let ub = vec![1.0; n];
        let cap: f64 = cols.iter().map(|c| c[0].abs() + c[1].abs()).sum();
        let b = [
            cap * (rng.uniform() - 0.5) * 3.0,
            cap * (rng.uniform() - 0.5) * 3.0,
        ];
        let mut a = vec![0.0; n];
        let r = so.solve(&cols, b, &lb, &ub, &mut a);
        assert!(r.converged);
        let w = 1.0 / so.epsilon(&cols);
        let reference = clarabel(&cols, b, &lb, &ub, Some(w));
        let primal = |x: &[f64]| {
            let made = [0, 1].map(|j| cols.iter().zip(x).map(|(c, a)| c[j] * a).sum::<f64>());
            objective(x) + w * ((b[0] - made[0]).powi(2) + (b[1] - made[1]).powi(2))
        };
        // Never worse than the interior-point reference (which stops at its own tolerance).
        assert!(
            primal(&a) <= primal(&reference) * (1.0 + 1e-9),
            "trial {trial}: {} vs {}",
            primal(&a),
            primal(&reference)
        );
        for i in 0..n {
            assert!(a[i] >= 0.0 && a[i] <= 1.0);
            assert!(
                (a[i] - reference[i]).abs() < 1e-3,
                "trial {trial}: {} vs {}",
                a[i],
                reference[i]
            );
        }
        let made = [0, 1].map(|j| cols.iter().zip(&a).map(|(c, a)| c[j] * a).sum::<f64>());
        assert!((r.shortfall[0] - (b[0] - made[0])).abs() < 1e-9 * cap);
    }
    // With the default (heavy) reserve an out-of-reach torque saturates the agonists and the
    // shortfall is what is missing.
    let cols = vec![
        [10.0, 0.0],
        [20.0, 0.0],
        [-15.0, 0.0],
        [0.0, 5.0],
        [0.0, -5.0],
    ];
    let mut so = StaticOptimizer::default();
    let mut a = vec![0.0; 5];
    let r = so.solve(&cols, [50.0, -2.0], &[0.0; 5], &[1.0; 5], &mut a);
    assert_eq!((a[0], a[1], a[2]), (1.0, 1.0, 0.0));
    assert!(
        (r.shortfall[0] - 20.0).abs() < 1e-6 && r.shortfall[1].abs() < 1e-6,
        "{r:?}"
    );
}

#[test]
fn arm_torques_are_met_with_the_real_muscle_columns() {
    let m = ArmModel::default_model();
    let q = m.reference_posture;
    let cols: Vec<[f64; 2]> = m
        .paths
        .iter()
        .zip(&m.consts)
        .map(|(p, c)| {
            let r = p.moment_arms(q);
            let (fa, _) = pulsr_arm::muscle::fibre_force_split(c, 1.0, 1.0, 0.0);
            [r[0] * fa, r[1] * fa]
        })
        .collect();
    let n = cols.len();
    let mut so = StaticOptimizer::default();
    let mut a = vec![0.0; n];
    for b in [[1.0, 0.5], [-3.0, 2.0], [0.01, -0.02], [20.0, -15.0]] {
        let r = so.solve(&cols, b, &vec![0.02; n], &vec![1.0; n], &mut a);
        assert!(r.converged);
        let made = [0, 1].map(|j| cols.iter().zip(&a).map(|(c, a)| c[j] * a).sum::<f64>());
        assert!(
            (made[0] - b[0]).abs() < 1e-6 * b[0].abs()
                && (made[1] - b[1]).abs() < 1e-6 * b[1].abs(),
            "{made:?} {b:?}"
        );
        let reference = clarabel(&cols, b, &vec![0.02; n], &vec![1.0; n], None);
        assert!(objective(&a) <= objective(&reference) * (1.0 + 1e-7));
    }
}

#[test]
fn array_passes_solve_bit_for_bit_as_the_one_muscle_loop() {
    // Feasible and infeasible torques, tight and loose bounds, warm starts carried from solve
    // to solve (as the arm's control ticks do), on the vector passes where the CPU has AVX2
    // and on the scalar ones, against the one-muscle-at-a-time reference.
    let mut rng = Rng::new(11);
    for scalar in [false, true] {
        pulsr_arm::cpu::set_scalar_only(scalar);
        for n in [1, 3, 16, 17] {
            let (mut fast, mut slow) = (StaticOptimizer::default(), StaticOptimizer::default());
            for case in 0..80 {
                let cols = random_cols(&mut rng, n);
                let scale = if case % 7 == 3 { 400.0 } else { 30.0 };
                let b = [scale * (rng.uniform() - 0.5), scale * (rng.uniform() - 0.5)];
                let floor = if case % 2 == 0 { 0.0 } else { 0.05 };
                let lb = vec![floor; n];
                let ub: Vec<f64> = (0..n)
                    .map(|i| {
                        if case % 5 == 1 && i % 4 == 0 {
                            0.3
                        } else {
                            1.0
                        }
                    })
                    .collect();
                if case % 11 == 0 {
                    fast.reset();
                    slow.reset();
                }
                let (mut a_fast, mut a_slow) = (vec![f64::NAN; n], vec![f64::NAN; n]);
                let rf = fast.solve(&cols, b, &lb, &ub, &mut a_fast);
                let rs = slow.solve_reference(&cols, b, &lb, &ub, &mut a_slow);
                assert_eq!(rf.iterations, rs.iterations, "n {n} case {case}");
                assert_eq!(rf.converged, rs.converged, "n {n} case {case}");
                assert_eq!(
                    rf.shortfall.map(f64::to_bits),
                    rs.shortfall.map(f64::to_bits),
                    "n {n} case {case}"
                );
                let bits = |a: &[f64]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a_fast), bits(&a_slow), "n {n} case {case}");
            }
        }
    }
    pulsr_arm::cpu::set_scalar_only(false);
}
