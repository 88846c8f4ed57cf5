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
    /// A Zenoh JSON5 config file to start from (e.g.
    /// deploy/zenoh/router.json5; --listen replaces its endpoints).
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<std::path::PathBuf>,
    /// Secure mode: mutual TLS with `DIR/router.pem` and the swarm's
    /// access control (`baton certs DIR`); --listen must be tls/….
    #[arg(long, value_name = "DIR")]
    pub secure: Option<std::path::PathBuf>,
}

/// Runs `baton router` until Ctrl-C or SIGTERM; returns the process's exit
/// code.
pub fn main(args: RouterArgs) -> ExitCode {
    parts::block_on("router", |interrupt| async move {
        let secure = (args.secure).map(|dir| net::Secure::new(dir, net::Identity::Router));
        let config = engine::parts::router::RouterConfig {
            listen: args.listen,
            config_file: args.zenoh_config,
            secure,
        };
        engine::parts::router::run(config, &parts::stdout, interrupt).await
    })
}
