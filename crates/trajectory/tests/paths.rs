//! Geometry and timing of the paths: constant speed along the arc, derivatives against finite
//! differences, closed laps, the analytic perimeter.
use pulsr_trajectory::*;
use std::f64::consts::{PI, TAU};

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Complete elliptic integral of the second kind E(m), m = e², by the AGM (Abramowitz &
/// Stegun 17.6): an independent reference for the perimeter 4 a E(e²).
fn elliptic_e(m: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    let mut c2sum = 0.5 * m; // c0² / 2 with c0² = m
    let mut pow = 1.0;
    for _ in 0..30 {
        let an = 0.5 * (a + b);
        let cn = 0.5 * (a - b);
        b = (a * b).sqrt();
        a = an;
        pow *= 2.0;
        c2sum += 0.5 * pow * cn * cn;
        if cn.abs() < 1e-17 {
            break;
        }
    }
    PI / (2.0 * a) * (1.0 - c2sum)
}

fn specs() -> Vec<PathSpec> {
    vec![
        PathSpec::Ellipse(EllipseSpec::default()),
        PathSpec::Ellipse(EllipseSpec {
            centre: [0.1, 0.3],
            semi_major: 0.15,
            eccentricity: 0.99,
            orientation: 0.3,
            period: 3.0,
            start_phase: 0.37,
            clockwise: true,
        }),
        PathSpec::Ellipse(EllipseSpec {
            eccentricity: 0.0,
            ..Default::default()
        }),
        PathSpec::Circle(CircleSpec::default()),
        PathSpec::Circle(CircleSpec {
            clockwise: true,
            start_phase: 0.25,
            ..Default::default()
        }),
    ]
}

#[test]
fn ellipse_perimeter_matches_the_elliptic_integral() {
    for e in [0.0, 0.5, 0.94, 0.99, 0.999] {
        let p = PathSpec::Ellipse(EllipseSpec {
            eccentricity: e,
            ..Default::default()
        })
        .build()
        .unwrap();
        let want = 4.0 * 0.11 * elliptic_e(e * e);
        assert!(
            (p.lap_length() / want - 1.0).abs() < 1e-13,
            "e = {e}: {} vs {want}",
            p.lap_length()
        );
    }
}

#[test]
fn constant_speed_along_the_arc_to_1e_6() {
    for spec in specs() {
        let p = spec.build().unwrap();
        let v = p.lap_length() / p.period();
        let dt = 2e-6 * p.period(); // chord vs arc: (curvature x 2 v dt)^2 / 24 < 3e-8
        let n = 20_000;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let t = p.period() * i as f64 / n as f64;
            let (a, b) = (p.sample(t - dt).pos, p.sample(t + dt).pos);
            let chord = norm([b[0] - a[0], b[1] - a[1]]) / (2.0 * dt);
            worst = worst.max((chord / v - 1.0).abs());
            // the reported speed too
            assert!((norm(p.sample(t).vel) / v - 1.0).abs() < 1e-12);
        }
        assert!(
            worst < 1e-6,
            "{spec:?}: worst relative speed deviation {worst:e}"
        );
    }
}

#[test]
fn equal_times_cover_equal_arc_lengths() {
    // the arc between phases k/M and (k+1)/M, summed from fine chords, is L/M for every k:
    // this fails for a constant-angle parameterisation by a factor up to a/b.
    let p = PathSpec::Ellipse(EllipseSpec::default()).build().unwrap();
    let (m, sub) = (16, 4000);
    for k in 0..m {
        let mut len = 0.0;
        let mut prev = p.sample(p.period() * k as f64 / m as f64).pos;
        for j in 1..=sub {
            let t = p.period() * (k as f64 + j as f64 / sub as f64) / m as f64;
            let q = p.sample(t).pos;
            len += norm([q[0] - prev[0], q[1] - prev[1]]);
            prev = q;
        }
        assert!(
            (len / (p.lap_length() / m as f64) - 1.0).abs() < 1e-6,
            "segment {k}: {len}"
        );
    }
}

#[test]
fn velocity_and_acceleration_match_finite_differences() {
    let mut all = specs();
    all.push(PathSpec::Line(LineSpec::default()));
    all.push(PathSpec::Line(LineSpec {
        orientation: 0.7,
        start_phase: 0.6,
        ..Default::default()
    }));
    for spec in all {
        let p = spec.build().unwrap();
        let dt = 1e-5 * p.period();
        let vscale = (0..100)
            .map(|i| norm(p.sample(i as f64 * p.period() / 100.0).vel))
            .fold(0.0, f64::max);
        let ascale = (0..1000)
            .map(|i| norm(p.sample(i as f64 * p.period() / 1000.0).acc))
            .fold(0.0, f64::max);
        for i in 0..2000 {
            let t = p.period() * (i as f64 + 0.5) / 2000.0;
            let (a, s, b) = (p.sample(t - dt), p.sample(t), p.sample(t + dt));
            for d in 0..2 {
                let fv = (b.pos[d] - a.pos[d]) / (2.0 * dt);
                let fa = (b.vel[d] - a.vel[d]) / (2.0 * dt);
                assert!(
                    (fv - s.vel[d]).abs() < 1e-6 * vscale,
                    "{spec:?} t={t} vel[{d}] {fv} vs {}",
                    s.vel[d]
                );
                assert!(
                    (fa - s.acc[d]).abs() < 1e-5 * ascale,
                    "{spec:?} t={t} acc[{d}] {fa} vs {}",
                    s.acc[d]
                );
            }
        }
    }
}

#[test]
fn laps_are_closed_and_counted() {
    let mut all = specs();
    all.push(PathSpec::Line(LineSpec::default()));
    for spec in all {
        let p = spec.build().unwrap();
        let t0 = 0.123;
        let (a, b) = (p.sample(t0), p.sample(t0 + 3.0 * p.period()));
        for d in 0..2 {
            assert!((a.pos[d] - b.pos[d]).abs() < 1e-12, "{spec:?}");
            assert!((a.vel[d] - b.vel[d]).abs() < 1e-10, "{spec:?}");
            assert!((a.acc[d] - b.acc[d]).abs() < 1e-8, "{spec:?}");
        }
        assert!((b.lap - a.lap - 3.0).abs() < 1e-12);
        assert!((a.phase - b.phase).abs() < 1e-12);
        // continuity across the seam of the lap
        let eps = 1e-9 * p.period();
        let lap_end = (1.0 - p.sample(0.0).phase) * p.period();
        let (u, w) = (p.sample(lap_end - eps), p.sample(lap_end + eps));
        assert!(
            norm([u.pos[0] - w.pos[0], u.pos[1] - w.pos[1]]) < 1e-8,
            "{spec:?}"
        );
        assert!(
            norm([u.vel[0] - w.vel[0], u.vel[1] - w.vel[1]]) < 1e-6,
            "{spec:?}"
        );
        assert_eq!(w.lap, u.lap + 1.0);
    }
}

#[test]
fn geometry_of_the_default_ellipse() {
    let s = EllipseSpec::default();
    let p = PathSpec::Ellipse(s).build().unwrap();
    let a = s.semi_major;
    let b = a * (1.0 - 0.94f64 * 0.94).sqrt();
    // phase 0: the far end of the major axis (orientation pi/2 -> along +y)
    let s0 = p.sample(0.0);
    assert!(
        (s0.pos[0] - s.centre[0]).abs() < 1e-15 && (s0.pos[1] - (s.centre[1] + a)).abs() < 1e-15
    );
    // quarter of the arc length is the end of the minor axis (symmetry); counterclockwise
    // from +y goes to -x
    let q = p.sample(0.25 * s.period);
    assert!(
        (q.pos[0] - (s.centre[0] - b)).abs() < 1e-13 && (q.pos[1] - s.centre[1]).abs() < 1e-13,
        "{q:?}"
    );
    // acceleration at the end of the major axis points to the centre with v² a / b²
    let v = p.lap_length() / s.period;
    assert!(
        (s0.acc[1] + v * v * a / (b * b)).abs() < 1e-9 * v * v * a / (b * b),
        "{:?}",
        s0.acc
    );
    // every point lies on the ellipse
    for i in 0..1000 {
        let x = p.sample(i as f64 * 0.00731).pos;
        let (dx, dy) = (x[0] - s.centre[0], x[1] - s.centre[1]);
        let r = (dy / a).powi(2) + (dx / b).powi(2);
        assert!((r - 1.0).abs() < 1e-13, "{r}");
    }
}

#[test]
fn line_turns_round_smoothly_at_its_ends() {
    let s = LineSpec {
        orientation: 0.0,
        ..Default::default()
    };
    let p = PathSpec::Line(s).build().unwrap();
    let a = p.sample(0.0);
    let b = p.sample(0.5 * s.period);
    assert!((a.pos[0] - (s.centre[0] - 0.1)).abs() < 1e-15 && norm(a.vel) < 1e-15);
    assert!((b.pos[0] - (s.centre[0] + 0.1)).abs() < 1e-15 && norm(b.vel) < 1e-15);
    let peak = norm(p.sample(0.25 * s.period).vel);
    assert!((peak - PI * s.length / s.period).abs() < 1e-14);
    assert_eq!(p.lap_length(), 0.4);
}

#[test]
fn circle_is_a_circle() {
    let s = CircleSpec::default();
    let p = PathSpec::Circle(s).build().unwrap();
    for i in 0..100 {
        let x = p.sample(i as f64 * 0.05);
        assert!((norm([x.pos[0] - s.centre[0], x.pos[1] - s.centre[1]]) - s.radius).abs() < 1e-15);
        let w = TAU / s.period;
        assert!((norm(x.acc) - s.radius * w * w).abs() < 1e-13);
    }
}

#[test]
fn bad_parameters_are_named() {
    let cases: Vec<(PathSpec, &str)> = vec![
        (
            PathSpec::Ellipse(EllipseSpec {
                eccentricity: 1.0,
                ..Default::default()
            }),
            "eccentricity",
        ),
        (
            PathSpec::Ellipse(EllipseSpec {
                semi_major: -1.0,
                ..Default::default()
            }),
            "semi_major",
        ),
        (
            PathSpec::Ellipse(EllipseSpec {
                period: 0.0,
                ..Default::default()
            }),
            "period",
        ),
        (
            PathSpec::Ellipse(EllipseSpec {
                start_phase: 1.0,
                ..Default::default()
            }),
            "start_phase",
        ),
        (
            PathSpec::Ellipse(EllipseSpec {
                centre: [f64::NAN, 0.0],
                ..Default::default()
            }),
            "centre_x",
        ),
        (
            PathSpec::Circle(CircleSpec {
                radius: 0.0,
                ..Default::default()
            }),
            "radius",
        ),
        (
            PathSpec::Line(LineSpec {
                length: f64::INFINITY,
                ..Default::default()
            }),
            "length",
        ),
    ];
    for (spec, name) in cases {
        let e = spec.build().unwrap_err();
        assert!(e.0.starts_with(name), "{e}");
    }
}
