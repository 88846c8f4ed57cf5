//! # agent: Baton's composition framework
//!
//! The mathematics of "A Sequential Composition Framework for Coordinating
//! Multi-Robot Behaviors" (Pierpaoli et al.), pure and transport-free: an
//! agent's step takes what the robot knows (own pose, neighbours' shared
//! states, the map) and returns a safe velocity command plus the values it
//! shares. Zenoh I/O wraps this core in [`node`]; nothing else does I/O.
//!
//! # Layout
//! - [`class_k`]: ᾱ(h) = γ·sign(h)·|h|^ρ and the finite-time bound Tₖ;
//!   linear and cubic class-𝒦 functions.
//! - [`constraints`]: the FCBF rows: connectivity (ᾱ(h)/2, distributed),
//!   collision, ellipse obstacles, wall segments, the input-bound polygon.
//! - [`qp`]: the per-robot QP min ‖u − û‖² s.t. Au ≤ b; an exact 2-D
//!   solver (hot path) and Clarabel (general path, oracle).
//! - [`safety`]: the safety filter: exact solve, then penalised slack on
//!   connectivity rows only, then brake; counts every event; never NaN.
//! - [`consensus`]: the consensus sequencer of Algorithm 1 (σ for task
//!   completion, η for assembly) with phase tags, in the paper's averaging
//!   form and an exact min-plus form.
//! - [`centralized`]: the team QP of Section IV (2N variables), which also
//!   expresses the Robotarium barrier certificate.
//! - [`unicycle`]: the near-identity diffeomorphism between single
//!   integrator and unicycle.
//! - [`radio`]: the radio layer without a transport: range filtering by
//!   the link graph, the paper's uniform delays and packet loss, and the
//!   multi-hop estimate table for future neighbours.
//! - [`brain`]: [`AgentBrain`], one agent's step: behaviors, sequencer,
//!   rows and filter put together; under `on_agent_lost = "drop"` the plan
//!   without the agents lost.
//! - [`detour`]: the nominal control turned round a lost agent's stopped
//!   robot, which a collision row alone cannot get past.
//! - [`hosted`]: [`HostedAgent`], the brain with its radio and estimate
//!   table, turning one `WorldTick` into the messages it publishes; pure,
//!   stepped by the Zenoh node and by the engine's in-process transport.
//! - [`convert`]: the brain's types as wire messages (telemetry, relayed
//!   estimates).
//! - [`node`] (feature `node`, on by default): the agent node on Zenoh:
//!   [`node::AgentHost`], one session hosting one or many agents in
//!   lockstep with the world (the only module here that does I/O). Without
//!   the feature the crate has no Zenoh and no tokio in its tree:
//!   `cargo build -p baton-agent --no-default-features`.

pub mod brain;
pub mod centralized;
pub mod class_k;
pub mod consensus;
pub mod constraints;
pub mod convert;
pub mod detour;
pub mod hosted;
#[cfg(feature = "node")]
pub mod node;
pub mod qp;
pub mod radio;
pub mod safety;
pub mod unicycle;

pub use brain::{
    AgentBrain, BrainConfig, NeighborReport, Percept, PositionEstimate, StepOutput, StepTelemetry,
};
pub use class_k::{ClassK, FiniteTimeAlpha};
pub use constraints::{BarrierParams, HalfPlane, Row, RowKind};
pub use hosted::HostedAgent;
