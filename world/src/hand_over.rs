//! Hand-overs: a team moved at once between a building's small door and
//! its inset's ([`mission_kit::map::Inset`], the paper's two scales).
//!
//! A robot waiting to be handed over sends a [`HandOverAsk`] with its
//! command each tick ([`crate::World::ask_hand_over`]). At the start of
//! its next step the world groups the asks by (building, direction, team
//! size): a group with as many robots as its stated team size is complete
//! and is moved by the building's [`HandOver`] (inward) or its inverse
//! (outward), every robot keeping its place relative to the door and its
//! heading turned by the same angle, so a formation arrives as it left.
//!
//! A complete group is refused whole, nothing moved, when a landing pose
//! would break a rule of the starting poses (outside the arena, inside a
//! building, on a wall) or lands closer than
//! [`crate::WorldConfig::hand_over_gap`] to any robot (moving or not);
//! the team may ask again. Asks naming a building without a hand-over are
//! dropped and counted. Asks last one tick: they are the command's, and a
//! robot that stops asking is no longer waiting.

use mission_kit::map::{HandOver, HandOverAsk};
use mission_kit::{AgentId, Pose};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A team moved this tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HandedOver {
    /// Index into the map's buildings.
    pub building: u16,
    /// Into the inset (else out of it).
    pub inward: bool,
    /// Who moved, in id order.
    pub agents: Vec<AgentId>,
}

/// Hand-over counts, in one tick or in total.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct HandOverStats {
    /// Teams moved.
    pub done: u64,
    /// Complete groups refused (a landing pose broke a rule).
    pub refused: u64,
    /// Asks for a building with no hand-over (dropped).
    pub unknown_door: u64,
}

impl HandOverStats {
    pub(crate) fn add(&mut self, other: &HandOverStats) {
        self.done += other.done;
        self.refused += other.refused;
        self.unknown_door += other.unknown_door;
    }
}

/// A complete group and where each of its robots lands.
#[derive(Clone, Debug, PartialEq)]
pub struct Move {
    pub ask: HandOverAsk,
    /// (robot, landing pose), in id order.
    pub landings: Vec<(AgentId, Pose)>,
}

/// The complete groups among `asks` and where they land, in ask order
/// (building, direction, size), and how many asks named no door. Robots
/// not in `poses` are not counted in any group.
pub fn complete_groups(
    asks: &BTreeMap<AgentId, HandOverAsk>,
    doors: &BTreeMap<u16, HandOver>,
    poses: &BTreeMap<AgentId, Pose>,
) -> (Vec<Move>, u64) {
    let mut groups: BTreeMap<HandOverAsk, Vec<AgentId>> = BTreeMap::new();
    let mut unknown_door = 0;
    for (&id, ask) in asks {
        if !poses.contains_key(&id) {
            continue;
        }
        if !doors.contains_key(&ask.building) {
            unknown_door += 1;
            continue;
        }
        groups.entry(*ask).or_default().push(id);
    }
    let moves = groups
        .into_iter()
        .filter(|(ask, ids)| ids.len() == usize::from(ask.team_size))
        .map(|(ask, ids)| {
            let door = doors[&ask.building];
            let h = if ask.inward { door } else { door.inverse() };
            let landings = ids
                .into_iter()
                .map(|id| {
                    let p = poses[&id];
                    let q = h.point(p.position);
                    (id, Pose::new(q.x, q.y, p.heading + h.turn()))
                })
                .collect();
            Move { ask, landings }
        })
        .collect();
    (moves, unknown_door)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::Vec2;
    use mission_kit::map::DoorFrame;

    /// A door at the origin facing −y handed over to one at (0, 5) facing
    /// +x: a quarter turn counter-clockwise, then a shift.
    fn doors() -> BTreeMap<u16, HandOver> {
        let from = DoorFrame {
            origin: Vec2::zeros(),
            along: Vec2::new(-1.0, 0.0),
            out: Vec2::new(0.0, -1.0),
        };
        let to = DoorFrame {
            origin: Vec2::new(0.0, 5.0),
            along: Vec2::new(0.0, -1.0),
            out: Vec2::new(1.0, 0.0),
        };
        BTreeMap::from([(3, HandOver { from, to })])
    }

    fn ask(building: u16, inward: bool, team_size: u16) -> HandOverAsk {
        HandOverAsk {
            building,
            inward,
            team_size,
        }
    }

    fn poses() -> BTreeMap<AgentId, Pose> {
        (1..=4)
            .map(|i| (AgentId(i), Pose::new(0.1 * i as f64, -0.3, 0.0)))
            .collect()
    }

    #[test]
    fn a_team_moves_only_when_every_member_asks() {
        let mut asks: BTreeMap<AgentId, HandOverAsk> =
            (1..=2).map(|i| (AgentId(i), ask(3, true, 3))).collect();
        let (moves, unknown) = complete_groups(&asks, &doors(), &poses());
        assert_eq!((moves.len(), unknown), (0, 0), "two of three asked");
        asks.insert(AgentId(3), ask(3, true, 3));
        // Robot 4 asks for the other direction: its own group, incomplete.
        asks.insert(AgentId(4), ask(3, false, 3));
        let (moves, _) = complete_groups(&asks, &doors(), &poses());
        assert_eq!(moves.len(), 1);
        let ids: Vec<AgentId> = moves[0].landings.iter().map(|(id, _)| *id).collect();
        assert_eq!(ids, vec![AgentId(1), AgentId(2), AgentId(3)]);
        // Too many asking for a size is no group either: a lost member is
        // left out of the size its teammates state.
        asks.insert(AgentId(4), ask(3, true, 3));
        assert!(complete_groups(&asks, &doors(), &poses()).0.is_empty());
    }

    #[test]
    fn robots_land_where_the_doors_say_with_their_headings_turned() {
        let asks = BTreeMap::from([(AgentId(2), ask(3, true, 1))]);
        let (moves, _) = complete_groups(&asks, &doors(), &poses());
        let (id, landed) = moves[0].landings[0];
        assert_eq!(id, AgentId(2));
        // (0.2, −0.3): 0.3 out of the first door and 0.2 to its left
        // (along is −x): 0.3 out of the second (+x) and 0.2 to its left
        // (+y), heading turned by +90°.
        assert!(
            (landed.position - Vec2::new(0.3, 5.2)).norm() < 1e-12,
            "{landed:?}"
        );
        assert!((landed.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // And back out.
        let asks = BTreeMap::from([(AgentId(2), ask(3, false, 1))]);
        let out = BTreeMap::from([(AgentId(2), landed)]);
        let (moves, _) = complete_groups(&asks, &doors(), &out);
        let back = moves[0].landings[0].1;
        assert!((back.position - Vec2::new(0.2, -0.3)).norm() < 1e-12);
        assert!(back.heading.abs() < 1e-12);
    }

    #[test]
    fn asks_for_no_door_or_from_no_robot_are_dropped() {
        let asks = BTreeMap::from([(AgentId(1), ask(7, true, 1)), (AgentId(9), ask(3, true, 1))]);
        let (moves, unknown) = complete_groups(&asks, &doors(), &poses());
        assert!(moves.is_empty());
        assert_eq!(unknown, 1);
    }
}
