//! Wire messages on Zenoh: typed put, and decode that drops and counts.

use wire::{DecodeCounters, WireMessage};
use zenoh::bytes::Encoding;
use zenoh::qos::{CongestionControl, Priority};

/// `application/cbor;baton.<Type>/v<N>` for message type `M`.
pub fn encoding_of<M: WireMessage>() -> Encoding {
    Encoding::APPLICATION_CBOR.with_schema(M::schema_string())
}

/// How a put travels when the queue towards a subscriber is full: a slow
/// link, or a dead one that Zenoh has not yet closed (its lease, 3 s). A
/// router forwards each message with the publisher's choice, so the choice
/// decides whether one dead link can stall everything the router carries
/// (docs/deploy.md, "When a link dies").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Delivery {
    /// Every message is used: lockstep ticks, states, telemetry and
    /// commands. A full queue makes the publisher (or the router) wait
    /// (congestion control `Block`), which paces a lockstep swarm and never
    /// loses a frame or a tick under load. A lockstep world stops
    /// publishing while it waits for answers, so a dead link fills slowly
    /// and its lease closes it first.
    Each,
    /// A newer message replaces it: the same kinds in real time, where the
    /// world steps every dt whether or not anyone answered. A full queue
    /// drops it (`Drop`: after Zenoh's `wait_before_drop`, 1 ms, once; then
    /// at once while that queue stays full), so a router whose link to a
    /// cut-off host is dead keeps carrying everyone else's traffic. Blocked
    /// instead, such a router stalled for Zenoh's `wait_before_close` (5 s)
    /// and the world, stalled behind it, lost its own link: a real-time run
    /// ended with every agent "gone" 7.9 s after one host was cut.
    Latest,
    /// Must arrive and is rare: events (phase switches, detections, lost
    /// agents). Blocks, one priority above the periodic traffic, so it has
    /// a queue of its own and never waits behind one that `Latest` traffic
    /// filled.
    Event,
}

impl Delivery {
    /// Each message in lockstep, the latest in real time.
    pub fn periodic(realtime: bool) -> Delivery {
        if realtime {
            Delivery::Latest
        } else {
            Delivery::Each
        }
    }

    /// Zenoh's congestion control for it.
    pub fn congestion_control(self) -> CongestionControl {
        match self {
            Delivery::Each | Delivery::Event => CongestionControl::Block,
            Delivery::Latest => CongestionControl::Drop,
        }
    }

    /// Zenoh's priority for it: events above the periodic traffic.
    pub fn priority(self) -> Priority {
        match self {
            Delivery::Each | Delivery::Latest => Priority::Data,
            Delivery::Event => Priority::DataHigh,
        }
    }
}

/// Publishes `message` on `key` with its encoding, travelling as
/// `delivery` says.
pub async fn put_message<M: WireMessage>(
    session: &zenoh::Session,
    key: &str,
    message: &M,
    delivery: Delivery,
) -> Result<(), String> {
    put_bytes(
        session,
        key,
        message.encode(),
        encoding_of::<M>(),
        None,
        delivery,
    )
    .await
}

pub(crate) async fn put_bytes(
    session: &zenoh::Session,
    key: &str,
    payload: Vec<u8>,
    encoding: Encoding,
    attachment: Option<Vec<u8>>,
    delivery: Delivery,
) -> Result<(), String> {
    session
        .put(key, payload)
        .encoding(encoding)
        .attachment(attachment)
        .congestion_control(delivery.congestion_control())
        .priority(delivery.priority())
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
