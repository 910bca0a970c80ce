//! Runs a plan of trials in parallel. Each trial is a pure function of its spec (its seed is
//! in the spec), and results are kept in plan order, so the output does not depend on the
//! number of jobs.

use crate::controller::{inspect_controller, ControllerChoice};
use crate::trial::{self, Models, TrialOutcome, TrialSpec};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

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

/// Runs every trial of `plan` on `jobs` threads (0: all cores), with a progress bar when
/// `progress` is true. Returns one result per trial, in plan order.
pub fn run_plan(
    plan: &[TrialSpec],
    models: &Models,
    jobs: usize,
    progress: bool,
) -> Result<Vec<Result<TrialOutcome, TrialFailure>>, String> {
    let path = trial::planned_path()?;
    let bar = if progress {
        let bar = ProgressBar::new(plan.len() as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} trials, {eta} left {msg}",
            )
            .map_err(|e| e.to_string())?,
        );
        bar
    } else {
        ProgressBar::hidden()
    };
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
    for spec in plan {
        if let Some(ControllerChoice::Fmu(p)) = &spec.controller {
            if !seen.contains(&p) {
                seen.push(p);
                let _ = inspect_controller(&mut base, p);
            }
        }
    }
    let results = pool.install(|| {
        plan.par_iter()
            .map_init(
                || base.clone(),
                |loader, spec| {
                    let r = trial::run_trial(spec, models, loader, &path).map_err(|error| {
                        TrialFailure {
                            spec: spec.clone(),
                            error,
                        }
                    });
                    bar.inc(1);
                    r
                },
            )
            .collect::<Vec<_>>()
    });
    bar.finish_and_clear();
    Ok(results)
}

/// The trials of a plan that ran and those that failed, in plan order, and the wall time.
#[derive(Debug)]
pub struct PlanRun {
    pub outcomes: Vec<TrialOutcome>,
    pub failures: Vec<TrialFailure>,
    pub wall_time_s: f64,
}

/// Creates `out`, runs `plan` like [`run_plan`] and splits the results.
pub fn run_split(
    out: &std::path::Path,
    plan: &[TrialSpec],
    models: &Models,
    jobs: usize,
    progress: bool,
) -> Result<PlanRun, String> {
    std::fs::create_dir_all(out)
        .map_err(|e| format!("cannot create output directory {}: {e}", out.display()))?;
    let start = std::time::Instant::now();
    let (mut outcomes, mut failures) = (Vec::new(), Vec::new());
    for r in run_plan(plan, models, jobs, progress)? {
        match r {
            Ok(o) => outcomes.push(o),
            Err(f) => failures.push(f),
        }
    }
    Ok(PlanRun {
        outcomes,
        failures,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}
