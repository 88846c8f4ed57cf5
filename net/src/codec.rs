//! Wire messages on Zenoh: typed put, and decode that drops and counts.

use mission_kit::wire::{DecodeCounters, WireMessage};
use zenoh::bytes::Encoding;

/// `application/cbor;baton.<Type>/v<N>` for message type `M`.
pub fn encoding_of<M: WireMessage>() -> Encoding {
    Encoding::APPLICATION_CBOR.with_schema(M::schema_string())
}

/// Publishes `message` on `key` with its encoding.
pub async fn put_message<M: WireMessage>(
    session: &zenoh::Session,
    key: &str,
    message: &M,
) -> Result<(), String> {
    session
        .put(key, message.encode())
        .encoding(encoding_of::<M>())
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
