//! `baton-fuzz`: the long fuzzing run, one line of figures per target.
//!
//! `cargo run --release -p baton-fuzz -- --inputs 1000000` feeds every
//! target a million mutated inputs; `--target plan` picks one. A panic's
//! input is written to `fuzz-<target>-<index>.bin` and the exit code is 1.

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(about = "Structure-aware fuzzing of Baton's decoders (stable Rust)")]
struct Args {
    /// Inputs per target.
    #[arg(long, default_value_t = 1_000_000)]
    inputs: u64,
    /// Only this target (AgentState, WorldTick, Command, Telemetry, Event,
    /// PlanOffer, PlanAsk, keys, plan, map, zenoh-config).
    #[arg(long)]
    target: Option<String>,
    /// The mutator's seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Threads (default: the machine's cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let targets = fuzz::targets::all();
    let known: Vec<&str> = targets.iter().map(|t| t.name).collect();
    if let Some(name) = &args.target
        && !known.contains(&name.as_str())
    {
        eprintln!(
            "baton-fuzz: no target {name:?}; targets: {}",
            known.join(", ")
        );
        return ExitCode::from(2);
    }
    println!(
        "{:<14} {:>10} {:>10} {:>7} {:>9} {:>10}",
        "target", "inputs", "accepted", "panics", "wall s", "inputs/s"
    );
    let mut failed = false;
    for t in targets
        .iter()
        .filter(|t| args.target.as_deref().is_none_or(|n| n == t.name))
    {
        let o = fuzz::run(t, args.inputs, args.seed, threads);
        println!(
            "{:<14} {:>10} {:>10} {:>7} {:>9.1} {:>10.0}",
            o.name,
            o.inputs,
            o.accepted,
            o.panic_count,
            o.wall.as_secs_f64(),
            o.inputs as f64 / o.wall.as_secs_f64().max(1e-9)
        );
        for (i, input) in &o.panics {
            let file = format!("fuzz-{}-{i}.bin", o.name);
            match std::fs::write(&file, input) {
                Ok(()) => eprintln!(
                    "baton-fuzz: {} panicked on input {i}, written to {file}",
                    o.name
                ),
                Err(e) => eprintln!("baton-fuzz: {} panicked on input {i} ({file}: {e})", o.name),
            }
        }
        failed |= o.panic_count > 0;
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
