//! Simulated sensors: what robots notice about the world.
//!
//! The world calls every [`Sensor`] once per tick, after physics, with a
//! read-only [`WorldView`] (poses, static geometry, line of sight) and
//! publishes what they return as [`Detection`]s in the tick report. A
//! detection is generic (who saw what kind of thing where), so mission
//! code can give meaning to kinds such as `"target"`, `"entrance"` or
//! `"subject"` without the world knowing about missions.
//!
//! A detection may also carry the [`SensedFact`] it teaches its robot
//! (e.g. `target` = the building's name); the world node sends those to
//! the robot in its tick ([`wire::Sensed`]).
//!
//! [`MarkerSensor`] is the generic one: fixed markers, seen by a robot
//! within a sensing radius and with a clear line of sight.
//! [`crate::MissionSensor`] is the "Securing a Building" one (target
//! marker, entrance, subject), built from a map by [`crate::map_load`].

use crate::statics::StaticGeometry;
use mission_kit::{AgentId, Pose, Vec2};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use wire::SensedFact;

/// One robot noticing one thing this tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// The robot that sensed it.
    pub agent: AgentId,
    /// What it is (sensor-defined, e.g. `"target"`).
    pub kind: String,
    /// Where it is (m, world frame).
    pub position: Vec2,
    /// The fact this sighting teaches the robot, if the sensor gives one.
    #[serde(default)]
    pub fact: Option<SensedFact>,
}

impl Detection {
    /// A sighting that teaches no fact.
    pub fn new(agent: AgentId, kind: impl Into<String>, position: Vec2) -> Self {
        Detection {
            agent,
            kind: kind.into(),
            position,
            fact: None,
        }
    }

    pub fn with_fact(mut self, fact: SensedFact) -> Self {
        self.fact = Some(fact);
        self
    }
}

/// What a sensor may read each tick.
pub struct WorldView<'a> {
    pub tick: u64,
    /// Simulated time (s).
    pub time: f64,
    pub poses: &'a BTreeMap<AgentId, Pose>,
    pub geometry: &'a StaticGeometry,
    line_of_sight: &'a dyn Fn(Vec2, Vec2) -> bool,
    /// Robots whose agents were lost ([`crate::World::mark_lost`]).
    pub lost: &'a BTreeSet<AgentId>,
}

/// No robot lost.
static NONE_LOST: BTreeSet<AgentId> = BTreeSet::new();

impl<'a> WorldView<'a> {
    /// A view with the given line-of-sight test (the world passes its ray
    /// cast; a test may pass [`StaticGeometry::geometric_line_of_sight`]).
    pub fn new(
        tick: u64,
        time: f64,
        poses: &'a BTreeMap<AgentId, Pose>,
        geometry: &'a StaticGeometry,
        line_of_sight: &'a dyn Fn(Vec2, Vec2) -> bool,
    ) -> Self {
        WorldView {
            tick,
            time,
            poses,
            geometry,
            line_of_sight,
            lost: &NONE_LOST,
        }
    }

    /// The view with `lost` as the robots whose agents were lost.
    pub fn with_lost(mut self, lost: &'a BTreeSet<AgentId>) -> Self {
        self.lost = lost;
        self
    }

    /// Whether no wall or building edge cuts the segment from `a` to `b`.
    pub fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        (self.line_of_sight)(a, b)
    }
}

/// A simulated sensor. `Send` so a world can move to the thread that runs
/// its network node.
pub trait Sensor: Send {
    /// What the robots sense this tick. Called once per tick, in the order
    /// the sensors were added; the result should be in a deterministic order.
    fn sense(&mut self, view: &WorldView<'_>) -> Vec<Detection>;

    /// The position of the subject this sensor simulates, if any (for
    /// reports: where the subject really is, seen or not).
    fn subject(&self) -> Option<Vec2> {
        None
    }
}

/// A thing at a fixed point, e.g. a target building's marker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    pub kind: String,
    pub position: Vec2,
}

impl Marker {
    pub fn new(kind: impl Into<String>, position: Vec2) -> Self {
        Marker {
            kind: kind.into(),
            position,
        }
    }
}

/// Markers seen within `radius` (centre to marker) with line of sight.
///
/// Sight is checked to a point `MarkerSensor::STANDOFF` short of the
/// marker, so a marker painted on a building's wall is seen from outside
/// rather than hidden by the wall it sits on. Every tick in sight gives a
/// detection; deduplication is the consumer's choice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarkerSensor {
    pub markers: Vec<Marker>,
    pub radius: f64,
    /// The robots that carry this sensor (`None`: all of them).
    pub carriers: Option<BTreeSet<AgentId>>,
}

impl MarkerSensor {
    /// How far short of a marker sight is checked (m).
    pub const STANDOFF: f64 = 1e-3;

    pub fn new(markers: Vec<Marker>, radius: f64) -> Self {
        MarkerSensor {
            markers,
            radius,
            carriers: None,
        }
    }

    /// Only these robots carry the sensor.
    pub fn carried_by(mut self, ids: impl IntoIterator<Item = AgentId>) -> Self {
        self.carriers = Some(ids.into_iter().collect());
        self
    }
}

impl Sensor for MarkerSensor {
    fn sense(&mut self, view: &WorldView<'_>) -> Vec<Detection> {
        let mut out = Vec::new();
        for (&agent, pose) in view.poses {
            if self.carriers.as_ref().is_some_and(|c| !c.contains(&agent)) {
                continue;
            }
            for m in &self.markers {
                let to = m.position - pose.position;
                let d = to.norm();
                if d > self.radius {
                    continue;
                }
                let visible = d <= Self::STANDOFF
                    || view.line_of_sight(pose.position, m.position - to * (Self::STANDOFF / d));
                if visible {
                    out.push(Detection::new(agent, m.kind.clone(), m.position));
                }
            }
        }
        out
    }
}
