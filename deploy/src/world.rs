//! `baton world`: the world node of a scenario, alone in its process.

use crate::options::{NetOpts, ScenarioOpts};
use crate::parts;
use clap::Args;
use engine::Clock;
use engine::parts::world::{self, WorldPart};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Clone, Debug)]
pub struct WorldArgs {
    #[command(flatten)]
    pub scenario: ScenarioOpts,
    #[command(flatten)]
    pub net: NetOpts,
    /// Step when every live agent answered (the default).
    #[arg(long, conflicts_with = "realtime")]
    pub lockstep: bool,
    /// Step every dt of wall time with the latest commands.
    #[arg(long)]
    pub realtime: bool,
    /// Stop after this much simulated time (default: the scenario's).
    #[arg(long, value_name = "SECONDS")]
    pub max_time: Option<f64>,
    /// Before the first tick, also wait for this many `baton viz` bridges
    /// to be ready (so they record the whole run).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub wait_for_viz: usize,
    /// Write the run's report (JSON, docs/report.md) here when the world
    /// stops, however it stops (its `stopped` says why).
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
}

/// Runs `baton world`; returns the process's exit code.
pub fn main(args: WorldArgs) -> ExitCode {
    parts::block_on("world", |interrupt| async move {
        let (scenario, keys) = args.scenario.build()?;
        let part = WorldPart {
            scenario,
            keys,
            net: args.net.to_net(net::Identity::World),
            clock: if args.realtime {
                Clock::Realtime
            } else {
                Clock::Lockstep
            },
            max_time: args.max_time,
            wait_for_viz: args.wait_for_viz,
            report: args.report.clone(),
        };
        world::run(part, &parts::stdout, interrupt).await?.outcome()
    })
}
