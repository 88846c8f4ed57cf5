//! # world: Baton's physical truth, without the network
//!
//! The simulated world of a Baton mission (docs/design.md §6): robot bodies and
//! static walls in rapier2d, per-robot dynamics (single integrator or
//! unicycle) with command limits, the radio link graph (range Δ plus
//! occlusion by walls), contact and collision counting, simulated sensors,
//! and the logic that decides *when* to step (lockstep or real time).
//!
//! Nothing in the core does I/O, spawns threads or reads a clock: the
//! [`node`] module wraps [`World`] in a Zenoh node that feeds it the
//! agents' commands and publishes its [`TickReport`]s. That keeps every
//! rule of the world testable in a plain `cargo test`, and a run
//! reproducible bit for bit (same config and commands give identical
//! reports).
//!
//! ```
//! use std::collections::BTreeMap;
//! use mission_kit::{AgentId, Pose, Vec2};
//! use world::{Command, World, WorldConfig};
//!
//! let config = WorldConfig::robotarium();
//! let robots = [(AgentId(1), Pose::new(0.0, 0.0, 0.0)), (AgentId(2), Pose::new(0.3, 0.0, 0.0))];
//! let mut world = World::new(config, &robots).unwrap();
//! let commands = BTreeMap::from([(AgentId(1), Command::Unicycle { v: 0.1, omega: 0.0 })]);
//! let report = world.step(&commands);
//! assert_eq!(report.tick, 1);
//! assert!(report.links.has_pair(AgentId(1), AgentId(2)));
//! ```
//!
//! # Layout
//! - [`config`]: [`WorldConfig`]: arena, walls, buildings, robot radius,
//!   [`Dynamics`] per robot, radio range Δ, occlusion, dt.
//! - [`command`]: [`Command`] and the limits applied to it (clipping,
//!   non-finite commands, exact unicycle motion over a tick).
//! - [`obstacle`]: [`Obstacle`] and [`Opening`], the named pieces of the
//!   static world.
//! - [`statics`]: [`StaticGeometry`], the walls, building edges (minus
//!   their entrance [`Opening`]s) and arena boundary as labelled segments
//!   ([`Obstacle`]), with the pure-geometry line-of-sight test.
//! - [`links`]: the link graph rule (range + line of sight) and its
//!   pure-geometry reference.
//! - `physics`: the rapier2d side: bodies, colliders, stepping, ray casts
//!   and proximity queries (crate-private).
//! - [`contacts`]: [`Contact`] pairs and the collision [`ContactCounters`].
//! - [`world`]: [`World`] itself, [`TickReport`] and [`WorldCounters`].
//! - [`sensor`]: the [`Sensor`] hook, [`Detection`], [`WorldView`] and
//!   [`MarkerSensor`].
//! - [`subject`]: [`Subject`], the simulated person of "Securing a
//!   Building": waits until found, then follows its escort, never through
//!   a wall.
//! - [`mission_sensor`]: [`MissionSensor`], target marker, entrance and
//!   subject sensing with the facts each teaches.
//! - [`map_load`]: a [`mission_kit::Map`] and its seeded target choice made
//!   into a [`WorldConfig`], a [`MissionSensor`], or a whole [`World`].
//! - [`hand_over`]: a team moved at once between a building's small door
//!   and its inset's ([`World::ask_hand_over`], [`World::relocate`]).
//! - [`clock`]: [`LockstepClock`], [`RealtimeClock`] and [`LatestCommands`]:
//!   when to step, decided from `Instant`s handed in.
//! - `start`: the checks on starting poses behind [`World::new`]'s errors.
//! - [`error`]: [`WorldError`], one variant per way the input can be wrong,
//!   each naming the agent or config field at fault.
//! - [`node`]: [`WorldNode`], the world on Zenoh: liveliness, startup wait,
//!   lockstep or real-time stepping on the agents' commands, ticks and
//!   events published, [`WorldRunSummary`] at the end.

pub mod clock;
pub mod command;
pub mod config;
pub mod contacts;
pub mod error;
pub mod hand_over;
pub mod links;
pub mod map_load;
pub mod mission_sensor;
pub mod node;
pub mod obstacle;
mod physics;
pub mod sensor;
mod start;
pub mod statics;
pub mod subject;
pub mod world;

pub use clock::{Answer, LatestCommands, LockstepClock, RealtimeClock, StepReason};
pub use command::{Command, CommandIssue};
pub use config::{Arena, Dynamics, UnicycleLimits, WheelLimits, WorldConfig};
pub use contacts::{Contact, ContactCounters};
pub use error::WorldError;
pub use links::{LinkWork, geometric_link_graph, link_graph_counted, link_graph_with};
pub use mission_sensor::MissionSensor;
pub use node::{ClockMode, NodeOptions, StopHandle, WorldNode, WorldRunSummary};
pub use sensor::{Detection, Marker, MarkerSensor, Sensor, WorldView};
pub use statics::{Obstacle, Opening, StaticGeometry};
pub use subject::Subject;
pub use world::{CommandStats, TickReport, World, WorldCounters, WorldWork};
