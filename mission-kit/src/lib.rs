//! # mission-kit: Baton's vocabulary
//!
//! The words every part of Baton shares, and nothing that talks to the
//! outside world: this crate does no I/O, so agents on real robots, the
//! simulated world, the wire and the viewer all share one definition of
//! each idea.
//!
//! It follows "A Sequential Composition Framework for Coordinating
//! Multi-Robot Behaviors" (Pierpaoli et al.): a mission is an ordered
//! sequence of behaviors, each behavior needs a communication graph, and the
//! framework (crate `agent`) assembles each next graph before switching.
//!
//! Beside it, in `mission-kit/`: the behavior library (`behaviors`, with
//! Voronoi and path geometry) and the plan-file compiler (`plan_file`).
//! The wire protocol is `net/wire` (`wire`).
//!
//! # Layout
//! - [`geometry`]: 2-D vectors, segments, polygons and ellipses (nalgebra).
//! - [`ids`]: [`AgentId`], the name of a robot everywhere in Baton.
//! - [`pose`]: [`Pose`], position and heading of a robot.
//! - [`graph`]: [`Graph`], undirected edge sets with the helpers researchers
//!   expect (cycle, complete, line, star, minimally rigid) and the queries
//!   the framework needs (union, subset, connectivity, diameter, rigidity).
//! - [`behavior`]: the [`Behavior`] trait: nominal controller, required
//!   graph, local completion test, parameters, extra constraints.
//! - [`phase`]: [`Phase`] and [`Mode`], where an agent is in its plan
//!   (Algorithm 1).
//! - [`facts`]: [`Facts`], what the team learns while a mission runs
//!   (target building, subject), merged by gossip deterministically.
//! - [`map`]: [`Map`], map files (arena, buildings with entrances and
//!   rooms, base, safe zone, target candidates, subject spots) checked with
//!   located errors, and the seeded [`TargetChoice`].
//! - [`decision`]: [`Decision`], what a plan decides at run time (task
//!   allocation, roles), each agent for itself, as derived facts.
//! - [`plan`]: [`Plan`], an ordered list of behaviors over a team, checked
//!   before anything runs, and what runs in each phase.
//! - [`source`]: [`SourceError`], `file:line:column: message` for plan
//!   and map files.
//! - [`rng`]: [`SplitMix64`], the one small seeded generator of the
//!   vocabulary (start jitter, map choices).

pub mod behavior;
pub mod decision;
pub mod facts;
pub mod geometry;
pub mod graph;
pub mod ids;
pub mod map;
pub mod phase;
pub mod plan;
pub mod pose;
pub mod rng;
pub mod source;
pub mod spatial;

pub use behavior::{Behavior, BehaviorContext, Keep, NeighborState, Parameter};
pub use decision::Decision;
pub use facts::{Fact, FactValue, Facts};
pub use geometry::{Ellipse, Polygon, Segment, Vec2};
pub use graph::{Edge, Graph};
pub use ids::AgentId;
pub use map::{Map, TargetChoice};
pub use phase::{Mode, Phase};
pub use plan::{OnAgentLost, Plan, PlanError};
pub use pose::Pose;
pub use rng::SplitMix64;
pub use source::{Location, SourceError};
