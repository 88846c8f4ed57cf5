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
    session
        .put(key, message.encode())
        .encoding(encoding_of::<M>())
        .congestion_control(CongestionControl::Block)
        .await
        .map_err(|e| format!("put on {key}: {e}"))
}

/// Decodes a sample as `M`, or counts why not and returns `None`.
pub fn decode_sample<M: WireMessage>(
    sample: &zenoh::sample::Sample,
    counters: &mut DecodeCounters,
) -> Option<M> {
    counters.decode::<M>(&sample.payload().to_bytes())
}
