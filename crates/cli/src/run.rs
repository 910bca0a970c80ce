//! `pulsr-sim run`: one system, results to CSV and a JSON summary.

use clap::Args;
use pulsr_master::{Backend, FmuOptions, Loader, MasterError, SystemDescription};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// System description file (JSON)
    ///
    /// Fields: "fmus" (name, path to the .fmu relative to this file, or
    /// "model" for an in-process model; "parameters" by variable name), "connections"
    /// ({"from": "inst.output", "to": "inst.input"}), "step_size" and "stop_time" (s),
    /// "start_time" (s, default 0), "algorithm" ({"type": "gauss_seidel" | "jacobi" |
    /// "iterative_gauss_seidel", "order": [...], "tolerance", "max_iterations",
    /// "hold": "end" | "mean"}), "record" (["inst.var", ...]), "record_every" (n).
    #[arg(long, value_name = "FILE")]
    pub system: PathBuf,

    /// Output directory, created if missing
    ///
    /// Receives results.csv (time, then each recorded
    /// variable) and summary.json (steps, wall time, real-time factor, iterations).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,

    /// Run every instance in-process, without FMI
    ///
    /// Each instance uses the built-in model with the FMU's identifier (its "model" field,
    /// else the FMU file stem): the same numbers as through FMI, without the C-ABI overhead.
    #[arg(long)]
    pub in_process: bool,

    /// Run only this instance in-process (repeatable); the others stay FMUs.
    #[arg(long, value_name = "INSTANCE")]
    pub in_process_instance: Vec<String>,

    /// Override the stop time of the description (s).
    #[arg(long, value_name = "SECONDS")]
    pub stop_time: Option<f64>,

    /// Turn FMU debug logging on and print every FMU message to stderr.
    #[arg(long)]
    pub fmu_log: bool,

    /// Measure the wall time of each unit's do_step (reported in summary.json).
    #[arg(long)]
    pub profile: bool,

    /// Print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn execute(args: &RunArgs) -> Result<(), MasterError> {
    let mut desc = SystemDescription::from_file(&args.system)?;
    if let Some(stop) = args.stop_time {
        desc.stop_time = stop;
    }
    if args.profile {
        desc.profile_units = true;
    }
    let mut loader = Loader::new()
        .with_registry(crate::registry::models())
        .backend(if args.in_process {
            Backend::InProcess
        } else {
            Backend::Fmi
        })
        .fmu_options(FmuOptions {
            logging: args.fmu_log,
            ..FmuOptions::default()
        });
    for name in &args.in_process_instance {
        if !desc.fmus.iter().any(|u| &u.name == name) {
            return Err(MasterError::Config(format!(
                "--in-process-instance {name}: the system has no such instance{}",
                pulsr_master::suggest::nearest_phrase(
                    name,
                    desc.fmus.iter().map(|u| u.name.as_str())
                )
            )));
        }
        loader = loader.instance_backend(name, Backend::InProcess);
    }
    let mut sim = loader.build(&desc)?;
    let summary = sim.run()?;
    std::fs::create_dir_all(&args.out).map_err(|source| MasterError::Io {
        path: args.out.clone(),
        source,
    })?;
    let csv = args.out.join("results.csv");
    let json = args.out.join("summary.json");
    sim.recording().write_csv(&csv)?;
    summary.write_json(&json)?;
    if !args.quiet {
        println!(
            "{} steps of {} s with {} in {:.3} s wall ({:.0}x real time); wrote {} and {}",
            summary.steps,
            summary.step_size,
            summary.algorithm,
            summary.wall_time_s,
            summary.real_time_factor,
            csv.display(),
            json.display()
        );
    }
    Ok(())
}
