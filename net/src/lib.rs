//! # net: Baton's Zenoh plumbing
//!
//! Every Baton process (world, agent host, viewer bridge, router, CLI)
//! talks over Zenoh with the same rules, kept here in one place: this is
//! the only crate that knows Zenoh's configuration keys and put options
//! (the wire itself is `wire`, which knows no Zenoh):
//!
//! - sessions have explicit endpoints: a part that only connects is a
//!   client of the router or world it connects to (which forwards for it:
//!   it works from any host that reaches that one address), one that
//!   listens is a peer ([`NetConfig::default_mode`]); gossip scouting is
//!   on so peers find each other through the first one they reach (Zenoh
//!   1.10 peers do not relay for each other, so they must connect
//!   directly); multicast scouting is off unless a config file turns it
//!   on; a link silent for [`LEASE_MS`] counts as gone;
//! - payloads are [`wire`] messages, CBOR-encoded, sent with
//!   `Encoding::APPLICATION_CBOR.with_schema("baton.<Type>/v<N>")`;
//! - a payload that does not decode is dropped and counted, never a panic;
//! - every put says how it travels when a queue is full ([`Delivery`]):
//!   lockstep traffic blocks (each message is used), real-time periodic
//!   traffic drops (a newer one replaces it; one dead link must not stall
//!   a router), events block on a priority of their own.
//!
//! # Layout
//! - [`config`]: [`NetConfig`] (listen, connect, optional Zenoh config
//!   file) and its translation into a `zenoh::Config`.
//! - [`codec`]: typed `put` and decode of wire messages on Zenoh samples.
//! - [`trust`]: who may speak for a key in the open mode (session keys in
//!   the `alive` tokens, tagged messages).
//! - [`secure`]: secure mode (mutual TLS, access control by certificate,
//!   `baton certs`).

pub mod codec;
pub mod config;
pub mod secure;
pub mod trust;

pub use codec::{Delivery, attachment_of, declare_key, decode_sample, encoding_of, put_message};
pub use config::{
    KEEP_ALIVES, LEASE_MS, NetConfig, NetError, SessionMode, concrete_endpoint,
    free_loopback_endpoint, free_loopback_endpoint_for, open_session, reachable, scheme_of,
};
pub use secure::{Identity, Secure};
pub use trust::{Gate, Party, Refusal, Trust, TrustCounters};
