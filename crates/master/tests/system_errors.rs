//! Errors of the system description: each names the input at fault and the nearest names.

use pulsr_master::analytic::{Integrator, SpringMass};
use pulsr_master::*;

fn loader() -> Loader {
    Loader::new().with_registry(
        ModelRegistry::new()
            .with::<SpringMass>()
            .with::<Integrator>(),
    )
}

fn base() -> SystemDescription {
    SystemDescription::new(0.01, 1.0)
        .unit(UnitSpec::model("left", "spring_mass"))
        .unit(UnitSpec::model("right", "spring_mass"))
}

fn build_err(desc: &SystemDescription) -> String {
    match loader().build(desc) {
        Ok(_) => panic!("system built but should have failed:\n{}", desc.to_json()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unknown_instance_lists_nearest_names() {
    let msg = build_err(&base().connect("lefft.x", "right.x_other"));
    assert!(msg.contains("unknown instance 'lefft'"), "{msg}");
    assert!(msg.contains("nearest: left, right"), "{msg}");
}

#[test]
fn unknown_variable_lists_nearest_outputs() {
    let msg = build_err(&base().connect("left.xx", "right.x_other"));
    assert!(
        msg.contains("instance 'left' has no variable 'xx'"),
        "{msg}"
    );
    assert!(msg.contains("nearest: x, v"), "{msg}");
    let msg = build_err(&base().connect("left.x", "right.x_othre"));
    assert!(msg.contains("nearest: x_other"), "{msg}");
}

#[test]
fn causality_mismatch_is_named() {
    let msg = build_err(&base().connect("left.x_other", "right.x_other"));
    assert!(
        msg.contains("'left.x_other' is input, a connection must start at an output"),
        "{msg}"
    );
    let msg = build_err(&base().connect("left.x", "right.v"));
    assert!(
        msg.contains("'right.v' is output, a connection must end at an input"),
        "{msg}"
    );
    assert!(msg.contains("nearest inputs: x_other"), "{msg}");
    let msg = build_err(&base().connect("left.x", "right.kc"));
    assert!(msg.contains("is parameter"), "{msg}");
}

#[test]
fn input_connected_twice_is_an_error() {
    let msg = build_err(
        &base()
            .connect("left.x", "right.x_other")
            .connect("left.v", "right.x_other"),
    );
    assert!(msg.contains("'right.x_other' is connected twice"), "{msg}");
}

#[test]
fn parameter_errors() {
    let d = base();
    let mut bad_name = d.clone();
    bad_name.fmus[0] = UnitSpec::model("left", "spring_mass").param("kk", 1.0);
    let msg = build_err(&bad_name);
    assert!(
        msg.contains("parameter 'left.kk'") && msg.contains("nearest: k, kc"),
        "{msg}"
    );

    let mut bad_type = d.clone();
    bad_type.fmus[0] = UnitSpec::model("left", "spring_mass").param("k", "stiff");
    let msg = build_err(&bad_type);
    assert!(
        msg.contains("Real expects a number, got \"stiff\""),
        "{msg}"
    );

    let mut output = d;
    output.fmus[0] = UnitSpec::model("left", "spring_mass").param("x", 1.0);
    let msg = build_err(&output);
    assert!(msg.contains("the variable is output"), "{msg}");
}

#[test]
fn order_and_grid_errors() {
    let msg = build_err(&base().algorithm(AlgorithmSpec::GaussSeidel {
        order: vec!["left".into(), "rigth".into()],
    }));
    assert!(
        msg.contains("unknown instance 'rigth'") && msg.contains("nearest: right"),
        "{msg}"
    );
    let msg = build_err(&base().algorithm(AlgorithmSpec::GaussSeidel {
        order: vec!["left".into()],
    }));
    assert!(msg.contains("missing instance(s) right"), "{msg}");
    let msg = build_err(&SystemDescription {
        stop_time: 1.005,
        ..base()
    });
    assert!(msg.contains("not a whole number of steps"), "{msg}");
    let msg = build_err(&SystemDescription {
        step_size: -1.0,
        ..base()
    });
    assert!(msg.contains("step_size -1 s"), "{msg}");
}

#[test]
fn record_errors() {
    let msg = build_err(&base().record("left.position"));
    assert!(msg.contains("record 'left.position'"), "{msg}");
    let msg = build_err(&base().record("leftx"));
    assert!(msg.contains("not of the form instance.variable"), "{msg}");
}

#[test]
fn unknown_model_and_missing_fmu_file() {
    let d = SystemDescription::new(0.01, 1.0).unit(UnitSpec::model("m", "sprng_mass"));
    let msg = build_err(&d);
    assert!(
        msg.contains("no in-process model 'sprng_mass'") && msg.contains("nearest: spring_mass"),
        "{msg}"
    );

    let d = SystemDescription::new(0.01, 1.0).unit(UnitSpec::fmu("t", "/does/not/exist.fmu"));
    let msg = build_err(&d);
    assert!(
        msg.contains("/does/not/exist.fmu") && msg.contains("No such file"),
        "{msg}"
    );
}

#[test]
fn missing_system_file_and_bad_json() {
    let msg = SystemDescription::from_file("/no/such/dir/system.json")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("/no/such/dir/system.json"), "{msg}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.json");
    std::fs::write(&p, r#"{"fmus": [], "step_size": "fast", "stop_time": 1}"#).unwrap();
    let msg = SystemDescription::from_file(&p).unwrap_err().to_string();
    assert!(
        msg.contains("s.json") && msg.contains("invalid system description"),
        "{msg}"
    );
}

/// In-process get/set state: a restored unit repeats its outputs bit for bit.
#[test]
fn in_process_state_round_trip() {
    let mut u = InProcessUnit::<SpringMass>::new("s").unwrap();
    use pulsr_master::analytic::spring_mass_vr as vr;
    u.set_real(vr::X0, 0.3).unwrap();
    u.set_real(vr::KC, 1.0).unwrap();
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization().unwrap();
    u.exit_initialization().unwrap();
    u.set_real(vr::X_OTHER, 0.1).unwrap();
    u.do_step(0.0, 0.1).unwrap();
    u.get_state().unwrap();
    let mut first = Vec::new();
    for n in 1..20 {
        u.do_step(n as f64 * 0.1, 0.1).unwrap();
        first.push(u.get_real(vr::X).unwrap());
    }
    u.set_state().unwrap();
    for (n, want) in (1..20).zip(&first) {
        u.do_step(n as f64 * 0.1, 0.1).unwrap();
        assert_eq!(u.get_real(vr::X).unwrap().to_bits(), want.to_bits());
    }
    // NaN is refused and the old value kept, as the FMI layer does.
    assert!(u.set_real(vr::X_OTHER, f64::NAN).is_err());
    assert_eq!(u.get_real(vr::X_OTHER).unwrap(), 0.1);
}
