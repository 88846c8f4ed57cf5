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
//! - [`Stage`]: a plan step in which each team runs its own behavior over
//!   the union of their graphs, optionally ended early by a fact.
//! - [`Coverage`]: Voronoi area coverage, ûᵢ = sat(k (Cᵢ − xᵢ)) (Lloyd/Cortés).

mod coverage;
mod cyclic_pursuit;
mod formation;
mod hold;
mod rendezvous;
mod stage;
#[cfg(test)]
mod testkit;

pub use coverage::Coverage;
pub use cyclic_pursuit::{CyclicPursuit, CyclicPursuitError};
pub use formation::{FormationError, FormationWithLeader};
pub use hold::Hold;
pub use rendezvous::Rendezvous;
pub use stage::{Stage, StageError, TeamPart};
