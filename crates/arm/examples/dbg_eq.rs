use pulsr_arm::*;
fn main() {
    let m = ArmModel::default_model();
    let k = m.index_of("biceps_short").unwrap();
    let c = &m.consts[k];
    let q = m.skeleton.ik_hand([0.03, 0.40]);
    let l = m.paths[k].length(q);
    println!("q={q:?} L={l} slack+L0={}", c.see_slack + c.lceopt);
    for v in [0.0, -0.5, 0.5] {
        let s = muscle::equilibrium_fibre_length(c, 0.04, 1.0, l, v);
        println!("v={v} {s:?}");
    }
    for x in [0.9, 0.95, 1.0, 1.05, 1.1, 1.3, 1.5, 1.6, 1.7] {
        let (proj, cosp, ..) = muscle::fibre_geometry(c, x);
        let e = l - proj - c.see_slack;
        println!("x={x} e={e:.5} see={:.5}", muscle::see_force(c, e).0);
    }
}
