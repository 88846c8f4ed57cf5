//! `baton router`: an embedded Zenoh router.

use crate::parts;
use clap::Args;
use std::process::ExitCode;

#[derive(Args, Clone, Debug)]
pub struct RouterArgs {
    /// Endpoint to listen on (repeatable; default a free loopback port,
    /// printed as `listening on <endpoint>`).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
}

/// Runs `baton router` until Ctrl-C; returns the process's exit code.
pub fn main(args: RouterArgs) -> ExitCode {
    parts::block_on("router", |interrupt| async move {
        engine::parts::router::run(args.listen, &parts::stdout, interrupt).await
    })
}
