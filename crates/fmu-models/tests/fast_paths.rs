//! The contracts the FMI layer's hot paths rest on, for every model of the packaged FMUs:
//! `get_reals` refuses every reference that is not a Real variable (so that fmi2GetReal
//! need not check each one first: `GET_REALS_REFUSES_NON_REALS`), and `set_inputs` stores
//! exactly the finite values of Real inputs, stopping at anything else.

use fmi_export::{Causality, InstantiateContext, Model, VarType, Variability};
use pulsr_fmu_models::controller::{
    AanControllerFmu, AdmittanceControllerFmu, ImpedanceControllerFmu, PathControllerFmu,
    PdControllerFmu,
};
use pulsr_fmu_models::{arm::ArmFmu, pulsr::PulsrFmu, trajectory::TrajectoryFmu};

fn ctx() -> InstantiateContext {
    InstantiateContext {
        instance_name: "t".into(),
        resources_dir: None,
    }
}

/// `fast_set`: the model stores its inputs in `set_inputs` (a block with a flat table; a
/// generic block has none and stores nothing, leaving every value to the checked path).
fn check<M: Model>(fast_set: bool) {
    let name = M::info().model_identifier;
    let vars = M::variables();
    let is_real = |vr: u32| {
        vars.iter()
            .any(|v| v.value_reference == vr && matches!(v.ty, VarType::Real { .. }))
    };
    let is_input = |vr: u32| {
        vars.iter().any(|v| {
            v.value_reference == vr
                && matches!(v.ty, VarType::Real { .. })
                && v.causality == Causality::Input
                && v.variability != Variability::Constant
        })
    };
    let max = vars.iter().map(|v| v.value_reference).max().unwrap();
    let probe: Vec<u32> = (0..=max + 20).chain([u32::MAX, 65_535, 65_536]).collect();
    let mut m = M::instantiate(&ctx()).unwrap();
    m.enter_initialization(0.0).unwrap();
    // before initialization ends, and after steps (the arm's outputs are then live)
    for phase in ["initialization", "stepping"] {
        if phase == "stepping" {
            m.exit_initialization().unwrap();
            for n in 0..3 {
                m.do_step(n as f64 * 1e-3, 1e-3).unwrap();
            }
        }
        let reals: Vec<u32> = probe.iter().copied().filter(|&v| is_real(v)).collect();
        let mut all = vec![0.0; reals.len()];
        m.get_reals(&reals, &mut all).unwrap();
        for (k, &vr) in reals.iter().enumerate() {
            assert_eq!(
                all[k].to_bits(),
                m.get_real(vr).unwrap().to_bits(),
                "{name} {phase}: vr {vr} batched"
            );
        }
        for &vr in probe.iter().filter(|&&v| !is_real(v)) {
            let mut out = [0.0];
            assert!(
                m.get_reals(&[vr], &mut out).is_err(),
                "{name} {phase}: get_reals answered vr {vr}, which is not a Real"
            );
            // also behind Reals in one batch
            let mut batch = reals.clone();
            batch.push(vr);
            let mut out = vec![0.0; batch.len()];
            assert!(
                m.get_reals(&batch, &mut out).is_err(),
                "{name} {phase}: vr {vr}"
            );
        }
        // set_inputs: each Real input alone is stored (a finite value); nothing else is, and
        // a batch stops at the first value it does not store
        for &vr in &probe {
            let mut n = m.clone();
            let before = n.get_real(vr).ok();
            let stored = n.set_inputs(&[vr], &[0.25]);
            assert!(
                stored <= 1 && (stored == 0 || is_input(vr)),
                "{name} {phase}: vr {vr}"
            );
            if fast_set {
                assert_eq!(stored == 1, is_input(vr), "{name} {phase}: vr {vr}");
            }
            if stored == 1 {
                assert_eq!(n.get_real(vr), Ok(0.25), "{name} {phase}: vr {vr}");
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    assert_eq!(n.set_inputs(&[vr], &[bad]), 0, "{name}: {bad} into {vr}");
                    assert_eq!(n.get_real(vr), Ok(0.25));
                }
            } else {
                assert_eq!(
                    n.get_real(vr).ok().map(f64::to_bits),
                    before.map(f64::to_bits)
                );
            }
        }
        let inputs: Vec<u32> = probe.iter().copied().filter(|&v| is_input(v)).collect();
        if let Some(&first_other) = probe.iter().find(|&&v| !is_input(v)) {
            for k in 0..=inputs.len() {
                let mut n = m.clone();
                let mut vrs = inputs.clone();
                vrs.insert(k, first_other);
                let vals = vec![0.5; vrs.len()];
                let stored = n.set_inputs(&vrs, &vals);
                assert!(stored <= k, "{name} {phase}: stored past {k}");
                if fast_set {
                    assert_eq!(stored, k, "{name} {phase}: stop at {k}");
                }
            }
        }
    }
}

#[test]
fn every_model_refuses_non_reals_in_get_reals_and_sets_only_inputs_in_set_inputs() {
    check::<ArmFmu>(true);
    check::<PulsrFmu>(true);
    check::<TrajectoryFmu>(true);
    check::<ImpedanceControllerFmu>(false);
    check::<AdmittanceControllerFmu>(false);
    check::<AanControllerFmu>(false);
    check::<PathControllerFmu>(false);
    check::<PdControllerFmu>(false);
}
