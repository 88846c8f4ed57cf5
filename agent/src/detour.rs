//! Going round a lost robot.
//!
//! A robot whose agent is gone stands still where the world holds it
//! (docs/deploy.md, "When a host goes away"); the others keep a collision
//! row for it. A row alone cannot get a robot past it: when the nominal
//! control points straight at the stopped robot, the minimally invasive
//! filter removes the approaching part and leaves nothing, and the robot
//! waits there for ever (measured: robotarium-5 with agent 3 killed
//! mid-pursuit, robot 2 stood pressed at Dₐ against robot 3 until the
//! time limit). Teammates do not stall this way: they move out of each
//! other's way, a stopped robot never does.
//!
//! So, near a stopped robot o, the approaching part of ûᵢ is turned
//! sideways, more the closer it is:
//!
//! ```text
//! e = (x_o − xᵢ)/‖x_o − xᵢ‖,   a = max(ûᵢ·e, 0),
//! w = clamp((r − ‖x_o − xᵢ‖)/(r − Dₐ), 0, 1),   ûᵢ ← ûᵢ + w·a·R(∓90°)e
//! ```
//!
//! The brain filters both sides and keeps the one that moves the robot
//! more (the right one on a tie): the other side may be closed by the
//! robot's own connectivity rows (measured: in that robotarium-5 run the
//! right side pulled robot 2 away from its cycle neighbour 4, already at
//! Δ, and the whole team stood still; the left side got it past).
//!
//! with r = [`DETOUR_RANGE`]·Dₐ. The sideways term is perpendicular to e,
//! so at Dₐ the collision row takes away the approach and leaves the
//! sideways part: the robot slides round the obstacle (a gyroscopic
//! avoidance, Chang & Marsden, "Gyroscopic forces and collision avoidance
//! with convex obstacles", 2003) and the behavior's own law brings it
//! back. Only the nominal changes: safety is still the filter's.

use mission_kit::{NeighborState, Vec2};

/// r / Dₐ: how far from a stopped robot the detour starts.
pub const DETOUR_RANGE: f64 = 3.0;

/// Which way to turn round a stopped robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Right,
    Left,
}

/// `nominal` turned to `side` round the `stopped` robots (see the module
/// docs) for a robot at `x`; `safety_distance` is Dₐ. Unchanged when none
/// is near or the robot is moving away from them.
pub fn around_stopped(
    nominal: Vec2,
    x: Vec2,
    stopped: &[NeighborState],
    safety_distance: f64,
    side: Side,
) -> Vec2 {
    let turn = match side {
        Side::Right => 1.0,
        Side::Left => -1.0,
    };
    let range = DETOUR_RANGE * safety_distance;
    let mut u = nominal;
    for o in stopped {
        let to = o.position - x;
        let d = to.norm();
        if !(d.is_finite() && d > 1e-9 && d < range) {
            continue;
        }
        let e = to / d;
        let approach = nominal.dot(&e).max(0.0);
        let weight = ((range - d) / (range - safety_distance)).clamp(0.0, 1.0);
        u += turn * weight * approach * Vec2::new(e.y, -e.x);
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{BarrierParams, collision_row};
    use crate::safety::SafetyFilter;
    use mission_kit::AgentId;

    #[test]
    fn only_an_approach_near_a_stopped_robot_is_turned() {
        let o = [NeighborState {
            id: AgentId(3),
            position: Vec2::new(1.0, 0.0),
        }];
        let u = Vec2::new(0.2, 0.0);
        // Far away, or moving away: unchanged.
        let right = |u, x| around_stopped(u, x, &o, 0.17, Side::Right);
        assert_eq!(right(u, Vec2::new(-2.0, 0.0)), u);
        assert_eq!(right(-u, Vec2::new(0.8, 0.0)), -u);
        // At D_a, heading straight at it: the whole approach is added to
        // the right (−y for a robot heading +x), or to the left.
        let turned = right(u, Vec2::new(0.83, 0.0));
        assert!((turned - Vec2::new(0.2, -0.2)).norm() < 1e-12, "{turned}");
        let left = around_stopped(u, Vec2::new(0.83, 0.0), &o, 0.17, Side::Left);
        assert!((left - Vec2::new(0.2, 0.2)).norm() < 1e-12, "{left}");
    }

    /// The deadlock the module docs describe, and its end: a robot driven
    /// at a goal straight behind a stopped robot stalls at Dₐ under the
    /// filter alone, and gets past it with the detour, never closer than
    /// Dₐ.
    #[test]
    fn a_robot_heading_through_a_stopped_one_gets_past_it_safely() {
        let p = BarrierParams::default();
        let stopped = [NeighborState {
            id: AgentId(3),
            position: Vec2::zeros(),
        }];
        let goal = Vec2::new(1.0, 0.0);
        let run = |detour: bool| {
            let mut filter = SafetyFilter::new(p.u_max);
            let mut x = Vec2::new(-1.0, 0.0);
            let mut closest = f64::INFINITY;
            for _ in 0..4000 {
                let to_goal = goal - x;
                let mut u = to_goal * (0.2 / to_goal.norm().max(0.2));
                if detour {
                    u = around_stopped(u, x, &stopped, p.safety_distance, Side::Right);
                }
                let row = collision_row(
                    x,
                    Vec2::zeros(),
                    AgentId(3),
                    p.safety_distance,
                    &p.collision,
                );
                x += 0.01 * filter.filter(u, &[row]).u;
                closest = closest.min(x.norm());
            }
            (x, closest)
        };
        let (stalled, _) = run(false);
        assert!(
            stalled.x < 0.0,
            "without the detour it waits behind: {stalled}"
        );
        let (past, closest) = run(true);
        assert!(
            (past - goal).norm() < 0.05,
            "with it, it reaches the goal: {past}"
        );
        assert!(closest >= p.safety_distance - 1e-3, "{closest}");
    }
}
