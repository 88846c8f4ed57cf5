//! `baton`: run Baton scenarios, and the swarm's parts one by one.
//!
//! The binary stays thin: each subcommand's file turns its flags into
//! calls of the engine (`engine`), prints and picks the exit code.
//!
//! - `run.rs`: `baton run <scenario>` (Zenoh on loopback by default,
//!   `--transport local|kinematic`, recorded for Rerun);
//! - `world.rs`, `agent.rs`, `viz.rs`, `router.rs`: the swarm's parts as
//!   separate processes, run by `parts.rs`;
//! - `certs.rs`: `baton certs`, the certificates of secure mode;
//! - `options.rs`: flags several subcommands share;
//! - `logging.rs`: the log subscriber (`RUST_LOG`, `-v`, `-q`) and the
//!   progress line.

mod agent;
mod bench;
mod certs;
mod logging;
mod options;
mod parts;
mod router;
mod run;
mod sweep;
mod viz;
mod world;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// mimalloc, not glibc's malloc: see deploy/Cargo.toml and docs/scale.md.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser, Debug)]
#[command(
    name = "baton",
    version,
    about = "Multi-robot sequential composition of behaviors"
)]
struct Cli {
    /// More log lines on stderr (-v Baton's info, -vv debug, -vvv all);
    /// RUST_LOG, when set, decides instead.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    /// Errors only on stderr.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario to the end of its plan and print a summary.
    ///
    /// By default the swarm runs over Zenoh on loopback in lockstep (the
    /// world steps once every agent has answered: deterministic, as fast
    /// as the CPU allows) and is recorded to <scenario>.rrd; `--realtime`
    /// steps the world every dt of wall time instead. It prints the
    /// swarm's name and the world's endpoint first, so `baton viz` or any
    /// Zenoh client can attach. `--transport local` steps the same world
    /// and agents in one loop without Zenoh (fastest; no message counters,
    /// not recorded); `--transport kinematic` runs the agents' brains
    /// without Zenoh or physics (no walls, sensors or contact counters).
    /// Exits 0 when the plan finished, 1 when it did not, 2 on bad
    /// arguments.
    Run(run::RunArgs),
    /// Run only the world node of a scenario; agents join with `baton agent`.
    ///
    /// With --connect (a router's endpoint) it is the router's client;
    /// otherwise it listens on --listen (default: a free tcp/127.0.0.1
    /// port) and prints `listening on <endpoint>` (with the addresses other
    /// hosts reach for 0.0.0.0). It serves its plan to the parts that join
    /// (baton/<swarm>/plan), waits until every robot's agent is ready, then
    /// steps (lockstep by default). Prints the team's phase events, `tick
    /// <n>` every 100 ticks and a summary; --report FILE.json writes the
    /// report however it ends. Exits 0 once every agent is past its plan, 1
    /// at --max-time, when every agent left before finishing, or on Ctrl-C
    /// or SIGTERM, 2 when it could not start.
    ///
    /// When an agent dies or its host is cut off (its liveliness token
    /// vanishes: at once for a dead process, within the 3 s Zenoh lease
    /// for a cut link), the world logs `agent <id> lost`, publishes an
    /// AgentLost event on baton/<swarm>/events, holds that robot still and
    /// stops waiting for it; the other agents keep it as an obstacle and
    /// drop it from their waits, its consensus values no longer arrive, so
    /// behaviors that need it do not complete and the world runs on until
    /// --max-time (docs/deploy.md). A plan with `on_agent_lost = "drop"`
    /// goes on without it (every agent runs the plan without the lost one)
    /// and finishes when the others have, unless a behavior cannot go on
    /// without it; with `on_agent_lost = "abort"` it stops: no step after
    /// the loss, report `stopped: agent_lost`, exit 1. A restarted agent
    /// process rejoins in its neighbours' phase.
    World(world::WorldArgs),
    /// Host some of a scenario's agents in one process and run them with
    /// the world (`--connect` to its endpoint or its router's).
    ///
    /// With no scenario it takes the world's plan (and seed); given one, it
    /// refuses to run unless the world runs the same plan and seed. --ids
    /// A..B hosts agents A to B-1 (A..=B includes B); ids the scenario does
    /// not have are rejected. Exits 0 when the world stopped after every
    /// hosted agent finished the plan, 1 when it stopped (or never ticked)
    /// before that or on Ctrl-C/SIGTERM, 2 when it could not start.
    Agent(agent::AgentArgs),
    /// Record a running swarm with the Rerun bridge.
    ///
    /// Joins the swarm through --connect/--zenoh-config (the Zenoh
    /// endpoints; e.g. the world's or its router's), takes the world's plan
    /// (or checks its own against it like `baton agent`), subscribes to its ticks, states,
    /// telemetry and events, and records them: to --save FILE.rrd (the
    /// default: <scenario>.rrd), a --spawn'ed viewer, or the viewer at
    /// --viewer URL. Once it hears the world and every agent it declares
    /// baton/<swarm>/ready/viz/<id>, for `baton world --wait-for-viz`.
    /// Stops when the world's liveliness token goes away (or Ctrl-C), then
    /// flushes the recording and prints what it received.
    Viz(viz::VizArgs),
    /// Run an embedded Zenoh router (mode router, multicast scouting off)
    /// until Ctrl-C or SIGTERM; prints `listening on <endpoint>` (and the
    /// addresses other hosts reach for 0.0.0.0). The world and the agents
    /// --connect to it as its clients (docs/deploy.md).
    Router(router::RouterArgs),
    /// Make the certificates of a secure swarm: a CA and one key pair per
    /// part (router, world, viz, agent-K) plus the access-control rules,
    /// in DIR. Every part then runs with --secure DIR: mutual TLS on every
    /// link, and agent K's certificate may publish only agent K's state,
    /// telemetry and commands (docs/security.md).
    Certs(certs::CertsArgs),
    /// Measure how the swarm's cost grows with N (docs/scale.md).
    ///
    /// Runs swarm-N at each of --sizes in process (`--transport local`)
    /// and at --zenoh-sizes over Zenoh (one process, or with --processes K
    /// a world and K agent processes), each a child process, for
    /// --max-time simulated seconds; writes OUT/bench.json (per run: wall
    /// time per tick with p50 and p99, real-time factor, µs per
    /// agent-tick, the control step's time, peak memory per agent),
    /// OUT/runs/*.json (the reports) and OUT/scale-tick.png,
    /// scale-real-time.png, scale-memory.png. --robotarium also times the
    /// Robotarium simulator's barrier certificate (in a venv it makes)
    /// against Baton's whole-swarm control step at --robotarium-sizes and
    /// prints the ratio. Exits 0 when every run counted ticks, 1 when one
    /// did not, 2 on bad arguments or a run that could not start.
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    logging::init(cli.verbose, cli.quiet);
    match cli.command {
        Command::Run(args) => run::main(args),
        Command::World(args) => world::main(args),
        Command::Agent(args) => agent::main(args),
        Command::Viz(args) => viz::main(args),
        Command::Router(args) => router::main(args),
        Command::Certs(args) => certs::main(args),
        Command::Bench(args) => bench::main(args),
    }
}
