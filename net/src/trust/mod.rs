//! Trust in the open mode: who may speak for a key (issue 12's defence in
//! depth; secure mode adds TLS and access control on top).
//!
//! Zenoh 1.10 tells a subscriber nothing it can trust about a sample's
//! sender (`source_info` is unstable and written by the sender itself), so
//! Baton proves it in the message:
//!
//! - every world and agent-host session makes an X25519 key pair when it
//!   starts and ends its `alive` tokens in the public key
//!   (`baton/S/alive/agent/3/<64 hex>`, [`wire::Keys::alive_with_key`]);
//! - the first live token of a part binds it to that key: an agent is
//!   spoken for by the session whose token for it was seen first, the
//!   world by the world's. A token of the same part with another key is
//!   refused and its coming and going ignored (a rogue cannot make an
//!   agent look lost); when the bound token goes, the binding goes with it,
//!   so a restarted part binds its new key;
//! - every message a bound session puts carries an attachment ([`tag`])
//!   with its public key and, for each session it knows (itself included),
//!   a 128-bit HMAC-SHA256 tag under the key the two share by X25519;
//! - a receiver takes `agent/K/*` only from agent K's session, `world/*`
//!   only from the world's, `events` from any bound session, and only
//!   with its own tag verifying. Anything else is refused by source
//!   ([`Refusal`], counted as [`wire::DropReason::RefusedSource`]).
//!
//! What it does not cover: a rogue that is on the network before a part
//! declares its token takes that part's name (trust on first use: secure
//! mode's certificates close that); ready tokens and the world's plan are
//! not tagged; replays of a part's own earlier messages are left to the
//! receivers' tick and `seq` checks. Viz bridges and monitors do not check
//! tags. The in-process transport has no wire and no tags.

pub mod party;
pub mod tag;

pub use party::Party;

use aws_lc_rs::agreement::{self, PrivateKey, UnparsedPublicKey, X25519};
use aws_lc_rs::{hmac, rand};
use std::collections::BTreeMap;
use wire::{Keys, Role, Topic};

/// Why a message was refused by source.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// No attachment, or not one of ours.
    Unsigned,
    /// Signed by a session that does not speak for the key (or the key
    /// has no owner yet).
    NotOwner,
    /// The sender did not tag it for this session.
    NotForUs,
    /// The tag does not verify: forged or altered.
    BadTag,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Refusal::Unsigned => "no trust attachment",
            Refusal::NotOwner => "sent by a session that does not own the key",
            Refusal::NotForUs => "no tag for this session",
            Refusal::BadTag => "a tag that does not verify",
        })
    }
}

/// Refusals by kind, and tokens refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct TrustCounters {
    pub unsigned: u64,
    pub not_owner: u64,
    pub not_for_us: u64,
    pub bad_tag: u64,
    /// `alive` tokens of a bound part with another key, or of a world or
    /// agent without a key.
    pub tokens_refused: u64,
}

impl TrustCounters {
    /// Messages refused, all kinds.
    pub fn messages_refused(&self) -> u64 {
        self.unsigned + self.not_owner + self.not_for_us + self.bad_tag
    }

    /// Adds another session's counters.
    pub fn merge(&mut self, other: &TrustCounters) {
        self.unsigned += other.unsigned;
        self.not_owner += other.not_owner;
        self.not_for_us += other.not_for_us;
        self.bad_tag += other.bad_tag;
        self.tokens_refused += other.tokens_refused;
    }

    /// One line: `12 messages (3 unsigned, 9 from another session's key,
    /// 0 not tagged for this one, 0 bad tags), 2 tokens`.
    pub fn summary(&self) -> String {
        format!(
            "{} messages ({} unsigned, {} from another session's key, {} not tagged for this one, \
             {} bad tags), {} tokens",
            self.messages_refused(),
            self.unsigned,
            self.not_owner,
            self.not_for_us,
            self.bad_tag,
            self.tokens_refused
        )
    }
}

/// Making a session's key pair failed (the system's random source).
#[derive(Debug, thiserror::Error)]
#[error("making the session's X25519 key pair failed")]
pub struct KeyPairError;

/// One session's key pair, the parts bound to keys, and the pair keys.
pub struct Trust {
    keys: Keys,
    secret: PrivateKey,
    public: [u8; 32],
    /// Which key speaks for each part.
    owners: BTreeMap<(Role, u32), [u8; 32]>,
    /// The MAC key shared with each bound session (ourselves included,
    /// under a random key of our own).
    pairs: BTreeMap<[u8; 32], hmac::Key>,
    counters: TrustCounters,
}

impl std::fmt::Debug for Trust {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trust")
            .field("owners", &self.owners.len())
            .field("counters", &self.counters)
            .finish()
    }
}

impl Trust {
    /// A new key pair for a session of swarm `keys`.
    pub fn new(keys: Keys) -> Result<Trust, KeyPairError> {
        let secret = PrivateKey::generate(&X25519).map_err(|_| KeyPairError)?;
        let public: [u8; 32] = secret
            .compute_public_key()
            .map_err(|_| KeyPairError)?
            .as_ref()
            .try_into()
            .map_err(|_| KeyPairError)?;
        let own = hmac::Key::generate(hmac::HMAC_SHA256, &rand::SystemRandom::new())
            .map_err(|_| KeyPairError)?;
        Ok(Trust {
            keys,
            secret,
            public,
            owners: BTreeMap::new(),
            pairs: BTreeMap::from([(public, own)]),
            counters: TrustCounters::default(),
        })
    }

    /// This session's public key.
    pub fn public_key(&self) -> &[u8; 32] {
        &self.public
    }

    /// The `alive` token this session declares for part `(role, id)`.
    pub fn token(&self, role: Role, id: u32) -> String {
        self.keys.alive_with_key(role, id, &self.public)
    }

    /// The key part `(role, id)` is bound to, if any.
    pub fn owner(&self, role: Role, id: u32) -> Option<&[u8; 32]> {
        self.owners.get(&(role, id))
    }

    /// The counters so far.
    pub fn counters(&self) -> TrustCounters {
        self.counters
    }

    /// A liveliness sample on `key` (`appeared`: put, else delete). Answers
    /// the part it is about, or `None` when the token is not to be acted
    /// on (refused, or not an `alive` token). Viz tokens pass unbound.
    pub fn on_token(&mut self, key: &str, appeared: bool) -> Option<(Role, u32)> {
        let Some(Topic::Alive(role, id)) = self.keys.parse(key) else {
            return None;
        };
        if role == Role::Viz {
            return Some((role, id));
        }
        let Some(public) = self.keys.alive_public_key(key) else {
            self.refuse_token(key, "it carries no key");
            return None;
        };
        match (self.owners.get(&(role, id)), appeared) {
            (Some(bound), _) if *bound != public => {
                self.refuse_token(key, "the part is bound to another key");
                None
            }
            (Some(_), true) => Some((role, id)),
            (Some(_), false) => {
                self.owners.remove(&(role, id));
                if public != self.public && !self.owners.values().any(|k| *k == public) {
                    self.pairs.remove(&public);
                }
                Some((role, id))
            }
            (None, true) => {
                if !self.pairs.contains_key(&public) {
                    let Some(pair) = self.agree(&public) else {
                        self.refuse_token(key, "its key is not an X25519 public key");
                        return None;
                    };
                    self.pairs.insert(public, pair);
                }
                self.owners.insert((role, id), public);
                Some((role, id))
            }
            // A token that goes without having been bound: nothing to act on.
            (None, false) => None,
        }
    }

    fn agree(&self, peer: &[u8; 32]) -> Option<hmac::Key> {
        let peer_key = UnparsedPublicKey::new(&X25519, peer);
        agreement::agree(&self.secret, peer_key, (), |shared| {
            Ok(tag::pair_key(shared, &self.public, peer))
        })
        .ok()
    }

    fn refuse_token(&mut self, key: &str, why: &str) {
        self.counters.tokens_refused += 1;
        let n = self.counters.tokens_refused;
        if n == 1 {
            tracing::warn!(target: "baton::trust", "refused token {key}: {why} (further refusals at debug)");
        } else {
            tracing::debug!(target: "baton::trust", "refused token {key}: {why}");
        }
    }

    /// The attachment for a message put on `key`: tags for every bound
    /// session and this one.
    pub fn attachment(&self, key: &str, payload: &[u8]) -> Vec<u8> {
        let digest = tag::message_digest(key, payload);
        tag::write(&self.public, &digest, self.pairs.iter())
    }

    /// Whether a message on `key` was sent by the session that owns the
    /// key, for this session; counts the refusal if not.
    pub fn check(
        &mut self,
        key: &str,
        payload: &[u8],
        attachment: Option<&[u8]>,
    ) -> Result<(), Refusal> {
        let verdict = self.verdict(key, payload, attachment);
        if let Err(refusal) = verdict {
            let c = &mut self.counters;
            let counter = match refusal {
                Refusal::Unsigned => &mut c.unsigned,
                Refusal::NotOwner => &mut c.not_owner,
                Refusal::NotForUs => &mut c.not_for_us,
                Refusal::BadTag => &mut c.bad_tag,
            };
            *counter += 1;
            if c.messages_refused() == 1 {
                tracing::warn!(target: "baton::trust", "refused a message on {key}: {refusal} (further refusals counted)");
            } else {
                tracing::debug!(target: "baton::trust", "refused a message on {key}: {refusal}");
            }
        }
        verdict
    }

    fn verdict(&self, key: &str, payload: &[u8], attachment: Option<&[u8]>) -> Result<(), Refusal> {
        let a = attachment
            .and_then(tag::Attachment::read)
            .ok_or(Refusal::Unsigned)?;
        let owns = |part: (Role, u32)| self.owners.get(&part) == Some(&a.sender);
        let owned = match self.keys.parse(key) {
            Some(Topic::AgentState(id) | Topic::AgentCmd(id) | Topic::AgentTelemetry(id)) => {
                owns((Role::Agent, id.0))
            }
            Some(Topic::WorldTick) => owns((Role::World, 0)),
            Some(Topic::Events) => self.owners.values().any(|k| *k == a.sender),
            _ => false,
        };
        if !owned {
            return Err(Refusal::NotOwner);
        }
        let pair = self.pairs.get(&a.sender).ok_or(Refusal::NotOwner)?;
        let digest = tag::message_digest(key, payload);
        match a.verify(&self.public, pair, &digest) {
            None => Err(Refusal::NotForUs),
            Some(false) => Err(Refusal::BadTag),
            Some(true) => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests;
