//! Crash-safe output directories: a run writes into a staging folder beside its output
//! directory DIR and moves it into place in one step, so DIR never holds a mix of two runs.
//!
//! - [`OutDir::begin`] refuses a DIR that holds files that are not a pulsr-sim run, creates
//!   the staging folder `.NAME.partial` beside DIR (NAME = DIR's file name) with a manifest
//!   `run.json` of status `"incomplete"`, and, when DIR does not exist yet or is empty, puts
//!   such a manifest into DIR too. A previous complete run in DIR stays untouched until the
//!   new one is complete. A stale staging folder of an earlier interrupted run is removed.
//! - The run writes every output into [`OutDir::path`]; its journal lives beside DIR too,
//!   at [`OutDir::journal_path`] (`.NAME.journal`).
//! - [`OutDir::write_hashed`] writes an output and keeps its SHA-256 (computed from the
//!   bytes in memory, on the writing thread: the trial workers write the traces this way).
//! - [`OutDir::commit`] hashes every other file (SHA-256), writes `run.json` last, marks the
//!   staging folder (`.committing`) and exchanges it with DIR atomically (Linux `renameat2`
//!   with `RENAME_EXCHANGE`; where the file system lacks it, two renames); then it removes the
//!   previous run, the journal and, last, the marker.
//! - [`OutDir::resume`] reopens the staging folder of an interrupted run, or finishes a
//!   commit that was cut short (the marker in DIR: the move happened, clean up; a complete
//!   manifest in the staging folder: move it into place).
//!
//! So after the process dies at any point, DIR holds the previous complete run, or a
//! `run.json` with status "incomplete" (the journal beside it holds the finished trials), or
//! the new complete run; `--resume` completes it.
//!
//! Fault injection for tests: the environment variable `PULSR_FAULT=POINT` makes the process
//! stop at [`fault_point`]`(POINT)` (printing `PULSR_FAULT: paused at POINT` on stderr) until
//! it is killed or interrupted. The points: `trials:N` (after the N-th trial of this process
//! is journaled), `before-commit` (outputs written to the staging folder, no manifest yet),
//! `before-swap` (manifest and marker written, before the exchange), `after-swap` (before
//! the previous run, the journal and the marker are removed).

use crate::journal::hex;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// File name of the manifest.
pub const MANIFEST: &str = "run.json";
/// Marker put into the staging folder just before it is moved into place; it moves with the
/// outputs and is removed last, so a resumed run can tell whether the move happened.
const COMMITTING: &str = ".committing";

/// Files a pulsr-sim run writes; a DIR holding only these (a run from before manifests
/// existed) may be replaced.
const KNOWN: [&str; 10] = [
    MANIFEST,
    COMMITTING,
    "trials.csv",
    "signatures.csv",
    "traces",
    "anova.json",
    "figures",
    "report.md",
    "results.csv",
    "summary.json",
];

/// Counts of a run's trials.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrialCounts {
    pub planned: usize,
    pub done: usize,
    pub failed: usize,
}

/// The manifest `run.json`, written last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// "incomplete" while running (or after an interruption), then "complete", or the
    /// reason the results are partial: "failed" (some trials failed), "diverged".
    pub status: String,
    /// The command line that made the run (argv, program name first).
    pub command: Vec<String>,
    /// pulsr-sim version.
    pub version: String,
    /// Master seed, when the run has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trials: Option<TrialCounts>,
    /// How to go on from here (for incomplete runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Every output file (path relative to DIR, '/'-separated) with its SHA-256.
    #[serde(default)]
    pub files: BTreeMap<String, String>,
}

impl Manifest {
    /// An incomplete manifest for `command`.
    pub fn new(command: Vec<String>, seed: Option<u64>) -> Self {
        Manifest {
            status: "incomplete".into(),
            command,
            version: env!("CARGO_PKG_VERSION").into(),
            seed,
            trials: None,
            note: None,
            files: BTreeMap::new(),
        }
    }

    /// Reads `dir/run.json`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let p = dir.join(MANIFEST);
        let text =
            std::fs::read_to_string(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: not a run manifest: {e}", p.display()))
    }

    /// Writes `dir/run.json` atomically (a temporary file renamed over it).
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let text = serde_json::to_string_pretty(self).map_err(|e| e.to_string())? + "\n";
        let tmp = dir.join(".run.json.tmp");
        std::fs::write(&tmp, text).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
        let p = dir.join(MANIFEST);
        std::fs::rename(&tmp, &p).map_err(|e| format!("cannot write {}: {e}", p.display()))
    }
}

/// A run's output directory and its staging folder; see the module documentation.
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    staging: PathBuf,
    /// SHA-256 of each file written through [`OutDir::write_hashed`], by relative path.
    written: Mutex<BTreeMap<String, String>>,
}

/// `.NAME.SUFFIX` beside `dir`.
fn sibling(dir: &Path, suffix: &str) -> Result<PathBuf, String> {
    let name = dir
        .file_name()
        .ok_or_else(|| {
            format!(
                "output directory {}: needs a final name component (not '/', '.' or '..')",
                dir.display()
            )
        })?
        .to_string_lossy();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(parent.join(format!(".{name}.{suffix}")))
}

fn remove_dir(p: &Path) -> Result<(), String> {
    match std::fs::remove_dir_all(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("cannot remove {}: {e}", p.display())),
    }
}

/// Whether `dir` may be replaced by a new run: missing, empty, or a pulsr-sim run.
fn check_replaceable(dir: &Path) -> Result<bool, String> {
    let entries = match std::fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(format!("output directory {}: {e}", dir.display())),
    };
    let names: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if names.iter().any(|n| n == MANIFEST) {
        return Ok(!names.is_empty());
    }
    let foreign: Vec<&String> = names
        .iter()
        .filter(|n| !KNOWN.contains(&n.as_str()))
        .collect();
    if !foreign.is_empty() {
        return Err(format!(
            "output directory {} holds files that are not a pulsr-sim run ({}); a run replaces its whole output directory, so choose a new or empty one",
            dir.display(),
            foreign
                .iter()
                .take(5)
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(!names.is_empty())
}

impl OutDir {
    /// Starts a fresh run into `dir` with the incomplete manifest `m` (see the module
    /// documentation).
    pub fn begin(dir: &Path, m: &Manifest) -> Result<OutDir, String> {
        let previous = check_replaceable(dir)?;
        let staging = sibling(dir, "partial")?;
        if staging.exists() {
            eprintln!(
                "pulsr-sim: discarding the interrupted run in {} (use `--resume {}` to continue one)",
                staging.display(),
                dir.display()
            );
        }
        remove_dir(&staging)?;
        remove_dir(&sibling(dir, "old")?)?;
        remove_file(&sibling(dir, "journal")?)?;
        remove_file(&dir.join(COMMITTING))?;
        std::fs::create_dir_all(&staging)
            .map_err(|e| format!("cannot create {}: {e}", staging.display()))?;
        let mut m = m.clone();
        m.status = "incomplete".into();
        m.note = Some(format!(
            "interrupted before its outputs were complete; the finished trials are kept beside it; `pulsr-sim experiment --resume {}` completes the run",
            dir.display()
        ));
        m.write(&staging)?;
        if !previous {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create output directory {}: {e}", dir.display()))?;
            m.write(dir)?;
        }
        Ok(OutDir {
            dir: dir.to_path_buf(),
            staging,
            written: Mutex::default(),
        })
    }

    /// Reopens the interrupted run of `dir`: `Ok(Some(..))` with the staging folder and the
    /// manifest written when it began, or `Ok(None)` when only the last steps of its commit
    /// were missing and have now been done (the run in `dir` is complete).
    pub fn resume(dir: &Path) -> Result<Option<(OutDir, Manifest)>, String> {
        let staging = sibling(dir, "partial")?;
        let o = OutDir {
            dir: dir.to_path_buf(),
            staging: staging.clone(),
            written: Mutex::default(),
        };
        if dir.join(COMMITTING).exists() {
            o.clean_up()?; // moved into place; the staging folder holds the previous run
            return Ok(None);
        }
        if !staging.is_dir() {
            return Err(format!(
                "--resume {}: no interrupted run to continue ({} does not exist){}",
                dir.display(),
                staging.display(),
                if dir.join(MANIFEST).is_file() {
                    "; the run in it is complete"
                } else {
                    ""
                }
            ));
        }
        let m = Manifest::read(&staging)?;
        if m.status != "incomplete" {
            o.move_into_place()?; // outputs and manifest complete, not moved yet
            return Ok(None);
        }
        Ok(Some((o, m)))
    }

    /// Where the outputs are written (the staging folder).
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Writes `bytes` to `rel` ('/'-separated, relative to [`OutDir::path`]; its folder
    /// exists) and keeps their SHA-256 for the manifest, so the commit need not read the file
    /// back. Thread-safe.
    pub fn write_hashed(&self, rel: &str, bytes: &[u8]) -> Result<(), String> {
        let p = self.staging.join(rel);
        std::fs::write(&p, bytes).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        let hash = hex(&Sha256::digest(bytes));
        self.written
            .lock()
            .map_err(|_| "a writer thread panicked".to_string())?
            .insert(rel.to_string(), hash);
        Ok(())
    }

    /// Whether this process wrote `rel` through [`OutDir::write_hashed`].
    pub fn has_written(&self, rel: &str) -> bool {
        self.written.lock().is_ok_and(|w| w.contains_key(rel))
    }

    /// The output directory the run ends up in.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The journal of finished trials, beside the output directory (`.NAME.journal`).
    pub fn journal_path(&self) -> PathBuf {
        sibling(&self.dir, "journal").unwrap_or_else(|_| self.staging.join(".journal"))
    }

    /// Writes the manifest `m` (with every file's SHA-256) and moves the outputs into place;
    /// see the module documentation.
    pub fn commit(mut self, mut m: Manifest) -> Result<(), String> {
        fault_point("before-commit");
        m.note = None;
        let known = std::mem::take(
            self.written
                .get_mut()
                .map_err(|_| "a writer thread panicked".to_string())?,
        );
        m.files = hash_tree(&self.staging, &known)?;
        m.write(&self.staging)?;
        self.move_into_place()
    }

    /// Marks the staging folder, swaps it into place and cleans up.
    fn move_into_place(&self) -> Result<(), String> {
        let marker = self.staging.join(COMMITTING);
        std::fs::write(&marker, b"")
            .map_err(|e| format!("cannot write {}: {e}", marker.display()))?;
        fault_point("before-swap");
        if self.dir.exists() {
            exchange(&self.staging, &self.dir)?;
        } else {
            std::fs::rename(&self.staging, &self.dir).map_err(|e| {
                format!(
                    "cannot move {} to {}: {e}",
                    self.staging.display(),
                    self.dir.display()
                )
            })?;
        }
        fault_point("after-swap");
        self.clean_up()
    }

    /// After the move: removes the previous run, the journal and, last, the marker.
    fn clean_up(&self) -> Result<(), String> {
        remove_dir(&self.staging)?;
        remove_file(&self.journal_path())?;
        remove_file(&self.dir.join(COMMITTING))
    }
}

fn remove_file(p: &Path) -> Result<(), String> {
    match std::fs::remove_file(p) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("cannot remove {}: {e}", p.display())),
    }
}

/// SHA-256 of every file under `root` except the manifest, by '/'-separated relative path:
/// from `known` where it has the file (hashed when written), else read and hashed on every
/// core.
fn hash_tree(
    root: &Path,
    known: &BTreeMap<String, String>,
) -> Result<BTreeMap<String, String>, String> {
    let mut files = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        let rd = std::fs::read_dir(&d).map_err(|e| format!("cannot list {}: {e}", d.display()))?;
        for e in rd {
            let e = e.map_err(|e| format!("cannot list {}: {e}", d.display()))?;
            let p = e.path();
            let ft = e
                .file_type()
                .map_err(|e| format!("cannot stat {}: {e}", p.display()))?;
            if ft.is_dir() {
                stack.push(p);
                continue;
            }
            let rel = p
                .strip_prefix(root)
                .map_err(|e| e.to_string())?
                .components()
                .map(|c| c.as_os_str().to_string_lossy())
                .collect::<Vec<_>>()
                .join("/");
            if rel == MANIFEST || rel == COMMITTING || rel.starts_with(".run.json") {
                continue;
            }
            files.push((rel, p));
        }
    }
    use rayon::prelude::*;
    files
        .into_par_iter()
        .map(|(rel, p)| {
            if let Some(h) = known.get(&rel) {
                return Ok((rel, h.clone()));
            }
            let bytes =
                std::fs::read(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            Ok((rel, hex(&Sha256::digest(&bytes))))
        })
        .collect()
}

/// Swaps the directories `a` and `b` (both exist) in one step where the file system allows.
fn exchange(a: &Path, b: &Path) -> Result<(), String> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::ffi::OsStrExt;
        let ca = std::ffi::CString::new(a.as_os_str().as_bytes()).map_err(|e| e.to_string())?;
        let cb = std::ffi::CString::new(b.as_os_str().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: two valid NUL-terminated paths relative to the working directory.
        let r = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                ca.as_ptr(),
                libc::AT_FDCWD,
                cb.as_ptr(),
                libc::RENAME_EXCHANGE,
            )
        };
        if r == 0 {
            return Ok(());
        }
        let e = std::io::Error::last_os_error();
        if !matches!(e.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) {
            return Err(format!(
                "cannot move {} into place at {}: {e}",
                a.display(),
                b.display()
            ));
        }
    }
    // Fallback: two renames (a crash between them leaves the previous run in `.NAME.old`).
    let old = sibling(b, "old")?;
    remove_dir(&old)?;
    std::fs::rename(b, &old).map_err(|e| format!("cannot move {} aside: {e}", b.display()))?;
    std::fs::rename(a, b).map_err(|e| format!("cannot move {} into place: {e}", a.display()))?;
    std::fs::rename(&old, a).map_err(|e| format!("cannot move {}: {e}", old.display()))
}

/// Test hook: when `PULSR_FAULT` names this point, say so on stderr and wait until the
/// process is killed or interrupted (see the module documentation).
pub fn fault_point(point: &str) {
    static FAULT: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();
    let at = FAULT.get_or_init(|| std::env::var("PULSR_FAULT").ok());
    if at.as_deref() == Some(point) {
        eprintln!("PULSR_FAULT: paused at {point}");
        while !pulsr_master::interrupt::requested() {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files(dir: &Path) -> Vec<String> {
        hash_tree(dir, &BTreeMap::new())
            .unwrap()
            .into_keys()
            .collect()
    }

    #[test]
    fn a_new_run_replaces_the_old_one_whole() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        // first run: two files
        let o = OutDir::begin(&dir, &Manifest::new(vec!["a".into()], Some(1))).unwrap();
        assert_eq!(Manifest::read(&dir).unwrap().status, "incomplete");
        std::fs::create_dir_all(o.path().join("traces")).unwrap();
        std::fs::write(o.path().join("traces/x.csv"), "1").unwrap();
        std::fs::write(o.path().join("trials.csv"), "t").unwrap();
        std::fs::write(o.journal_path(), "j").unwrap();
        let mut m = Manifest::new(vec!["a".into()], Some(1));
        m.status = "complete".into();
        o.commit(m).unwrap();
        assert_eq!(files(&dir), ["traces/x.csv", "trials.csv"]);
        let m = Manifest::read(&dir).unwrap();
        assert_eq!(m.status, "complete");
        assert_eq!(
            m.files["trials.csv"],
            hex(&Sha256::digest(b"t")),
            "sha256 of the file"
        );
        // second run with fewer files: while it runs, DIR keeps the first run
        let o = OutDir::begin(&dir, &Manifest::new(vec!["b".into()], Some(2))).unwrap();
        assert_eq!(Manifest::read(&dir).unwrap().status, "complete");
        std::fs::write(o.path().join("trials.csv"), "u").unwrap();
        o.commit(Manifest::new(vec!["b".into()], Some(2))).unwrap();
        assert_eq!(
            files(&dir),
            ["trials.csv"],
            "no stale trace of the first run"
        );
        assert!(!sibling(&dir, "partial").unwrap().exists());
        assert_eq!(
            std::fs::read_to_string(dir.join("trials.csv")).unwrap(),
            "u"
        );
    }

    #[test]
    fn foreign_directories_are_refused_and_resume_needs_a_staging_folder() {
        let root = tempfile::tempdir().unwrap();
        std::fs::write(root.path().join("notes.txt"), "mine").unwrap();
        let e = OutDir::begin(root.path(), &Manifest::new(vec![], None)).unwrap_err();
        assert!(
            e.contains("notes.txt") && e.contains("not a pulsr-sim run"),
            "{e}"
        );
        let dir = root.path().join("fresh");
        let e = OutDir::resume(&dir).unwrap_err();
        assert!(e.contains("no interrupted run"), "{e}");
        let o = OutDir::begin(&dir, &Manifest::new(vec!["x".into()], None)).unwrap();
        let (o2, m) = OutDir::resume(&dir).unwrap().unwrap();
        assert_eq!(o2.path(), o.path());
        assert_eq!(m.command, ["x"]);
    }
}
