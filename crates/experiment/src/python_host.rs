//! The Python runtime that pythonfmu FMUs need from their host.
//!
//! On Linux, pythonfmu's binary (`libpythonfmu-export.so`, renamed to the FMU's
//! modelIdentifier) is deliberately not linked to libpython: the Python C API symbols
//! (`Py_Initialize`, `_Py_NoneStruct`, ...) stay undefined and are resolved from the host
//! process (see NTNU-IHB/PythonFMU#187). A Python host (fmpy) has them; a Rust host must load
//! libpython with `RTLD_GLOBAL` before it loads the FMU, or `dlopen` fails with "undefined
//! symbol: _Py_NoneStruct". pythonfmu then starts an embedded interpreter and imports the
//! script from the FMU's resources.
//!
//! Which libpython: `$PULSR_LIBPYTHON` (a path), else the shared library of the Python found
//! as `$PULSR_PYTHON`, `python3` (asked through `sysconfig`).

use pulsr_master::Fmu;
use std::path::PathBuf;
use std::process::Command;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

/// True when a load error says the binary needs the Python C API.
pub fn needs_libpython(error: &str) -> bool {
    error.contains("undefined symbol") && (error.contains(": Py") || error.contains(": _Py"))
}

/// The libpython to load.
pub fn find_libpython() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("PULSR_LIBPYTHON") {
        return Ok(PathBuf::from(p));
    }
    let python = std::env::var_os("PULSR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("python3"));
    // The first existing shared libpython among the places sysconfig names (a Debian
    // python keeps it in LIBDIR/MULTIARCH).
    let script = "import os, sysconfig as s\n\
                  v = lambda k: s.get_config_var(k) or ''\n\
                  dirs = [v('LIBDIR'), os.path.join(v('LIBDIR'), v('MULTIARCH')), v('LIBPL')]\n\
                  names = [v('INSTSONAME'), v('LDLIBRARY'), 'libpython' + v('VERSION') + '.so.1.0', 'libpython' + v('VERSION') + '.so']\n\
                  c = [os.path.join(d, n) for d in dirs if d for n in names if n.endswith(('.so', '.so.1.0', '.so.1'))]\n\
                  print(next((p for p in c if os.path.isfile(p)), ''))";
    let out = Command::new(&python)
        .args(["-c", script])
        .output()
        .map_err(|e| {
            format!(
                "cannot run {} to find libpython: {e} (set PULSR_LIBPYTHON to the path of libpython3.X.so)",
                python.display()
            )
        })?;
    let path = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if !out.status.success() || path.is_empty() {
        return Err(format!(
            "{} has no shared libpython (built without --enable-shared?); set PULSR_LIBPYTHON to the path of a libpython3.X.so",
            python.display()
        ));
    }
    Ok(PathBuf::from(path))
}

static LOADED: OnceLock<Result<(), String>> = OnceLock::new();

/// True once [`load_libpython`] has loaded libpython into this process.
pub fn libpython_loaded() -> bool {
    matches!(LOADED.get(), Some(Ok(())))
}

/// A process-wide lock to hold over a whole co-simulation with a third-party controller FMU
/// once libpython is loaded (`None` before): pythonfmu instances used from two threads at
/// once crash the process (seen: a segmentation fault with two parallel trials of a
/// pythonfmu controller; one at a time, any number of trials run fine), so such trials run
/// one at a time. Python's global interpreter lock would serialise most of their work
/// anyway.
pub fn serial_guard() -> Option<MutexGuard<'static, ()>> {
    static SERIAL: Mutex<()> = Mutex::new(());
    libpython_loaded().then(|| SERIAL.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Keeps `fmu` (its library) loaded for the life of the process once libpython is loaded:
/// unloading a pythonfmu binary finalizes the embedded interpreter, which crashes any other
/// instance still using it (seen: `PyThreadState_New(interp=NULL)` in one worker while
/// another unloaded its copy). Costs one unpacked FMU in the temporary directory per
/// controller FMU and process.
pub fn keep_loaded(fmu: &Arc<Fmu>) {
    static KEPT: Mutex<Vec<Arc<Fmu>>> = Mutex::new(Vec::new());
    if libpython_loaded() {
        let mut kept = KEPT.lock().unwrap_or_else(|e| e.into_inner());
        if !kept.iter().any(|f| Arc::ptr_eq(f, fmu)) {
            kept.push(fmu.clone());
        }
    }
}

/// Loads libpython into the process with global symbols, once; later calls return the
/// first result.
pub fn load_libpython() -> Result<(), String> {
    LOADED
        .get_or_init(|| {
            let path = find_libpython()?;
            // SAFETY: loading libpython runs no Python code (its constructors only set up
            // the C runtime); the library is kept loaded for the life of the process, as
            // the FMUs that use it may be instantiated at any time.
            let lib = unsafe {
                libloading::os::unix::Library::open(
                    Some(&path),
                    libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_GLOBAL,
                )
            }
            .map_err(|e| format!("cannot load libpython {}: {e}", path.display()))?;
            std::mem::forget(lib);
            Ok(())
        })
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recognises_the_missing_python_api() {
        assert!(needs_libpython(
            "x.so: cannot load the binary: x.so: undefined symbol: _Py_NoneStruct"
        ));
        assert!(needs_libpython("undefined symbol: PyBool_FromLong"));
        assert!(!needs_libpython("undefined symbol: fmi2GetReal"));
        assert!(!needs_libpython("not a zip archive"));
    }
}
