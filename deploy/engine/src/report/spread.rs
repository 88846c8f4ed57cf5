//! Switch spreads (Algorithm 1): how far apart in time the agents that
//! run a stage entered each of its phases, team by team.
//!
//! A phase belongs to the stage whose behavior runs in it, as
//! `Plan::running_behavior` says: Execute(k) belongs to stage k; Assemble(k) to
//! stage k − 1, whose end it marks (bₖ₋₁ keeps running while 𝒢ₖ is
//! assembled); finishing the plan (Assemble(M), M stages) to the last
//! stage. The start, Assemble(0), is no switch (every agent is in it at
//! t = 0) and is left out.
//!
//! Each team of that stage (the plan file's `teams.NAME`) gives its own
//! spread: from the first of its members to enter the phase to the last.
//! The teams of one stage may reach a phase far apart by design (two
//! teams out of each other's range each run their consensus alone), so a
//! team-wide figure would measure the plan, not the switching. Agents in
//! none of the stage's teams (they hold still through it) do not count;
//! a team of one agent has no spread; a team some of whose members never
//! entered the phase (an unfinished run) gives none for it.

use super::{AgentTimeline, RunReport, TeamEvent};
use mission_kit::{AgentId, Mode, Phase, Plan};
use plan_file::StageTeam;
use serde::Serialize;
use std::collections::BTreeMap;

/// How far apart one team of a stage entered one phase: its first
/// member's entry to its last's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwitchSpread {
    /// The phase: behavior index (from 0; the plan's length once
    /// finished) and `"assemble"`, `"execute"` or `"finished"`.
    pub k: u32,
    pub mode: String,
    /// What the phase is, e.g. `execute 1 (formation-with-leader)`.
    pub label: String,
    /// The stage the phase belongs to, its team (`teams.NAME`) and the
    /// team's members.
    pub stage: u32,
    pub team: String,
    pub members: Vec<u32>,
    /// When its first and its last member entered the phase (s).
    pub first: f64,
    pub last: f64,
    /// `last - first` (s).
    pub spread: f64,
}

impl RunReport {
    /// The switch spread of every phase switch of the plan, per team of
    /// the stage the phase belongs to (see the module's doc), in plan
    /// order and, within a phase, by team name. `stage_teams` is the
    /// run's scenario's (`Scenario::stage_teams`); the entry times are the
    /// report's `timelines`.
    pub fn switch_spreads(&self, stage_teams: &[Vec<StageTeam>]) -> Vec<SwitchSpread> {
        switch_spreads(&self.timelines, &self.events, stage_teams)
    }
}

impl SwitchSpread {
    /// Whether the graph the framework kept up to this switch joins the
    /// whole team: the constrained graph (`Plan::constrained_graph`) of
    /// the phase before it, Execute(k − 1) before Assemble(k) and
    /// Assemble(k) before Execute(k). Then its edges kept the members
    /// within Δ of each other while they decided; otherwise parts of the
    /// team may be out of each other's range and decide alone.
    /// `plan` is the run's.
    pub fn held_together(&self, plan: &Plan) -> bool {
        let before = match self.mode.as_str() {
            "execute" => Phase::new(self.k, Mode::Assemble),
            _ => Phase::new(self.k.saturating_sub(1), Mode::Execute),
        };
        let graph = plan.constrained_graph(before);
        let Some(&first) = self.members.first() else {
            return true;
        };
        let reached = graph.hop_distances(AgentId(first));
        (self.members.iter()).all(|&id| reached.contains_key(&AgentId(id)))
    }
}

/// [`RunReport::switch_spreads`] from a run's timelines (entry times) and
/// team events (the phases' labels).
pub fn switch_spreads(
    timelines: &[AgentTimeline],
    events: &[TeamEvent],
    stage_teams: &[Vec<StageTeam>],
) -> Vec<SwitchSpread> {
    let by_id: BTreeMap<u32, &AgentTimeline> = timelines.iter().map(|t| (t.id, t)).collect();
    let stages = stage_teams.len() as u32;
    let mut spreads = Vec::new();
    for k in 0..=stages {
        // (phase, the stage it belongs to): Assemble(k) ends stage k - 1.
        let mut switches = Vec::new();
        if k > 0 {
            switches.push((Phase::new(k, Mode::Assemble), k - 1));
        }
        if k < stages {
            switches.push((Phase::new(k, Mode::Execute), k));
        }
        for (phase, stage) in switches {
            let (mode, label) = label_of(events, phase, stages);
            for team in &stage_teams[stage as usize] {
                if team.members.len() < 2 {
                    continue;
                }
                let entries: Option<Vec<f64>> = (team.members.iter())
                    .map(|id| by_id.get(&id.0).and_then(|t| reached(t, phase)))
                    .collect();
                let Some(entries) = entries else { continue };
                let first = entries.iter().copied().fold(f64::INFINITY, f64::min);
                let last = entries.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                spreads.push(SwitchSpread {
                    k: phase.k,
                    mode: mode.clone(),
                    label: label.clone(),
                    stage,
                    team: team.name.clone(),
                    members: team.members.iter().map(|id| id.0).collect(),
                    first,
                    last,
                    spread: last - first,
                });
            }
        }
    }
    spreads
}

/// When the agent of `timeline` first was in `phase` or later, if it got
/// there: Execute(k) is the start of its behavior k (or of a later one);
/// Assemble(k) is the end of its behavior k − 1, when it left it (or the
/// start of a later one).
fn reached(timeline: &AgentTimeline, phase: Phase) -> Option<f64> {
    let starts = (timeline.behaviors.iter())
        .filter(|b| b.k >= phase.k)
        .map(|b| b.start);
    let ends = (timeline.behaviors.iter())
        .filter(|b| phase.mode == Mode::Assemble && b.k + 1 >= phase.k)
        .filter_map(|b| b.end);
    starts.chain(ends).reduce(f64::min)
}

/// The phase's mode and label as the team events give them (`finished`
/// past the last stage); if no event names it, `execute k`, `assemble k`
/// or `finished`.
fn label_of(events: &[TeamEvent], phase: Phase, stages: u32) -> (String, String) {
    let finished = phase.k >= stages;
    let mode = if finished {
        "finished"
    } else {
        phase.mode.as_str()
    };
    let label = (events.iter())
        .find(|e| e.k == phase.k && e.mode == mode)
        .map(|e| e.label.clone())
        .unwrap_or_else(|| match finished {
            true => mode.to_string(),
            false => phase.to_string(),
        });
    (mode.to_string(), label)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{BehaviorSpan, Entry};
    use mission_kit::{Behavior, Graph};
    use std::sync::Arc;

    fn team(name: &str, ids: &[u32]) -> StageTeam {
        StageTeam {
            name: name.into(),
            members: ids.iter().copied().map(AgentId).collect(),
        }
    }

    /// Agent `id` executing behavior k over `spans[k]` (start, end).
    fn timeline(id: u32, spans: &[(f64, Option<f64>)]) -> AgentTimeline {
        AgentTimeline {
            id,
            control_effort: 0.0,
            behaviors: (spans.iter().enumerate())
                .map(|(k, &(start, end))| BehaviorSpan {
                    k: k as u32,
                    behavior: format!("b{k}"),
                    ran: format!("b{k}"),
                    start,
                    end,
                })
                .collect(),
        }
    }

    /// Two stages run by teams `red` = {1, 2} and `blue` = {3, 4}; blue
    /// finishes stage 0 forty seconds after red, by design. Agent 5 runs
    /// no team's part and `solo` = {6} is a team of one: neither counts.
    fn two_teams() -> (Vec<AgentTimeline>, Vec<Vec<StageTeam>>) {
        let timelines = vec![
            timeline(1, &[(1.0, Some(10.0)), (11.0, Some(20.0))]),
            timeline(2, &[(1.1, Some(10.2)), (11.05, Some(20.1))]),
            timeline(3, &[(1.0, Some(50.0)), (52.0, Some(60.0))]),
            timeline(4, &[(1.2, Some(50.3)), (52.1, Some(60.4))]),
            timeline(5, &[(0.5, Some(90.0)), (95.0, Some(99.0))]),
            timeline(6, &[(7.0, Some(70.0)), (80.0, Some(85.0))]),
        ];
        let stage = vec![
            team("blue", &[3, 4]),
            team("red", &[1, 2]),
            team("solo", &[6]),
        ];
        (timelines, vec![stage.clone(), stage])
    }

    fn spreads_of(spreads: &[SwitchSpread]) -> Vec<(String, String, u32, f64)> {
        (spreads.iter())
            .map(|s| {
                let rounded = (s.spread * 1e6).round() / 1e6;
                (s.mode.clone(), s.team.clone(), s.k, rounded)
            })
            .collect()
    }

    #[test]
    fn two_teams_entering_a_phase_apart_give_a_spread_each() {
        let (timelines, stages) = two_teams();
        let spreads = switch_spreads(&timelines, &[], &stages);
        let s = |mode: &str, team: &str, k: u32, spread: f64| {
            (mode.to_string(), team.to_string(), k, spread)
        };
        assert_eq!(
            spreads_of(&spreads),
            vec![
                s("execute", "blue", 0, 0.2),
                s("execute", "red", 0, 0.1),
                // Not the 40.3 s between red's first and blue's last.
                s("assemble", "blue", 1, 0.3),
                s("assemble", "red", 1, 0.2),
                s("execute", "blue", 1, 0.1),
                s("execute", "red", 1, 0.05),
                s("finished", "blue", 2, 0.4),
                s("finished", "red", 2, 0.1),
            ]
        );
        let blue_assembling = &spreads[2];
        assert_eq!((blue_assembling.first, blue_assembling.last), (50.0, 50.3));
        assert_eq!(
            (blue_assembling.stage, &blue_assembling.members[..]),
            (0, &[3, 4][..])
        );
        assert_eq!(blue_assembling.label, "assemble 1", "no event names it");
    }

    #[test]
    fn a_team_not_all_in_a_phase_gives_no_spread_for_it() {
        let (mut timelines, stages) = two_teams();
        // Agent 4 never left behavior 0: blue neither assembled 1 nor
        // executed it nor finished.
        timelines[3].behaviors.truncate(1);
        timelines[3].behaviors[0].end = None;
        let spreads = switch_spreads(&timelines, &[], &stages);
        let blue: Vec<u32> = (spreads.iter())
            .filter(|s| s.team == "blue")
            .map(|s| s.k)
            .collect();
        assert_eq!(blue, vec![0], "only Execute(0)");
        assert_eq!(spreads.iter().filter(|s| s.team == "red").count(), 4);
    }

    #[test]
    fn labels_come_from_the_team_events() {
        let (timelines, stages) = two_teams();
        let event = TeamEvent {
            time: 1.0,
            tick: 100,
            k: 0,
            mode: "execute".into(),
            label: "execute 0 (meet)".into(),
            entry: Entry::First,
            agent: 1,
            entered: 1,
            team: 6,
        };
        let spreads = switch_spreads(&timelines, &[event], &stages);
        assert_eq!(spreads[0].label, "execute 0 (meet)");
        assert_eq!(spreads.last().unwrap().label, "finished");
    }

    #[test]
    fn a_team_is_held_together_only_if_the_graph_before_the_switch_joins_it() {
        // Stage 0: red linked (1-2), blue not (3, 4); stage 1: both linked.
        let hold = |pairs: &[(u32, u32)]| -> Arc<dyn Behavior> {
            let mut g = Graph::from_pairs(pairs.iter().copied());
            (1..=4).for_each(|i| g.add_node(AgentId(i)));
            Arc::new(behaviors::Hold::new(g, 0.0))
        };
        let plan = Plan::new(
            (1..=4).map(AgentId),
            vec![hold(&[(1, 2)]), hold(&[(1, 2), (3, 4)])],
        )
        .unwrap();
        let (timelines, stages) = two_teams();
        let held: Vec<(String, String, u32, bool)> = (switch_spreads(&timelines, &[], &stages)
            .iter())
        .map(|s| (s.mode.clone(), s.team.clone(), s.k, s.held_together(&plan)))
        .collect();
        let h = |mode: &str, team: &str, k: u32, held: bool| {
            (mode.to_string(), team.to_string(), k, held)
        };
        assert_eq!(
            held,
            vec![
                h("execute", "blue", 0, false), // assembling 𝒢₀: no (3, 4)
                h("execute", "red", 0, true),
                h("assemble", "blue", 1, false), // executing b₀: 𝒢₀
                h("assemble", "red", 1, true),
                h("execute", "blue", 1, true), // assembling 𝒢₀ ∪ 𝒢₁
                h("execute", "red", 1, true),
                h("finished", "blue", 2, true), // executing b₁
                h("finished", "red", 2, true),
            ]
        );
    }
}
