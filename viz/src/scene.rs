//! [`Scene`]: what the bridge knows before the first message arrives.
//!
//! The wire (docs/design.md §5) carries what changes: poses, links, phases,
//! telemetry, events. What does not change — the walls, the buildings, the
//! base and safe zone, Δ, the teams, and each behavior's required graph —
//! comes from the scenario, which every part of a swarm builds from its
//! name and seed (`baton viz robotarium-5` builds it too). The `deploy`
//! crate turns a scenario into a `Scene`; this crate never sees a plan.

use mission_kit::{AgentId, Vec2};
use std::collections::BTreeSet;

/// A closed polygon (walls, buildings, zones), vertices in order; the
/// closing edge back to the first vertex is implied.
pub type Polygon = Vec<Vec2>;

/// A named polygon: a building, the base, the safe zone.
#[derive(Clone, Debug, PartialEq)]
pub struct Area {
    pub name: String,
    pub outline: Polygon,
}

/// A team: its name and its robots. Each team gets one colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Team {
    pub name: String,
    pub members: Vec<AgentId>,
}

/// One behavior of the plan, as the viewer shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage {
    /// The behavior's name (e.g. `cyclic_pursuit`).
    pub behavior: String,
    /// Its required graph, each pair once.
    pub required: Vec<(AgentId, AgentId)>,
}

/// The static picture of one swarm; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The scenario's name (the recording's application id is `baton`,
    /// its recording name this).
    pub name: String,
    /// Every robot, in id order.
    pub robots: Vec<AgentId>,
    pub teams: Vec<Team>,
    /// Radius of a robot body (m), for the points' size.
    pub robot_radius: f64,
    /// Δ, the radio range (m).
    pub delta: f64,
    /// The arena boundary and interior walls (each a closed polygon or,
    /// for a lone wall, a two-point polygon).
    pub walls: Vec<Polygon>,
    pub buildings: Vec<Area>,
    pub base: Option<Area>,
    pub safe_zone: Option<Area>,
    /// The plan's behaviors in order (index k).
    pub stages: Vec<Stage>,
}

/// Where an agent is in its plan: behavior index and whether it is
/// assembling that behavior's graph (mirrors `Phase`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PhaseView {
    pub k: u32,
    pub assembling: bool,
}

impl Scene {
    /// A scene with robots and Δ only (no walls, one team, no plan).
    pub fn bare(name: &str, robots: &[AgentId], delta: f64) -> Self {
        Scene {
            name: name.to_string(),
            robots: robots.to_vec(),
            teams: vec![Team {
                name: "team".into(),
                members: robots.to_vec(),
            }],
            robot_radius: 0.05,
            delta,
            walls: Vec::new(),
            buildings: Vec::new(),
            base: None,
            safe_zone: None,
            stages: Vec::new(),
        }
    }

    /// The team index of `id` (0 for robots in no team).
    pub fn team_of(&self, id: AgentId) -> usize {
        self.teams
            .iter()
            .position(|t| t.members.contains(&id))
            .unwrap_or(0)
    }

    /// The edges the running behaviors need in `phase` (docs/design.md §3):
    /// executing k, 𝒢ₖ; assembling k, 𝒢ₖ₋₁ ∪ 𝒢ₖ (the old behavior still
    /// runs while the new graph is built); past the plan, none.
    pub fn required_in(&self, phase: PhaseView) -> BTreeSet<(AgentId, AgentId)> {
        let k = phase.k as usize;
        let mut out = BTreeSet::new();
        if k >= self.stages.len() {
            return out;
        }
        let mut add = |k: usize| {
            if let Some(stage) = self.stages.get(k) {
                out.extend(stage.required.iter().map(|&(a, b)| ordered(a, b)));
            }
        };
        add(k);
        if phase.assembling && k >= 1 {
            add(k - 1);
        }
        out
    }
}

/// A pair with the smaller id first.
pub fn ordered(a: AgentId, b: AgentId) -> (AgentId, AgentId) {
    if a <= b { (a, b) } else { (b, a) }
}

/// The rectangle's outline, counter-clockwise from the lower left.
pub fn rectangle(min: Vec2, max: Vec2) -> Polygon {
    vec![min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assembling_needs_the_old_and_the_new_graph() {
        let ids: Vec<AgentId> = (1..=3).map(AgentId).collect();
        let mut s = Scene::bare("t", &ids, 1.0);
        s.stages = vec![
            Stage {
                behavior: "a".into(),
                required: vec![(AgentId(2), AgentId(1))],
            },
            Stage {
                behavior: "b".into(),
                required: vec![(AgentId(2), AgentId(3))],
            },
        ];
        let e12 = (AgentId(1), AgentId(2));
        let e23 = (AgentId(2), AgentId(3));
        let phase = |k, assembling| PhaseView { k, assembling };
        assert_eq!(s.required_in(phase(0, true)), [e12].into());
        assert_eq!(s.required_in(phase(0, false)), [e12].into());
        assert_eq!(s.required_in(phase(1, true)), [e12, e23].into());
        assert_eq!(s.required_in(phase(1, false)), [e23].into());
        assert!(s.required_in(phase(2, true)).is_empty());
    }
}
