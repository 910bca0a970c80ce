//! Project tasks run with `cargo run -p xtask -- TASK`.
//!
//! `build-fmus`: builds every FMU with the `fmu` profile (release with fat LTO) and packages it as `$TARGET/fmus/NAME.fmu`
//! (`$TARGET` is `$CARGO_TARGET_DIR` or `./target`). For each `fmus/NAME/` whose
//! `modelDescription/NAME.xml` exists, the zip holds
//!
//! - `modelDescription.xml`: `modelDescription/NAME.xml` with its `generationDateAndTime`
//!   added, a reproducible date (`SOURCE_DATE_EPOCH`, else the source commit time, else
//!   1980-01-01T00:00:00Z; see [`stamp`]) that also dates every zip entry;
//! - `binaries/linux64/ID.so` from `$TARGET/fmu/libID.so`, ID the CoSimulation
//!   `modelIdentifier` (the cdylib's `[lib]` name, e.g. `controller_pd` for `controller-pd`);
//! - `documentation/index.html`, generated from that modelDescription ([`doc`]): every
//!   variable with its unit, description, start and range;
//! - `resources/...` and `documentation/...` from `fmus/NAME/` when present (symlinks
//!   followed, entries in name order); an empty `resources/` folder otherwise, so that the
//!   resource location a host passes exists.
//!
//! Packages without a modelDescription are skipped with a message.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

mod doc;
mod package;
mod stamp;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("build-fmus") if args.len() == 1 => build_fmus(),
        _ => Err("usage: cargo run -p xtask -- build-fmus".to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("build-fmus: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root (this crate's parent directory).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives inside the workspace")
        .to_path_buf()
}

/// `$CARGO_TARGET_DIR` (relative to the root when relative) or `ROOT/target`.
fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(t) if !t.is_empty() => root.join(t),
        _ => root.join("target"),
    }
}

fn build_fmus() -> Result<(), String> {
    let root = root();
    let target = target_dir(&root);
    let fmus = package::find_fmus(&root)?;
    if fmus.is_empty() {
        return Err("no FMU to build".into());
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root)
        .args(["build", "--profile", package::PROFILE]);
    for f in &fmus {
        cmd.args(["-p", &f.package]);
    }
    let names: Vec<&str> = fmus.iter().map(|f| f.package.as_str()).collect();
    println!(
        "build-fmus: cargo build --profile {} -p {}",
        package::PROFILE,
        names.join(" -p ")
    );
    let _ = std::io::stdout().flush();
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build failed ({status})"));
    }
    let stamp = stamp::Stamp::for_source(&root)?;
    println!("build-fmus: generation date {}", stamp.describe());
    let out = target.join("fmus");
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    for f in &fmus {
        let fmu = package::package(&root, &target, &out, f, &stamp)?;
        let size = std::fs::metadata(&fmu).map(|m| m.len()).unwrap_or(0);
        println!("build-fmus: wrote {} ({size} bytes)", fmu.display());
    }
    Ok(())
}
