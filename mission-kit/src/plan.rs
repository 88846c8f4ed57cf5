//! Plans: the ordered sequence of behaviors a team runs (paper, Section II:
//! a mission is a sequence b₁, b₂, …, b_M with graphs 𝒢₁, 𝒢₂, …).
//!
//! This first plan type is an in-memory list; plan files with teams,
//! stages, loops and branches build on it. A plan is checked when it is
//! made, so nothing runs with an edge to a robot that is not in the team.

use crate::behavior::{Behavior, Keep};
use crate::decision::Decision;
use crate::facts::{Fact, Facts};
use crate::graph::Graph;
use crate::ids::AgentId;
use crate::phase::{Mode, Phase};
use std::collections::BTreeSet;
use std::sync::Arc;
use thiserror::Error;

/// Why a plan was refused. Each variant names the behavior (by position,
/// from 0, and name) and the offending agent, so the author can find it.
#[derive(Debug, Error, PartialEq)]
pub enum PlanError {
    #[error("the plan has no behaviors")]
    NoBehaviors,
    #[error("the plan's team is empty")]
    EmptyTeam,
    #[error("behavior {index} ({name}) requires an edge to {agent}, which is not in the team")]
    UnknownAgent {
        index: usize,
        name: String,
        agent: AgentId,
    },
    #[error("behavior {index} ({name}) cannot go on without {lost}: {why}")]
    CannotDrop {
        index: usize,
        name: String,
        /// The lost agents, e.g. "agent 3" or "agents 3, 4".
        lost: String,
        why: String,
    },
}

/// What the swarm does when an agent is lost mid-run (its process died or
/// its host was cut off: its liveliness token vanished). A plan chooses it
/// (`[mission] on_agent_lost`); the world acts on it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnAgentLost {
    /// The world holds the lost robot still (an obstacle to the others)
    /// and runs on; behaviors that need the lost agent do not complete, so
    /// the run usually ends at its time limit, unless the agent comes back
    /// (a restarted process rejoins where its neighbours are).
    #[default]
    Continue,
    /// The lost agent leaves the team: the world holds its robot still (an
    /// obstacle), and every agent runs the plan without it
    /// ([`Plan::without`]): its edges leave the required graphs, cycles
    /// close over the robots left, a tree is re-joined around it. The run
    /// finishes when every agent left has finished. Where a behavior of
    /// the plan cannot go on without it (a formation's leader), the run
    /// stops as with `Abort`, saying which behavior and why; every
    /// behavior is checked, those already run too (the world does not
    /// know how far each agent is), so the check errs on the side of
    /// stopping.
    Drop,
    /// The world stops at once: no robot gets another command (every
    /// robot stands still from the tick the loss is noticed), and the run
    /// ends with `stopped: agent_lost`.
    Abort,
}

impl OnAgentLost {
    /// The plan file's word for it.
    pub fn as_str(self) -> &'static str {
        match self {
            OnAgentLost::Continue => "continue",
            OnAgentLost::Abort => "abort",
            OnAgentLost::Drop => "drop",
        }
    }
}

/// An ordered list of behaviors run by a team, one after another.
#[derive(Clone, Debug)]
pub struct Plan {
    team: BTreeSet<AgentId>,
    behaviors: Vec<Arc<dyn Behavior>>,
    /// The team with no edges: the graph past the end of the plan.
    no_edges: Graph,
    /// 𝒢ₖ₋₁ ∪ 𝒢ₖ for k = 1..len (index k − 1), the assembly graphs,
    /// built once: every agent asks for its phase's graph every tick.
    assembly: Vec<Graph>,
    /// What the plan decides at run time, in order ([`crate::decision`]).
    decisions: Vec<Arc<dyn Decision>>,
}

impl Plan {
    /// Checks that the team is not empty, that there is at least one
    /// behavior and that every required edge joins two team members.
    pub fn new(
        team: impl IntoIterator<Item = AgentId>,
        behaviors: Vec<Arc<dyn Behavior>>,
    ) -> Result<Plan, PlanError> {
        let team: BTreeSet<AgentId> = team.into_iter().collect();
        if team.is_empty() {
            return Err(PlanError::EmptyTeam);
        }
        if behaviors.is_empty() {
            return Err(PlanError::NoBehaviors);
        }
        for (index, b) in behaviors.iter().enumerate() {
            if let Some(agent) = b.required_graph().nodes().find(|n| !team.contains(n)) {
                return Err(PlanError::UnknownAgent {
                    index,
                    name: b.name().to_string(),
                    agent,
                });
            }
        }
        Ok(Plan::of(team, behaviors))
    }

    /// The plan of checked parts, with its graphs built.
    fn of(team: BTreeSet<AgentId>, behaviors: Vec<Arc<dyn Behavior>>) -> Plan {
        let assembly = (behaviors.windows(2))
            .map(|w| w[0].required_graph().union(w[1].required_graph()))
            .collect();
        Plan {
            no_edges: Graph::empty(team.iter().copied()),
            team,
            behaviors,
            assembly,
            decisions: Vec::new(),
        }
    }

    /// The plan that decides `decisions` at run time, in this order (each
    /// sees the answers of those before it).
    pub fn with_decisions(mut self, decisions: Vec<Arc<dyn Decision>>) -> Plan {
        self.decisions = decisions;
        self
    }

    /// What the plan decides at run time.
    pub fn decisions(&self) -> &[Arc<dyn Decision>] {
        &self.decisions
    }

    /// The derived facts of agent `me` ([`crate::decision`]): every
    /// decision of the plan taken, in order, for the live team (the plan's
    /// team without `dropped`), knowing `facts` and the answers of the
    /// decisions before it. Derived facts carry no time (`learned_at` 0)
    /// and `me` as who learned them; in an agent's view of the facts they
    /// replace sensed ones of the same name.
    pub fn derive(&self, me: AgentId, facts: &Facts, dropped: &BTreeSet<AgentId>) -> Facts {
        let mut derived = Facts::new();
        if self.decisions.is_empty() {
            return derived;
        }
        let live: BTreeSet<AgentId> = self.team.difference(dropped).copied().collect();
        let mut view = facts.clone();
        for d in &self.decisions {
            for (name, value) in d.decide(&live, &view) {
                let fact = Fact {
                    value,
                    learned_at: 0.0,
                    by: me,
                    tracking: false,
                };
                view.set(name.clone(), fact.clone());
                derived.set(name, fact);
            }
        }
        derived
    }

    /// The plan run with the `derived` facts ([`Plan::derive`]) and
    /// without `dropped`: the decided branches taken ([`Plan::resolved`]),
    /// then the dropped agents out ([`Plan::without`]).
    pub fn run_with(
        &self,
        derived: &Facts,
        dropped: &BTreeSet<AgentId>,
    ) -> Result<Plan, PlanError> {
        if self.decisions.is_empty() {
            return self.without(dropped);
        }
        self.resolved(derived).without(dropped)
    }

    /// The plan agent `me` runs, and its derived facts: [`Plan::derive`]
    /// then [`Plan::run_with`]. The one rule an agent's brain and a run's
    /// books rebuild the plan by (each calls the two halves itself when it
    /// keeps its plan while the decisions stay the same), so both run the
    /// same.
    pub fn as_run(
        &self,
        me: AgentId,
        facts: &Facts,
        dropped: &BTreeSet<AgentId>,
    ) -> Result<(Plan, Facts), PlanError> {
        let derived = self.derive(me, facts, dropped);
        Ok((self.run_with(&derived, dropped)?, derived))
    }

    /// The plan with every branch on a decided fact taken
    /// ([`Behavior::resolve`]) for the `derived` facts ([`Plan::derive`]).
    /// Same length, same decisions; a branch whose value is not decided
    /// yet stays a branch. Resolve the plan as written, then take the lost
    /// agents out ([`Plan::without`]).
    pub fn resolved(&self, derived: &Facts) -> Plan {
        let behaviors = (self.behaviors.iter())
            .map(|b| b.resolve(derived).unwrap_or_else(|| b.clone()))
            .collect();
        Plan::of(self.team.clone(), behaviors).with_decisions(self.decisions.clone())
    }

    pub fn team(&self) -> impl Iterator<Item = AgentId> + '_ {
        self.team.iter().copied()
    }

    pub fn len(&self) -> usize {
        self.behaviors.len()
    }

    pub fn is_empty(&self) -> bool {
        self.behaviors.is_empty()
    }

    /// Behavior `k` (from 0), if the plan has one.
    pub fn behavior(&self, k: usize) -> Option<&Arc<dyn Behavior>> {
        self.behaviors.get(k)
    }

    /// The plan for the team without `lost` (`on_agent_lost = "drop"`):
    /// every behavior rebuilt for the robots left
    /// ([`crate::behavior::without`]; those already run too, which changes
    /// nothing, and so the one still running while the next graph is
    /// assembled is rebuilt as well). Computed from the plan as written with
    /// every agent lost so far, so each agent arrives at the same plan
    /// whatever its phase and whatever order it heard of the losses in.
    pub fn without(&self, lost: &BTreeSet<AgentId>) -> Result<Plan, PlanError> {
        let named = || {
            let ids: Vec<String> = lost.iter().map(|a| a.0.to_string()).collect();
            match ids.len() {
                1 => format!("agent {}", ids[0]),
                _ => format!("agents {}", ids.join(", ")),
            }
        };
        let behaviors = (self.behaviors.iter().enumerate())
            .map(|(index, b)| {
                crate::behavior::without(b, lost).map_err(|why| PlanError::CannotDrop {
                    index,
                    name: b.name().to_string(),
                    lost: named(),
                    why,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(
            Plan::of(self.team.difference(lost).copied().collect(), behaviors)
                .with_decisions(self.decisions.clone()),
        )
    }

    /// 𝒢ₖ, or the empty graph past the end of the plan.
    pub fn required_graph(&self, k: usize) -> &Graph {
        self.behaviors
            .get(k)
            .map_or(&self.no_edges, |b| b.required_graph())
    }
}

/// What runs in each phase (Algorithm 1): the one place that answers it for
/// the agent's brain and for the books of a run.
impl Plan {
    /// The behavior whose controller runs in `phase`: bₖ while executing
    /// it, bₖ₋₁ while assembling 𝒢ₖ (the previous behavior keeps running
    /// while the next graph is built), none before the first or after the
    /// last.
    pub fn running_behavior(&self, phase: Phase) -> Option<&Arc<dyn Behavior>> {
        let k = phase.k as usize;
        match phase.mode {
            Mode::Execute => self.behavior(k),
            Mode::Assemble if k > 0 && k < self.len() => self.behavior(k - 1),
            Mode::Assemble => None,
        }
    }

    /// The graph the running behavior needs in `phase` (see
    /// [`Plan::running_behavior`]); `None` when nothing runs.
    pub fn running_graph(&self, phase: Phase) -> Option<&Graph> {
        self.running_behavior(phase).map(|b| b.required_graph())
    }

    /// The graph whose edges get connectivity rows in `phase`: 𝒢ₖ while
    /// executing bₖ; 𝒢ₖ₋₁ ∪ 𝒢ₖ while assembling 𝒢ₖ (𝒢₀ at the start, the
    /// last graph once finished).
    pub fn constrained_graph(&self, phase: Phase) -> &Graph {
        let k = phase.k as usize;
        match phase.mode {
            Mode::Execute => self.required_graph(k),
            Mode::Assemble if k == 0 => self.required_graph(0),
            Mode::Assemble if k >= self.len() => self.required_graph(k - 1),
            Mode::Assemble => &self.assembly[k - 1],
        }
    }

    /// The extra constraints (Section V-B) in force in `phase`: those of
    /// bₖ while executing it, of bₖ₋₁ and bₖ while assembling 𝒢ₖ (the same
    /// rule as [`Plan::constrained_graph`]).
    pub fn keeps_in(&self, phase: Phase) -> Vec<&Keep> {
        let k = phase.k as usize;
        let of = |i: usize| self.behavior(i).map(|b| b.keeps()).unwrap_or(&[]);
        match phase.mode {
            Mode::Execute => of(k).iter().collect(),
            Mode::Assemble if k == 0 => of(0).iter().collect(),
            Mode::Assemble => of(k - 1).iter().chain(of(k)).collect(),
        }
    }

    /// How a phase reads in reports: `("assemble", "assemble graph of 1
    /// (formation-with-leader)")`, `("execute", "execute 0 (cyclic-pursuit)")`
    /// or `("finished", "finished")` past the last behavior. Behaviors are
    /// numbered from 0, as `Phase::k`.
    pub fn phase_label(&self, phase: Phase) -> (String, String) {
        let k = phase.k as usize;
        let name = |k: usize| self.behavior(k).map_or("?", |b| b.name()).to_string();
        if k >= self.len() {
            return ("finished".into(), "finished".into());
        }
        match phase.mode {
            Mode::Assemble => (
                "assemble".into(),
                format!("assemble graph of {k} ({})", name(k)),
            ),
            Mode::Execute => ("execute".into(), format!("execute {k} ({})", name(k))),
        }
    }
}
