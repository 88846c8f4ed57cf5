//! Behaviors shipped with Baton. Each documents its controller, required
//! graph, completion test and parameters.
//!
//! - [`Hold`]: stay put for a while (ûᵢ = 0); the neutral behavior used to
//!   test transitions, whose only motion is the assembly of the next graph.
//! - [`Rendezvous`]: the consensus protocol ûᵢ = k Σⱼ (xⱼ − xᵢ).
//! - [`CyclicPursuit`]: circle a point at radius R, evenly spaced, on a
//!   cycle graph (circulant pursuit plus radius and circulation terms).
//! - [`FormationWithLeader`]: the paper's distance-based formation law
//!   ûᵢ = k Σⱼ (‖xᵢ−xⱼ‖² − dᵢⱼ²)(xⱼ − xᵢ) on a rigid graph, one robot
//!   pulled to a goal.

mod containment;
mod control;
mod cyclic_pursuit;
mod formation;
mod go_to_goal;
mod hold;
mod hull;
mod leader_follower;
mod offset_path;
mod perimeter_patrol;
mod rendezvous;
mod task_allocation;
#[cfg(test)]
mod testkit;
#[cfg(test)]
mod testsim;

pub use cyclic_pursuit::{CyclicPursuit, CyclicPursuitError};
pub use containment::{Containment, ContainmentError};
pub use control::{NotPositive, go_to_point, saturate};
pub use formation::{FormationError, FormationWithLeader};
pub use go_to_goal::{GoToGoal, GoToGoalError};
pub use hold::Hold;
pub use hull::{convex_hull, inside_convex_hull};
pub use leader_follower::{LeaderFollower, LeaderFollowerError};
pub use offset_path::{ClosedPath, PathError, Projection};
pub use perimeter_patrol::{PatrolError, PerimeterPatrol};
pub use rendezvous::Rendezvous;
pub use task_allocation::{
    ASSIGNMENT_RESOLUTION, AllocationError, Assignment, TaskAllocation, assign,
};
