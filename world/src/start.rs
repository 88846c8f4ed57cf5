//! Checks on the robots' starting poses, before any body is built.
//!
//! A robot must have a finite pose, a unique id, its whole disc inside the
//! arena, its centre outside every building and its disc clear of every
//! wall, building edge and other robot (touching is allowed). Every
//! dynamics override must name a robot of the list. The first rule broken
//! is returned, naming the agent.

use crate::config::WorldConfig;
use crate::error::WorldError;
use crate::statics::{Obstacle, StaticGeometry};
use mission_kit::{AgentId, Pose};

/// The robots in id order, or the first rule they break.
pub(crate) fn check_robots(
    config: &WorldConfig,
    statics: &StaticGeometry,
    robots: &[(AgentId, Pose)],
) -> Result<Vec<(AgentId, Pose)>, WorldError> {
    let mut sorted: Vec<(AgentId, Pose)> = robots.to_vec();
    sorted.sort_by_key(|(id, _)| *id);
    for w in sorted.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(WorldError::DuplicateAgent { agent: w[0].0 });
        }
    }
    for &(agent, pose) in robots {
        check_start(config, statics, agent, pose)?;
    }
    check_no_overlap(&sorted, config.robot_radius)?;
    if let Some(&agent) = config
        .dynamics_overrides
        .keys()
        .find(|&&id| sorted.binary_search_by_key(&id, |(i, _)| *i).is_err())
    {
        return Err(WorldError::UnknownOverride { agent });
    }
    Ok(sorted)
}

/// One robot's starting pose against the config and the statics (also a
/// hand-over's landing pose: [`crate::World::relocate`]).
pub(crate) fn check_start(
    config: &WorldConfig,
    statics: &StaticGeometry,
    agent: AgentId,
    pose: Pose,
) -> Result<(), WorldError> {
    let p = pose.position;
    if !(p.x.is_finite() && p.y.is_finite() && pose.heading.is_finite()) {
        return Err(WorldError::NonFinitePose { agent, pose });
    }
    let radius = config.robot_radius;
    let clearance = config.arena.clearance(p);
    if clearance < radius {
        return Err(WorldError::OutsideArena {
            agent,
            position: p,
            clearance,
            radius,
        });
    }
    if let Some(b) = statics.building_containing(p) {
        return Err(WorldError::InsideBuilding {
            agent,
            position: p,
            obstacle: Obstacle::Building(b),
        });
    }
    if let Some((obstacle, distance)) = statics.nearest_obstacle(p)
        && distance < radius
    {
        return Err(WorldError::OverlapsObstacle {
            agent,
            position: p,
            obstacle,
            distance,
            radius,
        });
    }
    Ok(())
}

fn check_no_overlap(sorted: &[(AgentId, Pose)], radius: f64) -> Result<(), WorldError> {
    for (i, (a, pa)) in sorted.iter().enumerate() {
        for (b, pb) in &sorted[i + 1..] {
            let distance = (pa.position - pb.position).norm();
            if distance < 2.0 * radius {
                return Err(WorldError::RobotsOverlap {
                    agent: *a,
                    other: *b,
                    distance,
                    radius,
                });
            }
        }
    }
    Ok(())
}
