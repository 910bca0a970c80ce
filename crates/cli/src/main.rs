//! `pulsr-sim`: the PULSR virtual-patient co-simulator's command line.
//!
//! A small dispatcher: one module per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod bench;
mod experiment;
mod registry;
mod run;

/// PULSR virtual-patient co-simulator: runs FMI 2.0 Co-Simulation systems (a virtual human
/// arm, the PULSR robot and its controller, a reference trajectory) with a Rust master.
#[derive(Debug, Parser)]
#[command(name = "pulsr-sim", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one co-simulation system described in a JSON file; write the recorded variables
    /// to DIR/results.csv and a run summary to DIR/summary.json.
    Run(run::RunArgs),
    /// Run an experiment of many trials in parallel and write its results, figures and report.
    Experiment(experiment::ExperimentArgs),
    /// Time one paper trial on one core: the Rust master over the FMUs, in-process and the
    /// fmpy master; FMI overhead, speed-up, per-unit split; optionally the whole experiment.
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::execute(&args).map_err(|e| e.to_string()),
        Command::Experiment(args) => experiment::execute(&args),
        Command::Bench(args) => bench::execute(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pulsr-sim: error: {e}");
            ExitCode::FAILURE
        }
    }
}
