//! [`Party`]: a session that speaks for parts with a [`Trust`] kept up to
//! date by its own liveliness subscriber: for programs that stand in for a
//! world or an agent (tests, tools) without the world node's or the agent
//! host's loop.

use super::{Refusal, Trust};
use crate::codec::{attachment_of, encoding_of, put_bytes};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;
use tokio::sync::watch;
use wire::{Keys, Role, WireMessage};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Subscriber;
use zenoh::sample::{Sample, SampleKind};

/// A session's trust and the subscriber that binds the others' tokens
/// (see the [module docs](self)).
pub struct Party {
    session: zenoh::Session,
    trust: Arc<Mutex<Trust>>,
    /// Bumped after every token handled.
    heard: watch::Receiver<u64>,
    _alive: Subscriber<()>,
}

impl Party {
    /// Makes a key pair and binds every `alive` token already there or to
    /// come.
    pub async fn join(session: &zenoh::Session, keys: &Keys) -> Result<Party, String> {
        let trust = Arc::new(Mutex::new(
            Trust::new(keys.clone()).map_err(|e| e.to_string())?,
        ));
        let t = trust.clone();
        let (tell, heard) = watch::channel(0u64);
        let alive = session
            .liveliness()
            .declare_subscriber(keys.all_alive())
            .history(true)
            .callback(move |s: Sample| {
                let appeared = s.kind() == SampleKind::Put;
                lock(&t).on_token(s.key_expr().as_str(), appeared);
                tell.send_modify(|n| *n += 1);
            })
            .await
            .map_err(|e| format!("subscribing to liveliness: {e}"))?;
        Ok(Party {
            session: session.clone(),
            trust,
            heard,
            _alive: alive,
        })
    }

    /// Waits until part `(role, id)` is bound to a key, at most `timeout`;
    /// whether it is.
    pub async fn wait_bound(&self, role: Role, id: u32, timeout: Duration) -> bool {
        let mut heard = self.heard.clone();
        let bound = heard.wait_for(|_| lock(&self.trust).owner(role, id).is_some());
        matches!(tokio::time::timeout(timeout, bound).await, Ok(Ok(_)))
    }

    /// Declares this session's `alive` token for `(role, id)`; the part is
    /// there as long as the token is held.
    pub async fn declare(&self, role: Role, id: u32) -> Result<LivelinessToken, String> {
        let key = lock(&self.trust).token(role, id);
        self.session
            .liveliness()
            .declare_token(&key)
            .await
            .map_err(|e| format!("declaring {key}: {e}"))
    }

    /// Puts `message` on `key` with this session's tags.
    pub async fn put<M: WireMessage>(&self, key: &str, message: &M) -> Result<(), String> {
        self.put_raw(key, message.encode(), encoding_of::<M>())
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
        let attachment = lock(&self.trust).attachment(key, &payload);
        put_bytes(&self.session, key, payload, encoding, Some(attachment)).await
    }

    /// Whether `sample` came from the session that owns its key.
    pub fn check(&self, sample: &Sample) -> Result<(), Refusal> {
        let payload = sample.payload().to_bytes();
        let attachment = attachment_of(sample);
        lock(&self.trust).check(sample.key_expr().as_str(), &payload, attachment.as_deref())
    }

    /// This session's public key.
    pub fn public_key(&self) -> [u8; 32] {
        *lock(&self.trust).public_key()
    }
}

fn lock(trust: &Mutex<Trust>) -> std::sync::MutexGuard<'_, Trust> {
    trust.lock().unwrap_or_else(PoisonError::into_inner)
}
