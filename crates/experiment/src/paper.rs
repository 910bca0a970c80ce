//! The paper's experiment: conditions fml, tc and tc-long-links, ten trials of each of the
//! seven subjects, and everything it writes (trials.csv, traces/, anova.json, figures/,
//! report.md).

use crate::controller::ControllerChoice;
use crate::runner::{run_staged, PlanRun, RunMeta};
use crate::setup::{self, trial_seed, Condition};
use crate::trial::{Models, Signature, TrialOutcome, TrialSpec};
use crate::write::{write_outputs, Outputs};
use std::path::PathBuf;

/// Options of `pulsr-sim experiment paper`.
#[derive(Debug, Clone)]
pub struct PaperOptions {
    /// Output directory (created).
    pub out: PathBuf,
    /// Master seed from which every trial's seed derives.
    pub seed: u64,
    /// Worker threads (0: all cores).
    pub jobs: usize,
    /// Trials per subject and condition.
    pub trials: u32,
    /// Subjects to run (names from [`setup::SUBJECTS`]).
    pub subjects: Vec<String>,
    /// Conditions to run.
    pub conditions: Vec<Condition>,
    /// Revolutions of the ellipse per trial.
    pub laps: f64,
    /// FMUs (and where) or in-process models.
    pub models: Models,
    /// Show a progress bar.
    pub progress: bool,
    /// Overrides the conditions' controller (`None`: each condition's impedance mode).
    pub controller: Option<ControllerChoice>,
}

impl PaperOptions {
    /// The paper's full experiment writing to `out`, with FMUs from `fmu_dir`.
    pub fn paper(out: PathBuf, fmu_dir: PathBuf) -> Self {
        PaperOptions {
            out,
            seed: 1,
            jobs: 0,
            trials: 10,
            subjects: setup::SUBJECTS.iter().map(|s| s.to_string()).collect(),
            conditions: Condition::ALL.to_vec(),
            laps: setup::LAPS,
            models: Models::Fmus(fmu_dir),
            progress: false,
            controller: None,
        }
    }

    /// Checks names and ranges, naming the bad input.
    pub fn check(&self) -> Result<(), String> {
        setup::check_plan(
            &self.subjects,
            "condition",
            self.conditions.len(),
            self.trials,
            self.laps,
        )?;
        setup::no_duplicates("--conditions", self.conditions.iter().map(|c| c.name()))?;
        if let Models::Fmus(dir) = &self.models {
            crate::trial::check_fmu_dir(dir)?;
        }
        if let Some(ControllerChoice::Fmu(p)) = &self.controller {
            // Load it and check its interface once, before any trial runs.
            crate::controller::inspect_controller(&mut crate::trial::loader(&self.models), p)?;
        }
        Ok(())
    }

    /// Every trial, in condition, subject, trial order.
    pub fn plan(&self) -> Vec<TrialSpec> {
        let mut plan = Vec::new();
        for &condition in &self.conditions {
            for subject in &self.subjects {
                for trial in 0..self.trials {
                    plan.push(TrialSpec {
                        condition,
                        subject: subject.clone(),
                        trial,
                        seed: trial_seed(self.seed, subject, trial),
                        laps: self.laps,
                        controller: self.controller.clone(),
                    });
                }
            }
        }
        plan
    }
}

/// What a run of the experiment produced.
pub type PaperRun = PlanRun;

/// Runs the experiment and writes its outputs; failed trials are listed in the result (and
/// in the report), the others are still written.
pub fn run_paper(opts: &PaperOptions) -> Result<PaperRun, String> {
    run_paper_with(opts, &RunMeta::default())
}

/// As [`run_paper`], recording `meta.command` in run.json, or continuing the interrupted run
/// of `opts.out` when `meta.resume` (see [`crate::runner::run_staged`]).
pub fn run_paper_with(opts: &PaperOptions, meta: &RunMeta) -> Result<PaperRun, String> {
    opts.check()?;
    let staged = run_staged(
        &opts.out,
        opts.seed,
        &opts.plan(),
        &opts.models,
        opts.jobs,
        opts.progress,
        meta,
        crate::write::trace_name,
    )?;
    let mut into = opts.clone();
    into.out = staged.path().to_path_buf();
    write_outputs(&Outputs {
        opts: &into,
        outcomes: &staged.run.outcomes,
        failures: &staged.run.failures,
        wall_time_s: staged.run.wall_time_s,
    })?;
    staged.commit()
}

/// Mean of a signature field over the outcomes of one condition and subject.
pub fn mean_signature(
    outcomes: &[TrialOutcome],
    condition: &str,
    subject: &str,
    f: impl Fn(&Signature) -> f64,
) -> f64 {
    let v: Vec<f64> = outcomes
        .iter()
        .filter(|o| o.record.condition == condition && o.record.subject == subject)
        .map(|o| f(&o.signature))
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}
