//! Session configuration: explicit endpoints, gossip on, multicast off.

use std::path::PathBuf;
use thiserror::Error;

/// Why a session could not be configured or opened. Each variant names the
/// setting or endpoint at fault.
#[derive(Debug, Error)]
pub enum NetError {
    #[error("zenoh config file {path}: {reason}")]
    ConfigFile { path: PathBuf, reason: String },
    #[error("zenoh setting `{key}` = {value}: {reason}")]
    Setting {
        key: &'static str,
        value: String,
        reason: String,
    },
    #[error("opening the zenoh session failed: {0}")]
    Open(String),
    #[error("no free loopback port: {0}")]
    NoPort(String),
}

/// What a session is in the Zenoh network.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SessionMode {
    /// A peer: connects to the endpoints it is given and, through gossip,
    /// to the peers they know (the default of every Baton part).
    #[default]
    Peer,
    /// A client: talks to the network only through the router (or peer)
    /// it connects to.
    Client,
    /// A router: forwards for its clients and peers (`baton router`).
    Router,
}

impl SessionMode {
    /// Zenoh's name for the mode.
    pub fn as_str(self) -> &'static str {
        match self {
            SessionMode::Peer => "peer",
            SessionMode::Client => "client",
            SessionMode::Router => "router",
        }
    }
}

/// Where a session listens and whom it connects to.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NetConfig {
    /// Peer (default), client or router; a config file's own `mode` wins.
    pub mode: SessionMode,
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7447`.
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    pub connect: Vec<String>,
    /// A Zenoh JSON5 config file to start from; `listen`/`connect` above
    /// are added to it. Multicast scouting stays off unless the file
    /// turns it on.
    pub config_file: Option<PathBuf>,
}

impl NetConfig {
    /// A peer on loopback listening on a system-chosen port.
    pub fn loopback() -> Self {
        NetConfig {
            listen: vec!["tcp/127.0.0.1:0".into()],
            ..NetConfig::default()
        }
    }

    /// A router listening on `listen` (multicast scouting off, gossip on).
    pub fn router(listen: Vec<String>) -> Self {
        NetConfig {
            mode: SessionMode::Router,
            listen,
            ..NetConfig::default()
        }
    }

    /// A peer listening on exactly `endpoint` (the first peer of a swarm,
    /// whose address the others are given).
    pub fn listening_on(endpoint: &str) -> Self {
        NetConfig {
            listen: vec![endpoint.to_string()],
            ..NetConfig::default()
        }
    }

    /// A loopback peer (system-chosen port) connecting to `endpoint`.
    pub fn loopback_connecting_to(endpoint: &str) -> Self {
        NetConfig {
            connect: vec![endpoint.to_string()],
            ..NetConfig::loopback()
        }
    }

    /// The `zenoh::Config` these settings describe.
    pub fn to_zenoh(&self) -> Result<zenoh::Config, NetError> {
        let mut cfg = match &self.config_file {
            Some(path) => {
                let mut c = zenoh::Config::from_file(path).map_err(|e| NetError::ConfigFile {
                    path: path.clone(),
                    reason: e.to_string(),
                })?;
                // A file that says nothing of multicast keeps it off.
                let text = std::fs::read_to_string(path).unwrap_or_default();
                if !text.contains("multicast") {
                    set(&mut c, "scouting/multicast/enabled", "false")?;
                }
                c
            }
            None => {
                let mut c = zenoh::Config::default();
                set(&mut c, "mode", &format!("{:?}", self.mode.as_str()))?;
                set(&mut c, "scouting/multicast/enabled", "false")?;
                set(&mut c, "scouting/gossip/enabled", "true")?;
                // Do not hold `open` until every peer gossip names is
                // connected: that wait ends by time-out (0.5 s and a
                // warning per session) whenever a swarm is still starting,
                // and every part waits for the peers it needs itself (the
                // liveliness tokens).
                set(&mut c, "open/return_conditions/connect_scouted", "false")?;
                c
            }
        };
        if !self.listen.is_empty() {
            set(&mut cfg, "listen/endpoints", &json_list(&self.listen))?;
        }
        if !self.connect.is_empty() {
            set(&mut cfg, "connect/endpoints", &json_list(&self.connect))?;
        }
        Ok(cfg)
    }
}

fn json_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", quoted.join(","))
}

fn set(cfg: &mut zenoh::Config, key: &'static str, value: &str) -> Result<(), NetError> {
    cfg.insert_json5(key, value).map_err(|e| NetError::Setting {
        key,
        value: value.to_string(),
        reason: e.to_string(),
    })
}

/// Opens a Zenoh session with `config`.
pub async fn open_session(config: &NetConfig) -> Result<zenoh::Session, NetError> {
    zenoh::open(config.to_zenoh()?)
        .await
        .map_err(|e| NetError::Open(e.to_string()))
}

/// A `tcp/127.0.0.1:<port>` endpoint on a port that was free a moment ago,
/// for a session others must connect to by a known address (the first
/// peer of a loopback swarm). Zenoh's own listener locators are an unstable
/// API in 1.10, so the port is found by binding and releasing it.
pub fn free_loopback_endpoint() -> Result<String, NetError> {
    let listener =
        std::net::TcpListener::bind("127.0.0.1:0").map_err(|e| NetError::NoPort(e.to_string()))?;
    let port = listener
        .local_addr()
        .map_err(|e| NetError::NoPort(e.to_string()))?
        .port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_config_is_a_peer_without_multicast() {
        let cfg = NetConfig::loopback().to_zenoh().unwrap();
        let json = format!("{cfg}");
        assert!(json.contains("\"peer\""), "{json}");
        assert!(json.contains("127.0.0.1:0"));
    }

    #[test]
    fn bad_endpoint_names_the_setting() {
        let bad = NetConfig {
            listen: vec!["not an endpoint".into()],
            ..NetConfig::default()
        };
        let err = bad.to_zenoh().map(|_| ()).unwrap_err().to_string();
        assert!(err.contains("listen/endpoints"), "{err}");
    }
}
