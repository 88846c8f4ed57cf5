//! An embedded Zenoh router (`baton router`): mode router, multicast
//! scouting off, listening on the endpoints given (default: a free
//! loopback port; each announced as `listening on <endpoint>`, with the
//! addresses it is reachable at for `0.0.0.0`), until interrupted. Its Zenoh configuration is `net::NetConfig::router`'s, the
//! same rules as every other part's.

use super::{Interrupt, PartError, Say, announced_listen};
use net::{NetConfig, Secure};

/// What the router runs with.
#[derive(Clone, Debug, Default)]
pub struct RouterConfig {
    /// Endpoints to listen on (default: a free loopback port).
    pub listen: Vec<String>,
    /// A Zenoh config to start from (e.g. `deploy/zenoh/router.json5`).
    pub config_file: Option<std::path::PathBuf>,
    /// Secure mode (`router.pem`, the access control; docs/security.md).
    pub secure: Option<Secure>,
}

/// Runs the router until `interrupt` fires.
pub async fn run(
    config: RouterConfig,
    say: Say<'_>,
    mut interrupt: Interrupt,
) -> Result<(), PartError> {
    let net = NetConfig {
        config_file: config.config_file,
        secure: config.secure,
        ..NetConfig::router(config.listen)
    };
    // A file's own endpoints are its listeners; they are not announced.
    let (listen, lines) = if net.config_file.is_some() && net.listen.is_empty() {
        (Vec::new(), Vec::new())
    } else {
        announced_listen(&net)?
    };
    let session = net::open_session(&NetConfig { listen, ..net })
        .await
        .map_err(PartError::setup("opening the zenoh router"))?;
    for line in &lines {
        say(line);
    }
    tracing::info!(target: "baton::router", zid = %session.zid(), "router up");
    interrupt.wait().await;
    let _ = session.close().await;
    Ok(())
}
