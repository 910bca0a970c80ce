//! The defining property of each built-in law other than impedance, against the robot plant
//! (no arm; or a point-mass hand driven by a simple subject model through the strap):
//! admittance renders its virtual mass and damping; assist-as-needed's assistance grows with
//! the error and fades when the subject does well; path control exerts no force inside its
//! channel and pushes back outside; PD tracks the ellipse.
#![allow(clippy::needless_range_loop)]
mod common;
use common::{ellipse, lsq2};
use pulsr_controllers::{AdmittanceGains, EllipsePath};
use pulsr_robot::workspace::ELLIPSE_CENTRE;
use pulsr_robot::{
    BuiltinController, ControlMode, Geometry, HandState, PulsrConfig, PulsrSystem, Reference,
    RobotParams, StepInputs, StrapParams,
};
use std::f64::consts::PI;

const H: f64 = 1e-3;

/// The tests' ellipse (common::ellipse) as the controllers' path parameters.
fn test_path() -> EllipsePath {
    EllipsePath {
        centre: ELLIPSE_CENTRE,
        semi_major: 0.11,
        eccentricity: 0.94,
        orientation: PI / 2.0,
    }
}

fn free_config(control: ControlMode, geometry: Geometry) -> PulsrConfig {
    let mut cfg = PulsrConfig {
        robot: RobotParams::with_geometry(geometry),
        control,
        strap: StrapParams {
            attached: false,
            ..Default::default()
        },
        ..Default::default()
    };
    cfg.laws.aan.path = test_path();
    cfg.laws.path.path = test_path();
    cfg
}

fn push_profile(t: f64) -> [f64; 2] {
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

/// Pushes B (no strap) with the known force profile for 10 s and identifies (mass, damping)
/// of `m a + b v = F` by least squares from the true motion.
fn identify(cfg: PulsrConfig, start: [f64; 2]) -> [f64; 2] {
    let mut sys = PulsrSystem::new(cfg).unwrap();
    let r0 = Reference {
        pos: start,
        ..Default::default()
    };
    sys.initialize(0.0, HandState::default(), r0).unwrap();
    // per axis: (acceleration over the step, mean velocity over it, push over it)
    let mut series: [Vec<[f64; 3]>; 2] = [Vec::new(), Vec::new()];
    let mut v_prev = sys.outputs().ee_vel;
    for k in 0..10_000 {
        let f = push_profile(k as f64 * H);
        let inp = StepInputs {
            push: f,
            reference: r0,
            ..Default::default()
        };
        sys.step(H, &inp).unwrap();
        assert!(!sys.outputs().singular);
        let v = sys.outputs().ee_vel;
        if k > 500 {
            for i in 0..2 {
                series[i].push([(v[i] - v_prev[i]) / H, 0.5 * (v[i] + v_prev[i]), f[i]]);
            }
        }
        v_prev = v;
    }
    // The same linear filter on both sides of m a + b v = F keeps the relation exact and
    // removes what lies above the push's band (0.5..3 Hz): a law with a position loop
    // jitters at its loop bandwidth on the encoder quantisation (1.6 mm per count at B),
    // and that noise in the regressor a would bias the mass low (errors in variables).
    // Two passes of a 40 ms moving average: -3 dB near 11 Hz.
    let mut rows = Vec::new();
    for s in &series {
        let s = moving_average(&moving_average(s, 40), 40);
        rows.extend(s.iter().map(|r| ([r[0], r[1]], r[2])));
    }
    lsq2(&rows)
}

fn moving_average(x: &[[f64; 3]], n: usize) -> Vec<[f64; 3]> {
    x.windows(n)
        .map(|w| {
            let mut m = [0.0; 3];
            for r in w {
                for j in 0..3 {
                    m[j] += r[j] / n as f64;
                }
            }
            m
        })
        .collect()
}

#[test]
fn admittance_renders_its_virtual_mass_and_damping() {
    for g in [Geometry::paper(), Geometry::paper_second()] {
        for (m, b) in [(1.5, 30.0), (3.0, 15.0)] {
            let mut cfg = free_config(ControlMode::Admittance, g);
            cfg.laws.admittance = AdmittanceGains {
                mass: m,
                damping: b,
                ..Default::default()
            };
            let [mi, bi] = identify(cfg, ELLIPSE_CENTRE);
            eprintln!(
                "admittance l1={} M={m} B={b}: identified {mi:.4} kg, {bi:.3} N s/m",
                g.l1
            );
            assert!((mi - m).abs() < 0.05 * m, "mass {mi} vs {m}");
            assert!((bi - b).abs() < 0.05 * b, "damping {bi} vs {b}");
        }
    }
}

/// A point-mass hand (mass `m_h`) strapped to B, driven by a subject that aims at the
/// reference with stiffness `k_s`, damping `d_s` and a fraction `ff` of the reference's
/// inertial force; returns per lap (mean |x_r - hand|, mean |x_r - B|, mean learned
/// stiffness).
fn aan_laps(
    sys: &mut PulsrSystem,
    laps: usize,
    k_s: f64,
    d_s: f64,
    ff: f64,
) -> Vec<(f64, f64, f64)> {
    let m_h = 2.0;
    let steps_per_lap = 5000;
    let t0 = sys.time();
    let mut hand = HandState {
        pos: sys.outputs().ee_pos,
        vel: sys.outputs().ee_vel,
    };
    let mut out = Vec::new();
    for lap in 0..laps {
        let (mut err, mut err_b) = (0.0, 0.0);
        for s in 0..steps_per_lap {
            let t = t0 + (lap * steps_per_lap + s) as f64 * H;
            let r = ellipse(ELLIPSE_CENTRE, t);
            // the subject's step (predictor) with the strap force of the robot's last step
            let fh = sys.outputs().force_hand;
            for i in 0..2 {
                let fs = k_s * (r.pos[i] - hand.pos[i])
                    + d_s * (r.vel[i] - hand.vel[i])
                    + ff * m_h * r.acc[i];
                hand.vel[i] += H * (fs + fh[i]) / m_h;
                hand.pos[i] += H * hand.vel[i];
            }
            let r1 = ellipse(ELLIPSE_CENTRE, t + H);
            sys.step(
                H,
                &StepInputs {
                    hand,
                    reference: r1,
                    ..Default::default()
                },
            )
            .unwrap();
            err += (r1.pos[0] - hand.pos[0]).hypot(r1.pos[1] - hand.pos[1]);
            let b = sys.outputs().ee_pos;
            err_b += (r1.pos[0] - b[0]).hypot(r1.pos[1] - b[1]);
        }
        let Some(BuiltinController::AssistAsNeeded(c)) = sys.controller() else {
            panic!("not the assist-as-needed law")
        };
        let k = c.stiffness().iter().sum::<f64>() / c.stiffness().len() as f64;
        let n = steps_per_lap as f64;
        out.push((err / n, err_b / n, k));
    }
    out
}

#[test]
fn assist_as_needed_grows_with_the_error_and_fades_when_the_subject_does_well() {
    let mut cfg = free_config(ControlMode::AssistAsNeeded, Geometry::paper());
    cfg.strap.attached = true;
    let mut sys = PulsrSystem::new(cfg).unwrap();
    let r0 = ellipse(ELLIPSE_CENTRE, 0.0);
    sys.initialize(
        0.0,
        HandState {
            pos: r0.pos,
            vel: r0.vel,
        },
        r0,
    )
    .unwrap();
    // a weak subject: soft, no anticipation
    let weak = aan_laps(&mut sys, 10, 40.0, 5.0, 0.0);
    for (i, (e, _, k)) in weak.iter().enumerate() {
        eprintln!(
            "weak lap {i}: mean error {:.2} mm, mean stiffness {k:.1} N/m",
            e * 1e3
        );
    }
    // assistance grows while the error is large, and the error falls as it grows
    for w in weak.windows(2) {
        assert!(w[1].2 > w[0].2, "assistance did not grow: {weak:?}");
    }
    assert!(weak[0].2 > 0.0 && weak[9].2 > 1.5 * weak[0].2, "{weak:?}");
    assert!(weak[9].0 < 0.6 * weak[0].0, "error did not fall: {weak:?}");
    // the learned stiffness follows the Emken fixed point for the error it sees:
    // K ~ g e / (1 - f) bounded by K_max
    // then a good subject: stiff and anticipating; the assistance fades
    let good = aan_laps(&mut sys, 40, 2000.0, 100.0, 1.0);
    for (i, (e, _, k)) in good.iter().enumerate() {
        eprintln!(
            "good lap {i}: mean error {:.3} mm, mean stiffness {k:.2} N/m",
            e * 1e3
        );
    }
    for w in good.windows(2) {
        assert!(w[1].2 < w[0].2, "assistance did not fade: {good:?}");
    }
    let k_end = good[39].2;
    assert!(
        k_end < 0.3 * weak[9].2,
        "assistance did not fade: {k_end} vs {}",
        weak[9].2
    );
    // it settles near the fixed point g e / (1 - f) of the small error the law sees
    // (its error is B's, from the encoders: B's true error is the proxy here)
    let fixed = 3000.0 * good[39].1 / 0.1;
    assert!(
        (k_end - fixed).abs() < 0.3 * fixed,
        "{k_end} vs fixed point {fixed}"
    );
}

#[test]
fn path_control_exerts_no_force_inside_the_channel_and_pushes_back_outside() {
    let cfg = free_config(ControlMode::Path, Geometry::paper());
    let gains = cfg.laws.path;
    let b = gains.path.semi_minor();
    // B on the path at the end of the minor axis (+x side), where the outward normal is +x
    let start = [ELLIPSE_CENTRE[0] + b, ELLIPSE_CENTRE[1]];
    // 1) inside: a push along the path (y) with a small normal wobble; the wall force stays
    //    exactly zero while B is inside, and B moves as the free light load M_p, B_p
    let mut sys = PulsrSystem::new(cfg.clone()).unwrap();
    let r0 = Reference {
        pos: start,
        ..Default::default()
    };
    sys.initialize(0.0, HandState::default(), r0).unwrap();
    let mut rows = Vec::new();
    let mut v_prev = sys.outputs().ee_vel;
    let mut inside_steps = 0;
    for k in 0..1500 {
        let t = k as f64 * H;
        let w = std::f64::consts::TAU;
        let f = [
            0.3 * (w * 2.0 * t).sin(),
            1.0 * (w * 1.0 * t).sin() + 0.5 * (w * 3.3 * t).sin(),
        ];
        sys.step(
            H,
            &StepInputs {
                push: f,
                reference: r0,
                ..Default::default()
            },
        )
        .unwrap();
        let Some(BuiltinController::Path(c)) = sys.controller() else {
            panic!()
        };
        if c.distance() < gains.half_width {
            inside_steps += 1;
            assert_eq!(c.wall_force(), [0.0, 0.0], "wall force inside at t = {t}");
        }
        let v = sys.outputs().ee_vel;
        for i in 0..2 {
            rows.push(([(v[i] - v_prev[i]) / H, 0.5 * (v[i] + v_prev[i])], f[i]));
        }
        v_prev = v;
    }
    let ee = sys.outputs().ee_pos;
    let d_end = EllipsePath::nearest(&gains.path, ee);
    let d_end = (ee[0] - d_end[0]).hypot(ee[1] - d_end[1]);
    assert!(
        inside_steps == 1500,
        "left the channel: {inside_steps} of 1500 steps inside, d = {d_end}"
    );
    let [m, bd] = lsq2(&rows);
    eprintln!("path, inside the channel: identified {m:.3} kg, {bd:.3} N s/m");
    assert!((m - gains.mass).abs() < 0.05 * gains.mass, "mass {m}");
    assert!(
        (bd - gains.damping).abs() < 0.1 * gains.damping,
        "damping {bd}"
    );

    // 2) outside: a steady outward push F0 settles at d = w + F0 / K_w
    let mut sys = PulsrSystem::new(cfg).unwrap();
    sys.initialize(0.0, HandState::default(), r0).unwrap();
    let f0 = 10.0;
    for _ in 0..4000 {
        sys.step(
            H,
            &StepInputs {
                push: [f0, 0.0],
                reference: r0,
                ..Default::default()
            },
        )
        .unwrap();
    }
    let ee = sys.outputs().ee_pos;
    let p = gains.path.nearest(ee);
    let d = (ee[0] - p[0]).hypot(ee[1] - p[1]);
    let expect = gains.half_width + f0 / gains.wall_stiffness;
    let Some(BuiltinController::Path(c)) = sys.controller() else {
        panic!()
    };
    eprintln!(
        "path, outward push {f0} N: d = {:.3} mm (expected {:.3} mm), wall force {:?}",
        d * 1e3,
        expect * 1e3,
        c.wall_force()
    );
    assert!(
        (d - expect).abs() < 0.05 * (expect - gains.half_width),
        "d = {d}, expected {expect}"
    );
    assert!(
        (c.wall_force()[0] + f0).abs() < 0.05 * f0,
        "{:?}",
        c.wall_force()
    );
}

#[test]
fn pd_tracks_the_ellipse_without_an_arm() {
    for g in [Geometry::paper(), Geometry::paper_second()] {
        let cfg = free_config(ControlMode::Pd, g);
        let mut sys = PulsrSystem::new(cfg).unwrap();
        // start 1 cm off the reference, at rest
        let r0 = ellipse(ELLIPSE_CENTRE, 0.0);
        let start = Reference {
            pos: [r0.pos[0] + 0.01, r0.pos[1]],
            ..Default::default()
        };
        sys.initialize(0.0, HandState::default(), start).unwrap();
        let (mut worst, mut ss, mut n) = (0.0f64, 0.0, 0);
        for k in 0..10_000 {
            let t = k as f64 * H;
            let r = ellipse(ELLIPSE_CENTRE, t);
            sys.step(
                H,
                &StepInputs {
                    reference: r,
                    ..Default::default()
                },
            )
            .unwrap();
            // the law acts on the reference at the start of the step
            let r1 = ellipse(ELLIPSE_CENTRE, t + H);
            let e =
                (sys.outputs().ee_pos[0] - r1.pos[0]).hypot(sys.outputs().ee_pos[1] - r1.pos[1]);
            if t > 1.0 {
                worst = worst.max(e);
                ss += e * e;
                n += 1;
            }
        }
        let rms = (ss / n as f64).sqrt();
        eprintln!(
            "pd l1={}: after 1 s max error {:.3} mm, RMS {:.3} mm",
            g.l1,
            worst * 1e3,
            rms * 1e3
        );
        assert!(worst < 1e-3, "max tracking error {worst} m");
    }
}
