//! Prints the robot's derived masses, lumped inertias and workspace figures.
use pulsr_robot::workspace::{ellipse_points, path_margins, ELLIPSE_CENTRE};
use pulsr_robot::{Geometry, RobotParams};

fn main() {
    for g in [Geometry::paper(), Geometry::paper_second()] {
        let p = RobotParams::with_geometry(g);
        let d = p.lumped();
        let (rmin, rmax) = g.reach();
        println!("geometry l1={} l2={} l3={} l4={}", g.l1, g.l2, g.l3, g.l4);
        println!(
            "  link masses {:?} kg, mount {} kg, joints {} kg each",
            p.link_masses(),
            p.mount_mass,
            p.joint_mass
        );
        println!(
            "  reflected rotor inertia {:.4} kg m^2; a11 {:.4}, a22 {:.4}, b {:.4} kg m^2",
            p.reflected_rotor_inertia(),
            d.a11,
            d.a22,
            d.b
        );
        println!("  reach |AB| {rmin:.4}..{rmax:.4} m (phi 15..165 deg)");
        let b = 0.11;
        let a = b * (1.0f64 - 0.94 * 0.94).sqrt();
        for c in [ELLIPSE_CENTRE, [0.0, 0.45]] {
            match path_margins(&g, ellipse_points(c, a, b, 720)) {
                Ok((r, phi)) => println!(
                    "  ellipse at {c:?}: |AB| {:.3}..{:.3} m, phi {:.1}..{:.1} deg",
                    r[0],
                    r[1],
                    phi[0].to_degrees(),
                    phi[1].to_degrees()
                ),
                Err(e) => println!("  ellipse at {c:?}: {e}"),
            }
        }
        // apparent mass at B at the ellipse centre (eigenvalues of J^-T M J^-1)
        let q = g.inverse(ELLIPSE_CENTRE).unwrap();
        let j = g.jacobian(q);
        let m = d.mass_matrix(q);
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let ji = [
            [j[1][1] / det, -j[0][1] / det],
            [-j[1][0] / det, j[0][0] / det],
        ];
        let mut l = [[0.0; 2]; 2];
        for r in 0..2 {
            for c in 0..2 {
                for k in 0..2 {
                    for s in 0..2 {
                        l[r][c] += ji[k][r] * m[k][s] * ji[s][c];
                    }
                }
            }
        }
        let tr = l[0][0] + l[1][1];
        let dt = l[0][0] * l[1][1] - l[0][1] * l[1][0];
        let disc = (tr * tr / 4.0 - dt).sqrt();
        println!(
            "  apparent mass at B at the ellipse centre: {:.2}..{:.2} kg",
            tr / 2.0 - disc,
            tr / 2.0 + disc
        );
    }
}
