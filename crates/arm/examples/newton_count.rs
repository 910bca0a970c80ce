//! Mean Newton iterations per fibre solve over a lap (cost diagnostic).
use pulsr_arm::task::{run_trial, Ellipse};
use pulsr_arm::{ArmModel, Subject, VirtualArm, DEFAULT_SHOULDER, ELLIPSE_CENTRE_FROM_SHOULDER};
fn main() {
    let mut m = ArmModel::default_model();
    m.skeleton.shoulder = DEFAULT_SHOULDER;
    let e = Ellipse::paper([
        DEFAULT_SHOULDER[0],
        DEFAULT_SHOULDER[1] + ELLIPSE_CENTRE_FROM_SHOULDER,
    ]);
    for s in Subject::ALL {
        let mut a = VirtualArm::new(m.clone(), s.params(), 1).unwrap();
        let t0 = std::time::Instant::now();
        let r = run_trial(&mut a, &e, 5.0, 1e-3, false, 0.5, |_, _| {});
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "{:<20} newton/solve {:.2}  rmse {:.2} mm  wall {:.2} us/step (incl. target+metrics)",
            s.name(),
            a.newton_iterations() as f64 / (5000.0 * a.model.len() as f64),
            r.rmse * 1e3,
            dt / 5000.0 * 1e6
        );
    }
}
