//! What the world node sends: [`WorldTick`]s and [`Event`]s.
//!
//! The conversions from the core's [`TickReport`] are plain functions
//! (testable without zenoh); [`Outbox`] puts the results on the swarm's
//! keys with their CBOR schema encoding: a lockstep world's ticks as
//! [`Delivery::Each`] (a lost tick would cost a deadline, so a full queue
//! waits), a real-time world's as [`Delivery::Latest`] (the next one
//! replaces it, and a dead link to one host must not stall the router that
//! carries everyone's), events as [`Delivery::Event`]. A failed put is
//! logged once and counted, never fatal: the run goes on.

use crate::contacts::ContactCounters;
use crate::sensor::Detection;
use crate::world::TickReport;
use mission_kit::AgentId;
use net::{Delivery, Gate};
use wire::{AgentPose, CollisionCounters, Event, EventKind, Keys, Sensed, WireMessage, WorldTick};

/// The `agent` (reporter) of the events the world itself publishes
/// (agent lost, notes): an id no scenario gives a robot.
pub const WORLD_REPORTER: AgentId = AgentId(u32::MAX);

/// The wire tick for a report, with the collision totals since the start
/// and the facts its detections teach ([`Sensed`], one per detection that
/// carries a fact, in detection order).
pub fn world_tick(report: &TickReport, contacts: &ContactCounters) -> WorldTick {
    WorldTick {
        version: WorldTick::VERSION,
        tick: report.tick,
        time: report.time,
        poses: report
            .poses
            .iter()
            .map(|(&id, &pose)| AgentPose { id, pose })
            .collect(),
        links: report.links.edges().map(|e| e.ends()).collect(),
        collisions: CollisionCounters {
            agent_agent: contacts.robot_robot_contacts,
            agent_wall: contacts.robot_wall_contacts,
        },
        sensed: report
            .detections
            .iter()
            .filter_map(|d| {
                d.fact.clone().map(|fact| Sensed {
                    agent: d.agent,
                    fact,
                })
            })
            .collect(),
        // Set by the Outbox, which knows the world's clock.
        realtime: false,
    }
}

/// The event for one detection, reported by the robot that sensed it.
pub fn detection_event(time: f64, d: &Detection) -> Event {
    Event {
        version: Event::VERSION,
        time,
        agent: d.agent,
        kind: EventKind::Detection {
            what: d.kind.clone(),
            position: d.position,
        },
    }
}

/// The detections of `report` that start a sighting: no detection of the
/// same robot and kind was in `previous` (the report published before).
/// Only these become events, so a robot that keeps a thing in sight for a
/// thousand ticks logs one event, not a thousand (its tick still carries
/// every tick's facts).
pub fn new_sightings<'a>(
    report: &'a TickReport,
    previous: Option<&'a TickReport>,
) -> impl Iterator<Item = &'a Detection> + 'a {
    report.detections.iter().filter(move |d| {
        !previous.is_some_and(|p| {
            p.detections
                .iter()
                .any(|q| q.agent == d.agent && q.kind == d.kind)
        })
    })
}

/// An event the world reports about itself or an agent.
pub fn world_event(time: f64, kind: EventKind) -> Event {
    Event {
        version: Event::VERSION,
        time,
        agent: WORLD_REPORTER,
        kind,
    }
}

/// Puts ticks and events on the swarm's keys.
pub struct Outbox {
    session: zenoh::Session,
    tick_key: String,
    events_key: String,
    /// The world steps on the wall clock: ticks say so and travel as
    /// [`Delivery::Latest`].
    realtime: bool,
    /// Puts that failed.
    pub failures: u64,
}

impl Outbox {
    pub fn new(session: zenoh::Session, keys: &Keys, realtime: bool) -> Self {
        Outbox {
            session,
            tick_key: keys.world_tick(),
            events_key: keys.events(),
            realtime,
            failures: 0,
        }
    }

    /// Whether the world steps on the wall clock.
    pub fn realtime(&self) -> bool {
        self.realtime
    }

    /// Puts a tick (marked real-time if the world is), tagged by `gate`
    /// (see `net::trust`).
    pub async fn tick(&mut self, mut tick: WorldTick, gate: &Gate) {
        let key = self.tick_key.clone();
        tick.realtime = self.realtime;
        let delivery = Delivery::periodic(self.realtime);
        self.put(&key, &tick, gate, delivery).await;
    }

    /// Puts an event, tagged by `gate`.
    pub async fn event(&mut self, event: &Event, gate: &Gate) {
        let key = self.events_key.clone();
        self.put(&key, event, gate, Delivery::Event).await;
    }

    async fn put<M: WireMessage>(
        &mut self,
        key: &str,
        message: &M,
        gate: &Gate,
        delivery: Delivery,
    ) {
        if let Err(e) = gate.put(&self.session, key, message, delivery).await {
            if self.failures == 0 {
                tracing::warn!(target: "baton::world", "{e} (further failures only counted)");
            } else {
                tracing::debug!(target: "baton::world", "{e}");
            }
            self.failures += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{World, WorldConfig};
    use mission_kit::{Pose, Vec2};

    #[test]
    fn tick_carries_poses_links_and_collisions() {
        let robots = [
            (AgentId(1), Pose::new(0.0, 0.0, 0.0)),
            (AgentId(2), Pose::new(0.3, 0.0, 0.0)),
            (AgentId(3), Pose::new(1.2, 0.0, 0.0)),
        ];
        let world = World::new(WorldConfig::robotarium(), &robots).unwrap();
        let contacts = ContactCounters {
            robot_wall_contacts: 2,
            ..ContactCounters::default()
        };
        let snapshot = world.snapshot();
        let t = world_tick(&snapshot, &contacts);
        assert_eq!(t.tick, 0);
        assert_eq!(t.poses.len(), 3);
        assert_eq!(
            t.pose_of(AgentId(2)),
            snapshot.poses.get(&AgentId(2)).copied()
        );
        assert_eq!(t.links, vec![(AgentId(1), AgentId(2))]);
        assert_eq!(t.collisions.agent_wall, 2);
        assert_eq!(WorldTick::decode(&t.encode()), Ok(t));
    }

    #[test]
    fn detection_is_reported_by_its_robot() {
        let d = Detection::new(AgentId(4), "target", Vec2::new(1.0, 2.0));
        let e = detection_event(0.5, &d);
        assert_eq!(e.agent, AgentId(4));
        assert_eq!(
            e.kind,
            EventKind::Detection {
                what: "target".into(),
                position: Vec2::new(1.0, 2.0)
            }
        );
        assert_eq!(
            world_event(0.0, EventKind::AgentLost { id: AgentId(4) }).agent,
            WORLD_REPORTER
        );
    }

    #[test]
    fn facts_ride_in_the_tick_and_only_new_sightings_become_events() {
        use mission_kit::FactValue;
        use wire::SensedFact;
        let world = World::new(
            WorldConfig::robotarium(),
            &[(AgentId(1), Pose::new(0.0, 0.0, 0.0))],
        )
        .unwrap();
        let mut first = world.snapshot();
        let fact = SensedFact::new("target", FactValue::Name("north".into()), false);
        first.detections = vec![
            Detection::new(AgentId(1), "target", Vec2::new(1.0, 0.0)).with_fact(fact.clone()),
            Detection::new(AgentId(1), "beacon", Vec2::new(2.0, 0.0)),
        ];
        let t = world_tick(&first, &ContactCounters::default());
        assert_eq!(
            t.sensed,
            vec![Sensed {
                agent: AgentId(1),
                fact
            }]
        );
        let mut second = first.clone();
        second
            .detections
            .push(Detection::new(AgentId(2), "target", Vec2::new(1.0, 0.0)));
        let kinds = |r: &TickReport, p: Option<&TickReport>| -> Vec<(u32, String)> {
            new_sightings(r, p)
                .map(|d| (d.agent.0, d.kind.clone()))
                .collect()
        };
        assert_eq!(kinds(&first, None).len(), 2);
        assert_eq!(
            kinds(&second, Some(&first)),
            vec![(2, "target".to_string())]
        );
    }
}
