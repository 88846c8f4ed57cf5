//! Contacts and collision counting.
//!
//! A [`Contact`] is a pair touching at the end of a tick (gap at most the
//! config's `contact_tolerance`): two robots, or a robot and a static
//! [`Obstacle`]. "Wall" in the counters means any static obstacle: a free
//! wall, a building edge or the arena boundary.
//!
//! [`ContactCounters`] counts since the world started, in two ways,
//! because they answer different questions: *contacts* count a pair once
//! when it starts touching (how many collisions happened), *contact ticks*
//! count every tick a pair is touching (how long robots spent in contact).
//! It also keeps the smallest centre-to-centre distance between any two
//! robots seen at any tick, the number a safety analysis compares with Dₐ.

use crate::statics::Obstacle;
use mission_kit::AgentId;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// Two things touching at the end of a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Contact {
    /// Two robots, smaller id first.
    Robots(AgentId, AgentId),
    /// A robot and a wall, building edge or the arena boundary.
    Obstacle(AgentId, Obstacle),
}

impl Contact {
    /// The robot–robot contact between `a` and `b`, in canonical order.
    pub fn robots(a: AgentId, b: AgentId) -> Contact {
        Contact::Robots(a.min(b), a.max(b))
    }

    pub fn involves(&self, id: AgentId) -> bool {
        match self {
            Contact::Robots(a, b) => *a == id || *b == id,
            Contact::Obstacle(a, _) => *a == id,
        }
    }

    pub fn is_robot_robot(&self) -> bool {
        matches!(self, Contact::Robots(..))
    }
}

/// Collision statistics since the world started.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactCounters {
    /// Robot–robot pairs that started touching.
    pub robot_robot_contacts: u64,
    /// Robot–obstacle pairs that started touching.
    pub robot_wall_contacts: u64,
    /// Sum over ticks of robot–robot pairs touching.
    pub robot_robot_contact_ticks: u64,
    /// Sum over ticks of robot–obstacle pairs touching.
    pub robot_wall_contact_ticks: u64,
    /// Smallest centre-to-centre distance between two robots at any tick
    /// (`None` with fewer than two robots).
    pub min_robot_distance: Option<f64>,
}

impl ContactCounters {
    /// Records one tick's contacts, given the previous tick's.
    pub(crate) fn record(&mut self, previous: &BTreeSet<Contact>, now: &[Contact]) {
        for c in now {
            let started = !previous.contains(c);
            if c.is_robot_robot() {
                self.robot_robot_contact_ticks += 1;
                self.robot_robot_contacts += started as u64;
            } else {
                self.robot_wall_contact_ticks += 1;
                self.robot_wall_contacts += started as u64;
            }
        }
    }

    /// Records one tick's smallest inter-robot distance.
    pub(crate) fn record_distance(&mut self, d: Option<f64>) {
        if let Some(d) = d {
            self.min_robot_distance = Some(self.min_robot_distance.map_or(d, |m| m.min(d)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lasting_contact_counts_once_but_ticks_every_time() {
        let mut c = ContactCounters::default();
        let touch = [Contact::robots(AgentId(2), AgentId(1))];
        assert_eq!(touch[0], Contact::Robots(AgentId(1), AgentId(2)));
        let mut prev = BTreeSet::new();
        for _ in 0..3 {
            c.record(&prev, &touch);
            prev = touch.iter().copied().collect();
        }
        assert_eq!(c.robot_robot_contacts, 1);
        assert_eq!(c.robot_robot_contact_ticks, 3);
        c.record(&BTreeSet::new(), &[]);
        c.record(&BTreeSet::new(), &touch);
        assert_eq!(c.robot_robot_contacts, 2);
        assert_eq!(c.robot_wall_contacts, 0);
    }
}
