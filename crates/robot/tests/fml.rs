//! FML renders its load: push B with a known force profile (no arm, no strap) and identify
//! mass and damping from the true motion by least squares.
mod common;
use common::lsq2;
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    ControlMode, Geometry, HandState, ImpedanceMode, PulsrConfig, PulsrSystem, Reference,
    RobotParams, StepInputs, StrapParams,
};

fn push_profile(t: f64) -> [f64; 2] {
    // sums of sines between 0.5 and 3 Hz, 4 N peak per axis
    let w = std::f64::consts::TAU;
    [
        1.5 * (w * 0.5 * t).sin()
            + 1.0 * (w * 1.3 * t + 0.4).sin()
            + 0.8 * (w * 2.7 * t + 1.1).sin(),
        1.5 * (w * 0.6 * t + 0.9).sin()
            + 1.0 * (w * 1.7 * t + 2.0).sin()
            + 0.8 * (w * 3.1 * t + 0.3).sin(),
    ]
}

/// Returns the identified (mass kg, damping N s/m).
pub fn identify(geometry: Geometry, cfg_mod: impl Fn(&mut PulsrConfig)) -> [f64; 2] {
    let mut cfg = PulsrConfig {
        robot: RobotParams::with_geometry(geometry),
        control: ControlMode::Impedance(ImpedanceMode::Fml),
        strap: StrapParams {
            attached: false,
            ..Default::default()
        },
        ..Default::default()
    };
    cfg_mod(&mut cfg);
    let mut sys = PulsrSystem::new(cfg).unwrap();
    let r0 = Reference {
        pos: ELLIPSE_CENTRE,
        ..Default::default()
    };
    sys.initialize(0.0, HandState::default(), r0).unwrap();
    let h = 1e-3;
    let mut rows = Vec::new();
    let mut v_prev = sys.outputs().ee_vel;
    for k in 0..10_000 {
        let t = k as f64 * h;
        let f = push_profile(t);
        let inp = StepInputs {
            push: f,
            reference: r0,
            ..Default::default()
        };
        sys.step(h, &inp).unwrap();
        let v = sys.outputs().ee_vel;
        assert!(!sys.outputs().singular, "left the workspace at t = {t}");
        if k > 500 {
            for i in 0..2 {
                rows.push(([(v[i] - v_prev[i]) / h, 0.5 * (v[i] + v_prev[i])], f[i]));
            }
        }
        v_prev = v;
    }
    lsq2(&rows)
}

#[test]
fn fml_renders_1_5_kg_and_30_ns_per_m_for_both_geometries() {
    for g in [Geometry::paper(), Geometry::paper_second()] {
        let [m, b] = identify(g, |_| {});
        eprintln!(
            "geometry l1={} l4={}: identified mass {m:.4} kg, damping {b:.3} N s/m",
            g.l1, g.l4
        );
        assert!((m - 1.5).abs() < 0.05 * 1.5, "mass {m}");
        assert!((b - 30.0).abs() < 0.05 * 30.0, "damping {b}");
    }
}

#[test]
fn a_wrong_inertia_model_shows_in_the_identified_mass() {
    // the identification is sensitive: a controller whose model of the robot is 3x too
    // light masks only a third of the robot's inertia, and the identified mass shows it
    let [m, _] = identify(Geometry::paper(), |c| {
        let mut model = c.robot.model();
        model.dynamics.a11 /= 3.0;
        model.dynamics.a22 /= 3.0;
        model.dynamics.b /= 3.0;
        c.controller_model = Some(model);
    });
    assert!((m - 1.5).abs() > 0.2, "mass {m}");
}
