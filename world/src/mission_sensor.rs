//! [`MissionSensor`]: what robots notice in "Securing a Building" — the
//! target building's marker, its entrance, and the subject — and the
//! subject's body itself (see [`crate::subject`]).
//!
//! Per tick, after physics:
//! 1. the subject, if found on an earlier tick, walks with its escort
//!    (robots within the escort radius and in line of sight); once inside
//!    the safe zone it never steps out of it (a rescued person waits there
//!    while the team leaves);
//! 2. every robot (id order) senses, each within the sensing radius
//!    (centre to thing) and with line of sight (the world's ray cast):
//!    - a target marker, from outside the target building and in front
//!      of the wall it is painted on (not through a door from inside;
//!      sight checked to a point 1 mm short of the marker, as
//!      [`crate::MarkerSensor`] does, so that wall does not hide it): kind
//!      `"target"`, fact [`FACT_TARGET`] = `Name(building)`;
//!    - the entrance (the middle of the gap): kind `"entrance"`, fact
//!      [`FACT_TARGET_ENTRANCE`] = `Point`;
//!    - the subject (its centre): kind `"subject"`, fact
//!      [`FACT_SUBJECT_POSITION`] = `Point`, tracking;
//! 3. if any robot sensed the subject, it is found (and walks from the
//!    next tick on).
//!
//! Every tick in sight gives a detection (so the subject's position is
//! tracked); the world node turns the facts into the tick's
//! [`wire::Sensed`] list for the agents and the start of each
//! sighting into an event.

use crate::sensor::{Detection, Sensor, WorldView};
use crate::subject::Subject;
use mission_kit::map::{FACT_SUBJECT_POSITION, FACT_TARGET, FACT_TARGET_ENTRANCE};
use mission_kit::{FactValue, Vec2};
use wire::SensedFact;

/// The sensor of one run: one target building, its markers and entrance,
/// one subject (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct MissionSensor {
    /// The target building's name (the value of the `target` fact).
    pub target: String,
    /// Its index in the world's buildings.
    pub target_building: usize,
    /// Each marker and the outward normal of the wall it is painted on:
    /// it is seen only from in front of that wall.
    pub markers: Vec<(Vec2, Vec2)>,
    /// The middle of its entrance.
    pub entrance: Option<Vec2>,
    pub subject: Subject,
    /// Sensing radius (m).
    pub radius: f64,
    /// Robots' disc radius (m), for the subject's collisions.
    pub robot_radius: f64,
    /// The world's step (s), for the subject's walk.
    pub dt: f64,
    /// Where the subject is safe: once inside it follows its escort only
    /// within it (a rescued person waits in the safe zone while the team
    /// leaves). `None`: it follows its escort anywhere.
    pub safe_zone: Option<mission_kit::Polygon>,
}

impl MissionSensor {
    /// How far short of a marker sight is checked (m).
    pub const STANDOFF: f64 = 1e-3;

    /// Where the subject is now.
    pub fn subject_position(&self) -> Vec2 {
        self.subject.position
    }
}

impl Sensor for MissionSensor {
    fn subject(&self) -> Option<Vec2> {
        Some(self.subject.position)
    }

    fn sense(&mut self, view: &WorldView<'_>) -> Vec<Detection> {
        let robots: Vec<Vec2> = view.poses.values().map(|p| p.position).collect();
        let in_zone = |p: Vec2| (self.safe_zone.as_ref()).is_some_and(|z| z.contains(p));
        let before = self.subject.position;
        if self.subject.found {
            let s = self.subject.position;
            // The robots that escort it: near, in sight, and driven (a lost
            // agent's robot is only a body the subject walks round).
            let escort: Vec<Vec2> = (view.poses.iter())
                .filter(|(id, _)| !view.lost.contains(id))
                .map(|(_, p)| p.position)
                .filter(|&x| {
                    (x - s).norm() <= self.subject.params.escort_radius && view.line_of_sight(x, s)
                })
                .collect();
            self.subject
                .step(&escort, &robots, self.robot_radius, view.geometry, self.dt);
            if in_zone(before) && !in_zone(self.subject.position) {
                self.subject.position = before;
            }
        }
        let subject = self.subject.position;
        let mut out = Vec::new();
        for (&agent, pose) in view.poses {
            let x = pose.position;
            let near = |p: Vec2| (p - x).norm() <= self.radius;
            let outside = view.geometry.building_containing(x) != Some(self.target_building);
            for &(m, facing) in &self.markers {
                let to = m - x;
                let d = to.norm();
                let seen = outside
                    && near(m)
                    && (x - m).dot(&facing) > 0.0
                    && (d <= Self::STANDOFF
                        || view.line_of_sight(x, m - to * (Self::STANDOFF / d)));
                if seen {
                    let name = FactValue::Name(self.target.clone());
                    out.push(
                        Detection::new(agent, "target", m).with_fact(SensedFact::new(
                            FACT_TARGET,
                            name,
                            false,
                        )),
                    );
                }
            }
            if let Some(e) = self.entrance
                && near(e)
                && view.line_of_sight(x, e)
            {
                let point = FactValue::Point([e.x, e.y]);
                out.push(
                    Detection::new(agent, "entrance", e).with_fact(SensedFact::new(
                        FACT_TARGET_ENTRANCE,
                        point,
                        false,
                    )),
                );
            }
            if near(subject) && view.line_of_sight(x, subject) {
                let point = FactValue::Point([subject.x, subject.y]);
                out.push(
                    Detection::new(agent, "subject", subject).with_fact(SensedFact::new(
                        FACT_SUBJECT_POSITION,
                        point,
                        true,
                    )),
                );
            }
        }
        if out.iter().any(|d| d.kind == "subject") {
            self.subject.found = true;
        }
        out
    }
}
