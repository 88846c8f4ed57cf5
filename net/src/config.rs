//! Session configuration: explicit endpoints, gossip on, multicast off,
//! and the rule for which mode a part takes (docs/deploy.md).

use crate::secure::{Secure, SecureError};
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
    #[error("secure mode: {0}")]
    Secure(#[from] SecureError),
    #[error(
        "secure mode: endpoint {endpoint} (--{flag}) is not QUIC; write it quic/{rest} \
         (every link of a secure swarm is mutual TLS inside QUIC; Zenoh 1.10's tls/ \
         link drops under load, docs/security.md)"
    )]
    NotQuic {
        flag: &'static str,
        endpoint: String,
        rest: String,
    },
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

impl std::str::FromStr for SessionMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "peer" => Ok(SessionMode::Peer),
            "client" => Ok(SessionMode::Client),
            "router" => Ok(SessionMode::Router),
            other => Err(format!(
                "unknown zenoh mode {other:?} (expected peer, client or router)"
            )),
        }
    }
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
    /// Secure mode (mutual TLS, access control): the certificates' folder
    /// and who this part is; `None` for the open mode.
    pub secure: Option<Secure>,
}

/// How long a Zenoh link may stay silent before the other side counts it
/// as gone (Zenoh's `transport/link/tx/lease`, 10 s by default): with
/// keep-alives every quarter of it, a host whose link is cut is noticed
/// (its liveliness tokens vanish) within this bound.
pub const LEASE_MS: u64 = 3000;

/// Keep-alives per lease on an idle link (Zenoh's `transport/link/tx/keep_alive`,
/// 4 by default). Closing a link whose peer is unreachable waits up to
/// one keep-alive period to flush what is queued (zenoh-transport 1.10's
/// `write_loop` drain), and only then are the peer's liveliness tokens
/// undeclared: a cut-off host is noticed at the lease plus that period,
/// measured 3.75 s after the cut with 4 (one period 0.75 s), 3.3 s with
/// 10. A keep-alive goes out only on a link that sent nothing else for
/// that long.
pub const KEEP_ALIVES: u64 = 10;

/// How long a client keeps trying to reach the router or world it
/// connects to at start (Zenoh's `connect/timeout_ms`; its default for
/// clients is 0: one try).
pub const CLIENT_CONNECT_MS: u64 = 60_000;

impl NetConfig {
    /// The mode of a part that was not told one: a part that only connects
    /// (no endpoint of its own to listen on) is a **client** of the router
    /// or world it connects to, which forwards for it, so it works from any
    /// host that can reach that one address; a part that listens is a
    /// **peer** (others connect to it, and peers that gossip about each
    /// other connect directly: then every listening address must be
    /// reachable from every host).
    pub fn default_mode(listen: &[String], connect: &[String]) -> SessionMode {
        if listen.is_empty() && !connect.is_empty() {
            SessionMode::Client
        } else {
            SessionMode::Peer
        }
    }

    /// The link protocol of this part's endpoints: `quic` in secure mode
    /// (TLS 1.3 inside QUIC; why not `tls`: [`crate::secure`]), else `tcp`.
    pub fn scheme(&self) -> &'static str {
        scheme_of(self.secure.is_some())
    }

    /// The same settings in secure mode as `secure` (endpoints untouched).
    pub fn with_secure(mut self, secure: Option<Secure>) -> Self {
        self.secure = secure;
        self
    }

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

    /// A client of the router (or peer) at `endpoint`: it listens
    /// nowhere and talks only through that one.
    pub fn client_of(endpoint: &str) -> Self {
        NetConfig {
            mode: SessionMode::Client,
            connect: vec![endpoint.to_string()],
            ..NetConfig::default()
        }
    }

    /// The `zenoh::Config` these settings describe.
    pub fn to_zenoh(&self) -> Result<zenoh::Config, NetError> {
        let mut cfg = match &self.config_file {
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| NetError::ConfigFile {
                    path: path.clone(),
                    reason: e.to_string(),
                })?;
                self.file_text_to_zenoh(&text)
                    .map_err(|reason| NetError::ConfigFile {
                        path: path.clone(),
                        reason,
                    })?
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
                set(&mut c, "transport/link/tx/lease", &LEASE_MS.to_string())?;
                set(
                    &mut c,
                    "transport/link/tx/keep_alive",
                    &KEEP_ALIVES.to_string(),
                )?;
                if self.mode == SessionMode::Client {
                    // Zenoh's clients give up at once when the router is
                    // not (yet) there; a part started before its router
                    // (compose, systemd) keeps trying for this long.
                    set(&mut c, "connect/timeout_ms", &CLIENT_CONNECT_MS.to_string())?;
                }
                c
            }
        };
        if let Some(secure) = &self.secure {
            for (flag, list) in [("listen", &self.listen), ("connect", &self.connect)] {
                for ep in list {
                    let rest = ep.strip_prefix("tcp/").or_else(|| ep.strip_prefix("tls/"));
                    if let Some(rest) = rest {
                        return Err(NetError::NotQuic {
                            flag,
                            endpoint: ep.clone(),
                            rest: rest.to_string(),
                        });
                    }
                }
            }
            for (key, value) in secure.settings()? {
                set(&mut cfg, key, &value)?;
            }
        }
        if !self.listen.is_empty() {
            set(&mut cfg, "listen/endpoints", &json_list(&self.listen))?;
        }
        if !self.connect.is_empty() {
            set(&mut cfg, "connect/endpoints", &json_list(&self.connect))?;
        }
        Ok(cfg)
    }
}

impl NetConfig {
    /// The Zenoh config of a config file's text (JSON5): Zenoh's own
    /// parser, then multicast scouting off unless the text names it and
    /// this config's mode unless the text names one. `Err` says what is
    /// wrong (the caller adds the file's name). Fuzzed (`tests/fuzz`).
    pub fn file_text_to_zenoh(&self, text: &str) -> Result<zenoh::Config, String> {
        let mut c = zenoh::Config::from_json5(text).map_err(|e| e.to_string())?;
        let setting = |e: NetError| e.to_string();
        if !text.contains("multicast") {
            set(&mut c, "scouting/multicast/enabled", "false").map_err(setting)?;
        }
        if !text.contains("mode") {
            set(&mut c, "mode", &format!("{:?}", self.mode.as_str())).map_err(setting)?;
        }
        Ok(c)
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

/// The link protocol of a secure (`quic`) or open (`tcp`) part.
pub fn scheme_of(secure: bool) -> &'static str {
    if secure { "quic" } else { "tcp" }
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
    free_loopback_endpoint_for("tcp")
}

/// [`free_loopback_endpoint`] for link protocol `scheme` (`tcp`, `tls` or
/// `quic`, [`NetConfig::scheme`]).
pub fn free_loopback_endpoint_for(scheme: &str) -> Result<String, NetError> {
    let addr = "127.0.0.1:0"
        .parse()
        .map_err(|_| NetError::NoPort(String::new()))?;
    let port = free_port(scheme, addr).map_err(|e| NetError::NoPort(e.to_string()))?;
    Ok(format!("{scheme}/127.0.0.1:{port}"))
}

/// A port of `addr`'s host free a moment ago, for `scheme`'s socket kind
/// (UDP for `quic`, else TCP).
fn free_port(scheme: &str, addr: std::net::SocketAddr) -> std::io::Result<u16> {
    Ok(if scheme == "quic" {
        std::net::UdpSocket::bind(addr)?.local_addr()?.port()
    } else {
        std::net::TcpListener::bind(addr)?.local_addr()?.port()
    })
}

/// `endpoint` with a concrete port: `tcp/HOST:0` becomes `tcp/HOST:<a
/// port free a moment ago>` (so it can be announced); others unchanged.
/// Zenoh's own listener locators are an unstable API in 1.10.
pub fn concrete_endpoint(endpoint: &str) -> Result<String, NetError> {
    let Some((addr, None)) = socket_of(endpoint) else {
        return Ok(endpoint.to_string());
    };
    if addr.port() != 0 {
        return Ok(endpoint.to_string());
    }
    let (proto, _) = endpoint.split_once('/').unwrap_or(("tcp", ""));
    let port = free_port(proto, addr).map_err(|e| NetError::NoPort(format!("{endpoint}: {e}")))?;
    let mut bound = addr;
    bound.set_port(port);
    Ok(format!("{proto}/{bound}"))
}

/// The endpoints others can use to reach a session listening on
/// `endpoint`: itself, or for an unspecified address (`0.0.0.0`, `[::]`)
/// the same port on every address of this host's interfaces that are up
/// (loopback last).
pub fn reachable(endpoint: &str) -> Vec<String> {
    let Some((addr, None)) = socket_of(endpoint) else {
        return vec![endpoint.to_string()];
    };
    if !addr.ip().is_unspecified() {
        return vec![endpoint.to_string()];
    }
    let (proto, _) = endpoint.split_once('/').unwrap_or(("tcp", ""));
    let mut ips: Vec<std::net::IpAddr> = pnet_datalink::interfaces()
        .into_iter()
        .filter(|i| i.is_up())
        .flat_map(|i| i.ips.into_iter().map(|n| n.ip()))
        .filter(|ip| ip.is_ipv4() == addr.is_ipv4())
        .filter(
            |ip| !matches!(ip, std::net::IpAddr::V6(v6) if (v6.segments()[0] & 0xffc0) == 0xfe80),
        )
        .collect();
    ips.sort_by_key(|ip| ip.is_loopback());
    ips.dedup();
    let port = addr.port();
    ips.into_iter()
        .map(|ip| format!("{proto}/{}", std::net::SocketAddr::new(ip, port)))
        .collect()
}

/// The socket address of a `tcp/…` or `tls/…` endpoint with a numeric
/// address (and its `?…`/`#…` tail), `None` for anything else.
fn socket_of(endpoint: &str) -> Option<(std::net::SocketAddr, Option<&str>)> {
    let (proto, rest) = endpoint.split_once('/')?;
    if !matches!(proto, "tcp" | "tls" | "udp" | "quic") {
        return None;
    }
    let (addr, tail) = match rest.find(['?', '#']) {
        Some(i) => (&rest[..i], Some(&rest[i..])),
        None => (rest, None),
    };
    let addr = addr.parse().ok()?;
    Some((addr, tail.filter(|t| !t.is_empty())))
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
    fn a_part_that_only_connects_is_a_client() {
        let ep = vec!["tcp/10.0.0.1:7447".to_string()];
        assert_eq!(NetConfig::default_mode(&[], &ep), SessionMode::Client);
        assert_eq!(NetConfig::default_mode(&ep, &ep), SessionMode::Peer);
        assert_eq!(NetConfig::default_mode(&[], &[]), SessionMode::Peer);
        assert_eq!("client".parse(), Ok(SessionMode::Client));
        assert!(
            "server"
                .parse::<SessionMode>()
                .unwrap_err()
                .contains("server")
        );
    }

    #[test]
    fn endpoints_are_made_announceable() {
        let ep = concrete_endpoint("tcp/127.0.0.1:0").unwrap();
        assert!(
            ep.starts_with("tcp/127.0.0.1:") && !ep.ends_with(":0"),
            "{ep}"
        );
        assert_eq!(
            concrete_endpoint("tcp/127.0.0.1:7447").unwrap(),
            "tcp/127.0.0.1:7447"
        );
        assert_eq!(reachable("tcp/10.1.2.3:7447"), vec!["tcp/10.1.2.3:7447"]);
        let all = reachable("tcp/0.0.0.0:7447");
        assert!(all.contains(&"tcp/127.0.0.1:7447".to_string()), "{all:?}");
        assert!(
            all.iter()
                .all(|e| e.ends_with(":7447") && !e.contains("0.0.0.0"))
        );
        // Names are left to Zenoh to resolve.
        assert_eq!(reachable("tcp/router:7447"), vec!["tcp/router:7447"]);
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
