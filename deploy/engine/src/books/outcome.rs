//! The mission's outcome on a map ([`MissionOutcome`]): which building was
//! the target, when each phase ran, when the target and the subject were
//! first sensed, and where everyone ended up.
//!
//! Filled by the [`super::Collector`] from the world's reports (detections
//! as they happen, the subject's true position and the robots' poses at
//! the run's last counted tick) and the team's phase events.

use crate::report::{MissionOutcome, PhaseSpan, TeamEvent};
use crate::scenario::Scenario;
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
    let target = &map.buildings[choice.building].outline;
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
        subject_in_safe_zone: subject.is_some_and(|s| map.safe_zone.contains(s)),
        robots_in_target: inside,
        robots_at_base: base,
        robots_elsewhere: elsewhere,
        final_positions,
    })
}
