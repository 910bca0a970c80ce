//! The controller comparison (`pulsr-sim experiment controllers`): every controller against
//! every virtual subject on the paper's ellipse, with the paper's robot (links 0.3, 0.3, 0.3,
//! 0.6 m), and what it writes (trials.csv, traces/, figures/, report.md).

use crate::controller::{builtin_summary, inspect_controller, ControllerChoice, COMPARISON};
use crate::runner::{run_staged, PlanRun, RunMeta};
use crate::setup::{self, trial_seed, Condition};
use crate::trial::{self, Models, TrialSpec};
use crate::write::{
    failures_and_figures_md, hand_path, io, mean_sd, planned_polyline, run_line, FigureList,
};
use pulsr_analysis::plots::{
    save_svg_and_png, ConditionSeries, GroupedBarFigure, TrajectoryFigure, TrajectoryPanel,
};
use pulsr_analysis::report::{fmt_fixed, write_trials_csv, MarkdownTable, TrialRecord};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The robot condition of every comparison trial: the paper's links; the condition's own
/// controller (tc) is replaced by the trial's.
pub const CONDITION: Condition = Condition::Tc;

/// Options of `pulsr-sim experiment controllers`.
#[derive(Debug, Clone)]
pub struct ControllersOptions {
    /// Output directory (created).
    pub out: PathBuf,
    /// Master seed; a trial's seed derives from it, the subject and the trial number (not
    /// the controller: every controller meets the same noise draws).
    pub seed: u64,
    /// Worker threads (0: all cores).
    pub jobs: usize,
    /// Trials per subject and controller.
    pub trials: u32,
    /// Subjects (names from [`setup::SUBJECTS`]).
    pub subjects: Vec<String>,
    /// Controllers, in report order.
    pub controllers: Vec<ControllerChoice>,
    /// Revolutions of the ellipse per trial.
    pub laps: f64,
    /// FMUs (and where) or in-process models.
    pub models: Models,
    /// Show a progress bar.
    pub progress: bool,
}

impl ControllersOptions {
    /// The full comparison ([`COMPARISON`], seven subjects, ten trials, two laps) writing to
    /// `out`, with FMUs from `fmu_dir`.
    pub fn full(out: PathBuf, fmu_dir: PathBuf) -> Self {
        ControllersOptions {
            out,
            seed: 1,
            jobs: 0,
            trials: 10,
            subjects: setup::SUBJECTS.iter().map(|s| s.to_string()).collect(),
            controllers: COMPARISON
                .iter()
                .map(|n| ControllerChoice::Builtin(n.to_string()))
                .collect(),
            laps: setup::LAPS,
            models: Models::Fmus(fmu_dir),
            progress: false,
        }
    }

    /// Checks names, ranges and every controller FMU's interface (loaded once here, before
    /// any trial runs), naming the bad input.
    pub fn check(&self) -> Result<(), String> {
        setup::check_plan(
            &self.subjects,
            "controller",
            self.controllers.len(),
            self.trials,
            self.laps,
        )?;
        let labels: Vec<String> = self.controllers.iter().map(|c| c.label()).collect();
        setup::no_duplicates("--controllers", labels.iter().map(String::as_str))
            .map_err(|e| format!("{e} (FMUs are named by their file stem; rename one)"))?;
        if let Models::Fmus(dir) = &self.models {
            trial::check_fmu_dir(dir)?;
        }
        let mut loader = trial::loader(&self.models);
        for c in &self.controllers {
            if let ControllerChoice::Fmu(p) = c {
                inspect_controller(&mut loader, p)?;
            }
        }
        Ok(())
    }

    /// Every trial, in controller, subject, trial order.
    pub fn plan(&self) -> Vec<TrialSpec> {
        let mut plan = Vec::new();
        for controller in &self.controllers {
            for subject in &self.subjects {
                for trial in 0..self.trials {
                    plan.push(TrialSpec {
                        condition: CONDITION,
                        subject: subject.clone(),
                        trial,
                        seed: trial_seed(self.seed, subject, trial),
                        laps: self.laps,
                        controller: Some(controller.clone()),
                    });
                }
            }
        }
        plan
    }
}

/// What a run of the comparison produced.
pub type ControllersRun = PlanRun;

/// Runs the comparison and writes its outputs; failed trials are listed in the result and
/// the report, the others are still written.
pub fn run_controllers(opts: &ControllersOptions) -> Result<ControllersRun, String> {
    run_controllers_with(opts, &RunMeta::default())
}

/// As [`run_controllers`], recording `meta.command` in run.json, or continuing the
/// interrupted run of `opts.out` when `meta.resume` (see [`crate::runner::run_staged`]).
pub fn run_controllers_with(
    opts: &ControllersOptions,
    meta: &RunMeta,
) -> Result<ControllersRun, String> {
    opts.check()?;
    let staged = run_staged(
        &opts.out,
        opts.seed,
        &opts.plan(),
        &opts.models,
        opts.jobs,
        opts.progress,
        meta,
        trace_name,
    )?;
    let mut into = opts.clone();
    into.out = staged.path().to_path_buf();
    write_comparison(&into, &staged.run)?;
    staged.commit()
}

/// File name of a comparison trial's trace: `CONTROLLER_SUBJECT_NN.csv`.
pub fn trace_name(r: &TrialRecord) -> String {
    format!(
        "{}_{}_{:02}.csv",
        r.controller.as_deref().unwrap_or(&r.condition),
        r.subject,
        r.trial
    )
}

/// A measure compared between controllers.
struct Measure {
    key: &'static str,
    title: &'static str,
    unit: &'static str,
    decimals: usize,
    get: fn(&TrialRecord) -> f64,
}

const MEASURES: [Measure; 6] = [
    Measure {
        key: "rmse",
        title: "Tracking error (time-aligned RMSE)",
        unit: "mm",
        decimals: 2,
        get: |r| r.rmse_mm,
    },
    Measure {
        key: "path-rmse",
        title: "Path error (RMS distance from the ellipse)",
        unit: "mm",
        decimals: 2,
        get: |r| r.path_rmse_mm,
    },
    Measure {
        key: "interaction-force",
        title: "Interaction force (RMS of the strap force on the hand)",
        unit: "N",
        decimals: 2,
        get: |r| r.interaction_force_rms_n,
    },
    Measure {
        key: "work-assistive",
        title: "Assistive work (robot power on the hand, positive part)",
        unit: "J",
        decimals: 3,
        get: |r| r.robot_work_assist_j,
    },
    Measure {
        key: "work-resistive",
        title: "Resistive work (robot power on the hand, negative part, as a magnitude)",
        unit: "J",
        decimals: 3,
        get: |r| r.robot_work_resist_j,
    },
    Measure {
        key: "sparc",
        title: "Smoothness (SPARC of the hand speed; closer to 0 is smoother)",
        unit: "",
        decimals: 3,
        get: |r| r.sparc,
    },
];

struct View<'a> {
    opts: &'a ControllersOptions,
    run: &'a ControllersRun,
    labels: Vec<String>,
}

impl View<'_> {
    fn records<'b>(&'b self, c: &'b str, s: &'b str) -> impl Iterator<Item = &'b TrialRecord> {
        self.run
            .outcomes
            .iter()
            .map(|o| &o.record)
            .filter(move |r| r.controller.as_deref() == Some(c) && r.subject == s)
    }
    fn values(&self, c: &str, s: &str, f: fn(&TrialRecord) -> f64) -> Vec<f64> {
        self.records(c, s).map(f).collect()
    }
    fn mean(&self, c: &str, s: &str, f: fn(&TrialRecord) -> f64) -> Option<f64> {
        let v = self.values(c, s, f);
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }
    /// The controller with the smallest (or largest) subject mean of `f`.
    fn best(&self, s: &str, f: fn(&TrialRecord) -> f64, largest: bool) -> Option<(String, f64)> {
        self.labels
            .iter()
            .filter_map(|c| self.mean(c, s, f).map(|m| (c.clone(), m)))
            .filter(|(_, m)| m.is_finite())
            .reduce(|a, b| {
                let better = if largest { b.1 > a.1 } else { b.1 < a.1 };
                if better {
                    b
                } else {
                    a
                }
            })
    }
}

fn net_work(r: &TrialRecord) -> f64 {
    r.robot_work_assist_j - r.robot_work_resist_j
}

fn write_comparison(opts: &ControllersOptions, run: &ControllersRun) -> Result<(), String> {
    let out = &opts.out;
    let records: Vec<TrialRecord> = run.outcomes.iter().map(|t| t.record.clone()).collect();
    write_trials_csv(&out.join("trials.csv"), &records).map_err(|e| e.to_string())?;
    let view = View {
        opts,
        run,
        labels: opts.controllers.iter().map(|c| c.label()).collect(),
    };
    let figures = write_figures(&out.join("figures"), &view)?;
    let report = report_md(&view, &figures);
    let path = out.join("report.md");
    std::fs::write(&path, report).map_err(io(&path))
}

fn write_figures(dir: &Path, v: &View<'_>) -> Result<FigureList, String> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let e = |x: pulsr_analysis::AnalysisError| x.to_string();
    let reference = planned_polyline()?;
    let mut list = Vec::new();
    for c in &v.labels {
        let panels = v
            .opts
            .subjects
            .iter()
            .map(|s| TrajectoryPanel {
                title: s.clone(),
                reference: reference.clone(),
                traces: v
                    .run
                    .outcomes
                    .iter()
                    .filter(|t| t.record.controller.as_deref() == Some(c) && &t.record.subject == s)
                    .map(hand_path)
                    .collect(),
            })
            .collect();
        let fig = TrajectoryFigure {
            title: format!("Traced hand paths over the planned ellipse, controller {c}"),
            panels,
            columns: 4,
            panel_size: (360, 420),
        };
        let stem = format!("trajectories-{c}");
        save_svg_and_png(&fig, &dir.join(&stem)).map_err(e)?;
        list.push((
            format!("Traced hand paths, controller {c}"),
            format!("figures/{stem}"),
        ));
    }
    for m in MEASURES {
        let series = v
            .labels
            .iter()
            .map(|c| ConditionSeries {
                name: c.clone(),
                values: v
                    .opts
                    .subjects
                    .iter()
                    .map(|s| v.values(c, s, m.get))
                    .collect(),
            })
            .collect();
        let fig = GroupedBarFigure {
            title: format!("{} per subject, by controller", m.title),
            y_label: if m.unit.is_empty() {
                m.key.to_uppercase()
            } else {
                format!("{} ({})", m.key, m.unit)
            },
            categories: v.opts.subjects.clone(),
            series,
            size: (1100, 560),
        };
        save_svg_and_png(&fig, &dir.join(m.key)).map_err(e)?;
        list.push((
            format!("{} per subject, by controller", m.title),
            format!("figures/{}", m.key),
        ));
    }
    Ok(list)
}

/// One sentence per subject on which controller suits it, and one on the whole, from the
/// subject means (computed, not written by hand).
fn suitability(v: &View<'_>) -> Vec<String> {
    let mut lines = Vec::new();
    let baseline = v.labels.iter().find(|c| c.as_str() == "fml").cloned();
    let mut wins: Vec<[usize; 4]> = vec![[0; 4]; v.labels.len()];
    let mut tradeoff = 0usize;
    let mut counted = 0usize;
    for s in &v.opts.subjects {
        let crit = [
            v.best(s, |r| r.rmse_mm, false),
            v.best(s, |r| r.interaction_force_rms_n, false),
            v.best(s, net_work, true),
            v.best(s, |r| r.sparc, true),
        ];
        let [Some(err), Some(force), Some(assist), Some(smooth)] = crit.clone() else {
            lines.push(format!("{s}: no completed trials."));
            continue;
        };
        counted += 1;
        for (k, c) in crit.iter().enumerate() {
            if let Some((name, _)) = c {
                if let Some(i) = v.labels.iter().position(|l| l == name) {
                    wins[i][k] += 1;
                }
            }
        }
        let most_force = v.best(s, |r| r.interaction_force_rms_n, true);
        if most_force.as_ref().is_some_and(|(n, _)| *n == err.0) {
            tradeoff += 1;
        }
        let base = baseline
            .as_deref()
            .filter(|b| *b != err.0)
            .and_then(|b| v.mean(b, s, |r| r.rmse_mm).map(|m| (b, m)))
            .map(|(b, m)| {
                let pct = 100.0 * (1.0 - err.1 / m);
                if pct >= 0.0 {
                    format!(", {pct:.0} % below {b}'s {m:.2} mm")
                } else {
                    format!(", {:.0} % above {b}'s {m:.2} mm", -pct)
                }
            })
            .unwrap_or_default();
        lines.push(format!(
            "**{s}**: lowest error with {} ({:.2} mm{base}); lowest interaction force with {} ({:.2} N RMS); most assistive (largest net robot work on the hand, assistive minus resistive) with {} ({:+.3} J{}); smoothest with {} (SPARC {:.3}).",
            err.0,
            err.1,
            force.0,
            force.1,
            assist.0,
            assist.1,
            if assist.1 < 0.0 { ": every controller resists on balance, this one least" } else { "" },
            smooth.0,
            smooth.1
        ));
    }
    if counted > 0 {
        let names = [
            "lowest error",
            "lowest interaction force",
            "most assistive",
            "smoothest motion",
        ];
        let mut parts = Vec::new();
        for (k, what) in names.iter().enumerate() {
            let top = (0..v.labels.len())
                .max_by_key(|&i| (wins[i][k], std::cmp::Reverse(i)))
                .unwrap_or(0);
            parts.push(format!(
                "{what}: {} ({} of {counted} subject(s))",
                v.labels[top], wins[top][k]
            ));
        }
        lines.push(format!(
            "**Over the subjects** the most frequent best controller is, for {}.",
            parts.join("; ")
        ));
        lines.push(format!(
            "The controller with the lowest error also pressed hardest on the hand (highest RMS interaction force) for {tradeoff} of {counted} subject(s): {}.",
            if tradeoff * 2 > counted {
                "accuracy is mostly bought with force"
            } else {
                "accuracy and low force do not mostly conflict here"
            }
        ));
    }
    lines
}

fn report_md(v: &View<'_>, figures: &FigureList) -> String {
    let (opts, run) = (v.opts, v.run);
    let mut r = String::new();
    let _ = writeln!(r, "# Controller comparison\n");
    let _ = writeln!(
        r,
        "{}\n",
        run_line(
            run.outcomes.len(),
            run.failures.len(),
            opts.seed,
            opts.jobs,
            &opts.models,
            " where a twin exists"
        )
    );
    let _ = writeln!(r, "## What was run\n");
    let _ = writeln!(
        r,
        "- Task: the paper's ellipse (eccentricity {}), centre ({:.2}, {:.2}) m in the table frame, semi-major axis {:.0} mm along y, period {} s; {} revolution(s) per trial ({} s). Robot: the paper's links (0.3, 0.3, 0.3, 0.6 m); the `condition` column of trials.csv is `{}` (its links), the `controller` column says which law ran.",
        setup::ECCENTRICITY,
        setup::ELLIPSE_CENTRE[0],
        setup::ELLIPSE_CENTRE[1],
        setup::SEMI_MAJOR * 1e3,
        setup::PERIOD,
        opts.laps,
        opts.laps * setup::PERIOD,
        CONDITION.name()
    );
    let _ = writeln!(r, "- Controllers:");
    for c in &opts.controllers {
        let what = match c {
            ControllerChoice::Builtin(n) => builtin_summary(n).map_or_else(
                || {
                    format!(
                        "pulsr.fmu built-in law, controller_mode = {}",
                        c.pulsr_mode()
                    )
                },
                str::to_string,
            ),
            ControllerChoice::Fmu(p) => format!(
                "controller FMU {} with pulsr.fmu in external mode",
                p.display()
            ),
        };
        let _ = writeln!(r, "  - `{}`: {what}", c.label());
    }
    let _ = writeln!(
        r,
        "- Subjects: {}; {} trial(s) each. A trial's seed derives from the master seed, the subject and the trial number (not the controller), so every controller meets the same noise draws.\n",
        opts.subjects.join(", "),
        opts.trials
    );

    let _ = writeln!(r, "## Which controller suits which impairment\n");
    let _ = writeln!(
        r,
        "Computed from the subject means below (best = lowest RMSE, lowest RMS interaction force, largest net robot work on the hand, SPARC closest to 0).\n"
    );
    for line in suitability(v) {
        let _ = writeln!(r, "- {line}");
    }
    let _ = writeln!(r);

    for m in MEASURES {
        let unit = if m.unit.is_empty() {
            String::new()
        } else {
            format!(", {}", m.unit)
        };
        let _ = writeln!(r, "## {}{unit} (mean ± SD over trials)\n", m.title);
        let mut headers = vec!["subject".to_string()];
        headers.extend(v.labels.iter().cloned());
        let mut table = MarkdownTable::new(&headers);
        for s in &opts.subjects {
            let mut row = vec![s.clone()];
            for c in &v.labels {
                row.push(mean_sd(&v.values(c, s, m.get), m.decimals));
            }
            let _ = table.push_row(row);
        }
        let mut row = vec!["**mean of subjects**".to_string()];
        for c in &v.labels {
            let means: Vec<f64> = opts
                .subjects
                .iter()
                .filter_map(|s| v.mean(c, s, m.get))
                .collect();
            row.push(mean_sd(&means, m.decimals));
        }
        let _ = table.push_row(row);
        let _ = writeln!(r, "{}", table.to_markdown());
    }

    let _ = writeln!(r, "## Peak motor torque, N m (mean over trials)\n");
    let mut headers = vec!["subject".to_string()];
    headers.extend(v.labels.iter().cloned());
    let mut table = MarkdownTable::new(&headers);
    for s in &opts.subjects {
        let mut row = vec![s.clone()];
        for c in &v.labels {
            row.push(
                v.mean(c, s, |r| r.peak_motor_torque_nm)
                    .map(|x| fmt_fixed(x, 2))
                    .unwrap_or_else(|| "-".into()),
            );
        }
        let _ = table.push_row(row);
    }
    let _ = writeln!(r, "{}", table.to_markdown());

    failures_and_figures_md(&mut r, &run.failures, figures);
    let _ = writeln!(
        r,
        "## Files\n\n- `trials.csv`: one row per trial (the paper experiment's columns plus `controller`).\n- `traces/CONTROLLER_SUBJECT_NN.csv`: each trial's time series at 100 Hz (the metrics use the full 1 kHz trace).\n- `figures/`: the figures above, PNG and SVG.\n"
    );
    r
}
