//! TC without an arm: B converges onto the moving ellipse and tracks it, and the error
//! follows the second-order system M_d e'' + (B_d + B_K) e' + K_K e = 0 the gains define.
mod common;
use common::ellipse;
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    ControlMode, Geometry, HandState, ImpedanceGains, ImpedanceMode, PulsrConfig, PulsrSystem,
    Reference, RobotParams, StepInputs, StrapParams,
};

struct Run {
    /// max |e - e_model| over the transient (m)
    transient_dev: f64,
    /// RMS tracking error after 1 s (m)
    rms: f64,
    /// max tracking error after 1 s (m)
    max: f64,
}

fn run_tc(geometry: Geometry, gains: ImpedanceGains, e0: [f64; 2]) -> Run {
    let cfg = PulsrConfig {
        robot: RobotParams::with_geometry(geometry),
        control: ControlMode::Impedance(ImpedanceMode::Tc),
        gains,
        strap: StrapParams {
            attached: false,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut sys = PulsrSystem::new(cfg).unwrap();
    let r0 = ellipse(ELLIPSE_CENTRE, 0.0);
    // start B off the ellipse by e0, moving with the reference
    let start = Reference {
        pos: [r0.pos[0] + e0[0], r0.pos[1] + e0[1]],
        ..r0
    };
    sys.initialize(0.0, HandState::default(), start).unwrap();
    let (m, b, k) = (
        gains.mass,
        gains.damping + gains.ref_damping,
        gains.stiffness,
    );
    // analytic error of the second-order system from e(0) = e0, e'(0) = 0
    let wn = (k / m).sqrt();
    let zeta = b / (2.0 * (k * m).sqrt());
    let model = |t: f64, e: f64| -> f64 {
        if (zeta - 1.0).abs() < 1e-9 {
            e * (1.0 + wn * t) * (-wn * t).exp()
        } else if zeta < 1.0 {
            let wd = wn * (1.0 - zeta * zeta).sqrt();
            e * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
        } else {
            let s = (zeta * zeta - 1.0).sqrt();
            let (p1, p2) = (-wn * (zeta - s), -wn * (zeta + s));
            e * (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p2 - p1)
        }
    };
    let h = 1e-3;
    let mut dev: f64 = 0.0;
    let (mut sum2, mut n, mut max) = (0.0, 0, 0.0f64);
    for step in 0..6000 {
        let t = step as f64 * h;
        let inp = StepInputs {
            reference: ellipse(ELLIPSE_CENTRE, t),
            ..Default::default()
        };
        sys.step(h, &inp).unwrap();
        let t1 = t + h;
        let r = ellipse(ELLIPSE_CENTRE, t1);
        let x = sys.outputs().ee_pos;
        let e = [x[0] - r.pos[0], x[1] - r.pos[1]];
        if t1 <= 0.5 {
            for i in 0..2 {
                dev = dev.max((e[i] - model(t1, e0[i])).abs());
            }
        }
        if t1 > 1.0 {
            let en = e[0].hypot(e[1]);
            sum2 += en * en;
            n += 1;
            max = max.max(en);
        }
    }
    Run {
        transient_dev: dev,
        rms: (sum2 / n as f64).sqrt(),
        max,
    }
}

#[test]
fn tc_converges_onto_the_ellipse_as_its_second_order_error_model() {
    for g in [Geometry::paper(), Geometry::paper_second()] {
        let e0 = [0.02, -0.01];
        // kappa = 1: with the load fed forward along the reference, the error obeys the
        // second-order model exactly (the default kappa = 0 leaves a B_d v / K_K lag).
        let gains = ImpedanceGains {
            feedforward: 1.0,
            ..ImpedanceGains::paper()
        };
        let r = run_tc(g, gains, e0);
        eprintln!(
            "l1 = {}: transient deviation from the 2nd-order model {:.3} mm; tracking RMS {:.3} mm, max {:.3} mm",
            g.l1,
            r.transient_dev * 1e3,
            r.rms * 1e3,
            r.max * 1e3
        );
        // within 10 % of the initial error: the rest is the 1 kHz sampling and the
        // observer's (20 rad/s) response to what the model does not predict exactly
        assert!(
            r.transient_dev < 0.1 * 0.02,
            "transient {}",
            r.transient_dev
        );
        assert!(
            r.rms < 0.5e-3 && r.max < 1.5e-3,
            "rms {} max {}",
            r.rms,
            r.max
        );
    }
}

#[test]
fn tc_error_model_holds_when_underdamped() {
    // a softer, underdamped setting (zeta = 0.3, overshoot 37 % = 7.4 mm): matching the
    // model within 2 mm means the overshoot is there
    let gains = ImpedanceGains {
        stiffness: 400.0,
        ref_damping: 0.0,
        damping: 14.7,
        feedforward: 1.0,
        ..ImpedanceGains::paper()
    };
    let r = run_tc(Geometry::paper(), gains, [0.02, 0.0]);
    eprintln!(
        "underdamped: deviation {:.3} mm, RMS {:.3} mm",
        r.transient_dev * 1e3,
        r.rms * 1e3
    );
    assert!(
        r.transient_dev < 0.1 * 0.02,
        "transient {}",
        r.transient_dev
    );
}
