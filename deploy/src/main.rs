//! `baton`: run Baton scenarios. For now `baton run <scenario>` executes an
//! in-process kinematic simulation (see the library's `sim` module); the
//! Zenoh world service, agents and viewer come later.

use baton::scenarios::{self, SCENARIOS};
use baton::sim::{self, SimError, SimOptions};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "baton",
    version,
    about = "Multi-robot sequential composition of behaviors"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario to the end of its plan and print a summary.
    Run {
        /// The scenario's name (e.g. robotarium-5).
        scenario: String,
        /// Seed of the scenario's random start.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Also write the report as JSON to this file.
        #[arg(long, value_name = "FILE.json")]
        report: Option<PathBuf>,
        /// Time step in seconds (default: the scenario's).
        #[arg(long, value_name = "SECONDS")]
        dt: Option<f64>,
        /// Give up after this much simulated time (default: the scenario's).
        #[arg(long, value_name = "SECONDS")]
        max_time: Option<f64>,
    },
}

fn write_report(path: &Path, json: &str) -> Result<(), String> {
    std::fs::write(path, json)
        .map_err(|e| format!("cannot write the report to {}: {e}", path.display()))
}

fn main() -> ExitCode {
    let Command::Run {
        scenario,
        seed,
        report,
        dt,
        max_time,
    } = Cli::parse().command;
    let scenario = match scenarios::build(&scenario, seed) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("baton: {e}");
            for s in SCENARIOS {
                eprintln!("  {:<16} {}", s.name, s.summary);
            }
            return ExitCode::from(2);
        }
    };
    let mut options = SimOptions::for_scenario(&scenario);
    options.dt = dt.unwrap_or(options.dt);
    options.max_time = max_time.unwrap_or(options.max_time);
    println!(
        "baton run {} (seed {seed}, dt {} s, max time {} s, {} robots)",
        scenario.name,
        options.dt,
        options.max_time,
        scenario.start.len()
    );
    let outcome = sim::run(&scenario, &options, &mut |e| println!("{}", e.line()));
    let (result, failure) = match outcome {
        Ok(r) => (r, None),
        Err(SimError::NotFinished {
            max_time,
            where_,
            report,
        }) => (
            *report,
            Some(format!(
                "the run did not finish within --max-time {max_time} s: {where_}"
            )),
        ),
        Err(e) => {
            eprintln!("baton: {e}");
            return ExitCode::from(2);
        }
    };
    println!("{}", result.summary());
    if let Some(path) = report {
        if let Err(e) = write_report(&path, &result.to_json()) {
            eprintln!("baton: {e}");
            return ExitCode::FAILURE;
        }
        println!("report written to {}", path.display());
    }
    match failure {
        Some(msg) => {
            eprintln!("baton: {msg}");
            ExitCode::FAILURE
        }
        None => ExitCode::SUCCESS,
    }
}
