//! The master on the two-mass oscillator, whose exact coupled solution is known: each unit
//! integrates its own mass exactly with the other's position held, so the error measured is
//! the coupling error of the algorithm alone. Run with `--nocapture` to see the table.

use pulsr_master::analytic::{implicit_coupled_step, two_mass_exact, SpringMass, SpringMassParams};
use pulsr_master::*;

const T_END: f64 = 5.0;
const STEPS: [f64; 5] = [0.1, 0.05, 0.025, 0.0125, 0.00625];

fn pair() -> (SpringMassParams, SpringMassParams) {
    // Modes at about 1.7 and 2.6 rad/s: several periods in 5 s.
    (
        SpringMassParams {
            m: 1.0,
            k: 4.0,
            kc: 2.0,
            x0: 0.1,
            v0: 0.0,
        },
        SpringMassParams {
            m: 2.0,
            k: 1.0,
            kc: 2.0,
            x0: -0.05,
            v0: 0.3,
        },
    )
}

fn spec(name: &str, p: &SpringMassParams) -> UnitSpec {
    UnitSpec::model(name, "spring_mass")
        .param("m", p.m)
        .param("k", p.k)
        .param("kc", p.kc)
        .param("x0", p.x0)
        .param("v0", p.v0)
}

fn system(h: f64, algorithm: AlgorithmSpec) -> SystemDescription {
    let (a, b) = pair();
    SystemDescription::new(h, T_END)
        .unit(spec("a", &a))
        .unit(spec("b", &b))
        .connect("a.x", "b.x_other")
        .connect("b.x", "a.x_other")
        .algorithm(algorithm)
        .record_all(["a.x", "a.v", "b.x", "b.v"])
}

fn run(h: f64, algorithm: AlgorithmSpec) -> (Recording, RunSummary) {
    let mut loader = Loader::new().with_registry(ModelRegistry::new().with::<SpringMass>());
    let mut sim = loader.build(&system(h, algorithm)).expect("system builds");
    let summary = sim.run().expect("system runs");
    (sim.into_recording(), summary)
}

/// Max over the communication points of the position error of both masses (m).
fn max_error(rec: &Recording) -> f64 {
    let (a, b) = pair();
    (0..rec.len())
        .map(|i| {
            let row = rec.row(i);
            let ex = two_mass_exact(&a, &b, row[0]);
            (row[1] - ex[0]).abs().max((row[3] - ex[2]).abs())
        })
        .fold(0.0, f64::max)
}

fn gs() -> AlgorithmSpec {
    AlgorithmSpec::GaussSeidel {
        order: vec!["a".into(), "b".into()],
    }
}
fn jacobi() -> AlgorithmSpec {
    AlgorithmSpec::Jacobi { order: vec![] }
}
fn iterative(hold: InputHold) -> AlgorithmSpec {
    AlgorithmSpec::IterativeGaussSeidel {
        order: vec!["a".into(), "b".into()],
        tolerance: 1e-13,
        max_iterations: 100,
        hold,
    }
}

/// Errors for each step size and the observed orders log2(e(h) / e(h/2)).
fn convergence(algorithm: fn() -> AlgorithmSpec) -> (Vec<f64>, Vec<f64>) {
    let errs: Vec<f64> = STEPS
        .iter()
        .map(|&h| max_error(&run(h, algorithm()).0))
        .collect();
    let orders = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    (errs, orders)
}

#[test]
fn convergence_orders_of_the_three_algorithms() {
    type Case = (&'static str, fn() -> AlgorithmSpec, f64);
    let cases: [Case; 4] = [
        ("gauss_seidel", gs, 1.0),
        ("jacobi", jacobi, 1.0),
        ("iterative (end hold)", || iterative(InputHold::End), 1.0),
        ("iterative (mean hold)", || iterative(InputHold::Mean), 2.0),
    ];
    use std::fmt::Write;
    let mut table = String::new();
    let _ = writeln!(
        table,
        "\nTwo-mass oscillator, max position error over 0..{T_END} s (m), observed order"
    );
    let _ = write!(table, "{:<24}", "h (s)");
    for h in STEPS {
        let _ = write!(table, "{h:>12}");
    }
    let _ = writeln!(table);
    let mut results = Vec::new();
    for (name, algo, expected) in cases {
        let (errs, orders) = convergence(algo);
        let _ = write!(table, "{name:<24}");
        for e in &errs {
            let _ = write!(table, "{e:>12.3e}");
        }
        let _ = writeln!(table);
        let _ = write!(table, "{:<24}{:>12}", "  order", "");
        for p in &orders {
            let _ = write!(table, "{p:>12.3}");
        }
        let _ = writeln!(table);
        results.push((name, errs, orders, expected));
    }
    println!("{table}");
    for (name, errs, orders, expected) in &results {
        // The finest pairs are in the asymptotic range; all must be within the band.
        for p in &orders[1..] {
            assert!(
                (p - expected).abs() < 0.15,
                "{name}: observed order {p:.3}, expected {expected} (errors {errs:?})"
            );
        }
        assert!(errs[4] < errs[0], "{name}: error did not shrink");
    }
    // Sanity on magnitudes: the coupling errors are not noise-level (the test can fail).
    assert!(results[0].1[4] > 1e-6 && results[3].1[4] < results[0].1[4] / 10.0);
}

/// Iterative Gauss-Seidel with end-of-step hold converges, in every step, to the directly
/// solved implicitly coupled scheme.
#[test]
fn iterative_converges_to_the_implicit_coupled_solution() {
    let (a, b) = pair();
    let h = 0.05;
    let (rec, summary) = run(h, iterative(InputHold::End));
    let mut s = [a.x0, a.v0, b.x0, b.v0];
    let mut worst: f64 = 0.0;
    for i in 1..rec.len() {
        s = implicit_coupled_step(&a, &b, s, h);
        let row = rec.row(i);
        for j in 0..4 {
            worst = worst.max((row[j + 1] - s[j]).abs());
        }
    }
    assert!(
        worst < 1e-11,
        "iterative result differs from the implicit scheme by {worst}"
    );
    let it = summary.iterations.expect("iteration statistics");
    assert_eq!(it.steps_not_converged, 0, "{it:?}");
    assert!(it.mean_passes_per_step > 2.0, "{it:?}");
    assert!(it.max_final_residual <= 1e-13, "{it:?}");
    println!("iterative (end hold), h = {h}: {it:?}");
}

/// An iteration limit that is too small is reported, not hidden.
#[test]
fn iteration_limit_is_reported() {
    let alg = AlgorithmSpec::IterativeGaussSeidel {
        order: vec!["a".into(), "b".into()],
        tolerance: 1e-15,
        max_iterations: 2,
        hold: InputHold::End,
    };
    let (_, summary) = run(0.1, alg);
    let it = summary.iterations.unwrap();
    assert_eq!(it.max_passes_per_step, 2);
    assert_eq!(it.steps_not_converged, 50);
    assert!(it.max_final_residual > 1e-15);
}

/// Gauss-Seidel ordering matters: b-first differs from a-first, both converge.
#[test]
fn gauss_seidel_order_changes_the_result() {
    let (ra, _) = run(0.05, gs());
    let (rb, _) = run(
        0.05,
        AlgorithmSpec::GaussSeidel {
            order: vec!["b".into(), "a".into()],
        },
    );
    assert_ne!(ra.row(10), rb.row(10));
    assert!(max_error(&ra) < 0.02 && max_error(&rb) < 0.02);
}

/// Communication points are t0 + n h exactly, never accumulated.
#[test]
fn communication_points_are_not_accumulated() {
    let desc = system(0.001, gs()).start_time(0.3);
    let desc = SystemDescription {
        stop_time: 0.3 + 5.0,
        ..desc
    };
    let mut loader = Loader::new().with_registry(ModelRegistry::new().with::<SpringMass>());
    let mut sim = loader.build(&desc).unwrap();
    sim.run().unwrap();
    let times: Vec<f64> = sim.recording().times().collect();
    assert_eq!(times.len(), 5001);
    for (n, t) in times.iter().enumerate() {
        assert_eq!(*t, 0.3 + n as f64 * 0.001, "point {n}");
    }
    // Accumulating would have drifted: show the grid differs from a running sum somewhere.
    let mut acc = 0.3;
    let mut differs = false;
    for t in times.iter().skip(1) {
        acc += 0.001;
        differs |= acc != *t;
    }
    assert!(differs);
}
