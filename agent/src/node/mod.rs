//! The agent node: [`AgentBrain`](crate::AgentBrain)s on Zenoh (docs/design.md §5, §4).
//!
//! An [`AgentHost`] is one Zenoh session hosting one or many agents. It
//! declares a liveliness token `alive/agent/<id>` per hosted agent and
//! subscribes to the world's ticks, every agent's shared state and every
//! liveliness token. The protocol, in lockstep with the world:
//!
//! 1. the world publishes `WorldTick` t (poses and link graph);
//! 2. each hosted agent i in the tick waits, up to a deadline, until the
//!    state of seq t − 1 has arrived from every agent linked to i in t's
//!    graph whose token is alive (nobody at t = 0);
//! 3. those states (on a perfect radio only its neighbours': the others'
//!    would be dropped for range at this step) go through i's radio (range by the link graph, delay
//!    and loss in sim time), their relayed sightings into i's estimate
//!    table, and the brain steps;
//! 4. i publishes, in order, its `AgentState` (seq t), `Telemetry`, an
//!    `Event` if its phase switched, and its `Command` for tick t.
//!
//! Hosted agents hear each other through the same subscription as remote
//! ones (Zenoh delivers a session's own puts to its own subscribers).
//! Malformed payloads are dropped and counted, never a panic.
//!
//! # Layout
//! - [`HostedAgent`] (crate::hosted): one agent's tick without I/O, which
//!   this node and the engine's in-process transport both step.
//! - `engine`: the host's loop (waiting, deadlines, publishing).
//! - `mail`: the states heard, kept once and handed to each hosted agent
//!   at its step (only its neighbours' on a perfect radio).
//! - [`host`]: [`AgentHost`], the session, its subscriptions and tokens.
//! - [`report`]: [`HostReport`], [`AgentReport`], [`RunOutcome`].

mod engine;
pub mod host;
mod mail;
pub mod report;

pub use crate::hosted::{ESTIMATE_MAX_AGE, ESTIMATE_MAX_EXTRAPOLATION, HostedAgent, Outbox};
pub use host::{AgentHost, HostError};
pub use report::{AgentReport, HostReport, RunOutcome};

use crate::radio::RadioConfig;
use std::time::Duration;
use wire::Keys;

/// How a host runs.
#[derive(Clone, Debug)]
pub struct HostConfig {
    /// The swarm's keys.
    pub keys: Keys,
    /// How long an agent waits for its linked neighbours' previous states
    /// before stepping without them.
    pub wait_deadline: Duration,
    /// The radio's imperfections (range always applies).
    pub radio: RadioConfig,
    /// Relayed estimates older than this are forgotten (s, sim time).
    pub estimate_max_age: f64,
    /// Estimates are extrapolated along their velocity at most this long.
    pub estimate_max_extrapolation: f64,
    /// The world counts as stopped after this long without a tick.
    pub world_silence: Duration,
    /// Declare the hosted agents' keys to Zenoh once (`net::declare_key`):
    /// what pays when the world and the books share the host's session
    /// (`baton run`'s one process: swarm-64's lockstep tick 3.5 → 1.8 ms at
    /// the median), and cost swarm-1024 over 8 agent processes about a
    /// third more per tick, every host then routing every other host's
    /// declared keys (docs/scale.md). Off unless asked for.
    pub declare_keys: bool,
}

impl HostConfig {
    /// Defaults: 500 ms wait deadline, perfect radio within range,
    /// estimates kept 5 s and extrapolated up to 1 s, world silent after 5 s.
    pub fn new(keys: Keys) -> Self {
        HostConfig {
            keys,
            wait_deadline: Duration::from_millis(500),
            radio: RadioConfig::default(),
            estimate_max_age: ESTIMATE_MAX_AGE,
            estimate_max_extrapolation: ESTIMATE_MAX_EXTRAPOLATION,
            world_silence: Duration::from_secs(5),
            declare_keys: false,
        }
    }
}
