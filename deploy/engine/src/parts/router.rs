//! An embedded Zenoh router (`baton router`): mode router, multicast
//! scouting off, listening on the endpoints given (default: a free
//! loopback port, announced as `listening on <endpoint>`), until
//! interrupted. Its Zenoh configuration is `net::NetConfig::router`'s, the
//! same rules as every other part's.

use super::{Interrupt, PartError, Say, listen_or_free};
use net::NetConfig;

/// Runs the router until `interrupt` fires.
pub async fn run(
    listen: Vec<String>,
    say: Say<'_>,
    mut interrupt: Interrupt,
) -> Result<(), PartError> {
    let (listen, chosen) = listen_or_free(listen)?;
    let session = net::open_session(&NetConfig::router(listen))
        .await
        .map_err(PartError::setup("opening the zenoh router"))?;
    if let Some(ep) = chosen {
        say(&format!("listening on {ep}"));
    }
    tracing::info!(target: "baton::router", zid = %session.zid(), "router up");
    interrupt.wait().await;
    let _ = session.close().await;
    Ok(())
}
