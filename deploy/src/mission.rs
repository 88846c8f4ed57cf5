//! The mission's outcome on a map (DESIGN §6, issue 4's report): which
//! building was the target, when each phase ran, when the target and the
//! subject were first sensed, and where everyone ended up.
//!
//! Filled by the [`crate::collect::Collector`] from the world's reports
//! (detections as they happen, the subject's true position and the robots'
//! poses at the run's last counted tick) and the team's phase events.

use crate::report::TeamEvent;
use crate::scenarios::Scenario;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use world::TickReport;

/// One phase of the plan (`phase = "…"` on its stages).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseSpan {
    pub name: String,
    /// The plan's stages in this phase (indices k).
    pub stages: Vec<u32>,
    /// When the first agent entered the phase's first stage (s).
    pub start: Option<f64>,
    /// When the last agent left its last stage (s); `null` if not yet.
    pub end: Option<f64>,
}

/// The outcome of a mission on a map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MissionOutcome {
    /// The target building the seed chose, and the subject's spot in it.
    pub target: String,
    pub subject_spot: [f64; 2],
    /// First sighting (s) of each kind of thing the sensors report
    /// (`target`, `entrance`, `subject`).
    pub first_sighting: BTreeMap<String, f64>,
    pub phases: Vec<PhaseSpan>,
    /// Where the subject really is at the end, and whether in the safe zone.
    pub subject_final: Option<[f64; 2]>,
    pub subject_in_safe_zone: bool,
    /// Robots (ids) inside the target building's outline at the end.
    pub robots_in_target: Vec<u32>,
    /// Robots inside the base at the end.
    pub robots_at_base: Vec<u32>,
    /// Robots in neither.
    pub robots_elsewhere: Vec<u32>,
    /// Every robot's position at the end (id → [x, y]).
    pub final_positions: BTreeMap<u32, [f64; 2]>,
}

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

impl MissionOutcome {
    /// The outcome's lines of `baton run`'s summary.
    pub fn summarise(&self, s: &mut String) {
        let t = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |t| format!("{t:.2} s"));
        let _ = writeln!(
            s,
            "target building: {} (subject at [{:.2}, {:.2}]); first seen: {}",
            self.target,
            self.subject_spot[0],
            self.subject_spot[1],
            if self.first_sighting.is_empty() {
                "nothing".to_string()
            } else {
                (self.first_sighting.iter())
                    .map(|(k, v)| format!("{k} {v:.2} s"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        );
        for p in &self.phases {
            let _ = writeln!(s, "phase {:<15} {} to {}", p.name, t(p.start), t(p.end));
        }
        let ids = |v: &[u32]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
            }
        };
        let _ = writeln!(
            s,
            "end: subject {} the safe zone{}; robots in the target: {}; at the base: {}; elsewhere: {}",
            if self.subject_in_safe_zone {
                "in"
            } else {
                "NOT in"
            },
            self.subject_final
                .map_or_else(String::new, |[x, y]| format!(" (at [{x:.3}, {y:.3}])")),
            ids(&self.robots_in_target),
            ids(&self.robots_at_base),
            ids(&self.robots_elsewhere)
        );
        for id in &self.robots_elsewhere {
            if let Some([x, y]) = self.final_positions.get(id) {
                let _ = writeln!(s, "  robot {id} ended at [{x:.3}, {y:.3}]");
            }
        }
    }
}
