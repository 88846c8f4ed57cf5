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
//!   agent look lost); when the bound token goes, the binding stays for
//!   what is still in flight (a world's last tick) until another key's
//!   token for the part appears, so a restarted part binds its new key;
//! - every message a bound session puts carries an attachment ([`tag`])
//!   with its public key and, for each session it knows (itself included),
//!   a 128-bit HMAC-SHA256 tag under the key the two share by X25519;
//! - a receiver takes `agent/K/*` only from agent K's session, `world/*`
//!   only from the world's, `events` from any bound session, and only
//!   with its own tag verifying. Anything else is refused by source
//!   ([`Refusal`], counted as [`wire::DropReason::RefusedSource`]). The
//!   check runs in Zenoh's callbacks, before the part's queue ([`Gate`]).
//!
//! What it does not cover: a rogue that is on the network before a part
//! declares its token takes that part's name (trust on first use: secure
//! mode's certificates close that); ready tokens and the world's plan are
//! not tagged; replays of a part's own earlier messages are left to the
//! receivers' tick and `seq` checks. Viz bridges and monitors do not check
//! tags. The in-process transport has no wire and no tags.

pub mod gate;
pub mod party;
pub mod tag;

pub use gate::Gate;
pub use party::Party;

use aws_lc_rs::agreement::{self, PrivateKey, UnparsedPublicKey, X25519};
use aws_lc_rs::{hmac, rand};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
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
    /// Trusted messages dropped because the receiver's inbox was full (a
    /// flood from a part's own session; see [`Gate`]).
    #[serde(default)]
    pub inbox_full: u64,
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
        self.inbox_full += other.inbox_full;
    }

    /// One line: `12 messages (3 unsigned, 9 from another session's key,
    /// 0 not tagged for this one, 0 bad tags), 2 tokens`.
    pub fn summary(&self) -> String {
        format!(
            "{} messages ({} unsigned, {} from another session's key, {} not tagged for this one, \
             {} bad tags), {} tokens; {} dropped at a full inbox",
            self.messages_refused(),
            self.unsigned,
            self.not_owner,
            self.not_for_us,
            self.bad_tag,
            self.tokens_refused,
            self.inbox_full
        )
    }
}

/// Making a session's key pair failed (the system's random source).
#[derive(Debug, thiserror::Error)]
#[error("making the session's X25519 key pair failed")]
pub struct KeyPairError;

/// [`TrustCounters`] kept with atomics, so that checks can run under a
/// shared lock (in Zenoh's callbacks, see [`Gate`]).
#[derive(Debug, Default)]
struct Tally {
    unsigned: AtomicU64,
    not_owner: AtomicU64,
    not_for_us: AtomicU64,
    bad_tag: AtomicU64,
    tokens_refused: AtomicU64,
}

impl Tally {
    fn snapshot(&self) -> TrustCounters {
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        TrustCounters {
            unsigned: get(&self.unsigned),
            not_owner: get(&self.not_owner),
            not_for_us: get(&self.not_for_us),
            bad_tag: get(&self.bad_tag),
            tokens_refused: get(&self.tokens_refused),
            inbox_full: 0,
        }
    }
}

/// The key a part is bound to, and whether its token is still there.
#[derive(Clone, Copy, Debug)]
struct Owner {
    key: [u8; 32],
    live: bool,
}

/// One session's key pair, the parts bound to keys, and the pair keys.
pub struct Trust {
    keys: Keys,
    secret: PrivateKey,
    public: [u8; 32],
    /// Which key speaks for each part.
    owners: BTreeMap<(Role, u32), Owner>,
    /// The MAC key shared with each bound session (ourselves included,
    /// under a random key of our own).
    pairs: BTreeMap<[u8; 32], hmac::Key>,
    tally: Tally,
}

impl std::fmt::Debug for Trust {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trust")
            .field("owners", &self.owners.len())
            .field("counters", &self.counters())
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
            tally: Tally::default(),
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

    /// Binds part `(role, id)` to this session's own key and answers the
    /// token to declare for it: a session hears its own messages (a host's
    /// co-hosted agents) before its own token comes back to it.
    pub fn claim(&mut self, role: Role, id: u32) -> String {
        let me = Owner {
            key: self.public,
            live: true,
        };
        self.owners.insert((role, id), me);
        self.token(role, id)
    }

    /// The key part `(role, id)` is bound to, if any.
    pub fn owner(&self, role: Role, id: u32) -> Option<&[u8; 32]> {
        self.owners.get(&(role, id)).map(|o| &o.key)
    }

    /// The counters so far.
    pub fn counters(&self) -> TrustCounters {
        self.tally.snapshot()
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
        let bound = self.owners.get(&(role, id)).copied();
        match (bound, appeared) {
            // Its own token, appearing again or going: when gone, the key
            // still speaks for what is in flight, and another may take it.
            (Some(b), live) if b.key == public => {
                self.owners.insert((role, id), Owner { key: public, live });
                Some((role, id))
            }
            (Some(b), _) if b.live => {
                self.refuse_token(key, "the part is bound to another key");
                None
            }
            // A token going that is not the bound one: nothing to act on.
            (_, false) => None,
            // Unbound, or its bound token is gone: this key takes it.
            (_, true) => {
                if !self.pairs.contains_key(&public) {
                    let Some(pair) = self.agree(&public) else {
                        self.refuse_token(key, "its key is not an X25519 public key");
                        return None;
                    };
                    self.pairs.insert(public, pair);
                }
                let live = true;
                self.owners.insert((role, id), Owner { key: public, live });
                Some((role, id))
            }
        }
    }

    fn agree(&self, peer: &[u8; 32]) -> Option<hmac::Key> {
        let peer_key = UnparsedPublicKey::new(&X25519, peer);
        agreement::agree(&self.secret, peer_key, (), |shared| {
            Ok(tag::pair_key(shared, &self.public, peer))
        })
        .ok()
    }

    fn refuse_token(&self, key: &str, why: &str) {
        let n = self.tally.tokens_refused.fetch_add(1, Ordering::Relaxed) + 1;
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
        &self,
        key: &str,
        payload: &[u8],
        attachment: Option<&[u8]>,
    ) -> Result<(), Refusal> {
        let verdict = self.verdict(key, payload, attachment);
        if let Err(refusal) = verdict {
            let t = &self.tally;
            let counter = match refusal {
                Refusal::Unsigned => &t.unsigned,
                Refusal::NotOwner => &t.not_owner,
                Refusal::NotForUs => &t.not_for_us,
                Refusal::BadTag => &t.bad_tag,
            };
            counter.fetch_add(1, Ordering::Relaxed);
            if self.counters().messages_refused() == 1 {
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
        let owns = |part: (Role, u32)| self.owners.get(&part).is_some_and(|o| o.key == a.sender);
        let owned = match self.keys.parse(key) {
            Some(Topic::AgentState(id) | Topic::AgentCmd(id) | Topic::AgentTelemetry(id)) => {
                owns((Role::Agent, id.0))
            }
            Some(Topic::WorldTick) => owns((Role::World, 0)),
            Some(Topic::Events) => self.owners.values().any(|o| o.key == a.sender),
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
