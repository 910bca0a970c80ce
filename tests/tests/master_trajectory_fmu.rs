//! The master's FmuUnit against the packaged trajectory FMU (target/fmus/trajectory.fmu,
//! from scripts/build-fmus; PULSR_FMU_DIR overrides the directory): loading, the GUID check,
//! 5 s through FMI bit for bit equal to the same adapter in-process, and FMU state.

use pulsr_fmu_models::trajectory::TrajectoryFmu;
use pulsr_master::*;
use std::path::PathBuf;

fn fmu_path() -> PathBuf {
    let dir = std::env::var_os("PULSR_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmus"));
    let p = dir.join("trajectory.fmu");
    assert!(
        p.is_file(),
        "{} does not exist: run scripts/build-fmus first",
        p.display()
    );
    p
}

const OUTPUTS: [&str; 9] = [
    "target_x",
    "target_y",
    "target_vx",
    "target_vy",
    "target_ax",
    "target_ay",
    "phase",
    "lap",
    "target_speed",
];

fn system(unit: UnitSpec) -> SystemDescription {
    let name = unit.name.clone();
    let rec: Vec<String> = OUTPUTS.iter().map(|o| format!("{name}.{o}")).collect();
    SystemDescription::new(1e-3, 5.0)
        .unit(unit)
        .record_all(rec.iter().map(String::as_str))
}

fn run(desc: &SystemDescription, backend: Backend) -> Recording {
    let mut loader = Loader::new()
        .with_registry(ModelRegistry::new().with::<TrajectoryFmu>())
        .backend(backend);
    let mut sim = loader.build(desc).expect("builds");
    sim.run().expect("runs");
    sim.into_recording()
}

fn assert_same_bits(a: &Recording, b: &Recording) {
    assert_eq!(a.len(), b.len());
    for i in 0..a.len() {
        for (j, (x, y)) in a.row(i).iter().zip(b.row(i)).enumerate() {
            assert_eq!(x.to_bits(), y.to_bits(), "row {i} column {j}: {x} vs {y}");
        }
    }
}

#[test]
fn loads_with_the_adapters_variable_table_and_checks_the_guid() {
    let fmu = Fmu::load(fmu_path()).expect("trajectory.fmu loads");
    let md = fmu.description();
    assert_eq!(md.model_identifier, "trajectory");
    assert!(md.can_get_and_set_fmu_state);
    assert_eq!(
        md.variables,
        pulsr_master::in_process::variable_infos::<TrajectoryFmu>(),
        "modelDescription.xml of the packaged FMU differs from the adapter's table"
    );
    // The right GUID is accepted, a wrong one refused with the FMU's reason.
    FmuUnit::instantiate(&fmu, "ok").expect("instantiates with its own GUID");
    let bad = FmuOptions {
        guid_override: Some("{not-the-guid}".into()),
        ..Default::default()
    };
    let msg = match FmuUnit::instantiate_with(&fmu, "bad", &bad) {
        Ok(_) => panic!("wrong GUID accepted"),
        Err(e) => e.to_string(),
    };
    assert!(msg.to_lowercase().contains("guid"), "{msg}");
}

#[test]
fn five_seconds_through_fmi_equal_in_process_bit_for_bit() {
    let path = fmu_path();
    let default = system(UnitSpec::fmu("trajectory", &path));
    let via_fmi = run(&default, Backend::Fmi);
    let in_proc = run(&default, Backend::InProcess);
    assert_eq!(via_fmi.len(), 5001);
    assert_same_bits(&via_fmi, &in_proc);
    // The target moved and its speed is constant along the ellipse (arc-length
    // parameterised): the run is not trivially equal.
    let speed = via_fmi.column("trajectory.target_speed").unwrap();
    let mean = speed.iter().sum::<f64>() / speed.len() as f64;
    assert!(mean > 0.0);
    for v in &speed {
        assert!((v - mean).abs() < 1e-6 * mean, "speed {v} vs mean {mean}");
    }

    // Enumeration by item name, Boolean and Real parameters through FMI.
    let circle = system(
        UnitSpec::fmu("trajectory", &path)
            .param("shape", "circle")
            .param("clockwise", true)
            .param("period", 2.5),
    );
    let c_fmi = run(&circle, Backend::Fmi);
    let c_in = run(&circle, Backend::InProcess);
    assert_same_bits(&c_fmi, &c_in);
    assert_ne!(c_fmi.row(100), via_fmi.row(100), "parameters had no effect");
    // Laps completed with a 2.5 s period: 0 at 1 s, 1 at 3 s and 4.9 s.
    let lap = c_fmi.column("trajectory.lap").unwrap();
    assert_eq!((lap[1000], lap[3000], lap[4900]), (0.0, 1.0, 1.0));
}

#[test]
fn bad_parameter_values_are_named() {
    let desc = system(UnitSpec::fmu("trajectory", fmu_path()).param("shape", "square"));
    let msg = match Loader::new().build(&desc) {
        Ok(_) => panic!("unknown enumeration item accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        msg.contains("'square' is not an item") && msg.contains("ellipse, circle, line"),
        "{msg}"
    );
    let desc = system(UnitSpec::fmu("trajectory", fmu_path()).param("eccentricty", 0.5));
    let msg = match Loader::new().build(&desc) {
        Ok(_) => panic!("unknown parameter accepted"),
        Err(e) => e.to_string(),
    };
    assert!(msg.contains("nearest: eccentricity"), "{msg}");
}

#[test]
fn fmu_state_restores_and_repeats_bits() {
    let fmu = Fmu::load(fmu_path()).unwrap();
    let mut u = FmuUnit::instantiate(&fmu, "t").unwrap();
    let var = |u: &FmuUnit, n: &str| u.variable(n).unwrap().value_reference;
    let vrs: Vec<u32> = OUTPUTS.iter().map(|n| var(&u, n)).collect();
    u.setup_experiment(0.0, Some(10.0)).unwrap();
    u.enter_initialization().unwrap();
    u.exit_initialization().unwrap();
    let h = 1e-3;
    for n in 0..1000u32 {
        u.do_step(f64::from(n) * h, h).unwrap();
    }
    u.get_state().unwrap();
    let segment = |u: &mut FmuUnit| -> Vec<u64> {
        let mut out = vec![0.0; vrs.len()];
        let mut bits = Vec::new();
        for n in 1000..2000u32 {
            u.do_step(f64::from(n) * h, h).unwrap();
            u.get_reals(&vrs, &mut out).unwrap();
            bits.extend(out.iter().map(|v| v.to_bits()));
        }
        bits
    };
    let first = segment(&mut u);
    u.set_state().unwrap();
    assert_eq!(segment(&mut u), first, "outputs after a restore differ");
    u.set_state().unwrap();
    assert_eq!(segment(&mut u), first, "a second restore differs");
    // The restored FMU also accepts the old communication point (its time was restored).
    u.set_state().unwrap();
    u.do_step(1.0, h).expect("time restored with the state");
}
