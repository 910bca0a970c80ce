//! Writing an experiment's results: trials.csv, signatures.csv, traces/, anova.json,
//! figures/ and report.md.

use crate::paper::PaperOptions;
use crate::runner::TrialFailure;
use crate::setup::{self, Condition};
use crate::trial::{Models, TrialOutcome};
use pulsr_analysis::findings;
use pulsr_analysis::plots::{
    save_svg_and_png, ConditionSeries, GroupedBarFigure, SpreadFigure, SpreadGroup,
    TrajectoryFigure, TrajectoryPanel,
};
use pulsr_analysis::report::{
    csv_text, fmt_fixed, fmt_mean_sd, write_trials_csv, MarkdownTable, TrialRecord,
};
use pulsr_analysis::stats::{anova_one_way, Anova, Summary};
use std::fmt::Write as _;
use std::path::Path;

/// Traces are kept (by the runner, see [`crate::runner::run_plan`]) and written at 100 Hz
/// (every 10th 1 kHz sample): enough to redraw every figure, a tenth of the size.
pub(crate) const TRACE_EVERY: usize = 10;

/// The paper's reported figures, for the report's comparison.
const PAPER_MEAN_RMSE_MM: [(&str, f64); 3] = [("fml", 3.98), ("tc", 2.88), ("tc-long-links", 2.91)];

/// Inputs of [`write_outputs`].
pub struct Outputs<'a> {
    pub opts: &'a PaperOptions,
    pub outcomes: &'a [TrialOutcome],
    pub failures: &'a [TrialFailure],
    pub wall_time_s: f64,
}

pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("cannot write {}: {e}", path.display())
}

/// Writes every output file into `opts.out`.
pub fn write_outputs(o: &Outputs<'_>) -> Result<(), String> {
    let out = &o.opts.out;
    let records: Vec<TrialRecord> = o.outcomes.iter().map(|t| t.record.clone()).collect();
    write_trials_csv(&out.join("trials.csv"), &records).map_err(|e| e.to_string())?;
    write_signatures(&out.join("signatures.csv"), o.outcomes)?;
    let anova = anova_json(o.outcomes, &o.opts.subjects)?;
    let anova_path = out.join("anova.json");
    std::fs::write(
        &anova_path,
        serde_json::to_string_pretty(&anova).map_err(|e| e.to_string())?,
    )
    .map_err(io(&anova_path))?;
    let figures = write_figures(&out.join("figures"), o)?;
    let report = report_md(o, &anova, &figures);
    let report_path = out.join("report.md");
    std::fs::write(&report_path, report).map_err(io(&report_path))?;
    Ok(())
}

fn write_signatures(path: &Path, outcomes: &[TrialOutcome]) -> Result<(), String> {
    const HEADER: [&str; 8] = [
        "condition",
        "subject",
        "trial",
        "seed",
        "inward_width_ratio",
        "outward_width_ratio",
        "jerk_extension_rms",
        "jerk_flexion_rms",
    ];
    let header = HEADER.map(String::from).to_vec();
    let rows = outcomes.iter().map(|t| {
        let (r, g) = (&t.record, &t.signature);
        vec![
            r.condition.clone(),
            r.subject.clone(),
            r.trial.to_string(),
            r.seed.to_string(),
            g.inward_width_ratio.to_string(),
            g.outward_width_ratio.to_string(),
            g.jerk_extension_rms.to_string(),
            g.jerk_flexion_rms.to_string(),
        ]
    });
    std::fs::write(path, csv_text(std::iter::once(header).chain(rows))).map_err(io(path))
}

/// File name of a trial's trace.
pub fn trace_name(r: &TrialRecord) -> String {
    format!("{}_{}_{:02}.csv", r.condition, r.subject, r.trial)
}

/// A recorded trace as CSV (the runner writes each trial's, see
/// [`crate::runner::run_staged`]): one header per column ("time", then the variables), the time
/// with 3 decimals and every value with 8 significant digits (`{:.3}` and `{:.7e}`, written
/// by [`crate::decimal`], byte for byte what the standard library prints). Numbers never
/// need quoting, so only the header goes through the csv writer.
pub(crate) fn trace_csv(tr: &pulsr_master::Recording) -> Vec<u8> {
    let names = tr.names();
    let mut w = csv::WriterBuilder::new().from_writer(Vec::with_capacity(
        // "-1.2345678e-10," is 15 bytes
        64 + names.iter().map(|n| n.len() + 1).sum::<usize>() + tr.len() * (8 + 15 * names.len()),
    ));
    // writing to memory cannot fail
    let _ = w.write_record(std::iter::once("time").chain(names.iter().map(String::as_str)));
    let mut out = w.into_inner().unwrap_or_default();
    for i in 0..tr.len() {
        let row = tr.row(i);
        crate::decimal::push_fixed(&mut out, row[0], 3);
        for &v in &row[1..] {
            out.push(b',');
            crate::decimal::push_sci(&mut out, v, 7);
        }
        out.push(b'\n');
    }
    out
}

fn rmse_of<'a>(
    outcomes: &'a [TrialOutcome],
    condition: &'a str,
    subject: &'a str,
) -> impl Iterator<Item = &'a TrialRecord> + 'a {
    outcomes
        .iter()
        .map(|o| &o.record)
        .filter(move |r| r.condition == condition && r.subject == subject)
}

fn subject_means(outcomes: &[TrialOutcome], condition: &str, subjects: &[String]) -> Vec<f64> {
    subjects
        .iter()
        .filter_map(|s| {
            let v: Vec<f64> = rmse_of(outcomes, condition, s).map(|r| r.rmse_mm).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        })
        .collect()
}

fn anova_entry(a: &Anova) -> serde_json::Value {
    serde_json::json!({
        "f": a.f,
        "p": a.p,
        "f_crit": a.f_crit,
        "df_between": a.df_between,
        "df_within": a.df_within,
    })
}

/// Single-factor ANOVA of the subject mean RMSEs between two conditions (df 1 and 2n-2, as
/// the paper did with its seven subjects).
fn anova_json(outcomes: &[TrialOutcome], subjects: &[String]) -> Result<serde_json::Value, String> {
    let mut obj = serde_json::Map::new();
    for (key, a, b) in [
        ("tc_vs_tc_long_links", "tc", "tc-long-links"),
        ("fml_vs_tc", "fml", "tc"),
    ] {
        let (ga, gb) = (
            subject_means(outcomes, a, subjects),
            subject_means(outcomes, b, subjects),
        );
        let v = if ga.len() >= 2 && gb.len() >= 2 {
            match anova_one_way(&[&ga, &gb]) {
                Ok(r) => anova_entry(&r),
                Err(e) => serde_json::json!({ "error": e.to_string() }),
            }
        } else {
            serde_json::json!({ "error": format!("needs at least two subjects in both '{a}' and '{b}'") })
        };
        obj.insert(key.to_string(), v);
    }
    Ok(serde_json::Value::Object(obj))
}

pub(crate) fn planned_polyline() -> Result<Vec<[f64; 2]>, String> {
    let path = pulsr_trajectory::PathSpec::Ellipse(setup::ellipse_spec())
        .build()
        .map_err(|e| e.to_string())?;
    let n = 400;
    Ok((0..=n)
        .map(|i| path.sample(path.period() * i as f64 / n as f64).pos)
        .collect())
}

pub(crate) fn hand_path(t: &TrialOutcome) -> Vec<[f64; 2]> {
    let (x, y) = (
        t.trace.column("arm.hand_x").unwrap_or_default(),
        t.trace.column("arm.hand_y").unwrap_or_default(),
    );
    x.iter().zip(&y).map(|(&a, &b)| [a, b]).collect()
}

/// Figure files written, as (caption, stem relative to the output dir).
pub(crate) type FigureList = Vec<(String, String)>;

fn conditions_run(o: &Outputs<'_>) -> Vec<Condition> {
    o.opts.conditions.clone()
}

fn write_figures(dir: &Path, o: &Outputs<'_>) -> Result<FigureList, String> {
    use rayon::prelude::*;
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let reference = planned_polyline()?;
    // The figures are independent: drawn on every core (the trajectory figures, with every
    // hand path, are most of the work), listed in a fixed order.
    let conditions = conditions_run(o);
    let (per_condition, last) = rayon::join(
        || {
            conditions
                .par_iter()
                .map(|&c| condition_figures(dir, o, c, &reference))
                .collect::<Result<Vec<FigureList>, String>>()
        },
        || conditions_figure(dir, o),
    );
    let mut list: FigureList = per_condition?.into_iter().flatten().collect();
    list.push(last?);
    Ok(list)
}

/// The trajectory and RMSE figures of condition `c`.
fn condition_figures(
    dir: &Path,
    o: &Outputs<'_>,
    c: Condition,
    reference: &[[f64; 2]],
) -> Result<FigureList, String> {
    let e = |x: pulsr_analysis::AnalysisError| x.to_string();
    let mut list = Vec::new();
    let panels = o
        .opts
        .subjects
        .iter()
        .map(|s| TrajectoryPanel {
            title: s.clone(),
            reference: reference.to_vec(),
            traces: o
                .outcomes
                .iter()
                .filter(|t| t.record.condition == c.name() && &t.record.subject == s)
                .map(hand_path)
                .collect(),
        })
        .collect();
    let fig = TrajectoryFigure {
        title: format!("Traced hand paths over the planned ellipse, {}", c.name()),
        panels,
        columns: 4,
        panel_size: (360, 420),
    };
    let stem = format!("trajectories-{}", c.name());
    save_svg_and_png(&fig, &dir.join(&stem)).map_err(e)?;
    list.push((
        format!(
            "Traced hand paths, condition {} (cf. the paper's Fig. 6 and 7)",
            c.name()
        ),
        format!("figures/{stem}"),
    ));

    let groups = o
        .opts
        .subjects
        .iter()
        .map(|s| SpreadGroup {
            label: s.clone(),
            values: rmse_of(o.outcomes, c.name(), s)
                .map(|r| r.rmse_mm)
                .collect(),
        })
        .collect();
    let fig = SpreadFigure {
        title: format!("RMSE per subject, {}", c.name()),
        y_label: "RMSE (mm)".into(),
        groups,
        size: (900, 520),
    };
    let stem = format!("rmse-{}", c.name());
    save_svg_and_png(&fig, &dir.join(&stem)).map_err(e)?;
    list.push((
        format!(
            "RMSE per subject, condition {} (cf. the paper's Fig. 8-10)",
            c.name()
        ),
        format!("figures/{stem}"),
    ));
    Ok(list)
}

/// The RMSE per subject of every condition side by side.
fn conditions_figure(dir: &Path, o: &Outputs<'_>) -> Result<(String, String), String> {
    let e = |x: pulsr_analysis::AnalysisError| x.to_string();
    let series = conditions_run(o)
        .iter()
        .map(|c| ConditionSeries {
            name: c.name().to_string(),
            values: o
                .opts
                .subjects
                .iter()
                .map(|s| {
                    rmse_of(o.outcomes, c.name(), s)
                        .map(|r| r.rmse_mm)
                        .collect()
                })
                .collect(),
        })
        .collect();
    let fig = GroupedBarFigure {
        title: "RMSE per subject, conditions side by side".into(),
        y_label: "RMSE (mm)".into(),
        categories: o.opts.subjects.clone(),
        series,
        size: (1000, 540),
    };
    save_svg_and_png(&fig, &dir.join("conditions")).map_err(e)?;
    Ok((
        "RMSE per subject, the three conditions side by side".into(),
        "figures/conditions".into(),
    ))
}

fn summary(values: &[f64]) -> Option<Summary> {
    Summary::of(values).ok()
}

pub(crate) fn mean_sd(values: &[f64], decimals: usize) -> String {
    match summary(values) {
        Some(s) if values.len() > 1 => fmt_mean_sd(s.mean, s.sd, decimals),
        Some(s) => fmt_fixed(s.mean, decimals),
        None => "-".into(),
    }
}

fn report_md(o: &Outputs<'_>, anova: &serde_json::Value, figures: &FigureList) -> String {
    let opts = o.opts;
    let load =
        <pulsr_fmu_models::params::ImpedanceLoadParams as fmi_export::VariableBlock>::start_values(
        );
    let mut r = String::new();
    let _ = writeln!(r, "# The paper's experiment, rerun\n");
    let _ = writeln!(
        r,
        "{}\n",
        run_line(
            o.outcomes.len(),
            o.failures.len(),
            opts.seed,
            opts.jobs,
            &opts.models,
            ""
        )
    );
    let _ = writeln!(r, "## What was run\n");
    let _ = writeln!(
        r,
        "- Task: the paper's ellipse (eccentricity {}), centre ({:.2}, {:.2}) m in the table frame (origin at robot axis A, x to the subject's right, y away from the subject), 0.40 m in front of the shoulder at ({:.2}, {:.2}) m; semi-major axis {:.0} mm along y (the inward/outward direction), semi-minor {:.1} mm; period {} s at constant speed along the arc; {} revolution(s) per trial ({} s).",
        setup::ECCENTRICITY,
        setup::ELLIPSE_CENTRE[0],
        setup::ELLIPSE_CENTRE[1],
        setup::SHOULDER[0],
        setup::SHOULDER[1],
        setup::SEMI_MAJOR * 1e3,
        setup::SEMI_MAJOR * (1.0 - setup::ECCENTRICITY.powi(2)).sqrt() * 1e3,
        setup::PERIOD,
        opts.laps,
        opts.laps * setup::PERIOD
    );
    let _ = writeln!(
        r,
        "- Co-simulation: {}, Gauss-Seidel in the order {}{}, communication step {} ms.",
        setup::STEPPING_ORDER.map(|u| format!("{u}.fmu")).join(", "),
        setup::STEPPING_ORDER.join(", "),
        if setup::STEPPING_ORDER.iter().position(|u| *u == "arm")
            < setup::STEPPING_ORDER.iter().position(|u| *u == "pulsr")
        {
            " (the paper's predictor-corrector: the virtual human steps first with the force it was given, the robot corrects)"
        } else {
            ""
        },
        setup::STEP * 1e3
    );
    let _ = writeln!(
        r,
        "- Conditions: {}. Gains (pulsr.fmu's start values): rendered mass {} kg, damping {} N s/m; tracking stiffness {} N/m toward the reference with reference damping {} N s/m.",
        opts.conditions
            .iter()
            .map(|c| {
                let l = c.links();
                format!(
                    "{} (controller_mode {}, links 1-4 of {} m)",
                    c.name(),
                    c.controller_mode(),
                    l.map(|x| format!("{x}")).join("/")
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        load.impedance_mass,
        load.impedance_damping,
        load.tc_stiffness,
        load.tc_ref_damping,
    );
    if let Some(c) = &opts.controller {
        let _ = writeln!(
            r,
            "- Controller override: every condition ran with controller `{}` instead of its own impedance mode ({}); the conditions then differ only in their links.",
            c.label(),
            match c {
                crate::controller::ControllerChoice::Builtin(_) => format!("pulsr.fmu's built-in law, controller_mode = {}", c.pulsr_mode()),
                crate::controller::ControllerChoice::Fmu(p) => format!("controller FMU {} with pulsr.fmu in external mode", p.display()),
            }
        );
    }
    let _ = writeln!(
        r,
        "- Subjects: {}; {} trials each. A trial's seed derives from the master seed, the subject and the trial number (not the condition), so each condition sees the same noise draws.\n",
        opts.subjects.join(", "),
        opts.trials
    );

    let _ = writeln!(
        r,
        "## Tracking error (time-aligned RMSE, mm, mean ± SD over trials)\n"
    );
    let mut headers = vec!["subject".to_string()];
    headers.extend(opts.conditions.iter().map(|c| c.name().to_string()));
    let mut table = MarkdownTable::new(&headers);
    for s in &opts.subjects {
        let mut row = vec![s.clone()];
        for c in &opts.conditions {
            let v: Vec<f64> = rmse_of(o.outcomes, c.name(), s)
                .map(|r| r.rmse_mm)
                .collect();
            row.push(mean_sd(&v, 2));
        }
        let _ = table.push_row(row);
    }
    let mut row = vec!["**mean of subjects**".to_string()];
    for c in &opts.conditions {
        let m = subject_means(o.outcomes, c.name(), &opts.subjects);
        row.push(mean_sd(&m, 2));
    }
    let _ = table.push_row(row);
    let mut row = vec!["paper (mean)".to_string()];
    for c in &opts.conditions {
        let p = PAPER_MEAN_RMSE_MM
            .iter()
            .find(|(n, _)| *n == c.name())
            .map(|(_, v)| fmt_fixed(*v, 2))
            .unwrap_or_else(|| "-".into());
        row.push(p);
    }
    let _ = table.push_row(row);
    let _ = writeln!(r, "{}", table.to_markdown());

    let _ = writeln!(r, "## Other measures (mean over trials)\n");
    let mut table = MarkdownTable::new(&[
        "condition",
        "subject",
        "path RMSE (mm)",
        "max dev (mm)",
        "SPARC",
        "LDLJ",
        "F rms (N)",
        "F peak (N)",
        "W assist (J)",
        "W resist (J)",
        "peak tau (N m)",
    ]);
    for c in &opts.conditions {
        for s in &opts.subjects {
            let rs: Vec<&TrialRecord> = rmse_of(o.outcomes, c.name(), s).collect();
            if rs.is_empty() {
                continue;
            }
            let m =
                |f: fn(&TrialRecord) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / rs.len() as f64;
            let _ = table.push_row(vec![
                c.name().to_string(),
                s.clone(),
                fmt_fixed(m(|r| r.path_rmse_mm), 2),
                fmt_fixed(m(|r| r.max_deviation_mm), 2),
                fmt_fixed(m(|r| r.sparc), 3),
                fmt_fixed(m(|r| r.ldlj), 2),
                fmt_fixed(m(|r| r.interaction_force_rms_n), 2),
                fmt_fixed(m(|r| r.interaction_force_peak_n), 2),
                fmt_fixed(m(|r| r.robot_work_assist_j), 3),
                fmt_fixed(m(|r| r.robot_work_resist_j), 3),
                fmt_fixed(m(|r| r.peak_motor_torque_nm), 2),
            ]);
        }
    }
    let _ = writeln!(r, "{}", table.to_markdown());

    let _ = writeln!(r, "## ANOVA of the subject mean RMSEs\n");
    let mut table = MarkdownTable::new(&["comparison", "F", "p", "F-crit (0.05)", "df", "paper"]);
    for (key, label, paper) in [
        (
            "tc_vs_tc_long_links",
            "tc vs tc-long-links",
            "F = 0.533, p = 0.479, F-crit = 4.74",
        ),
        ("fml_vs_tc", "fml vs tc", "-"),
    ] {
        let a = &anova[key];
        let num = |k: &str| {
            a[k].as_f64()
                .map(|v| fmt_fixed(v, 3))
                .unwrap_or_else(|| "-".into())
        };
        let df = format!(
            "{}, {}",
            a["df_between"]
                .as_u64()
                .map(|v| v.to_string())
                .unwrap_or("-".into()),
            a["df_within"]
                .as_u64()
                .map(|v| v.to_string())
                .unwrap_or("-".into())
        );
        let _ = table.push_row(vec![
            label.to_string(),
            num("f"),
            num("p"),
            num("f_crit"),
            df,
            paper.to_string(),
        ]);
    }
    let _ = writeln!(r, "{}", table.to_markdown());

    if let Some(line) = links_paired_sentence(o) {
        let _ = writeln!(r, "{line}\n");
    }
    let _ = writeln!(r, "## The paper's qualitative findings\n");
    for line in findings(o) {
        let _ = writeln!(r, "- {line}");
    }
    let _ = writeln!(r);

    failures_and_figures_md(&mut r, o.failures, figures);
    let _ = writeln!(
        r,
        "## Files\n\n- `trials.csv`: one row per trial (metrics).\n- `signatures.csv`: per trial, the measures behind the qualitative findings.\n- `traces/CONDITION_SUBJECT_NN.csv`: each trial's time series at 100 Hz (the metrics use the full 1 kHz trace).\n- `anova.json`: the ANOVA results.\n"
    );
    r
}

fn has(o: &Outputs<'_>, c: &str, s: &str) -> bool {
    rmse_of(o.outcomes, c, s).next().is_some()
}

/// Per trial number, the values of `f` for subject `s` in conditions `a` and `b` (trials
/// share their seeds across conditions, so they pair by trial number).
fn paired_values(
    o: &Outputs<'_>,
    a: &str,
    b: &str,
    s: &str,
    f: fn(&TrialOutcome) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let find = |c: &str, trial: u32| {
        o.outcomes
            .iter()
            .find(|t| t.record.condition == c && t.record.subject == s && t.record.trial == trial)
    };
    let (mut xa, mut xb) = (Vec::new(), Vec::new());
    for t in o
        .outcomes
        .iter()
        .filter(|t| t.record.condition == a && t.record.subject == s)
    {
        if let Some(u) = find(b, t.record.trial) {
            xa.push(f(t));
            xb.push(f(u));
        }
    }
    (xa, xb)
}

/// Per trial number, `f` of subject `s` and of subject `base` in condition `c` (paired by seed
/// through the trial number).
fn paired_subjects(
    o: &Outputs<'_>,
    c: &str,
    s: &str,
    base: &str,
    f: fn(&TrialOutcome) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let (mut xs, mut xb) = (Vec::new(), Vec::new());
    for t in o
        .outcomes
        .iter()
        .filter(|t| t.record.condition == c && t.record.subject == s)
    {
        if let Some(u) = o.outcomes.iter().find(|u| {
            u.record.condition == c && u.record.subject == base && u.record.trial == t.record.trial
        }) {
            xs.push(f(t));
            xb.push(f(u));
        }
    }
    (xs, xb)
}

fn finding_or_untested(r: Result<findings::Finding, String>, what: &str) -> String {
    match r {
        Ok(f) => f.sentence,
        Err(e) => format!("{what}: not tested ({e})."),
    }
}

/// One sentence per qualitative finding of the paper, each decided by the test fixed in
/// advance in [`pulsr_analysis::findings`].
fn findings(o: &Outputs<'_>) -> Vec<String> {
    let subjects = &o.opts.subjects;
    let mut out = Vec::new();
    let rmse = |t: &TrialOutcome| t.record.rmse_mm;
    // 1. TC lowers every subject's error: a paired test per subject.
    let pairs: Vec<(String, Vec<f64>, Vec<f64>)> = subjects
        .iter()
        .filter(|s| has(o, "fml", s) && has(o, "tc", s))
        .map(|s| {
            let (a, b) = paired_values(o, "fml", "tc", s, rmse);
            (s.clone(), a, b)
        })
        .collect();
    if pairs.is_empty() {
        out.push(
            "TC lowers every subject's error: not tested (fml and tc were not both run).".into(),
        );
    } else {
        out.push(finding_or_untested(
            findings::tc_lowers_every_error(&pairs),
            "TC lowers every subject's error",
        ));
    }
    let cond = if o.opts.conditions.contains(&Condition::Fml) {
        "fml"
    } else {
        o.opts.conditions[0].name()
    };
    // 2. Synergies flatten the ellipse on the inward (flexion) or outward (extension) stroke.
    let inward = |t: &TrialOutcome| t.signature.inward_width_ratio;
    let outward = |t: &TrialOutcome| t.signature.outward_width_ratio;
    for (s, own, other, stroke) in [
        (
            "flexion-synergy",
            inward as fn(&TrialOutcome) -> f64,
            outward as fn(&TrialOutcome) -> f64,
            "inward",
        ),
        ("extension-synergy", outward, inward, "outward"),
    ] {
        let what = format!("{s} flattens the ellipse on the {stroke} stroke ({cond})");
        if !(has(o, cond, s) && has(o, cond, "unimpaired")) {
            out.push(format!(
                "{what}: not tested ({s} and unimpaired were not both run)."
            ));
            continue;
        }
        let (a, b) = paired_subjects(o, cond, s, "unimpaired", own);
        let (c, d) = paired_subjects(o, cond, s, "unimpaired", other);
        out.push(finding_or_untested(
            findings::synergy_flattens(&what, (&a, &b), (&c, &d)),
            &what,
        ));
    }
    // 3. Spasticity jerks during elbow extension.
    if has(o, cond, "spasticity") && has(o, cond, "unimpaired") {
        let (se, ue) = paired_subjects(o, cond, "spasticity", "unimpaired", |t| {
            t.signature.jerk_extension_rms
        });
        let (sf, uf) = paired_subjects(o, cond, "spasticity", "unimpaired", |t| {
            t.signature.jerk_flexion_rms
        });
        out.push(finding_or_untested(
            findings::spasticity_jerks_in_extension((&se, &ue), (&sf, &uf), o.opts.seed, cond),
            "Spasticity jerks during elbow extension",
        ));
    } else {
        out.push("Spasticity jerks during elbow extension: not tested (spasticity and unimpaired were not both run).".into());
    }
    // 4. Weakness shows no systematic pattern: the trend test across severity.
    let weak: Vec<Vec<f64>> = ["weakness-mild", "weakness-moderate", "weakness-severe"]
        .into_iter()
        .filter(|s| has(o, cond, s))
        .map(|s| rmse_of(o.outcomes, cond, s).map(|r| r.rmse_mm).collect())
        .collect();
    if weak.len() == 3 {
        out.push(finding_or_untested(
            findings::weakness_no_pattern(&weak[0], &weak[1], &weak[2], cond),
            "Weakness shows no systematic pattern",
        ));
    } else {
        out.push("Weakness shows no systematic pattern: not tested (the three weakness levels were not all run).".into());
    }
    out
}

/// The paired test of tc against tc-long-links over every (subject, trial) pair, beside the
/// paper's between-groups ANOVA of the subject means.
fn links_paired_sentence(o: &Outputs<'_>) -> Option<String> {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for s in &o.opts.subjects {
        let (x, y) = paired_values(o, "tc", "tc-long-links", s, |t| t.record.rmse_mm);
        a.extend(x);
        b.extend(y);
    }
    let t = findings::paired_t(&a, &b).ok()?;
    Some(format!(
        "The conditions share their seeds, so the same comparison as a paired t-test over the {} (subject, trial) pairs: mean difference tc - tc-long-links {:+.4} mm, t = {:.2}, p = {}{}.",
        t.n,
        t.mean_diff,
        t.t,
        findings::fmt_p(t.p),
        if t.p < findings::ALPHA {
            " (the link lengths change the error significantly)"
        } else {
            " (no significant effect of the link lengths)"
        }
    ))
}

/// The report's run line: version, trials, seed, jobs and where the models ran (`twin_note`
/// is appended to the in-process label). No wall time: a report depends only on the options,
/// so a resumed run's report is byte-identical to an uninterrupted one's (the command line
/// prints the wall time).
pub fn run_line(
    done: usize,
    failed: usize,
    seed: u64,
    jobs: usize,
    models: &Models,
    twin_note: &str,
) -> String {
    format!(
        "pulsr-sim {} · {} trials ({} failed) · master seed {} · jobs {} · models: {}",
        env!("CARGO_PKG_VERSION"),
        done + failed,
        failed,
        seed,
        if jobs == 0 {
            "all cores".to_string()
        } else {
            jobs.to_string()
        },
        match models {
            Models::Fmus(d) => format!("FMUs from {} through FMI 2.0 (Rust master)", d.display()),
            Models::InProcess => format!("in-process (no FMI){twin_note}"),
        }
    )
}

/// Appends the report's "Failed trials" section (when any failed) and its "Figures"
/// section (each figure as PNG with a link to its SVG).
pub fn failures_and_figures_md(r: &mut String, failures: &[TrialFailure], figures: &FigureList) {
    if !failures.is_empty() {
        let _ = writeln!(r, "## Failed trials\n");
        for f in failures {
            let _ = writeln!(r, "- {f}");
        }
        let _ = writeln!(r);
    }
    let _ = writeln!(r, "## Figures\n");
    for (caption, stem) in figures {
        let _ = writeln!(
            r,
            "### {caption}\n\n![{caption}]({stem}.png)\n\n([SVG]({stem}.svg))\n"
        );
    }
}
