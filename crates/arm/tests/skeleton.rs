//! The two-link skeleton: mass matrix (SPD, analytic two-link form, OpenSim), velocity terms
//! (Christoffel symbols of M), energy conservation, ID -> FD round trip, inverse kinematics.
use pulsr_arm::skeleton::{Marker, Skeleton};
use pulsr_arm::ArmModel;

fn sk() -> Skeleton {
    let mut s = ArmModel::default_model().skeleton;
    s.shoulder = [0.1, -0.2];
    s
}

fn grid() -> Vec<[f64; 2]> {
    let mut g = vec![];
    for i in 0..7 {
        for j in 0..7 {
            g.push([-0.5 + 0.5 * i as f64, 0.1 + 0.45 * j as f64]);
        }
    }
    g
}

/// M from each body's linear and angular Jacobians: sum m Jv^T Jv + I Jw^T Jw.
fn composite_mass_matrix(s: &Skeleton, q: [f64; 2]) -> [[f64; 2]; 2] {
    let (u, f) = (s.upper_arm, s.forearm);
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let jv1 = [[-u.com * s1, 0.0], [u.com * c1, 0.0]];
    let jv2 = [
        [-u.length * s1 - f.com * s12, -f.com * s12],
        [u.length * c1 + f.com * c12, f.com * c12],
    ];
    let jw1 = [1.0, 0.0];
    let jw2 = [1.0, 1.0];
    let mut m = [[0.0; 2]; 2];
    for a in 0..2 {
        for b in 0..2 {
            m[a][b] = u.mass * (jv1[0][a] * jv1[0][b] + jv1[1][a] * jv1[1][b])
                + f.mass * (jv2[0][a] * jv2[0][b] + jv2[1][a] * jv2[1][b])
                + u.inertia_com * jw1[a] * jw1[b]
                + f.inertia_com * jw2[a] * jw2[b];
        }
    }
    m
}

#[test]
fn mass_matrix_is_spd_and_equals_the_analytic_two_link_form() {
    let s = sk();
    let (u, f) = (s.upper_arm, s.forearm);
    for q in grid() {
        let m = s.mass_matrix(q);
        let c = composite_mass_matrix(&s, q);
        // Textbook form (e.g. Spong): M11 = I1 + I2 + m1 c1^2 + m2 (l1^2 + c2^2 + 2 l1 c2 cos q2) ...
        let m11 = u.inertia_com
            + f.inertia_com
            + u.mass * u.com.powi(2)
            + f.mass * (u.length.powi(2) + f.com.powi(2) + 2.0 * u.length * f.com * q[1].cos());
        let m12 = f.inertia_com + f.mass * (f.com.powi(2) + u.length * f.com * q[1].cos());
        let m22 = f.inertia_com + f.mass * f.com.powi(2);
        for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            assert!((m[a][b] - c[a][b]).abs() < 1e-14);
        }
        assert!(
            (m[0][0] - m11).abs() < 1e-14
                && (m[0][1] - m12).abs() < 1e-14
                && (m[1][1] - m22).abs() < 1e-14
        );
        assert_eq!(m[0][1], m[1][0]);
        assert!(m[0][0] > 0.0 && m[0][0] * m[1][1] - m[0][1] * m[1][0] > 0.0);
    }
}

#[test]
fn velocity_torques_are_the_christoffel_terms_of_m() {
    let s = sk();
    let h = 1e-6;
    for q in grid() {
        let qd = [0.7, -1.3];
        // dM/dq_k by central differences.
        let dm = |k: usize| {
            let (mut a, mut b) = (q, q);
            a[k] += h;
            b[k] -= h;
            let (ma, mb) = (s.mass_matrix(a), s.mass_matrix(b));
            [
                [
                    (ma[0][0] - mb[0][0]) / (2.0 * h),
                    (ma[0][1] - mb[0][1]) / (2.0 * h),
                ],
                [
                    (ma[1][0] - mb[1][0]) / (2.0 * h),
                    (ma[1][1] - mb[1][1]) / (2.0 * h),
                ],
            ]
        };
        let d = [dm(0), dm(1)];
        let mut c = [0.0; 2];
        for i in 0..2 {
            for j in 0..2 {
                for k in 0..2 {
                    c[i] += 0.5 * (d[k][i][j] + d[j][i][k] - d[i][j][k]) * qd[j] * qd[k];
                }
            }
        }
        let v = s.velocity_torques(q, qd);
        assert!(
            (v[0] - c[0]).abs() < 1e-7 && (v[1] - c[1]).abs() < 1e-7,
            "{v:?} {c:?}"
        );
    }
}

fn energy_drift(h: f64) -> f64 {
    let s = sk();
    let (mut q, mut qd) = ([0.6, 1.5], [2.0, -3.0]);
    let e0 = s.kinetic_energy(q, qd);
    let mut worst: f64 = 0.0;
    for _ in 0..(3.0 / h) as usize {
        (q, qd) = s.step_semi_implicit(q, qd, [0.0; 2], h);
        worst = worst.max((s.kinetic_energy(q, qd) - e0).abs() / e0);
    }
    worst
}

#[test]
fn energy_is_conserved_without_muscles() {
    // Symplectic Euler: bounded, first-order energy error.
    let (d1, d2) = (energy_drift(1e-3), energy_drift(1e-4));
    assert!(d1 < 0.02, "relative energy error {d1} at 1 ms");
    assert!(
        d2 < 0.2 * d1,
        "no convergence: {d1} at 1 ms, {d2} at 0.1 ms"
    );
    // Power balance with torques: dE/dt = qd . tau.
    let s = sk();
    let (q, qd, tau) = ([0.4, 1.2], [0.5, -0.8], [1.5, -0.7]);
    let qdd = s.forward_dynamics(q, qd, tau);
    let h = 1e-6;
    let e = |t: f64| {
        s.kinetic_energy(
            [q[0] + t * qd[0], q[1] + t * qd[1]],
            [qd[0] + t * qdd[0], qd[1] + t * qdd[1]],
        )
    };
    let de = (e(h) - e(-h)) / (2.0 * h);
    assert!((de - (qd[0] * tau[0] + qd[1] * tau[1])).abs() < 1e-6);
}

#[test]
fn inverse_then_forward_dynamics_round_trips() {
    let s = sk();
    for q in grid() {
        let (qd, qdd) = ([0.3, -1.1], [4.0, -2.5]);
        let tau = s.inverse_dynamics(q, qd, qdd);
        let back = s.forward_dynamics(q, qd, tau);
        assert!((back[0] - qdd[0]).abs() < 1e-10 && (back[1] - qdd[1]).abs() < 1e-10);
    }
}

#[test]
fn inverse_kinematics_closed_form_and_weighted_least_squares() {
    let s = sk();
    let hand = Marker::hand(&s);
    let elbow = Marker {
        segment: 0,
        local: [s.upper_arm.length, 0.0],
    };
    let mid = Marker {
        segment: 1,
        local: [0.15, 0.02],
    };
    for q in grid().into_iter().filter(|q| q[1] > 0.05 && q[1] < 3.0) {
        let p = s.hand(q);
        let back = s.ik_hand(p);
        let d = s.hand(back);
        assert!((d[0] - p[0]).abs() < 1e-12 && (d[1] - p[1]).abs() < 1e-12);
        assert!((back[1] - q[1]).abs() < 1e-9);
        // Weighted formulation, hand alone = closed form; consistent markers recover q.
        let w = s.ik_weighted(&[hand], &[p], &[2.0], [0.0, 1.0]);
        assert_eq!(w, back);
        let ms = [hand, elbow, mid];
        let ts = [p, s.marker(q, &elbow), s.marker(q, &mid)];
        let w = s.ik_weighted(&ms, &ts, &[1.0, 0.5, 0.3], [q[0] + 0.1, q[1] - 0.1]);
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        assert!(
            wrap(w[0] - q[0]).abs() < 1e-8 && (w[1] - q[1]).abs() < 1e-8,
            "{w:?} {q:?}"
        );
    }
    // Inconsistent markers: the weighted objective is stationary at the answer.
    let q = [0.6, 1.6];
    let ts = [[s.hand(q)[0] + 0.01, s.hand(q)[1]], s.marker(q, &elbow)];
    let ws = [1.0, 4.0];
    let ms = [hand, elbow];
    let w = s.ik_weighted(&ms, &ts, &ws, q);
    let obj = |q: [f64; 2]| -> f64 {
        ms.iter()
            .zip(ts.iter())
            .zip(ws.iter())
            .map(|((m, t), wi)| {
                let p = s.marker(q, m);
                wi * ((t[0] - p[0]).powi(2) + (t[1] - p[1]).powi(2))
            })
            .sum()
    };
    let h = 1e-6;
    for k in 0..2 {
        let (mut a, mut b) = (w, w);
        a[k] += h;
        b[k] -= h;
        assert!(((obj(a) - obj(b)) / (2.0 * h)).abs() < 1e-8);
    }
}

fn python() -> Option<String> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let env = std::env::var_os("PULSR_PYTHON").map(std::path::PathBuf::from);
    for p in env
        .into_iter()
        .chain([root.join(".venv/bin/python"), "python3".into()])
    {
        let ok = std::process::Command::new(&p)
            .args(["-c", "import opensim"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if ok {
            return Some(p.to_string_lossy().into_owned());
        }
    }
    None
}

#[test]
fn mass_matrix_matches_opensim_when_installed() {
    let Some(py) = python() else {
        eprintln!("opensim not importable (pip install opensim): OpenSim comparison skipped");
        return;
    };
    let s = sk();
    let seg = |g: &pulsr_arm::skeleton::Segment| {
        format!(
            "{{\"length\":{},\"mass\":{},\"com\":{},\"inertia_com\":{}}}",
            g.length, g.mass, g.com, g.inertia_com
        )
    };
    let pts: Vec<String> = grid()
        .iter()
        .map(|q| {
            let m = s.mass_matrix(*q);
            format!(
                "{{\"q\":[{},{}],\"M\":[[{},{}],[{},{}]]}}",
                q[0], q[1], m[0][0], m[0][1], m[1][0], m[1][1]
            )
        })
        .collect();
    let json = format!(
        "{{\"upper_arm\":{},\"forearm\":{},\"grid\":[{}]}}",
        seg(&s.upper_arm),
        seg(&s.forearm),
        pts.join(",")
    );
    let path = std::env::temp_dir().join(format!("pulsr-arm-mass-{}.json", std::process::id()));
    std::fs::write(&path, json).unwrap();
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scripts/opensim_mass_matrix.py");
    let out = std::process::Command::new(&py)
        .arg(&script)
        .arg(&path)
        .output()
        .unwrap();
    std::fs::remove_file(&path).ok();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{text}");
    assert!(out.status.success(), "OpenSim mass matrix differs: {text}");
}
