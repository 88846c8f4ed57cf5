//! [`Party`]: a session that speaks for parts with a [`Trust`] kept up to
//! date by its own liveliness subscriber: for programs that stand in for a
//! world or an agent (tests, tools) without the world node's or the agent
//! host's loop.

use super::{Gate, Refusal, Trust};
use crate::codec::Delivery;
use std::time::Duration;
use tokio::sync::watch;
use wire::{Keys, Role, WireMessage};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;

/// A session's trust and the subscriber that binds the others' tokens
/// (see the [module docs](self)).
pub struct Party {
    session: zenoh::Session,
    gate: Gate,
    /// Told after every token handled (what was handled is the gate's).
    heard: watch::Receiver<()>,
    _alive: Subscriber<()>,
}

impl Party {
    /// Makes a key pair and binds every `alive` token already there or to
    /// come.
    pub async fn join(session: &zenoh::Session, keys: &Keys) -> Result<Party, String> {
        let gate = Gate::new(Trust::new(keys.clone()).map_err(|e| e.to_string())?);
        let g = gate.clone();
        let (tell, heard) = watch::channel(());
        let alive = session
            .liveliness()
            .declare_subscriber(keys.all_alive())
            .history(true)
            .callback(move |s: Sample| {
                g.on_token(&s);
                tell.send_replace(());
            })
            .await
            .map_err(|e| format!("subscribing to liveliness: {e}"))?;
        Ok(Party {
            session: session.clone(),
            gate,
            heard,
            _alive: alive,
        })
    }

    /// Waits until part `(role, id)` is bound to a key, at most `timeout`;
    /// whether it is.
    pub async fn wait_bound(&self, role: Role, id: u32, timeout: Duration) -> bool {
        let mut heard = self.heard.clone();
        let bound = heard.wait_for(|_| self.gate.is_bound(role, id));
        matches!(tokio::time::timeout(timeout, bound).await, Ok(Ok(_)))
    }

    /// Declares this session's `alive` token for `(role, id)`; the part is
    /// there as long as the token is held.
    pub async fn declare(&self, role: Role, id: u32) -> Result<LivelinessToken, String> {
        let key = self.gate.claim(role, id);
        self.session
            .liveliness()
            .declare_token(&key)
            .await
            .map_err(|e| format!("declaring {key}: {e}"))
    }

    /// Puts `message` on `key` with this session's tags (as every message
    /// is needed: [`Delivery::Each`]).
    pub async fn put<M: WireMessage>(&self, key: &str, message: &M) -> Result<(), String> {
        (self.gate)
            .put(&self.session, key, message, Delivery::Each)
            .await
    }

    /// Puts any bytes on `key` with this session's tags (a trusted sender
    /// of a malformed payload).
    pub async fn put_raw(
        &self,
        key: &str,
        payload: Vec<u8>,
        encoding: zenoh::bytes::Encoding,
    ) -> Result<(), String> {
        self.gate
            .put_raw(&self.session, key, payload, encoding)
            .await
    }

    /// Whether `sample` came from the session that owns its key.
    pub fn check(&self, sample: &Sample) -> Result<(), Refusal> {
        self.gate.check(sample)
    }
}
