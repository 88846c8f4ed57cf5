//! # behaviors: the behavior library
//!
//! Behaviors shipped with Baton, each an implementation of
//! [`mission_kit::Behavior`] (the paper's Section II: a nominal controller,
//! a required communication graph, a local completion test), plus the
//! geometry they need: Voronoi partitions ([`voronoi`]) and offset paths
//! ([`ClosedPath`]). Each documents its controller, required graph,
//! completion test and parameters. This is the only crate that links the
//! geometry libraries (spade, cavalier_contours, pathfinding); the
//! vocabulary crate, the wire and the viewer do not.
//!
//! A behavior of your own needs only `mission-kit`: implement the trait and
//! register it with the plan compiler (`plan_file::Compiler`).
//!
//!
//! - [`Hold`]: stay put for a while (ûᵢ = 0); the neutral behavior used to
//!   test transitions, whose only motion is the assembly of the next graph.
//! - [`Rendezvous`]: the consensus protocol ûᵢ = k Σⱼ (xⱼ − xᵢ).
//! - [`CyclicPursuit`]: circle a point at radius R, evenly spaced, on a
//!   cycle graph (circulant pursuit plus radius and circulation terms).
//! - [`RelativeCyclicPursuit`]: the paper's law ûᵢ = k·R(−π/n)(x_next − xᵢ),
//!   relative positions only: a regular polygon about the start's
//!   centroid, turning, of the size the start gives.
//! - [`FormationWithLeader`]: the paper's distance-based formation law
//!   ûᵢ = k Σⱼ (‖xᵢ−xⱼ‖² − dᵢⱼ²)(xⱼ − xᵢ) on a rigid graph, one robot
//!   pulled to a goal.
//! - [`ByFact`]: a branch: one variant per value of a fact (e.g. the
//!   target building), chosen by what the agent has learned, or by what
//!   its plan decided ([`ByFact::decided`]).
//! - [`BuildingRound`], [`Roles`]: decisions taken at run time by every
//!   brain alike (FIND's task allocation of buildings to teams, ISOLATE's
//!   maneuvering and security teams), and [`TeamAllocation`], the stage
//!   behavior that holds while they are taken.
//! - [`Until`]: a team's behavior that is done once the team knows a
//!   fact (and not before).
//! - [`Stage`]: a plan step in which each team runs its own behavior over
//!   the union of their graphs, optionally ended early by a fact.
//! - [`Coverage`]: Voronoi area coverage, ûᵢ = sat(k (Cᵢ − xᵢ)) (Lloyd/Cortés).
//! - [`GoToGoal`]: each agent to its own goal, ûᵢ = sat_v(k (gᵢ − xᵢ)).
//! - [`LeaderFollower`]: a leader walks to a goal, followers keep a
//!   distance d from their parent on a spanning tree.
//! - [`PerimeterPatrol`]: one lap of a building's outline offset outward
//!   ([`ClosedPath::offset_outline`]), members spaced by arc length along a
//!   time-parameterised reference, a path-following law that keeps off
//!   the walls.
//! - [`cyclic_pursuit_around`]: [`CyclicPursuit`] on a [`ClearingCircle`]
//!   about a building's centroid that clears its outline; [`ring_order`]
//!   gives a ring (pursuit, containment) its counter-clockwise order.
//! - [`TaskAllocation`]: agents to slots by the Hungarian method
//!   ([`assign`], also callable alone), then go-to-goal.
//! - [`Containment`]: a ring of robots escorts a subject (a fact) to a
//!   safe zone inside the team's hull ([`inside_convex_hull`]).
//! - [`Scatter`]: potential-field dispersion to at least a distance apart
//!   inside a region.
//! - [`PersistentCoverage`]: beacons go to spots and hold; the others run
//!   a given behavior.
//! - [`HandOver`]: the team holds at a door and asks the world to move it
//!   between a building and its inset (a two-scale map's two scales).
//!
//! Shared pieces: [`saturate`] and [`go_to_point`] (the saturated laws
//! every behavior ends with; each behavior takes its top speed as a
//! parameter, the shipped robots' u_max is 0.2 m/s) and [`NotPositive`],
//! the error of a parameter that must be a positive number.

pub mod voronoi;

mod allocation;
mod building_pursuit;
mod by_fact;
mod containment;
mod control;
mod coverage;
mod cyclic_pursuit;
mod formation;
mod go_to_goal;
mod hand_over;
mod hold;
mod hull;
mod leader_follower;
mod offset_path;
mod perimeter_patrol;
mod persistent_coverage;
mod relative_pursuit;
mod rendezvous;
#[cfg(test)]
mod saturated_runs;
mod scatter;
mod stage;
mod task_allocation;
#[cfg(test)]
pub(crate) mod testkit;
#[cfg(test)]
mod testsim;
mod until;
#[cfg(test)]
mod without_tests;

pub use allocation::{BuildingRound, DecidingTeam, Roles, TeamAllocation};
pub use building_pursuit::{
    AroundBuildingError, ClearingCircle, cyclic_pursuit_around, ring_order,
};
pub use by_fact::{Absent, ByFact, ByFactError};
pub use containment::{Containment, ContainmentError};
pub use control::{NotPositive, go_to_point, saturate};
pub use coverage::Coverage;
pub use cyclic_pursuit::{CyclicPursuit, CyclicPursuitError};
pub use formation::{FormationError, FormationWithLeader};
pub use go_to_goal::{GoToGoal, GoToGoalError};
pub use hand_over::HandOver;
pub use hold::Hold;
pub use hull::{convex_hull, inside_convex_hull};
pub use leader_follower::{LeaderFollower, LeaderFollowerError};
pub use offset_path::{ClosedPath, PathError, Projection};
pub use perimeter_patrol::{PatrolError, PerimeterPatrol};
pub use persistent_coverage::PersistentCoverage;
pub use relative_pursuit::RelativeCyclicPursuit;
pub use rendezvous::Rendezvous;
pub use scatter::{Scatter, ScatterError};
pub use stage::{Stage, StageError, TeamPart};
pub use task_allocation::{
    ASSIGNMENT_RESOLUTION, AllocationError, Assignment, TaskAllocation, assign,
};
pub use until::Until;
