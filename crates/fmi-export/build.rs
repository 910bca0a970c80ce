//! Compiles the tests' C logger (a real variadic `fmi2CallbackLogger`, which stable Rust
//! cannot define) and links it into test binaries only.
use std::path::PathBuf;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=tests/support/logger.c");
    println!("cargo:rerun-if-env-changed=CC");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let obj = out.join("pulsr_test_logger.o");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let status = Command::new(&cc)
        .args([
            "-c",
            "-fPIC",
            "-O2",
            "-Wall",
            "tests/support/logger.c",
            "-o",
        ])
        .arg(&obj)
        .status();
    match status {
        Ok(s) if s.success() => {
            println!("cargo:rustc-link-arg-tests={}", obj.display());
        }
        other => panic!(
            "compiling tests/support/logger.c with '{cc}' failed ({other:?}); a C compiler is needed (the Rust linker on Linux needs one anyway)"
        ),
    }
}
