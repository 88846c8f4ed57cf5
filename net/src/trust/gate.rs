//! [`Gate`]: the trust check in front of a part's inbox.
//!
//! A world or agent host checks every sample in Zenoh's callback, before it
//! is queued: a refused one costs one HMAC and never reaches the part's
//! loop, so a flood of forgeries cannot pile up ahead of the real ticks and
//! states. What passes goes into a bounded queue ([`INBOX_CAPACITY`]); a
//! full queue (a flood from a part's own session) drops the sample and
//! counts it (`inbox_full`) instead of blocking Zenoh's receive thread,
//! which would stall every other sample on that link. Liveliness samples
//! bind and unbind keys here too, in the order Zenoh delivers them.

use super::{Refusal, Trust, TrustCounters};
use crate::codec::{Delivery, attachment_of, encoding_of, put_bytes};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, PoisonError, RwLock, RwLockReadGuard, RwLockWriteGuard};
use tokio::sync::mpsc;
use wire::{Role, WireMessage};
use zenoh::sample::{Sample, SampleKind};

/// Samples a part's loop may have waiting: far above a tick's worth (one
/// tick and one state per agent), far below what a flood fills.
pub const INBOX_CAPACITY: usize = 4096;

/// A session's [`Trust`], shared between its callbacks and its loop.
#[derive(Clone)]
pub struct Gate {
    trust: Arc<RwLock<Trust>>,
    full: Arc<AtomicU64>,
}

impl Gate {
    pub fn new(trust: Trust) -> Gate {
        Gate {
            trust: Arc::new(RwLock::new(trust)),
            full: Arc::new(AtomicU64::new(0)),
        }
    }

    fn read(&self) -> RwLockReadGuard<'_, Trust> {
        self.trust.read().unwrap_or_else(PoisonError::into_inner)
    }

    fn write(&self) -> RwLockWriteGuard<'_, Trust> {
        self.trust.write().unwrap_or_else(PoisonError::into_inner)
    }

    /// Binds `(role, id)` to this session's key; the `alive` token to
    /// declare for it ([`Trust::claim`]).
    pub fn claim(&self, role: Role, id: u32) -> String {
        self.write().claim(role, id)
    }

    /// Whether `(role, id)` is bound to a key.
    pub fn is_bound(&self, role: Role, id: u32) -> bool {
        self.read().owner(role, id).is_some()
    }

    /// A liveliness sample: binds or unbinds; the part to act on, if any
    /// ([`Trust::on_token`]).
    pub fn on_token(&self, sample: &Sample) -> Option<(Role, u32)> {
        let appeared = sample.kind() == SampleKind::Put;
        self.write().on_token(sample.key_expr().as_str(), appeared)
    }

    /// Whether `sample` came from the session that owns its key.
    pub fn check(&self, sample: &Sample) -> Result<(), Refusal> {
        let payload = sample.payload().to_bytes();
        let attachment = attachment_of(sample);
        (self.read()).check(sample.key_expr().as_str(), &payload, attachment.as_deref())
    }

    /// Checks `sample` and, if it is trusted, queues `item(sample)` on
    /// `inbox` without waiting; a full inbox drops it and counts it.
    pub fn admit<T>(
        &self,
        sample: &Sample,
        inbox: &mpsc::Sender<T>,
        item: impl FnOnce(&Sample) -> T,
    ) {
        if self.check(sample).is_ok()
            && let Err(mpsc::error::TrySendError::Full(_)) = inbox.try_send(item(sample))
        {
            let n = self.full.fetch_add(1, Ordering::Relaxed) + 1;
            if n == 1 {
                tracing::warn!(
                    target: "baton::trust",
                    "inbox full: dropping {} (a flood from its owner's session?); further drops counted",
                    sample.key_expr()
                );
            }
        }
    }

    /// Puts `message` on `key` with this session's tags, travelling as
    /// `delivery` says.
    pub async fn put<M: WireMessage>(
        &self,
        session: &zenoh::Session,
        key: &str,
        message: &M,
        delivery: Delivery,
    ) -> Result<(), String> {
        let payload = message.encode();
        let attachment = self.read().attachment(key, &payload);
        let encoding = encoding_of::<M>();
        put_bytes(session, key, payload, encoding, Some(attachment), delivery).await
    }

    /// Puts any bytes on `key` with this session's tags (as every message
    /// is needed: [`Delivery::Each`]).
    pub async fn put_raw(
        &self,
        session: &zenoh::Session,
        key: &str,
        payload: Vec<u8>,
        encoding: zenoh::bytes::Encoding,
    ) -> Result<(), String> {
        let attachment = self.read().attachment(key, &payload);
        put_bytes(
            session,
            key,
            payload,
            encoding,
            Some(attachment),
            Delivery::Each,
        )
        .await
    }

    /// Puts `message` on `key`, a key expression parsed once (and maybe
    /// declared with [`crate::declare_key`]), with this session's tags,
    /// travelling as `delivery` says (as [`Gate::put`]).
    pub async fn publish<M: WireMessage>(
        &self,
        session: &zenoh::Session,
        key: &zenoh::key_expr::KeyExpr<'static>,
        message: &M,
        delivery: Delivery,
    ) -> Result<(), String> {
        let payload = message.encode();
        let attachment = self.read().attachment(key.as_str(), &payload);
        session
            .put(key.clone(), payload)
            .encoding(encoding_of::<M>())
            .attachment(attachment)
            .congestion_control(delivery.congestion_control())
            .priority(delivery.priority())
            .await
            .map_err(|e| format!("put on {key}: {e}"))
    }

    /// What was refused or dropped so far.
    pub fn counters(&self) -> TrustCounters {
        TrustCounters {
            inbox_full: self.full.load(Ordering::Relaxed),
            ..self.read().counters()
        }
    }
}
