//! The mission's outcome on a map ([`MissionOutcome`]): which building was
//! the target, when each phase ran, when the target and the subject were
//! first sensed, and where everyone ended up.
//!
//! Filled by the [`super::Collector`] from the world's reports (detections
//! as they happen, the subject's true position and the robots' poses at
//! the run's last counted tick) and the team's phase events.

use crate::report::{MissionOutcome, PhaseSpan, TeamEvent};
use crate::scenario::Scenario;
use mission_kit::Fact;
use std::collections::BTreeMap;
use world::TickReport;

/// The plan's phases in order, each with its stages.
pub fn phases_of(scenario: &Scenario) -> Vec<(String, Vec<u32>)> {
    let mut out: Vec<(String, Vec<u32>)> = Vec::new();
    for (k, phase) in scenario.phases.iter().enumerate() {
        let Some(name) = phase else { continue };
        match out.last_mut() {
            Some((last, stages)) if last == name => stages.push(k as u32),
            _ => out.push((name.clone(), vec![k as u32])),
        }
    }
    out
}

/// The facts `report`'s detections teach their robots, learned at its
/// time by the robot that sensed each (as `WorldTick::facts_for` gives
/// them to the agents).
pub fn sensed_facts(report: &TickReport) -> impl Iterator<Item = (String, Fact)> + '_ {
    (report.detections.iter()).filter_map(|d| {
        let f = d.fact.as_ref()?;
        let fact = Fact {
            value: f.value.clone(),
            learned_at: report.time,
            by: d.agent,
            tracking: f.tracking,
        };
        Some((f.name.clone(), fact))
    })
}

/// Notes every kind's first sighting in `report`.
pub fn note_sightings(first: &mut BTreeMap<String, f64>, report: &TickReport) {
    for d in &report.detections {
        first.entry(d.kind.clone()).or_insert(report.time);
    }
}

/// The outcome, from the last counted report and the phase events; `None`
/// for a scenario without a map.
pub fn outcome(
    scenario: &Scenario,
    last: Option<&TickReport>,
    events: &[TeamEvent],
    first_sighting: BTreeMap<String, f64>,
) -> Option<MissionOutcome> {
    let (map, choice) = scenario.map.as_ref()?;
    let phases = phases_of(scenario)
        .into_iter()
        .map(|(name, stages)| {
            let (first, last_k) = (stages[0], *stages.last().expect("a phase has a stage"));
            let start = (events.iter())
                .filter(|e| e.k >= first)
                .map(|e| e.time)
                .reduce(f64::min);
            // Left the phase: reached stage last_k + 1 (or finished); the
            // last agent's event says when all had.
            let end = (events.iter())
                .filter(|e| e.k > last_k && e.entered == e.team)
                .map(|e| e.time)
                .reduce(f64::min);
            PhaseSpan {
                name,
                stages,
                start,
                end,
            }
        })
        .collect();
    // Inside the target: in its rooms (its inset's, if it has one).
    let target = map.buildings[choice.building].rooms();
    let (mut inside, mut base, mut elsewhere) = (Vec::new(), Vec::new(), Vec::new());
    if let Some(r) = last {
        for (id, pose) in &r.poses {
            if target.contains(pose.position) {
                inside.push(id.0);
            } else if map.base.contains(pose.position) {
                base.push(id.0);
            } else {
                elsewhere.push(id.0);
            }
        }
    }
    let subject = last.and_then(|r| r.subject);
    let final_positions = (last.iter())
        .flat_map(|r| r.poses.iter())
        .map(|(id, p)| (id.0, [p.position.x, p.position.y]))
        .collect();
    Some(MissionOutcome {
        target: choice.name.clone(),
        subject_spot: [choice.subject.x, choice.subject.y],
        first_sighting,
        phases,
        subject_final: subject.map(|s| [s.x, s.y]),
        subject_in_safe_zone: subject.is_some_and(|s| {
            map.safe_zone_of(choice.building)
                .is_some_and(|z| z.contains(s))
        }),
        robots_in_target: inside,
        robots_at_base: base,
        robots_elsewhere: elsewhere,
        final_positions,
        first_sighted_by: BTreeMap::new(),
        decided: BTreeMap::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Entry;
    use mission_kit::{AgentId, Pose, Vec2};

    fn event(time: f64, k: u32, entered: usize) -> TeamEvent {
        TeamEvent {
            time,
            tick: (time / 0.02).round() as u64,
            k,
            mode: "execute".into(),
            label: String::new(),
            entry: Entry::Last,
            agent: 1,
            entered,
            team: 8,
        }
    }

    #[test]
    fn phases_group_consecutive_stages_by_name() {
        let s = crate::scenario::build("securing-a-building", 0).unwrap();
        let phases = phases_of(&s);
        let names: Vec<&str> = phases.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["FIND", "ISOLATE", "RESCUE", "FOLLOW-THROUGH"]);
        // Every stage in exactly one phase, in order.
        let stages: Vec<u32> = phases.iter().flat_map(|(_, s)| s.clone()).collect();
        assert_eq!(stages, (0..s.plan.len() as u32).collect::<Vec<_>>());
    }

    #[test]
    fn the_outcome_places_each_robot_and_times_each_phase() {
        let s = crate::scenario::build("securing-a-building", 0).unwrap();
        let (map, choice) = s.map.clone().unwrap();
        let target = map.buildings[choice.building].rooms().centroid();
        let base = map.base.center();
        let far = Vec2::new(-100.0, -100.0);
        let poses: BTreeMap<AgentId, Pose> = [(1, target), (2, base), (3, far), (4, target)]
            .into_iter()
            .map(|(id, p)| (AgentId(id), Pose::new(p.x, p.y, 0.0)))
            .collect();
        let last = TickReport {
            tick: 500,
            time: 10.0,
            poses,
            links: Default::default(),
            contacts: Vec::new(),
            detections: Vec::new(),
            commands: Default::default(),
            subject: map.safe_zone_of(choice.building).map(|z| z.center()),
            hand_overs: Vec::new(),
        };
        let phases = phases_of(&s);
        let find_last = *phases[0].1.last().unwrap();
        // FIND starts at 0, and ends when the last agent reaches the
        // stage after it (the first agent's entry does not end it).
        let events = [
            event(0.0, 0, 8),
            event(4.0, find_last + 1, 3),
            event(5.0, find_last + 1, 8),
        ];
        let sightings: BTreeMap<String, f64> = [("target".to_string(), 3.5)].into();
        let o = outcome(&s, Some(&last), &events, sightings.clone()).unwrap();
        assert_eq!(o.target, choice.name);
        assert_eq!(o.robots_in_target, [1, 4]);
        assert_eq!(o.robots_at_base, [2]);
        assert_eq!(o.robots_elsewhere, [3]);
        assert!(o.subject_in_safe_zone);
        assert_eq!(o.first_sighting, sightings);
        assert_eq!((o.phases[0].start, o.phases[0].end), (Some(0.0), Some(5.0)));
        assert_eq!(o.phases[1].start, Some(4.0));
        assert_eq!(o.phases[1].end, None);
        assert_eq!(o.phases[3].start, None);
        // A subject outside the safe zone, and no map: said so.
        let outside = TickReport {
            subject: Some(far),
            hand_overs: Vec::new(),
            ..last
        };
        assert!(
            !outcome(&s, Some(&outside), &events, BTreeMap::new())
                .unwrap()
                .subject_in_safe_zone
        );
        let r5 = crate::scenario::build("robotarium-5", 0).unwrap();
        assert!(outcome(&r5, None, &events, BTreeMap::new()).is_none());
    }

    #[test]
    fn a_sighting_is_noted_once_at_its_first_time() {
        let mut first = BTreeMap::new();
        let mut r = TickReport {
            tick: 1,
            time: 0.5,
            poses: BTreeMap::new(),
            links: Default::default(),
            contacts: Vec::new(),
            detections: vec![world::Detection::new(AgentId(2), "target", Vec2::zeros())],
            commands: Default::default(),
            subject: None,
            hand_overs: Vec::new(),
        };
        note_sightings(&mut first, &r);
        r.time = 0.7;
        note_sightings(&mut first, &r);
        assert_eq!(first, [("target".to_string(), 0.5)].into());
    }
}
