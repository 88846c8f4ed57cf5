//! `baton`: run Baton scenarios. `baton run <scenario>` runs the world node
//! and one agent host per agent over Zenoh on 127.0.0.1 in this process
//! (the library's `swarm` module); `--transport inproc` runs the in-process
//! kinematic simulation instead (the `sim` module); the run is recorded
//! for the Rerun viewer (the `recording` module). `baton world`,
//! `baton agent`, `baton viz` and `baton router` run the swarm's parts as
//! separate processes (the `parts` module).

use baton::parts::{self, RadioOpts, agent::AgentArgs, viz::VizArgs, world::WorldArgs};
use baton::recording::{RecordOpts, how_to_open};
use baton::scenarios::{self, SCENARIOS};
use baton::sim::{self, SimError, SimOptions};
use baton::swarm::{self, SwarmClock, SwarmOptions};
use clap::{Parser, Subcommand, ValueEnum};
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

/// What carries the swarm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Transport {
    /// The world node (rapier2d bodies, walls, link graph with occlusion)
    /// and one agent host per agent, each with its own Zenoh session on
    /// 127.0.0.1, all in this process.
    Zenoh,
    /// No network: the same world (rapier2d, walls, sensors, subject) and
    /// the same agent code as `zenoh`, stepped in one loop in lockstep.
    /// The fastest faithful run; no message counters, not recorded.
    Local,
    /// No network, no physics: every brain stepped in one loop, Euler
    /// integration of the single integrators, a radio and gossip stand-in.
    Inproc,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario to the end of its plan and print a summary.
    ///
    /// By default the swarm runs over Zenoh on loopback in lockstep (the
    /// world steps once every agent has answered: deterministic, as fast
    /// as the CPU allows); `--realtime` steps the world every dt of wall
    /// time instead. `--transport local` steps the same world and agents
    /// in one loop without Zenoh (fastest; no message counters, not
    /// recorded); `--transport inproc` runs the kinematic simulation
    /// without Zenoh or physics (no walls, sensors or contact counters).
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
        /// What carries the swarm.
        #[arg(long, value_enum, default_value_t = Transport::Zenoh)]
        transport: Transport,
        /// Zenoh: step the world when every agent answered (the default).
        #[arg(long, conflicts_with = "realtime")]
        lockstep: bool,
        /// Zenoh: step the world every dt of wall time (sim time = wall time).
        #[arg(long)]
        realtime: bool,
        #[command(flatten)]
        radio: RadioOpts,
        /// Rerun recording (Zenoh runs): by default saved to <scenario>.rrd.
        #[command(flatten)]
        record: RecordOpts,
    },
    /// Run only the world node of a scenario; agents join with `baton agent`.
    ///
    /// Listens on --listen (default: a free tcp/127.0.0.1 port, printed
    /// first as `listening on <endpoint>`), waits until every robot's agent
    /// is ready, then steps (lockstep by default). Prints the team's phase
    /// events, `tick <n>` every 100 ticks and a summary; exits 0 once every
    /// agent is past its plan, 1 at --max-time, when every agent left
    /// before finishing, or on Ctrl-C.
    ///
    /// When an agent dies (its Zenoh session and liveliness token vanish),
    /// the world logs `agent <id> lost` on stderr, publishes an AgentLost
    /// event on baton/<swarm>/events, stops that robot (no command: zero
    /// velocity) and stops waiting for it; the other agents drop it from
    /// their waits and keep running, its consensus values no longer arrive
    /// and count as not heard, so behaviors that need it do not complete
    /// and the world runs on until --max-time.
    World(WorldArgs),
    /// Host some of a scenario's agents in one process and run them with
    /// the world (`--connect` to its endpoint).
    ///
    /// --ids A..B hosts agents A to B-1 (A..=B includes B); ids the
    /// scenario does not have are rejected. Exits 0 when the world stopped
    /// after every hosted agent finished the plan, 1 when it stopped (or
    /// never ticked) before that.
    Agent(AgentArgs),
    /// Record a running swarm with the Rerun bridge.
    ///
    /// Joins the swarm through --connect/--zenoh-config (the Zenoh
    /// endpoints; e.g. the world's), subscribes to its ticks, states,
    /// telemetry and events, and records them: to --save FILE.rrd (the
    /// default: <scenario>.rrd), a --spawn'ed viewer, or the viewer at
    /// --viewer URL. Once it hears the world and every agent it declares
    /// baton/<swarm>/ready/viz/<id>, for `baton world --wait-for-viz`.
    /// Stops when the world's liveliness token goes away (or Ctrl-C), then
    /// flushes the recording and prints what it received.
    Viz(VizArgs),
    /// Run an embedded Zenoh router (mode router, multicast scouting off)
    /// until Ctrl-C; prints `listening on <endpoint>` when it chose it.
    Router {
        /// Endpoint to listen on (repeatable; default a free loopback port).
        #[arg(long, value_name = "ENDPOINT")]
        listen: Vec<String>,
    },
}

fn write_report(path: &Path, json: &str) -> Result<(), String> {
    std::fs::write(path, json)
        .map_err(|e| format!("cannot write the report to {}: {e}", path.display()))
}

fn main() -> ExitCode {
    let run = match Cli::parse().command {
        Command::World(args) => return parts::world::main(args),
        Command::Agent(args) => return parts::agent::main(args),
        Command::Viz(args) => return parts::viz::main(args),
        Command::Router { listen } => return parts::router(listen),
        run @ Command::Run { .. } => run,
    };
    let Command::Run {
        scenario,
        seed,
        report,
        dt,
        max_time,
        transport,
        lockstep: _,
        realtime,
        radio,
        record,
    } = run
    else {
        unreachable!("the other commands returned above")
    };
    if realtime && transport != Transport::Zenoh {
        eprintln!("baton: --realtime needs --transport zenoh");
        return ExitCode::from(2);
    }
    if !radio.is_perfect() && transport == Transport::Inproc {
        eprintln!("baton: --delay-min/--delay-max/--loss need --transport zenoh");
        return ExitCode::from(2);
    }
    let radio = match radio.to_config(seed) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("baton: {e}");
            return ExitCode::from(2);
        }
    };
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
    let clock = if realtime {
        SwarmClock::Realtime
    } else {
        SwarmClock::Lockstep
    };
    let how = match (transport, clock) {
        (Transport::Inproc, _) => "in-process simulation",
        (Transport::Local, _) => "world and agents in one loop, lockstep",
        (Transport::Zenoh, SwarmClock::Lockstep) => "zenoh on 127.0.0.1, lockstep",
        (Transport::Zenoh, SwarmClock::Realtime) => "zenoh on 127.0.0.1, real time",
    };
    let radio_note = if radio.delay_max > 0.0 || radio.loss > 0.0 {
        format!(
            ", radio delay U[{}, {}] s, loss {}",
            radio.delay_min, radio.delay_max, radio.loss
        )
    } else {
        String::new()
    };
    println!(
        "baton run {} (seed {seed}, dt {} s, max time {} s, {} robots, {how}{radio_note})",
        scenario.name,
        options.dt,
        options.max_time,
        scenario.start.len()
    );
    let phases = scenario.clone();
    let mut print = |e: &baton::report::TeamEvent| {
        if e.mode == "assemble"
            && e.entry != baton::report::Entry::Last
            && let Some(phase) = phases.phase_starting_at(e.k)
        {
            println!("[{:8.3} s] ===== phase {phase} =====", e.time);
        }
        println!("{}", e.line())
    };
    let mut recorded = None;
    if transport != Transport::Zenoh && record.target(&scenario.name).is_some() {
        println!("(only --transport zenoh is recorded: the Rerun bridge listens on Zenoh)");
    }
    let outcome = match transport {
        Transport::Inproc => sim::run(&scenario, &options, &mut print),
        Transport::Local => baton::local::run(&scenario, &options, radio, &mut print),
        Transport::Zenoh => {
            let swarm_options = SwarmOptions {
                sim: options,
                clock,
                log: true,
                radio,
            };
            let target = record.target(&scenario.name);
            recorded = target.clone();
            swarm::run_blocking(&scenario, &swarm_options, &mut print, target)
        }
    };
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
    if let (Some(target), Some(r)) = (&recorded, &result.recording) {
        println!(
            "recording: {} frames, {} transitions; missing {} ticks, {} states, {} telemetry",
            r.frames, r.transitions, r.ticks_missing, r.states_missing, r.telemetry_missing
        );
        if let Some(e) = &r.flush_error {
            eprintln!("baton: flushing the recording failed: {e}");
        }
        println!("{}", how_to_open(target));
    }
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
