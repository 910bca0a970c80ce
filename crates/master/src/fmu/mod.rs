//! FMI 2.0 Co-Simulation FMUs: unpacking, modelDescription, and [`FmuUnit`], a [`Unit`]
//! calling the FMU's C API through libloading.

pub mod description;
mod ffi;
mod logger;

pub use description::ModelDescription;

use crate::error::{MasterError, Result};
use crate::unit::{Unit, VariableInfo};
use ffi::*;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// An unpacked FMU with its binary loaded; instantiate it any number of times.
pub struct Fmu {
    path: PathBuf,
    description: ModelDescription,
    resources_uri: CString,
    // Unloaded in `drop` (unless kept), before `_dir`, the unpack folder, is removed.
    api: ManuallyDrop<Fmi2Api>,
    keep_library: AtomicBool,
    _dir: tempfile::TempDir,
}

/// Bytes percent-encoded in a file URI's path: everything but RFC 3986's unreserved
/// characters (`A-Z a-z 0-9 - . _ ~`) and the separator `/`.
const PATH_ESCAPES: &percent_encoding::AsciiSet = &percent_encoding::NON_ALPHANUMERIC
    .remove(b'/')
    .remove(b'-')
    .remove(b'.')
    .remove(b'_')
    .remove(b'~');

impl Drop for Fmu {
    fn drop(&mut self) {
        // pythonfmu (0.7) resets its interpreter state from an ELF destructor that, at
        // process exit, runs after the C++ static destructors have freed that state: a
        // use-after-free that corrupted the heap and aborted the process at exit
        // ("free(): corrupted unsorted chunks", exit 134). Resetting it now, while every
        // instance is freed and the library's statics are alive, leaves the destructor
        // nothing to do.
        // SAFETY: pythonfmu's finalizePythonInterpreter takes no arguments and may be
        // called when no instance exists (each instance holds an Arc to this Fmu).
        unsafe { self.api.call_if_exported(b"finalizePythonInterpreter\0") };
        if !self.keep_library.load(Ordering::Relaxed) {
            // SAFETY: dropped once, here; no instance is alive (each holds an Arc).
            unsafe { ManuallyDrop::drop(&mut self.api) };
        }
    }
}

/// Percent-encodes a path for a file URI (unreserved characters and '/' kept).
fn file_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    format!(
        "file://{}",
        percent_encoding::percent_encode(path.as_os_str().as_bytes(), PATH_ESCAPES)
    )
}

/// Prefix of the folders FMUs are unpacked into: `pulsr-fmu-PID-XXXXXX` in the temporary
/// directory. A run removes its own as it ends (also after Ctrl-C); those of a process that
/// was killed are removed by the next process that loads an FMU ([`sweep_stale_folders`]).
pub const TEMP_PREFIX: &str = "pulsr-fmu-";

/// Removes, once per process (also called when `pulsr-sim` starts), the unpack folders of processes that no longer run (a killed
/// run cannot remove its own). A folder whose process id is alive, or that is not ours to
/// remove, is left alone.
pub fn sweep_stale_folders() {
    static DONE: std::sync::Once = std::sync::Once::new();
    DONE.call_once(|| {
        let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
            return;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(pid) = name
                .strip_prefix(TEMP_PREFIX)
                .and_then(|r| r.split('-').next())
                .and_then(|p| p.parse::<u32>().ok())
            else {
                continue;
            };
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    });
}

/// Unpacks every entry of `archive` into `dir`, refusing symbolic links and names that would
/// leave `dir` (absolute, `..`); every error names the entry.
fn unpack(
    archive: &mut zip::ZipArchive<std::fs::File>,
    dir: &Path,
) -> std::result::Result<(), String> {
    for i in 0..archive.len() {
        let mut entry = archive
            .by_index(i)
            .map_err(|e| format!("cannot read zip entry {}: {e}", i + 1))?;
        let name = entry.name().to_string();
        if entry.is_symlink() {
            return Err(format!(
                "zip entry '{name}' is a symbolic link; FMUs with links are refused (they can point outside the archive)"
            ));
        }
        let Some(rel) = entry.enclosed_name() else {
            return Err(format!(
                "zip entry '{name}' has an unsafe path (absolute or with '..'); refused"
            ));
        };
        let target = dir.join(rel);
        let io = |what: &str, e: std::io::Error| format!("zip entry '{name}': cannot {what}: {e}");
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(|e| io("create the folder", e))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(|e| io("create its folder", e))?;
        }
        let mut out = std::fs::File::create(&target).map_err(|e| io("create the file", e))?;
        std::io::copy(&mut entry, &mut out).map_err(|e| io("unpack", e))?;
    }
    Ok(())
}

impl Fmu {
    /// Unpacks `path` into a fresh temporary directory (removed when the `Fmu` is dropped),
    /// parses modelDescription.xml and loads `binaries/linux64/<modelIdentifier>.so`.
    pub fn load(path: impl AsRef<Path>) -> Result<Arc<Fmu>> {
        let path = path.as_ref().to_path_buf();
        let fmu_err = |message: String| MasterError::Fmu {
            path: path.clone(),
            message,
        };
        let file = std::fs::File::open(&path).map_err(|source| MasterError::Io {
            path: path.clone(),
            source,
        })?;
        let mut archive =
            zip::ZipArchive::new(file).map_err(|e| fmu_err(format!("not a zip archive: {e}")))?;
        sweep_stale_folders();
        let dir = tempfile::Builder::new()
            .prefix(&format!("{TEMP_PREFIX}{}-", std::process::id()))
            .tempdir()
            .map_err(|e| fmu_err(format!("cannot create a temporary directory: {e}")))?;
        unpack(&mut archive, dir.path()).map_err(fmu_err)?;

        let md_path = dir.path().join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path)
            .map_err(|e| fmu_err(format!("no readable modelDescription.xml at the root: {e}")))?;
        let description = ModelDescription::parse(&xml)
            .map_err(|e| fmu_err(format!("modelDescription.xml: {e}")))?;

        let bin_dir = dir.path().join("binaries").join("linux64");
        let so = bin_dir.join(format!("{}.so", description.model_identifier));
        if !so.is_file() {
            let mut found: Vec<String> = std::fs::read_dir(dir.path().join("binaries"))
                .into_iter()
                .flatten()
                .flatten()
                .flat_map(|platform| {
                    let p = platform.path();
                    std::fs::read_dir(&p)
                        .into_iter()
                        .flatten()
                        .flatten()
                        .map(move |f| {
                            format!(
                                "binaries/{}/{}",
                                p.file_name().unwrap_or_default().to_string_lossy(),
                                f.file_name().to_string_lossy()
                            )
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            found.sort();
            return Err(fmu_err(format!(
                "no binary binaries/linux64/{}.so for this platform (the archive has: {})",
                description.model_identifier,
                if found.is_empty() {
                    "no binaries".to_string()
                } else {
                    found.join(", ")
                }
            )));
        }
        // SAFETY: loading the FMU's binary is the point of an FMU importer.
        let api =
            unsafe { Fmi2Api::load(&so) }.map_err(|e| fmu_err(format!("{}: {e}", so.display())))?;
        // SAFETY: fmi2GetVersion returns a static NUL-terminated string.
        let version = unsafe {
            let p = (api.get_version)();
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        if !version.starts_with("2.") {
            return Err(fmu_err(format!(
                "fmi2GetVersion() returned \"{version}\", expected 2.x"
            )));
        }
        let resources_uri = CString::new(file_uri(&dir.path().join("resources")))
            .map_err(|_| fmu_err("temporary path contains a NUL byte".into()))?;
        Ok(Arc::new(Fmu {
            path,
            description,
            resources_uri,
            api: ManuallyDrop::new(api),
            keep_library: AtomicBool::new(false),
            _dir: dir,
        }))
    }

    /// Never unload this FMU's binary, even when the `Fmu` is dropped (its unpack folder
    /// is still removed then: the loaded library outlives its file). For binaries that
    /// share process-wide state that must outlive them, such as an embedded Python
    /// interpreter (see [`crate::python_host`]).
    pub fn keep_library_loaded(&self) {
        self.keep_library.store(true, Ordering::Relaxed);
    }

    /// The archive path it was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The parsed modelDescription.xml.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }
}

/// Options of one FMU instance.
#[derive(Debug, Clone, Default)]
pub struct FmuOptions {
    /// fmi2Instantiate's loggingOn, and print every FMU message to stderr.
    pub logging: bool,
    /// Pass this GUID instead of the modelDescription's (to test the FMU's GUID check).
    pub guid_override: Option<String>,
}

/// One FMI 2.0 Co-Simulation instance.
pub struct FmuUnit {
    name: String,
    fmu: Arc<Fmu>,
    component: Fmi2Component,
    state: Fmi2FmuState,
    fatal: bool,
    // Boxed so their addresses, handed to the FMU, stay fixed while it lives.
    _callbacks: Box<Fmi2CallbackFunctions>,
    _log_env: Box<logger::LogEnv>,
    sink: Box<logger::LogSink>,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls are not
// concurrent; `&mut self` on every call guarantees that. The pulsr FMUs hold no global state.
unsafe impl Send for FmuUnit {}

impl FmuUnit {
    /// fmi2Instantiate as Co-Simulation, non-interactive, with the resources URI of the
    /// unpacked archive and the modelDescription's GUID.
    pub fn instantiate(fmu: &Arc<Fmu>, instance_name: &str) -> Result<Self> {
        Self::instantiate_with(fmu, instance_name, &FmuOptions::default())
    }

    /// As [`FmuUnit::instantiate`], with options.
    pub fn instantiate_with(
        fmu: &Arc<Fmu>,
        instance_name: &str,
        opts: &FmuOptions,
    ) -> Result<Self> {
        let fail = |message: String| MasterError::unit(instance_name, "fmi2Instantiate", message);
        let c_name = CString::new(instance_name)
            .map_err(|_| fail("the instance name contains a NUL byte".into()))?;
        let guid = opts
            .guid_override
            .as_deref()
            .unwrap_or(&fmu.description.guid);
        let c_guid = CString::new(guid).map_err(|_| fail("the GUID contains a NUL byte".into()))?;
        let sink = Box::new(logger::LogSink::new(opts.logging));
        let mut log_env = Box::new(logger::LogEnv {
            sink: logger::log_sink,
            ctx: &*sink as *const logger::LogSink as *mut c_void,
        });
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(logger::c_logger()),
            allocate_memory: Some(fmi2_calloc),
            free_memory: Some(fmi2_free),
            step_finished: None,
            component_environment: &mut *log_env as *mut logger::LogEnv as *mut c_void,
        });
        // SAFETY: all pointers are valid NUL-terminated strings / boxed structs that outlive
        // the instance (they are owned by the returned FmuUnit).
        let instantiate = |logging: bool| unsafe {
            (fmu.api.instantiate)(
                c_name.as_ptr(),
                FMI2_COSIMULATION,
                c_guid.as_ptr(),
                fmu.resources_uri.as_ptr(),
                &*callbacks,
                FMI2_FALSE,
                if logging { FMI2_TRUE } else { FMI2_FALSE },
            )
        };
        let component = instantiate(opts.logging);
        if component.is_null() {
            let mut log = sink.take();
            if log.is_empty() && !opts.logging {
                // Some FMUs (pythonfmu) say why only with logging on: ask once more so the
                // error carries the reason (e.g. a Python traceback) without --fmu-log.
                let again = instantiate(true);
                log = sink.take();
                if !again.is_null() {
                    // SAFETY: the instance just created, freed once.
                    unsafe { (fmu.api.free_instance)(again) };
                    log = "a second fmi2Instantiate with logging on succeeded".into();
                }
            }
            return Err(fail(format!(
                "returned NULL{}",
                if log.is_empty() {
                    String::new()
                } else {
                    format!("; FMU log: {log}")
                }
            )));
        }
        let unit = FmuUnit {
            name: instance_name.to_string(),
            fmu: fmu.clone(),
            component,
            state: std::ptr::null_mut(),
            fatal: false,
            _callbacks: callbacks,
            _log_env: log_env,
            sink,
        };
        if opts.logging {
            // SAFETY: valid component; zero categories means all.
            let _ =
                unsafe { (fmu.api.set_debug_logging)(component, FMI2_TRUE, 0, std::ptr::null()) };
        }
        Ok(unit)
    }

    /// The FMU this instance was created from.
    pub fn fmu(&self) -> &Arc<Fmu> {
        &self.fmu
    }

    /// The bytes of the state saved by the last [`Unit::get_state`]
    /// (fmi2SerializedFMUstateSize and fmi2SerializeFMUstate).
    pub fn serialize_state(&mut self) -> Result<Vec<u8>> {
        self.usable("fmi2SerializeFMUstate")?;
        let Some((size_of, serialize, _)) = self.fmu.api.serialize else {
            return Err(MasterError::unit(
                &self.name,
                "fmi2SerializeFMUstate",
                "the FMU does not export the serialisation functions",
            ));
        };
        if self.state.is_null() {
            return Err(MasterError::unit(
                &self.name,
                "fmi2SerializeFMUstate",
                "no state was saved",
            ));
        }
        let mut n = 0usize;
        // SAFETY: the state was produced by this instance; n is a valid out pointer.
        let s = unsafe { size_of(self.component, self.state, &mut n) };
        self.check("fmi2SerializedFMUstateSize", s)?;
        let mut bytes = vec![0u8; n];
        // SAFETY: the buffer holds the n bytes the FMU asked for.
        let s = unsafe { serialize(self.component, self.state, bytes.as_mut_ptr(), n) };
        self.check("fmi2SerializeFMUstate", s)?;
        Ok(bytes)
    }

    /// Restores serialised state bytes (fmi2DeSerializeFMUstate, fmi2SetFMUstate, and the
    /// temporary state freed); an FMU that refuses the bytes is left as it was.
    pub fn restore_serialized(&mut self, bytes: &[u8]) -> Result<()> {
        self.usable("fmi2DeSerializeFMUstate")?;
        let (Some((_, _, deserialize)), Some((_, set, free))) =
            (self.fmu.api.serialize, self.fmu.api.state)
        else {
            return Err(MasterError::unit(
                &self.name,
                "fmi2DeSerializeFMUstate",
                "the FMU does not export the state functions",
            ));
        };
        let mut st: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: the byte slice is valid for its length; st receives a new state.
        let s = unsafe { deserialize(self.component, bytes.as_ptr(), bytes.len(), &mut st) };
        self.check("fmi2DeSerializeFMUstate", s)?;
        // SAFETY: st was produced by this instance just now and is freed once.
        let s = unsafe { set(self.component, st) };
        let r = self.check("fmi2SetFMUstate", s);
        unsafe { free(self.component, &mut st) };
        r
    }

    /// Turns a status into a result, attaching the FMU's recent log on failure.
    #[inline]
    fn check(&mut self, call: &'static str, status: Fmi2Status) -> Result<()> {
        if status == FMI2_OK || status == FMI2_WARNING {
            return Ok(());
        }
        Err(self.failure(call, status))
    }

    #[cold]
    #[inline(never)]
    fn failure(&mut self, call: &'static str, status: Fmi2Status) -> MasterError {
        if status == FMI2_FATAL {
            self.fatal = true;
        }
        let log = self.sink.take();
        MasterError::unit(
            &self.name,
            call,
            format!(
                "returned {}{}",
                status_name(status),
                if log.is_empty() {
                    String::new()
                } else {
                    format!("; FMU log: {log}")
                }
            ),
        )
    }

    /// Why a hot-path call is refused before reaching the FMU: `a` value references but
    /// `b` values, or an earlier fmi2Fatal (out of line, so that the calls stay small).
    #[cold]
    #[inline(never)]
    fn refused(&self, call: &'static str, a: usize, b: usize) -> MasterError {
        match len_check(&self.name, call, a, b).and_then(|()| self.usable(call)) {
            Err(e) => e,
            Ok(()) => MasterError::unit(&self.name, call, "refused"),
        }
    }

    fn usable(&self, call: &'static str) -> Result<()> {
        if self.fatal {
            Err(MasterError::unit(
                &self.name,
                call,
                "the FMU returned fmi2Fatal earlier; no further call is allowed",
            ))
        } else {
            Ok(())
        }
    }
}

impl Drop for FmuUnit {
    fn drop(&mut self) {
        if self.fatal {
            return; // after fmi2Fatal no call is allowed, not even freeing
        }
        // SAFETY: component and state were produced by this FMU and are freed once.
        unsafe {
            if !self.state.is_null() {
                if let Some((_, _, free_state)) = self.fmu.api.state {
                    free_state(self.component, &mut self.state);
                }
            }
            (self.fmu.api.free_instance)(self.component);
        }
    }
}

fn len_check(instance: &str, call: &'static str, a: usize, b: usize) -> Result<()> {
    if a == b {
        Ok(())
    } else {
        Err(MasterError::unit(
            instance,
            call,
            format!("{a} value references but {b} values"),
        ))
    }
}

impl Unit for FmuUnit {
    fn name(&self) -> &str {
        &self.name
    }
    fn variables(&self) -> &[VariableInfo] {
        &self.fmu.description.variables
    }
    fn can_get_set_state(&self) -> bool {
        self.fmu.description.can_get_and_set_fmu_state && self.fmu.api.state.is_some()
    }
    fn setup_experiment(&mut self, t0: f64, stop: Option<f64>) -> Result<()> {
        self.usable("fmi2SetupExperiment")?;
        // SAFETY: valid component.
        let s = unsafe {
            (self.fmu.api.setup_experiment)(
                self.component,
                FMI2_FALSE,
                0.0,
                t0,
                if stop.is_some() {
                    FMI2_TRUE
                } else {
                    FMI2_FALSE
                },
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)
    }
    fn enter_initialization(&mut self) -> Result<()> {
        self.usable("fmi2EnterInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (self.fmu.api.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", s)
    }
    fn exit_initialization(&mut self) -> Result<()> {
        self.usable("fmi2ExitInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (self.fmu.api.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", s)
    }
    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        if self.fatal {
            return Err(self.refused("fmi2DoStep", 0, 0));
        }
        // SAFETY: valid component, not after fmi2Fatal.
        let s = unsafe { (self.fmu.api.do_step)(self.component, t, h, FMI2_TRUE) };
        self.check("fmi2DoStep", s)
    }
    fn terminate(&mut self) -> Result<()> {
        self.usable("fmi2Terminate")?;
        // SAFETY: valid component.
        let s = unsafe { (self.fmu.api.terminate)(self.component) };
        self.check("fmi2Terminate", s)
    }
    #[inline]
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        if vrs.len() != out.len() || self.fatal {
            return Err(self.refused("fmi2GetReal", vrs.len(), out.len()));
        }
        // SAFETY: slices of equal length, valid component, not after fmi2Fatal.
        let s = unsafe {
            (self.fmu.api.get_real)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetReal", s)
    }
    #[inline]
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        if vrs.len() != values.len() || self.fatal {
            return Err(self.refused("fmi2SetReal", vrs.len(), values.len()));
        }
        // SAFETY: slices of equal length, valid component, not after fmi2Fatal.
        let s = unsafe {
            (self.fmu.api.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }
    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        self.usable("fmi2GetInteger")?;
        let mut v: c_int = 0;
        // SAFETY: one value reference, one output.
        let s = unsafe { (self.fmu.api.get_integer)(self.component, &vr, 1, &mut v) };
        self.check("fmi2GetInteger", s)?;
        Ok(v)
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<()> {
        self.usable("fmi2SetInteger")?;
        // SAFETY: one value reference, one value.
        let s = unsafe { (self.fmu.api.set_integer)(self.component, &vr, 1, &value) };
        self.check("fmi2SetInteger", s)
    }
    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        self.usable("fmi2GetBoolean")?;
        let mut v: c_int = 0;
        // SAFETY: one value reference, one output.
        let s = unsafe { (self.fmu.api.get_boolean)(self.component, &vr, 1, &mut v) };
        self.check("fmi2GetBoolean", s)?;
        Ok(v != FMI2_FALSE)
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<()> {
        self.usable("fmi2SetBoolean")?;
        let v = if value { FMI2_TRUE } else { FMI2_FALSE };
        // SAFETY: one value reference, one value.
        let s = unsafe { (self.fmu.api.set_boolean)(self.component, &vr, 1, &v) };
        self.check("fmi2SetBoolean", s)
    }
    fn get_string(&mut self, vr: u32) -> Result<String> {
        self.usable("fmi2GetString")?;
        let mut p: *const c_char = std::ptr::null();
        // SAFETY: one value reference, one output pointer.
        let s = unsafe { (self.fmu.api.get_string)(self.component, &vr, 1, &mut p) };
        self.check("fmi2GetString", s)?;
        if p.is_null() {
            return Ok(String::new());
        }
        // SAFETY: the FMU's string is valid until its next call; copied now.
        Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<()> {
        self.usable("fmi2SetString")?;
        let c = CString::new(value).map_err(|_| {
            MasterError::unit(&self.name, "fmi2SetString", "the value contains a NUL byte")
        })?;
        let p = c.as_ptr();
        // SAFETY: one value reference, one valid string.
        let s = unsafe { (self.fmu.api.set_string)(self.component, &vr, 1, &p) };
        self.check("fmi2SetString", s)
    }
    fn get_state(&mut self) -> Result<()> {
        self.usable("fmi2GetFMUstate")?;
        let Some((get, _, _)) = self.fmu.api.state.filter(|_| self.can_get_set_state()) else {
            return Err(MasterError::unit(
                &self.name,
                "fmi2GetFMUstate",
                "the FMU does not support canGetAndSetFMUstate",
            ));
        };
        // SAFETY: a non-null state is overwritten in place (FMI 2.0 §2.1.8).
        let s = unsafe { get(self.component, &mut self.state) };
        self.check("fmi2GetFMUstate", s)
    }
    fn set_state(&mut self) -> Result<()> {
        self.usable("fmi2SetFMUstate")?;
        let Some((_, set, _)) = self.fmu.api.state.filter(|_| self.can_get_set_state()) else {
            return Err(MasterError::unit(
                &self.name,
                "fmi2SetFMUstate",
                "the FMU does not support canGetAndSetFMUstate",
            ));
        };
        if self.state.is_null() {
            return Err(MasterError::unit(
                &self.name,
                "fmi2SetFMUstate",
                "no state was saved",
            ));
        }
        // SAFETY: the state was produced by this instance.
        let s = unsafe { set(self.component, self.state) };
        self.check("fmi2SetFMUstate", s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uri_percent_encodes() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/résumé/resources")),
            "file:///tmp/a%20b/r%C3%A9sum%C3%A9/resources"
        );
    }

    #[test]
    fn missing_file_is_an_io_error_naming_the_path() {
        let err = match Fmu::load("/nonexistent/dir/x.fmu") {
            Err(e) => e,
            Ok(_) => panic!("loading a missing file succeeded"),
        };
        let msg = err.to_string();
        assert!(msg.contains("/nonexistent/dir/x.fmu"), "{msg}");
        assert!(matches!(err, MasterError::Io { .. }));
    }

    #[test]
    fn non_zip_is_reported() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.fmu");
        std::fs::write(&p, b"this is not a zip archive").unwrap();
        let msg = match Fmu::load(&p) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("a text file loaded as an FMU"),
        };
        assert!(msg.contains("not a zip archive"), "{msg}");
    }

    fn zip_with(
        f: impl FnOnce(&mut zip::ZipWriter<std::fs::File>),
    ) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.fmu");
        let mut w = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
        f(&mut w);
        w.finish().unwrap();
        (dir, p)
    }

    fn load_err(p: &Path) -> String {
        match Fmu::load(p) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{} loaded", p.display()),
        }
    }

    #[test]
    fn symlink_entries_are_refused_naming_the_entry() {
        let (_d, p) = zip_with(|w| {
            let o = zip::write::SimpleFileOptions::default();
            w.start_file("modelDescription.xml", o).unwrap();
            std::io::Write::write_all(w, b"<x/>").unwrap();
            w.add_symlink("resources/passwd", "/etc/passwd", o).unwrap();
        });
        let msg = load_err(&p);
        assert!(
            msg.contains("zip entry 'resources/passwd' is a symbolic link"),
            "{msg}"
        );
    }

    #[test]
    fn entries_leaving_the_folder_are_refused_naming_the_entry() {
        let (_d, p) = zip_with(|w| {
            let o = zip::write::SimpleFileOptions::default();
            w.start_file("../../evil.txt", o).unwrap();
            std::io::Write::write_all(w, b"x").unwrap();
        });
        let msg = load_err(&p);
        assert!(
            msg.contains("zip entry '../../evil.txt' has an unsafe path"),
            "{msg}"
        );
    }
}
