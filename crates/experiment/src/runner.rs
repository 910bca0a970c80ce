//! Runs a plan of trials in parallel. Each trial is a pure function of its spec (its seed is
//! in the spec), and results are kept in plan order, so the output does not depend on the
//! number of jobs. [`run_staged`] runs a plan into an output directory crash-safely: every
//! finished trial goes to a journal ([`crate::journal`]) in the staging folder
//! ([`crate::outdir`]), so an interrupted run continues with `--resume` where it stopped and
//! ends byte-identical to an uninterrupted one.

use crate::controller::{inspect_controller, ControllerChoice};
use crate::journal::{fingerprint, Journal};
use crate::outdir::{fault_point, Manifest, OutDir, TrialCounts};
use crate::trial::{self, Models, TrialOutcome, TrialSpec};
use crate::write::{trace_csv, TRACE_EVERY};
use indicatif::{ProgressBar, ProgressStyle};
use pulsr_analysis::metrics::PathIndex;
use pulsr_analysis::report::TrialRecord;
use pulsr_master::{interrupt, Loader};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A trial that failed, with what identifies it.
#[derive(Debug, Clone)]
pub struct TrialFailure {
    pub spec: TrialSpec,
    pub error: String,
}

impl std::fmt::Display for TrialFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "trial failed: condition {}{}, subject {}, trial {}, seed {}: {}",
            self.spec.condition.name(),
            self.spec
                .controller
                .as_ref()
                .map(|c| format!(", controller {}", c.label()))
                .unwrap_or_default(),
            self.spec.subject,
            self.spec.trial,
            self.spec.seed,
            self.error
        )
    }
}

/// Most worker threads a run starts, whatever `--jobs` says.
pub const MAX_JOBS: usize = 256;

/// The worker threads for `jobs` (0: all cores) and `trials` trials: at most one per trial
/// and at most [`MAX_JOBS`].
pub fn worker_threads(jobs: usize, trials: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let want = if jobs == 0 { cores } else { jobs };
    want.min(trials.max(1)).min(MAX_JOBS)
}

/// What the journal keeps of a finished trial: its outcome, or the error of a failed one
/// (failures are as deterministic as results, so they are not run again either).
pub type JournalEntry = Result<TrialOutcome, String>;

/// Runs every trial of `plan` on `jobs` threads (0: all cores), with a progress bar when
/// `progress` is true. Returns one result per trial, in plan order.
pub fn run_plan(
    plan: &[TrialSpec],
    models: &Models,
    jobs: usize,
    progress: bool,
) -> Result<Vec<Result<TrialOutcome, TrialFailure>>, String> {
    run_plan_journaled(plan, models, jobs, progress, None, BTreeMap::new(), None)
}

/// Where the trial workers write each finished trial's trace: `traces/NAME` (NAME from
/// `name`) in the output directory, hashed as written (see [`OutDir::write_hashed`]).
#[derive(Clone, Copy)]
pub struct TraceSink<'a> {
    pub dir: &'a OutDir,
    pub name: fn(&TrialRecord) -> String,
}

impl TraceSink<'_> {
    /// The trace's path relative to the output directory.
    fn rel(&self, o: &TrialOutcome) -> String {
        format!("traces/{}", (self.name)(&o.record))
    }

    /// Writes `o`'s trace (every row: the runner keeps traces at 100 Hz).
    fn write(&self, o: &TrialOutcome) -> Result<(), String> {
        self.dir.write_hashed(&self.rel(o), &trace_csv(&o.trace))
    }
}

/// As [`run_plan`], skipping the trials in `done` (by plan index) and appending every trial
/// that finishes to `journal`. Each outcome's trace is kept at 100 Hz (every
/// `TRACE_EVERY`-th row), what the writers use; with `traces`, the worker that ran a trial
/// also writes its trace file (before journaling it), so formatting and hashing the traces
/// overlap the other trials instead of following them. After an interrupt request
/// ([`pulsr_master::interrupt`]) no further trial starts, the running ones stop at their
/// next step and are not journaled, and the result is an error saying how many trials the
/// journal holds.
pub fn run_plan_journaled(
    plan: &[TrialSpec],
    models: &Models,
    jobs: usize,
    progress: bool,
    journal: Option<&Journal<JournalEntry>>,
    mut done: BTreeMap<u64, JournalEntry>,
    traces: Option<TraceSink<'_>>,
) -> Result<Vec<Result<TrialOutcome, TrialFailure>>, String> {
    done.retain(|&k, _| (k as usize) < plan.len());
    let todo: Vec<usize> = (0..plan.len())
        .filter(|&i| !done.contains_key(&(i as u64)))
        .collect();
    let fresh = if todo.is_empty() {
        Vec::new()
    } else {
        run_trials(plan, &todo, models, jobs, progress, journal, traces)?
    };
    if interrupt::requested() {
        return Err(format!(
            "interrupted: {} of {} trials are finished and kept in the journal",
            done.len() + fresh.len(),
            plan.len()
        ));
    }
    done.extend(fresh.into_iter().map(|(i, e)| (i as u64, e)));
    Ok(done
        .into_iter()
        .map(|(i, e)| {
            e.map_err(|error| TrialFailure {
                spec: plan[i as usize].clone(),
                error,
            })
        })
        .collect())
}

/// Runs the trials `todo` of `plan`; returns (plan index, entry) of each that finished.
fn run_trials(
    plan: &[TrialSpec],
    todo: &[usize],
    models: &Models,
    jobs: usize,
    progress: bool,
    journal: Option<&Journal<JournalEntry>>,
    traces: Option<TraceSink<'_>>,
) -> Result<Vec<(usize, JournalEntry)>, String> {
    let bar = if progress {
        let bar = progress_bar(plan.len() as u64)?;
        bar.set_position((plan.len() - todo.len()) as u64);
        bar
    } else {
        ProgressBar::hidden()
    };
    let fmus: Vec<&Path> = todo
        .iter()
        .filter_map(|&i| match &plan[i].controller {
            Some(ControllerChoice::Fmu(p)) => Some(p.as_path()),
            _ => None,
        })
        .collect();
    let pool = TrialPool::new(models, worker_threads(jobs, todo.len()), &fmus)?;
    let finished = AtomicUsize::new(0);
    let results = pool
        .map(
            todo,
            |&i, loader, path| -> Result<Option<(usize, JournalEntry)>, String> {
                if interrupt::requested() {
                    return Ok(None);
                }
                let r = trial::run_trial(&plan[i], models, loader, path);
                if r.is_err() && interrupt::requested() {
                    return Ok(None); // stopped by the interrupt: not a result
                }
                let entry = r.map(|mut o| {
                    o.trace = o.trace.every(TRACE_EVERY);
                    o
                });
                if let (Some(sink), Ok(o)) = (traces, &entry) {
                    sink.write(o)?;
                }
                if let Some(j) = journal {
                    j.append(i as u64, &entry)?;
                }
                bar.inc(1);
                let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                fault_point(&format!("trials:{n}"));
                Ok(Some((i, entry)))
            },
        )
        .into_iter()
        .collect::<Result<Vec<_>, String>>();
    bar.finish_and_clear();
    Ok(results?.into_iter().flatten().collect())
}

/// A progress bar over `len` trials with elapsed time and ETA.
pub fn progress_bar(len: u64) -> Result<ProgressBar, String> {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} trials, {eta} left {msg}",
        )
        .map_err(|e| e.to_string())?,
    );
    Ok(bar)
}

/// Worker threads with one shared FMU cache and the planned path: what every batch of
/// trials needs, built once (a sweep runs many batches through one pool).
pub struct TrialPool {
    pool: rayon::ThreadPool,
    base: Loader,
    path: PathIndex,
}

impl TrialPool {
    /// `jobs` threads (0: all cores); the paper's FMUs (with FMU models) and the controller
    /// FMUs in `controller_fmus` are unpacked and loaded once, here.
    pub fn new(
        models: &Models,
        jobs: usize,
        controller_fmus: &[&Path],
    ) -> Result<TrialPool, String> {
        // The planned path (sampled and indexed) is built beside the FMUs' unpacking.
        std::thread::scope(|s| {
            let path = s.spawn(trial::planned_path);
            let pool = Self::threads_and_loader(models, jobs, controller_fmus);
            let path = path
                .join()
                .map_err(|_| "building the planned path panicked".to_string())??;
            pool.map(|(pool, base)| TrialPool { pool, base, path })
        })
    }

    /// The threads and the loader with the FMUs unpacked and loaded.
    fn threads_and_loader(
        models: &Models,
        jobs: usize,
        controller_fmus: &[&Path],
    ) -> Result<(rayon::ThreadPool, Loader), String> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
        // One loader for all workers (clones share its FMU cache): each controller FMU is
        // unpacked and loaded once, so a pythonfmu one has a single embedded interpreter.
        // Errors here reappear in the trials that use the FMU.
        let mut base = trial::loader(models);
        if let Models::Fmus(dir) = models {
            // Unpack the paper's FMUs once, not once per worker split.
            for name in ["trajectory", "arm", "pulsr"] {
                let _ = base.fmu(&dir.join(format!("{name}.fmu")));
            }
        }
        let mut seen = Vec::new();
        for p in controller_fmus {
            if !seen.contains(p) {
                seen.push(*p);
                let _ = inspect_controller(&mut base, p);
            }
        }
        Ok((pool, base))
    }

    /// `f` of every item on the pool's threads, each thread with its own clone of the
    /// loader; results in item order.
    pub fn map<T: Sync, R: Send>(
        &self,
        items: &[T],
        f: impl Fn(&T, &mut Loader, &PathIndex) -> R + Sync,
    ) -> Vec<R> {
        self.pool.install(|| {
            items
                .par_iter()
                .map_init(
                    || self.base.clone(),
                    |loader, item| f(item, loader, &self.path),
                )
                .collect()
        })
    }
}

/// The trials of a plan that ran and those that failed, in plan order, and the wall time.
#[derive(Debug)]
pub struct PlanRun {
    pub outcomes: Vec<TrialOutcome>,
    pub failures: Vec<TrialFailure>,
    pub wall_time_s: f64,
}

/// How a run meets its output directory.
#[derive(Debug, Clone, Default)]
pub struct RunMeta {
    /// The command line recorded in run.json (argv).
    pub command: Vec<String>,
    /// Continue the interrupted run of the output directory (its journal) instead of
    /// starting afresh.
    pub resume: bool,
}

/// A plan running into an output directory: staging folder and journal (see
/// [`crate::outdir`] and [`crate::journal`]).
pub struct StagedRun {
    pub dir: OutDir,
    pub run: PlanRun,
    manifest: Manifest,
}

impl StagedRun {
    /// Where the outputs go (the staging folder).
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Writes the manifest and moves the outputs into place; returns the results.
    pub fn commit(self) -> Result<PlanRun, String> {
        let mut m = self.manifest;
        m.status = "complete".into();
        m.trials = Some(TrialCounts {
            planned: self.run.outcomes.len() + self.run.failures.len(),
            done: self.run.outcomes.len(),
            failed: self.run.failures.len(),
        });
        self.dir.commit(m)?;
        Ok(self.run)
    }
}

/// Fingerprint of a plan's work: the plan, the models and the bytes of every FMU it loads.
fn plan_fingerprint(plan: &[TrialSpec], models: &Models) -> Result<String, String> {
    let mut text = format!("{plan:?}\n{models:?}\n");
    let mut fmus: Vec<PathBuf> = Vec::new();
    if let Models::Fmus(dir) = models {
        fmus.extend(["trajectory", "arm", "pulsr"].map(|n| dir.join(format!("{n}.fmu"))));
    }
    for s in plan {
        if let Some(ControllerChoice::Fmu(p)) = &s.controller {
            if !fmus.contains(p) {
                fmus.push(p.clone());
            }
        }
    }
    for p in fmus {
        let b = std::fs::read(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        text.push_str(&format!("{} {}\n", p.display(), fingerprint_bytes(&b)));
    }
    Ok(fingerprint(&text))
}

fn fingerprint_bytes(b: &[u8]) -> String {
    use sha2::Digest;
    crate::journal::hex(&sha2::Sha256::digest(b))
}

/// Begins (or, with `meta.resume`, continues) a run of `plan` into `out`, runs the trials
/// that are not in the journal yet and splits the results. Every finished trial's trace is
/// written to `traces/trace_name(record)` (by the worker that ran it; those of a resumed
/// run's journal after the trials). The caller writes its other outputs into
/// [`StagedRun::path`] and then calls [`StagedRun::commit`].
#[allow(clippy::too_many_arguments)]
pub fn run_staged(
    out: &Path,
    seed: u64,
    plan: &[TrialSpec],
    models: &Models,
    jobs: usize,
    progress: bool,
    meta: &RunMeta,
    trace_name: fn(&TrialRecord) -> String,
) -> Result<StagedRun, String> {
    let (dir, manifest) = if meta.resume {
        OutDir::resume(out)?.ok_or_else(|| {
            format!(
                "--resume {}: the run had finished; its last steps are now done",
                out.display()
            )
        })?
    } else {
        let m = Manifest::new(meta.command.clone(), Some(seed));
        (OutDir::begin(out, &m)?, m)
    };
    let (journal, done) = Journal::open(&dir.journal_path(), &plan_fingerprint(plan, models)?)?;
    let start = std::time::Instant::now();
    let traces_dir = dir.path().join("traces");
    std::fs::create_dir_all(&traces_dir)
        .map_err(|e| format!("cannot create {}: {e}", traces_dir.display()))?;
    let sink = TraceSink {
        dir: &dir,
        name: trace_name,
    };
    let (mut outcomes, mut failures) = (Vec::new(), Vec::new());
    for r in run_plan_journaled(
        plan,
        models,
        jobs,
        progress,
        Some(&journal),
        done,
        Some(sink),
    )? {
        match r {
            Ok(o) => outcomes.push(o),
            Err(f) => failures.push(f),
        }
    }
    // The traces of trials taken from the journal (a resumed run): a file of the interrupted
    // process may be missing or cut short, so each is written again.
    {
        use rayon::prelude::*;
        outcomes
            .par_iter()
            .filter(|o| !dir.has_written(&sink.rel(o)))
            .try_for_each(|o| sink.write(o))?;
    }
    Ok(StagedRun {
        dir,
        run: PlanRun {
            outcomes,
            failures,
            wall_time_s: start.elapsed().as_secs_f64(),
        },
        manifest,
    })
}
