//! Compiles the C shim for the FMI 2.0 variadic logger callback (see csrc/logger.c).
fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .warnings(true)
        .compile("pulsr_master_logger");
}
