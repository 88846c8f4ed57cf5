//! Secure mode: mutual TLS on every link and access control by
//! certificate (docs/security.md).
//!
//! A part started with `--secure DIR` ([`Secure`]) listens and connects
//! on `quic/` endpoints only (TLS 1.3 inside QUIC), presents
//! `DIR/<name>.pem` (its [`Identity`]) to whoever it links with, accepts
//! only peers whose certificate `DIR/ca.pem` signed (`enable_mtls`), and
//! enforces `DIR/access.json5` on what arrives from each link (who may
//! publish what, [`access`]). So a process without a certificate cannot
//! link at all (its handshake is refused, and the listening part logs
//! it), and one holding agent 2's certificate cannot publish agent 3's
//! commands or states: the first session its messages reach drops them.
//!
//! Why QUIC and not Zenoh's `tls/` link: in zenoh-link-tls 1.10.2 a link's
//! reader and writer share one rustls stream through an `UnsafeCell`
//! (`LinkUnicastTls::get_mut_socket`), each under its own mutex, so they
//! run concurrently on the same connection state. rustls's
//! `process_new_packets` parks that state as `Err(HandshakeNotComplete)`
//! while it decrypts, and a write landing meanwhile fails with "handshake
//! not complete": the link closes and the part's liveliness tokens go.
//! Under the lockstep's duplex traffic that happened every few seconds
//! (robotarium-5 over `tls/`: an agent lost every ~6 s of wall time,
//! deadline steps); `tests/secure.rs` keeps a duplex load test on `tls/`
//! that shows it. QUIC links (zenoh-link-quic, quinn) keep send and
//! receive streams apart and take the same certificates, the same
//! `transport/link/tls` settings and the same common-name access control.
//!
//! Server names are not checked on connect (`verify_name_on_connect`
//! off): robots are reached by addresses that change, the CA is the
//! swarm's own, and who a part is comes from its certificate's common
//! name, which the access control checks.
//!
//! A secure swarm has one hub: a router (or in `baton run`, a router
//! session) whose clients are the world, the agents and the bridges.
//! Peers pass on declarations and samples they heard from other peers, so
//! a check by the common name of the link a message came on is only
//! sound when every link ends at the hub.
//!
//! # Layout
//! - this file: [`Identity`], [`Secure`] (the files a part uses and the
//!   Zenoh settings they become), [`SecureError`].
//! - [`certs`]: `baton certs` ([`certs::issue`]).
//! - [`access`]: the access-control rules.

pub mod access;
pub mod certs;

use mission_kit::AgentId;
use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The CA certificate's file in a secure folder.
pub const CA_CERT: &str = "ca.pem";
/// The CA's private key (stays where certificates are made).
pub const CA_KEY: &str = "ca.key";
/// The access-control rules every part enforces.
pub const ACCESS_FILE: &str = "access.json5";

/// Who a part is in a secure swarm: the common name of its certificate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Identity {
    Router,
    World,
    /// Every viz bridge (they may only listen).
    Viz,
    Agent(AgentId),
}

impl Identity {
    /// `router`, `world`, `viz` or `agent-K`: the certificate's common
    /// name and the stem of its files.
    pub fn name(&self) -> String {
        match self {
            Identity::Router => "router".into(),
            Identity::World => "world".into(),
            Identity::Viz => "viz".into(),
            Identity::Agent(id) => format!("agent-{}", id.0),
        }
    }

    /// The certificate and private key files of this part in `dir`.
    pub fn files(&self, dir: &Path) -> (PathBuf, PathBuf) {
        let name = self.name();
        (
            dir.join(format!("{name}.pem")),
            dir.join(format!("{name}.key")),
        )
    }
}

impl fmt::Display for Identity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl std::str::FromStr for Identity {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "router" => Ok(Identity::Router),
            "world" => Ok(Identity::World),
            "viz" => Ok(Identity::Viz),
            other => other
                .strip_prefix("agent-")
                .and_then(|n| n.parse::<u32>().ok())
                .filter(|n| other == format!("agent-{n}"))
                .map(|n| Identity::Agent(AgentId(n)))
                .ok_or_else(|| format!("{other:?} is not a part (router, world, viz or agent-K)")),
        }
    }
}

/// Why secure mode could not be set up; each names the file at fault.
#[derive(Debug, Error)]
pub enum SecureError {
    #[error("{path}: {reason}")]
    Io { path: PathBuf, reason: String },
    #[error("{path}: {reason}")]
    Bad { path: PathBuf, reason: String },
    #[error("{path} is missing: {what} (make it with `baton certs {dir} {hint}`)")]
    Missing {
        path: PathBuf,
        what: String,
        dir: String,
        hint: String,
    },
    #[error("certificates: {what}: {reason}")]
    Rcgen { what: &'static str, reason: String },
}

impl SecureError {
    fn io(path: &Path, e: std::io::Error) -> SecureError {
        SecureError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        }
    }

    fn rcgen(what: &'static str) -> impl Fn(rcgen::Error) -> SecureError {
        move |e| SecureError::Rcgen {
            what,
            reason: e.to_string(),
        }
    }
}

/// A part's secure settings: the folder `baton certs` wrote and who the
/// part is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Secure {
    pub dir: PathBuf,
    pub identity: Identity,
}

impl Secure {
    pub fn new(dir: impl Into<PathBuf>, identity: Identity) -> Secure {
        Secure {
            dir: dir.into(),
            identity,
        }
    }

    /// The same folder for another part (a host of several agents opens
    /// one session per agent, each with its own certificate).
    pub fn as_part(&self, identity: Identity) -> Secure {
        Secure::new(self.dir.clone(), identity)
    }

    /// The Zenoh settings (key, JSON5 value) of this part: TLS with client
    /// authentication from its files, and the access control. Every file
    /// is checked to exist first, so a missing one is named here and not
    /// by a TLS error later.
    pub fn settings(&self) -> Result<Vec<(&'static str, String)>, SecureError> {
        let ca = self.dir.join(CA_CERT);
        let (cert, key) = self.identity.files(&self.dir);
        let access = self.dir.join(ACCESS_FILE);
        let hint = match self.identity {
            Identity::Agent(id) => format!("--agents {}", id.0),
            _ => "--agents …".to_string(),
        };
        for (path, what) in [
            (&ca, "the swarm's CA certificate".to_string()),
            (&cert, format!("{}'s certificate", self.identity)),
            (&key, format!("{}'s private key", self.identity)),
            (&access, "the access-control rules".to_string()),
        ] {
            if !path.is_file() {
                return Err(SecureError::Missing {
                    path: path.clone(),
                    what,
                    dir: self.dir.display().to_string(),
                    hint: hint.clone(),
                });
            }
        }
        let rules = std::fs::read_to_string(&access).map_err(|e| SecureError::io(&access, e))?;
        let quoted = |p: &Path| format!("{:?}", p.display().to_string());
        Ok(vec![
            ("transport/link/tls/root_ca_certificate", quoted(&ca)),
            ("transport/link/tls/listen_certificate", quoted(&cert)),
            ("transport/link/tls/listen_private_key", quoted(&key)),
            ("transport/link/tls/connect_certificate", quoted(&cert)),
            ("transport/link/tls/connect_private_key", quoted(&key)),
            ("transport/link/tls/enable_mtls", "true".into()),
            ("transport/link/tls/verify_name_on_connect", "false".into()),
            ("access_control", rules),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_round_trip_through_their_names() {
        for who in [
            Identity::Router,
            Identity::World,
            Identity::Viz,
            Identity::Agent(AgentId(12)),
        ] {
            assert_eq!(who.name().parse::<Identity>(), Ok(who));
        }
        for bad in ["agent-07", "agent-", "agent-x", "robot-1", ""] {
            assert!(bad.parse::<Identity>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_missing_file_is_named_with_the_command_that_makes_it() {
        let dir = std::env::temp_dir().join(format!("baton-secure-missing-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        certs::issue(&dir, &[AgentId(1)], false).unwrap();
        let e = Secure::new(&dir, Identity::Agent(AgentId(4)))
            .settings()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("agent-4.pem is missing: agent-4's certificate") && e.contains("--agents 4"),
            "{e}"
        );
        assert!(
            Secure::new(&dir, Identity::Agent(AgentId(1)))
                .settings()
                .is_ok()
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
