//! The arm's Initialization Mode placement is made when it is needed (a read of an output,
//! exit), not on every set: what a host reads and what runs after exit must be what placing
//! the arm on every set gave, bit for bit, and exit must refuse what it refused.
use fmi_export::{Causality, InstantiateContext, Model};
use pulsr_fmu_models::arm::ArmFmu;

fn vr(name: &str) -> u32 {
    ArmFmu::value_reference(name).unwrap_or_else(|| panic!("no variable {name}"))
}

fn new() -> ArmFmu {
    ArmFmu::instantiate(&InstantiateContext {
        instance_name: "arm".into(),
        resources_dir: None,
    })
    .unwrap()
}

/// A set of one variable.
#[derive(Clone, Copy)]
enum Set {
    Real(&'static str, f64),
    Int(&'static str, i32),
}

fn apply(f: &mut ArmFmu, s: Set) {
    match s {
        Set::Real(n, v) => f.set_real(vr(n), v).unwrap(),
        Set::Int(n, v) => f.set_integer(vr(n), v).unwrap(),
    }
}

/// Every output as bits, read one by one and as one batch (which must agree).
fn outputs(f: &ArmFmu) -> Vec<u64> {
    let vrs: Vec<u32> = ArmFmu::variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    let one: Vec<u64> = vrs
        .iter()
        .map(|&r| f.get_real(r).unwrap().to_bits())
        .collect();
    let mut batch = vec![0.0; vrs.len()];
    f.get_reals(&vrs, &mut batch).unwrap();
    assert_eq!(one, batch.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    one
}

/// The outputs after each of `n` 1 ms steps (the inputs held).
fn run(mut f: ArmFmu, n: usize) -> Vec<Vec<u64>> {
    (0..n)
        .map(|k| {
            f.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            outputs(&f)
        })
        .collect()
}

/// The reference: every set made before enter, then enter and exit (exit places the arm
/// once, for exactly these values, as placing on every set did for the last one).
fn placed_with(sets: &[Set]) -> ArmFmu {
    let mut f = new();
    for &s in sets {
        apply(&mut f, s);
    }
    f.enter_initialization(0.0).unwrap();
    f.exit_initialization().unwrap();
    f
}

const SETS: [Set; 9] = [
    Set::Int("subject", 3),
    Set::Real("target_x", -0.33),
    Set::Real("target_y", 0.52),
    Set::Real("target_vx", 0.08),
    Set::Real("target_vy", -0.05),
    Set::Real("force_x", 1.5),
    Set::Real("fes", 0.2),
    Set::Int("subject", 6),
    Set::Int("seed", 17),
];

#[test]
fn reads_in_initialization_mode_after_sets_equal_the_eager_placement() {
    // Reads after every set, after some, or none: each read and the run after exit equal
    // the reference placed for the values set so far.
    for read_after in [&[0, 1, 2, 3, 4, 5, 6, 7, 8][..], &[2, 6, 8], &[4], &[]] {
        let mut f = new();
        apply(&mut f, SETS[0]);
        f.enter_initialization(0.0).unwrap();
        for (k, &s) in SETS.iter().enumerate().skip(1) {
            apply(&mut f, s);
            if read_after.contains(&k) {
                let reference = placed_with(&SETS[..=k]);
                assert_eq!(outputs(&f), outputs(&reference), "read after set {k}");
                // a second read places nothing new
                assert_eq!(
                    outputs(&f),
                    outputs(&reference),
                    "second read after set {k}"
                );
            }
        }
        // a state taken in the mode reads the same
        let copy = f.clone();
        f.exit_initialization().unwrap();
        let reference = placed_with(&SETS);
        assert_eq!(
            outputs(&f),
            outputs(&reference),
            "after exit, reads {read_after:?}"
        );
        assert_eq!(
            outputs(&copy),
            outputs(&reference),
            "state copied in the mode"
        );
        assert_eq!(
            run(f, 30),
            run(reference, 30),
            "steps, reads {read_after:?}"
        );
    }
}

#[test]
fn exit_refuses_an_unreachable_start_target_whether_or_not_it_was_read() {
    let reachable = [Set::Real("target_x", -0.33), Set::Real("target_y", 0.52)];
    let mut errors = Vec::new();
    for read in [false, true] {
        let mut f = new();
        f.enter_initialization(0.0).unwrap();
        for &s in &reachable {
            apply(&mut f, s);
        }
        let placed = outputs(&f);
        // 2 m in front of the shoulder: out of reach
        apply(&mut f, Set::Real("target_y", 2.0));
        if read {
            // the last placement that succeeded, as when every set placed the arm
            assert_eq!(outputs(&f), placed);
        }
        let e = f.exit_initialization().unwrap_err();
        assert!(
            e.starts_with("the start target (-0.3300, 2.0000) m is ")
                && e.contains("the hand reaches"),
            "{e}"
        );
        errors.push(e);
        // a reachable target again: the reads follow and exit succeeds
        apply(&mut f, reachable[1]);
        let reference = placed_with(&reachable);
        assert_eq!(outputs(&f), outputs(&reference));
        f.exit_initialization().unwrap();
        assert_eq!(run(f, 10), run(reference, 10));
    }
    assert_eq!(errors[0], errors[1]);
}

#[test]
fn a_parameter_that_cannot_build_an_arm_keeps_the_last_placement_and_fails_exit() {
    let mut f = new();
    f.enter_initialization(0.0).unwrap();
    let placed = outputs(&f);
    f.set_real(vr("synergy_phi_min"), 3.0).unwrap(); // above synergy_phi_max
    assert_eq!(outputs(&f), placed);
    let e = f.exit_initialization().unwrap_err();
    assert!(e.contains("synergy_phi_min"), "{e}");
    f.set_real(vr("synergy_phi_min"), 0.7).unwrap();
    let reference = placed_with(&[Set::Real("synergy_phi_min", 0.7)]);
    assert_eq!(outputs(&f), outputs(&reference));
    f.exit_initialization().unwrap();
    assert_eq!(run(f, 10), run(reference, 10));
}
