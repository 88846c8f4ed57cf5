//! # wire: Baton's wire protocol
//!
//! The wire protocol (docs/design.md, "The wire"): key expressions, messages, and their
//! CBOR encoding. Types and bytes only; the zenoh code lives in the crates
//! that do I/O.
//!
//! Each message is a serde struct with a `version` field, encoded by
//! [`WireMessage::encode`] as a CBOR map with string keys, and sent with
//! `Encoding::APPLICATION_CBOR.with_schema(T::schema_string())`, e.g.
//! `baton.AgentState/v1`. A Python zenoh client reads it with `cbor2`:
//!
//! ```text
//! import cbor2, zenoh
//! def on_state(sample):
//!     msg = cbor2.loads(sample.payload.to_bytes())
//!     print(msg["id"], msg["phase"]["mode"], msg["pose"]["position"])
//! session.declare_subscriber("baton/demo/agent/*/state", on_state)
//! ```
//!
//! Vectors (positions, velocities) are two-element arrays `[x, y]`; every
//! other compound value is a map. Floats must be CBOR floats (a Python
//! sender writes `1.0`, not `1`) and finite.
//!
//! [`WireMessage::decode`] never panics: a payload that is too large, not
//! CBOR, not the message, of a newer version, or holds NaN/∞ is an error
//! naming the message type and field; [`DecodeCounters`] counts the drops.
//!
//! An agent's phase travels as `mission_kit::Phase` itself (one type for
//! the sequencer, the wire and the books).
//!
//! # Layout
//! - [`keys`]: [`Keys`], the key expressions of one swarm, and [`Topic`],
//!   what a concrete key is.
//! - [`codec`]: the [`WireMessage`] trait (schema, version, encode, decode)
//!   and [`DecodeError`].
//! - [`counters`]: [`DecodeCounters`] and [`DropReason`].
//! - [`state`]: [`AgentState`] with [`RelayedEstimate`]s (multi-hop gossip).
//! - [`command`]: [`Command`] with [`Control`] (velocity or unicycle).
//! - [`tick`]: [`WorldTick`] with [`AgentPose`] and [`CollisionCounters`].
//! - [`sensed`]: [`Sensed`] and [`SensedFact`], facts the world's sensors
//!   teach an agent, carried in its [`WorldTick`].
//! - [`telemetry`]: [`Telemetry`], one step of the safety filter.
//! - [`event`]: [`Event`] with [`EventKind`].
//! - [`plan`]: [`PlanOffer`] and [`PlanAsk`], the world's plan served to
//!   the parts that join it.

pub mod codec;
pub mod command;
pub mod counters;
pub mod event;
pub mod keys;
pub mod plan;
pub mod sensed;
pub mod state;
pub mod telemetry;
pub mod tick;

pub use codec::{
    DecodeError, MAX_COORDINATE, MAX_PAYLOAD_BYTES, MAX_SPEED, MAX_TIME, MAX_TURN_RATE, WireMessage,
};
pub use command::{Command, Control};
pub use counters::{DecodeCounters, DropReason};
pub use event::{Event, EventKind};
pub use keys::{KeyError, Keys, Role, Topic};
/// The phase in `AgentState` and `Event` is the vocabulary's own type.
pub use mission_kit::phase::{Mode, Phase};
pub use plan::{PlanAsk, PlanMap, PlanOffer};
pub use sensed::{Sensed, SensedFact};
pub use state::{AgentState, RelayedEstimate};
pub use telemetry::{FILTER_STATUSES, Telemetry};
pub use tick::{AgentPose, CollisionCounters, WorldTick};

#[cfg(test)]
mod tests;
