//! `pulsr-sim experiment`: the paper's experiments.

use clap::{Args, Subcommand};
use pulsr_experiment::{run_paper, Condition, Models, PaperOptions};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ExperimentArgs {
    #[command(subcommand)]
    pub which: Which,
}

#[derive(Debug, Subcommand)]
pub enum Which {
    /// The source paper's experiment: conditions fml, tc and tc-long-links, ten trials of each
    /// of the seven virtual subjects on the ellipse of eccentricity 0.94, with the Rust master
    /// over trajectory.fmu, arm.fmu and pulsr.fmu (Gauss-Seidel, arm first). Writes
    /// trials.csv, signatures.csv, traces/, anova.json, figures/ and report.md into --out.
    Paper(PaperArgs),
}

#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Master seed: every trial's seed derives from it, the subject and the trial number.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads; 0 uses all cores. Results are identical for any number of jobs.
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Trials per subject and condition.
    #[arg(long, default_value_t = 10)]
    pub trials: u32,
    /// Subjects to run (comma-separated). Default: all seven (unimpaired, weakness-mild,
    /// weakness-moderate, weakness-severe, spasticity, flexion-synergy, extension-synergy).
    #[arg(long, value_delimiter = ',')]
    pub subjects: Vec<String>,
    /// Conditions to run (comma-separated: fml, tc, tc-long-links). Default: all three.
    #[arg(long, value_delimiter = ',')]
    pub conditions: Vec<String>,
    /// Revolutions of the ellipse per trial (5 s each).
    #[arg(long, default_value_t = pulsr_experiment::setup::LAPS)]
    pub laps: f64,
    /// Directory holding trajectory.fmu, arm.fmu and pulsr.fmu (from scripts/build-fmus).
    /// Default: $CARGO_TARGET_DIR/fmus or target/fmus.
    #[arg(long, value_name = "DIR")]
    pub fmu_dir: Option<PathBuf>,
    /// Run the models in-process (no FMI) instead of through the FMUs.
    #[arg(long)]
    pub in_process: bool,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn execute(args: &ExperimentArgs) -> Result<(), String> {
    match &args.which {
        Which::Paper(a) => paper(a),
    }
}

fn paper(a: &PaperArgs) -> Result<(), String> {
    let fmu_dir = a
        .fmu_dir
        .clone()
        .unwrap_or_else(pulsr_experiment::trial::default_fmu_dir);
    let mut opts = PaperOptions::paper(a.out.clone(), fmu_dir);
    opts.seed = a.seed;
    opts.jobs = a.jobs;
    opts.trials = a.trials;
    opts.laps = a.laps;
    opts.progress = !a.quiet;
    if a.in_process {
        opts.models = Models::InProcess;
    }
    if !a.subjects.is_empty() {
        opts.subjects = a.subjects.clone();
    }
    if !a.conditions.is_empty() {
        opts.conditions = a
            .conditions
            .iter()
            .map(|c| Condition::parse(c))
            .collect::<Result<_, _>>()?;
    }
    let run = run_paper(&opts)?;
    let n = run.outcomes.len() + run.failures.len();
    eprintln!(
        "{} of {n} trials done in {:.1} s; report: {}",
        run.outcomes.len(),
        run.wall_time_s,
        opts.out.join("report.md").display()
    );
    if run.failures.is_empty() {
        Ok(())
    } else {
        for f in &run.failures {
            eprintln!("{f}");
        }
        Err(format!(
            "{} of {n} trials failed (listed above and in the report); the other results were written",
            run.failures.len()
        ))
    }
}
