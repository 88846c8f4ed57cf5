//! `baton viz`: the Rerun bridge in a process of its own, joining a swarm
//! that runs elsewhere.

use crate::options::{JoinOpts, NetOpts};
use crate::parts;
use clap::Args;
use engine::parts::viz::VizPart;
use std::path::PathBuf;
use std::process::ExitCode;
use viz::Target;

#[derive(Args, Clone, Debug)]
pub struct VizArgs {
    #[command(flatten)]
    pub plan: JoinOpts,
    #[command(flatten)]
    pub net: NetOpts,
    /// Save the recording to this file (default: <scenario>.rrd).
    #[arg(long, value_name = "FILE.rrd", group = "recording")]
    pub save: Option<PathBuf>,
    /// Start a Rerun viewer and stream to it (`rerun` on the PATH).
    #[arg(long, group = "recording")]
    pub spawn: bool,
    /// Stream to a running Rerun viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL", group = "recording")]
    pub viewer: Option<String>,
    /// This bridge's id in its tokens (several bridges may record a swarm).
    #[arg(long, default_value_t = 0)]
    pub viz_id: u32,
}

/// Runs `baton viz`; returns the process's exit code.
pub fn main(args: VizArgs) -> ExitCode {
    parts::block_on("viz", |interrupt| async move {
        let joining = args.plan.to_joining()?;
        let target = if args.spawn {
            Some(Target::Spawn)
        } else if let Some(url) = &args.viewer {
            Some(Target::Connect(url.clone()))
        } else {
            args.save.clone().map(Target::Save)
        };
        let part = VizPart {
            joining,
            net: args.net.to_net(net::Identity::Viz),
            target,
            viz_id: args.viz_id,
        };
        engine::parts::viz::run(part, &parts::stdout, interrupt).await
    })
}
