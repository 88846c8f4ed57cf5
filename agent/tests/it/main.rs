//! The agent crate's integration tests, one binary.
//!
//! - `brain`: `AgentBrain` end to end without a network.
//! - `clarabel_quirks`: known faults of the clarabel crate Baton works
//!   around, shown.
//! - `consensus`: the consensus sequencer of Algorithm 1 (averaging and
//!   min-plus) on paths, cycles and complete graphs.
//! - `finite_time`: finite-time assembly within Tₖ and forward invariance.
//! - `node`: agent hosts over Zenoh on 127.0.0.1 against a fake world.
//! - `robotarium_fixtures`: the centralized QP against the Robotarium
//!   simulator's recorded barrier certificate.
//! - `safety_filter`: the filter's promises over random inputs.
//! - `solver_agreement`: the exact 2-D solver against Clarabel.
//! - `walls`: wall rows on a non-convex building, the ellipse barrier in
//!   closed loop.

mod brain;
mod clarabel_quirks;
mod consensus;
mod finite_time;
// The Zenoh host, behind the crate's default feature `node` (without it,
// e.g. `tests/mutation/run.sh agent`, the rest builds with no Zenoh).
#[cfg(feature = "node")]
mod node;
mod robotarium_fixtures;
mod safety_filter;
mod solver_agreement;
mod walls;
