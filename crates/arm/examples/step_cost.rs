//! Runs a fixed number of 1 ms steps of a subject on the paper's ellipse and prints a
//! fingerprint of the final state: for instruction counting with callgrind
//! (`valgrind --tool=callgrind target/release/examples/step_cost unimpaired 5000`) and for
//! comparing results before and after a code change.
//! Usage: step_cost [subject] [steps]
use pulsr_arm::task::Ellipse;
use pulsr_arm::{ArmModel, Subject, VirtualArm, DEFAULT_SHOULDER, ELLIPSE_CENTRE_FROM_SHOULDER};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("unimpaired");
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5000);
    let Some(subject) = Subject::ALL.into_iter().find(|s| s.name() == name) else {
        eprintln!("unknown subject {name:?}");
        std::process::exit(2);
    };
    let mut m = ArmModel::default_model();
    m.skeleton.shoulder = DEFAULT_SHOULDER;
    let e = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    let targets: Vec<_> = (0..=steps).map(|k| e.target(k as f64 * 1e-3)).collect();
    let mut a = VirtualArm::new(m, subject.params(), 1).expect("preset parameters are valid");
    a.initialize(0.0, e.target(0.0), [0.0; 2], 0.0);
    let mut err2 = 0.0;
    let cpu0 = cpu_ns();
    for k in 0..steps {
        a.set_inputs(targets[k], [0.0; 2], 0.0);
        a.step(1e-3);
        let h = a.hand();
        let t = &targets[k + 1];
        err2 += (h[0] - t.pos[0]).powi(2) + (h[1] - t.pos[1]).powi(2);
    }
    let cpu = cpu_ns()
        .zip(cpu0)
        .map(|(b, a)| (b - a) as f64 / steps.max(1) as f64 * 1e-3);
    let h = a.hand();
    if let Some(us) = cpu {
        eprintln!("{name}: {us:.3} us CPU per step (loop incl. error sums)");
    }
    println!(
        "{name}: {steps} steps, rmse {:.6} mm, hand ({:.12}, {:.12}), newton {}, force sum {:.9}",
        (err2 / steps as f64).sqrt() * 1e3,
        h[0],
        h[1],
        a.newton_iterations(),
        a.forces().iter().sum::<f64>()
    );
}

/// CPU time of this process on Linux (ns), from /proc/self/schedstat: unlike wall time it
/// does not count the time other processes held the core.
fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}
