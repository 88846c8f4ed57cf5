//! Runs a plan file that may name `line-up` (this crate's own behavior)
//! through Baton's engine, on the local transport, and prints the report's
//! summary. `cargo run --release -p baton-example-line-up -- [PLAN] [SEED]`.

use engine::{RunEvent, RunOptions, Transport, scenario};
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let plan = args.next().unwrap_or_else(line_up::plan_path);
    let seed = match args.next().map(|s| s.parse::<u64>()) {
        None => 0,
        Some(Ok(seed)) => seed,
        Some(Err(e)) => {
            eprintln!("line-up: the seed must be a whole number: {e}");
            return ExitCode::from(2);
        }
    };
    let s = match scenario::build_with(&plan, seed, &line_up::compiler()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("line-up: {e}");
            return ExitCode::from(2);
        }
    };
    let options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
    let outcome = engine::run(&s, &options, &mut |e| {
        if let RunEvent::Team(e) = e {
            println!("{}", e.line());
        }
    });
    match outcome {
        Ok(r) => {
            println!("{}", r.summary());
            if r.finished {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("line-up: {e}");
            ExitCode::from(2)
        }
    }
}
