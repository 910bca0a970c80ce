//! FmuUnit against a real FMU binary: the analytic spring-mass model exported through
//! fmi-export (examples/spring_mass_fmu.rs), packaged here into an .fmu. The same systems run
//! through the C API and in-process must give the same bits.

use pulsr_master::analytic::{spring_mass_vr as vr, SpringMass};
use pulsr_master::*;
use std::io::Write;
use std::path::{Path, PathBuf};

/// target/<profile>/examples/libspring_mass_fmu.so, next to this test's deps/ directory.
fn example_library() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>");
    let so = profile_dir.join("examples").join("libspring_mass_fmu.so");
    assert!(so.is_file(), "{} was not built: run `cargo test -p pulsr-master` (which builds examples) or `cargo build -p pulsr-master --example spring_mass_fmu`", so.display());
    so
}

/// Packages the example library as `<dir>/spring_mass.fmu`.
fn package(dir: &Path) -> PathBuf {
    let so = std::fs::read(example_library()).expect("read the example library");
    let path = dir.join("spring_mass.fmu");
    let file = std::fs::File::create(&path).expect("create fmu");
    let mut zip = zip::ZipWriter::new(file);
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(fmi_export::xml::model_description::<SpringMass>().as_bytes())
        .unwrap();
    zip.add_directory("resources/", opts).unwrap();
    zip.start_file("binaries/linux64/spring_mass.so", opts)
        .unwrap();
    zip.write_all(&so).unwrap();
    zip.finish().unwrap();
    path
}

struct Fixture {
    _dir: tempfile::TempDir,
    fmu: PathBuf,
}

fn fixture() -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let fmu = package(dir.path());
    Fixture { _dir: dir, fmu }
}

fn system(fmu: &Path, algorithm: AlgorithmSpec) -> SystemDescription {
    let unit = |name: &str, m: f64, k: f64, x0: f64, v0: f64| {
        UnitSpec::fmu(name, fmu)
            .param("m", m)
            .param("k", k)
            .param("kc", 2.0)
            .param("x0", x0)
            .param("v0", v0)
    };
    SystemDescription::new(0.01, 3.0)
        .unit(unit("a", 1.0, 4.0, 0.1, 0.0))
        .unit(unit("b", 2.0, 1.0, -0.05, 0.3))
        .connect("a.x", "b.x_other")
        .connect("b.x", "a.x_other")
        .algorithm(algorithm)
        .record_all(["a.x", "a.v", "b.x", "b.v"])
}

fn run_with(desc: &SystemDescription, loader: Loader) -> Recording {
    let mut loader = loader.with_registry(ModelRegistry::new().with::<SpringMass>());
    let mut sim = loader.build(desc).expect("builds");
    sim.run().expect("runs");
    sim.into_recording()
}

fn assert_same_bits(a: &Recording, b: &Recording) {
    assert_eq!(a.len(), b.len());
    for i in 0..a.len() {
        let (ra, rb) = (a.row(i), b.row(i));
        for (x, y) in ra.iter().zip(rb) {
            assert_eq!(x.to_bits(), y.to_bits(), "row {i}: {ra:?} vs {rb:?}");
        }
    }
}

#[test]
fn description_and_variables_match_the_model() {
    let f = fixture();
    let fmu = Fmu::load(&f.fmu).expect("loads");
    let md = fmu.description();
    assert_eq!(md.model_identifier, "spring_mass");
    assert_eq!(md.guid, fmi_export::guid::<SpringMass>());
    assert!(md.can_get_and_set_fmu_state);
    let in_proc = pulsr_master::in_process::variable_infos::<SpringMass>();
    assert_eq!(md.variables, in_proc);
}

#[test]
fn fmi_and_in_process_give_the_same_bits_for_every_algorithm() {
    let f = fixture();
    let algorithms = [
        AlgorithmSpec::GaussSeidel {
            order: vec!["b".into(), "a".into()],
        },
        AlgorithmSpec::Jacobi { order: vec![] },
        AlgorithmSpec::IterativeGaussSeidel {
            order: vec![],
            tolerance: 1e-12,
            max_iterations: 50,
            hold: InputHold::Mean,
        },
    ];
    for alg in algorithms {
        let desc = system(&f.fmu, alg);
        let via_fmi = run_with(&desc, Loader::new());
        let in_proc = run_with(&desc, Loader::new().backend(Backend::InProcess));
        let mixed = run_with(
            &desc,
            Loader::new().instance_backend("a", Backend::InProcess),
        );
        assert_same_bits(&via_fmi, &in_proc);
        assert_same_bits(&via_fmi, &mixed);
        // And the run really moved.
        assert!(via_fmi.row(via_fmi.len() - 1)[1] != 0.1);
    }
}

#[test]
fn wrong_guid_is_refused_with_the_fmu_log() {
    let f = fixture();
    let fmu = Fmu::load(&f.fmu).unwrap();
    let opts = FmuOptions {
        guid_override: Some("{00000000-0000-0000-0000-000000000000}".into()),
        ..FmuOptions::default()
    };
    let msg = match FmuUnit::instantiate_with(&fmu, "x", &opts) {
        Ok(_) => panic!("a wrong GUID was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        msg.contains("fmi2Instantiate") && msg.contains("returned NULL"),
        "{msg}"
    );
    assert!(
        msg.to_lowercase().contains("guid"),
        "FMU log not forwarded: {msg}"
    );
    println!("{msg}");
}

#[test]
fn fmu_errors_carry_the_logged_reason() {
    let f = fixture();
    let fmu = Fmu::load(&f.fmu).unwrap();
    let mut u = FmuUnit::instantiate(&fmu, "s").unwrap();
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization().unwrap();
    u.exit_initialization().unwrap();
    u.set_real(vr::X_OTHER, 0.25).unwrap();
    let msg = u.set_real(vr::X_OTHER, f64::NAN).unwrap_err().to_string();
    assert!(
        msg.contains("fmi2SetReal") && msg.contains("fmi2Error"),
        "{msg}"
    );
    assert!(msg.contains("FMU log:"), "no FMU log in: {msg}");
    assert_eq!(
        u.get_real(vr::X_OTHER).unwrap(),
        0.25,
        "NaN replaced the old value"
    );
    // An illegal call in the current state: exit_initialization again.
    let msg = u.exit_initialization().unwrap_err().to_string();
    assert!(msg.contains("fmi2ExitInitializationMode"), "{msg}");
}

#[test]
fn fmu_state_round_trip_repeats_bits() {
    let f = fixture();
    let fmu = Fmu::load(&f.fmu).unwrap();
    let mut u = FmuUnit::instantiate(&fmu, "s").unwrap();
    u.set_real(vr::X0, 0.3).unwrap();
    u.set_real(vr::KC, 1.5).unwrap();
    u.setup_experiment(0.0, None).unwrap();
    u.enter_initialization().unwrap();
    u.exit_initialization().unwrap();
    let h = 0.01;
    for n in 0..10 {
        u.set_real(vr::X_OTHER, 0.01 * n as f64).unwrap();
        u.do_step(n as f64 * h, h).unwrap();
    }
    u.get_state().unwrap();
    let run = |u: &mut FmuUnit| -> Vec<u64> {
        (10..60)
            .map(|n| {
                u.set_real(vr::X_OTHER, (n as f64 * 0.37).sin()).unwrap();
                u.do_step(n as f64 * h, h).unwrap();
                u.get_real(vr::X).unwrap().to_bits()
            })
            .collect()
    };
    let first = run(&mut u);
    for _ in 0..3 {
        u.set_state().unwrap();
        assert_eq!(run(&mut u), first);
    }
    // Saving again overwrites the slot in place.
    u.get_state().unwrap();
    u.set_state().unwrap();
    u.terminate().unwrap();
}

#[test]
fn many_instances_of_one_fmu_in_threads() {
    let f = fixture();
    let desc = system(&f.fmu, AlgorithmSpec::GaussSeidel { order: vec![] });
    let reference = run_with(&desc, Loader::new());
    let handles: Vec<_> = (0..3)
        .map(|_| {
            let desc = desc.clone();
            std::thread::spawn(move || run_with(&desc, Loader::new()))
        })
        .collect();
    for h in handles {
        assert_same_bits(&h.join().unwrap(), &reference);
    }
}

#[test]
fn archive_without_the_platform_binary_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nobin.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(fmi_export::xml::model_description::<SpringMass>().as_bytes())
        .unwrap();
    zip.start_file("binaries/win64/spring_mass.dll", opts)
        .unwrap();
    zip.write_all(b"MZ").unwrap();
    zip.finish().unwrap();
    let msg = match Fmu::load(&path) {
        Ok(_) => panic!("loaded without a linux64 binary"),
        Err(e) => e.to_string(),
    };
    assert!(msg.contains("binaries/linux64/spring_mass.so"), "{msg}");
    assert!(msg.contains("binaries/win64/spring_mass.dll"), "{msg}");
}
