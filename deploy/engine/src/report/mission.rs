//! A mission's outcome on its map, as the report gives it (computed by
//! the books, `crate::books::outcome`).

use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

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
    /// Which robot made each first sighting (kind → id).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub first_sighted_by: BTreeMap<String, u32>,
    /// What the plan decided at run time, as the books took the decisions
    /// from every robot's sightings (mission_kit::decision): e.g. `roles`
    /// = `"team-2 team-1"` (the teams in the roles' order), `search-1` =
    /// `"team-1=north-west team-2=south-west"`, `search-1.team-1` =
    /// `"north-west"`.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub decided: BTreeMap<String, String>,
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
        for (kind, by) in &self.first_sighted_by {
            let _ = writeln!(s, "first {kind} sighting by robot {by}");
        }
        // The decisions' summaries (a round, the roles), not each team's part.
        for (name, value) in self.decided.iter().filter(|(n, _)| !n.contains('.')) {
            let _ = writeln!(s, "decided {name}: {value}");
        }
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
