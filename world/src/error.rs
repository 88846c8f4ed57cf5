//! Errors of building a world.
//!
//! Stepping never fails (bad commands are clipped or zeroed and counted, see
//! [`crate::command`]), so every error here is about the input to
//! [`crate::World::new`] (and to [`crate::World::relocate`], which moves
//! robots by the same rules). Each variant names the agent or config field at
//! fault and the numbers that break the rule, because the person reading it
//! is fixing a scenario file and needs to know which line.

use crate::obstacle::Obstacle;
use mission_kit::{AgentId, Pose, Vec2};

/// Why a world could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// A config field is out of range or malformed.
    #[error("world config: {field} {problem}")]
    Config { field: String, problem: String },
    /// The same id appears twice in the robot list.
    #[error("{agent} appears more than once in the robot list")]
    DuplicateAgent { agent: AgentId },
    /// A pose has a NaN or infinite component.
    #[error("{agent}: pose is not finite ({pose:?})")]
    NonFinitePose { agent: AgentId, pose: Pose },
    /// The robot's disc is not wholly inside the arena.
    #[error(
        "{agent} at ({:.4}, {:.4}) is outside the arena or closer than its radius {radius} m to the boundary (clearance {clearance:.4} m)",
        position.x, position.y
    )]
    OutsideArena {
        agent: AgentId,
        position: Vec2,
        clearance: f64,
        radius: f64,
    },
    /// The robot's centre is inside a building.
    #[error("{agent} at ({:.4}, {:.4}) is inside {obstacle}", position.x, position.y)]
    InsideBuilding {
        agent: AgentId,
        position: Vec2,
        obstacle: Obstacle,
    },
    /// The robot's disc overlaps a wall or a building edge.
    #[error(
        "{agent} at ({:.4}, {:.4}) overlaps {obstacle}: distance {distance:.4} m < radius {radius} m",
        position.x, position.y
    )]
    OverlapsObstacle {
        agent: AgentId,
        position: Vec2,
        obstacle: Obstacle,
        distance: f64,
        radius: f64,
    },
    /// A robot to move is not one of this world's.
    #[error("{agent} is not a robot of this world")]
    UnknownAgent { agent: AgentId },
    /// A handed-over robot would land too close to another.
    #[error(
        "{agent} would land {distance:.4} m from {other}, closer than {least:.4} m (2 × radius + the hand-over gap)"
    )]
    LandsTooClose {
        agent: AgentId,
        other: AgentId,
        distance: f64,
        least: f64,
    },
    /// Two robots' discs overlap.
    #[error("{agent} and {other} overlap: centres {distance:.4} m apart < 2 × radius {radius} m")]
    RobotsOverlap {
        agent: AgentId,
        other: AgentId,
        distance: f64,
        radius: f64,
    },
    /// `dynamics_overrides` names a robot that is not in the robot list.
    #[error("world config: dynamics_overrides names {agent}, which is not in the robot list")]
    UnknownOverride { agent: AgentId },
}

impl WorldError {
    pub(crate) fn config(field: impl Into<String>, problem: impl Into<String>) -> Self {
        WorldError::Config {
            field: field.into(),
            problem: problem.into(),
        }
    }

    /// The agent the error is about, if it is about one.
    pub fn agent(&self) -> Option<AgentId> {
        match self {
            WorldError::Config { .. } => None,
            WorldError::DuplicateAgent { agent }
            | WorldError::NonFinitePose { agent, .. }
            | WorldError::OutsideArena { agent, .. }
            | WorldError::InsideBuilding { agent, .. }
            | WorldError::OverlapsObstacle { agent, .. }
            | WorldError::RobotsOverlap { agent, .. }
            | WorldError::UnknownOverride { agent }
            | WorldError::UnknownAgent { agent }
            | WorldError::LandsTooClose { agent, .. } => Some(*agent),
        }
    }
}
