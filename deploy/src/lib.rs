//! # baton: the command-line tool's library
//!
//! The `baton` binary stays thin (DESIGN §10): it parses arguments and
//! wires the libraries together. What it runs lives here, so integration
//! tests drive the same code without a subprocess.
//!
//! # Layout
//! - [`scenarios`]: the scenarios `baton run` knows (team, start, plan,
//!   parameters), built from a name and a seed.
//! - [`sim`]: the in-process kinematic simulation: one `AgentBrain` per
//!   robot in lockstep, range-limited radio (with a gossip stand-in for
//!   future neighbours), Euler integration.
//! - [`swarm`]: the same scenario over Zenoh in one process: the rapier
//!   world node and one agent host (own session) per agent, on loopback,
//!   lockstep or real time. `baton run`'s default.
//! - [`parts`]: the swarm's parts as separate processes: `baton world`,
//!   `baton agent`, `baton router`, and what happens when an agent dies.
//! - [`collect`]: the Zenoh run's books, kept in tick order from the
//!   world's tick reports and the agents' states.
//! - [`metrics`]: the run's bookkeeping: phase events, transition timings
//!   against the finite-time bound, distances, connectivity.
//! - [`report`]: the run report, as terminal text and JSON.
//! - [`recording`]: recording a run with the Rerun bridge (`viz`): the
//!   scenario's scene, `--save`/`--spawn`/`--connect`, the report's part.

pub mod collect;
pub mod local;
pub mod metrics;
pub mod mission;
pub mod parts;
pub mod recording;
pub mod report;
pub mod scenarios;
pub mod sim;
pub mod swarm;

pub use report::RunReport;
pub use scenarios::{Scenario, ScenarioError, build};
pub use sim::{SimError, SimOptions, run};
pub use swarm::{SwarmClock, SwarmOptions};
