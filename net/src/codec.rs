//! Wire messages on Zenoh: typed put, and decode that drops and counts.

use wire::{DecodeCounters, WireMessage};
use zenoh::bytes::Encoding;
use zenoh::qos::CongestionControl;

/// `application/cbor;baton.<Type>/v<N>` for message type `M`.
pub fn encoding_of<M: WireMessage>() -> Encoding {
    Encoding::APPLICATION_CBOR.with_schema(M::schema_string())
}

/// Publishes `message` on `key` with its encoding.
///
/// Congestion control is `Block`: Zenoh's default for data (`Drop`)
/// silently discards a put when the session's transmit queue is full,
/// which under load lost whole frames for the Rerun bridge (the 64-agent
/// throughput test) and, in lockstep, would stall a tick waiting for a state
/// that was never sent. Blocking pushes back on the publisher instead; a
/// dead link is still closed by Zenoh's own timeout.
pub async fn put_message<M: WireMessage>(
    session: &zenoh::Session,
    key: &str,
    message: &M,
) -> Result<(), String> {
    put_bytes(session, key, message.encode(), encoding_of::<M>(), None).await
}

pub(crate) async fn put_bytes(
    session: &zenoh::Session,
    key: &str,
    payload: Vec<u8>,
    encoding: Encoding,
    attachment: Option<Vec<u8>>,
) -> Result<(), String> {
    session
        .put(key, payload)
        .encoding(encoding)
        .attachment(attachment)
        .congestion_control(CongestionControl::Block)
        .await
        .map_err(|e| format!("put on {key}: {e}"))
}

/// Declares `key` to Zenoh once, for a part that puts on it every tick:
/// Zenoh then routes each put by the declared key, without parsing the key
/// and matching it against every subscription again.
pub async fn declare_key(
    session: &zenoh::Session,
    key: String,
) -> Result<zenoh::key_expr::KeyExpr<'static>, String> {
    let what = format!("declaring the key {key}");
    session
        .declare_keyexpr(key)
        .await
        .map_err(|e| format!("{what}: {e}"))
}

/// A sample's attachment as bytes (what `Trust::check` reads).
pub fn attachment_of(sample: &zenoh::sample::Sample) -> Option<Vec<u8>> {
    sample.attachment().map(|a| a.to_bytes().into_owned())
}

/// Decodes a sample as `M`, or counts why not and returns `None`.
pub fn decode_sample<M: WireMessage>(
    sample: &zenoh::sample::Sample,
    counters: &mut DecodeCounters,
) -> Option<M> {
    counters.decode::<M>(&sample.payload().to_bytes())
}
