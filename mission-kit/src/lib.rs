//! # mission-kit: Baton's vocabulary
//!
//! Everything a Baton mission is written in, and nothing that talks to the
//! outside world: this crate does no I/O, so agents on real robots, the
//! simulated world and the viewer all share one definition of each idea.
//!
//! It follows "A Sequential Composition Framework for Coordinating
//! Multi-Robot Behaviors" (Pierpaoli et al.): a mission is an ordered
//! sequence of behaviors, each behavior needs a communication graph, and the
//! framework (crate `agent`) assembles each next graph before switching.
//!
//! # Layout
//! - [`geometry`]: 2-D vectors, segments, polygons and ellipses (nalgebra).
//! - [`ids`]: [`AgentId`], the name of a robot everywhere in Baton.
//! - [`pose`]: [`Pose`], position and heading of a robot.
//! - [`graph`]: [`Graph`], undirected edge sets with the helpers researchers
//!   expect (cycle, complete, line, star, minimally rigid) and the queries
//!   the framework needs (union, subset, connectivity, diameter, rigidity).
//! - [`behavior`]: the [`Behavior`] trait: nominal controller, required
//!   graph, local completion test, parameters.
//! - [`behaviors`]: the behaviors shipped so far.
//! - [`facts`]: [`Facts`], what the team learns while a mission runs
//!   (target building, subject), merged by gossip deterministically.
//! - [`map`]: [`Map`], map files (arena, buildings with entrances and
//!   rooms, base, safe zone, target candidates, subject spots) checked with
//!   located errors, and the seeded [`TargetChoice`].
//! - [`plan`]: [`Plan`], an ordered list of behaviors over a team, checked
//!   before anything runs.
//! - [`plan_file`]: [`MissionPlan`], a plan file (TOML): teams, stages,
//!   framework parameters, start; every error located.
//! - [`source`]: [`SourceError`], `file:line:column: message` for plan
//!   and map files.
//! - [`voronoi`]: Voronoi cells clipped to (non-convex, holed) domains, coverage cost, Lloyd.
//! - [`wire`]: the wire protocol: key expressions, messages and their CBOR
//!   encoding, with decoding that never panics.

pub mod behavior;
pub mod behaviors;
pub mod facts;
pub mod geometry;
pub mod graph;
pub mod ids;
pub mod map;
pub mod plan;
pub mod plan_file;
pub mod pose;
pub mod source;
pub mod voronoi;
pub mod wire;

pub use behavior::{Behavior, BehaviorContext, Keep, NeighborState, Parameter};
pub use facts::{Fact, FactValue, Facts};
pub use geometry::{Ellipse, Polygon, Segment, Vec2};
pub use graph::{Edge, Graph};
pub use ids::AgentId;
pub use map::{Map, TargetChoice};
pub use plan::{Plan, PlanError};
pub use plan_file::MissionPlan;
pub use pose::Pose;
pub use source::{Location, SourceError};
