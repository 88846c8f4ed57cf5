//! The consensus sequencer of Algorithm 1: agents agree, with no
//! supervisor, on when a behavior is done (σ) and when the next graph is
//! assembled (η).
//!
//! Each agent is in a [`Phase`]: assembling the graph 𝒢ₖ of behavior k, or
//! executing behavior k. In each phase it shares one value (σᵢ while
//! executing, ηᵢ while assembling) tagged with the phase, and updates it
//! from its local completion flag sᵢ and its neighbours' values:
//!
//! - [`ConsensusRule::Averaging`], the paper's update:
//!   vᵢ⁺ = sᵢ·(Σⱼ∈𝒩ᵢ vⱼ + 1)/(|𝒩ᵢ| + 1); switch when vᵢ > v̄ (σ̄ or η̄).
//! - [`ConsensusRule::MinPlus`], an exact variant (docs/design.md §3):
//!   cᵢ⁺ = sᵢ·(1 + min over j ∈ 𝒩ᵢ ∪ {i} of cⱼ); switch when cᵢ ≥ n.
//!
//! Phase tags: a neighbour in a later phase counts as done (1, or n), one in
//! an earlier phase as not done (0), so a value left over from another phase
//! never holds an agent back or pushes it on.
//!
//! Thresholds. With one agent stuck at s = 0 the averaging values settle
//! below 1 at a fixed point that rises towards 1 with the graph's diameter
//! (path of 8: 0.9984; so σ̄ = 0.99 switches falsely). Because the update is
//! monotone and starts at 0, the values never exceed that fixed point, so
//! any v̄ above it is safe: [`stuck_agent_fixed_point`] computes it and
//! [`safe_averaging_threshold`] puts v̄ halfway between it and 1. The
//! min-plus rule needs no such care: cᵢ is at most the hop distance to the
//! nearest agent with s = 0, so with n ≥ the diameter no agent ever switches
//! while another is not done, at any diameter.

use mission_kit::{AgentId, Graph};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// The phase types live in the vocabulary (one type for the sequencer,
/// the wire and the books); re-exported here where Algorithm 1 uses them.
pub use mission_kit::phase::{Mode, Phase};

/// What an agent shares for consensus: its value, tagged with its phase.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConsensusValue {
    pub phase: Phase,
    pub value: f64,
}

/// The update and switching rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum ConsensusRule {
    /// The paper's averaging, switching when σ > `sigma_bar` (executing)
    /// or η > `eta_bar` (assembling).
    Averaging { sigma_bar: f64, eta_bar: f64 },
    /// Min-plus counting, switching when c ≥ `n`; take n ≥ the diameter of
    /// the communication graph.
    MinPlus { n: u32 },
}

/// A change of phase, reported by [`Sequencer::step`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Switch {
    pub from: Phase,
    pub to: Phase,
}

/// One agent's sequencer over a plan of `behaviors` behaviors.
#[derive(Clone, Debug)]
pub struct Sequencer {
    rule: ConsensusRule,
    behaviors: u32,
    phase: Phase,
    value: f64,
}

impl Sequencer {
    pub fn new(rule: ConsensusRule, behaviors: usize) -> Self {
        Sequencer::starting_at(rule, behaviors, Phase::START)
    }

    /// A sequencer that starts in `phase` (e.g. a robot that joins late).
    pub fn starting_at(rule: ConsensusRule, behaviors: usize, phase: Phase) -> Self {
        Sequencer {
            rule,
            behaviors: behaviors as u32,
            phase,
            value: 0.0,
        }
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn rule(&self) -> ConsensusRule {
        self.rule
    }

    /// Past the last behavior: the plan is done.
    pub fn is_finished(&self) -> bool {
        self.phase.k >= self.behaviors
    }

    /// The value to share this tick.
    pub fn shared(&self) -> ConsensusValue {
        ConsensusValue {
            phase: self.phase,
            value: self.value,
        }
    }

    /// σᵢ while executing, ηᵢ while assembling.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// The value a neighbour's report counts as, from this agent's phase.
    fn counted(&self, v: &ConsensusValue) -> f64 {
        let done = match self.rule {
            ConsensusRule::Averaging { .. } => 1.0,
            ConsensusRule::MinPlus { n } => n as f64,
        };
        match v.phase.cmp(&self.phase) {
            std::cmp::Ordering::Greater => done,
            std::cmp::Ordering::Less => 0.0,
            std::cmp::Ordering::Equal => v.value.clamp(0.0, done),
        }
    }

    /// One tick of Algorithm 1. `local_done` is sᵢ for the current phase
    /// (executing: the behavior's completion test; assembling: every
    /// required edge of 𝒢ₖ is within Δ). `neighbors` are the values heard
    /// from 𝒩ᵢ this tick (non-finite values count as 0). Returns the switch,
    /// if this tick made one.
    pub fn step(&mut self, local_done: bool, neighbors: &[ConsensusValue]) -> Option<Switch> {
        if self.is_finished() {
            return None;
        }
        let s = if local_done { 1.0 } else { 0.0 };
        let heard = neighbors.iter().filter(|v| v.value.is_finite());
        let (next, switch) = match self.rule {
            ConsensusRule::Averaging { sigma_bar, eta_bar } => {
                let (mut sum, mut count) = (0.0, 0usize);
                for v in heard {
                    sum += self.counted(v);
                    count += 1;
                }
                let next = s * (sum + 1.0) / (count as f64 + 1.0);
                let bar = match self.phase.mode {
                    Mode::Execute => sigma_bar,
                    Mode::Assemble => eta_bar,
                };
                (next, next > bar)
            }
            ConsensusRule::MinPlus { n } => {
                let least = heard.map(|v| self.counted(v)).fold(self.value, f64::min);
                let next = s * (1.0 + least);
                (next, next >= n as f64)
            }
        };
        if switch {
            let from = self.phase;
            self.phase = from.next();
            self.value = 0.0;
            Some(Switch {
                from,
                to: self.phase,
            })
        } else {
            self.value = next;
            None
        }
    }
}

/// The largest value any agent's averaging update settles at when one agent
/// is stuck at s = 0 and all others of its connected component have s = 1,
/// over every choice of the stuck agent: the fixed point of
/// vᵢ = (Σⱼ vⱼ + 1)/(dᵢ + 1), v_z = 0, on z's component. More stuck agents
/// only lower the values, so this is the worst case. Returns 0 for graphs
/// whose components all have fewer than two nodes.
///
/// Per component, because no value crosses from one component to another:
/// on the whole graph a component without the stuck agent settles at
/// exactly 1, so the threshold would be 1 and `v > v̄` would never pass (the
/// deadlock of Algorithm 1 on a disconnected 𝒢ₖ: two teams, as in every
/// securing-a-building stage). With the threshold above every component's
/// own fixed point, each component switches when all of *its* agents are
/// done, which is what the min-plus rule does too (its count is at most the
/// hop distance to the nearest stuck agent, within the component).
pub fn stuck_agent_fixed_point(graph: &Graph) -> f64 {
    graph
        .components()
        .iter()
        .map(|c| {
            let others: BTreeSet<AgentId> = graph.nodes().filter(|n| !c.contains(n)).collect();
            connected_fixed_point(&graph.without(&others))
        })
        .fold(0.0, f64::max)
}

/// [`stuck_agent_fixed_point`] of a connected graph.
fn connected_fixed_point(graph: &Graph) -> f64 {
    let ids: Vec<AgentId> = graph.nodes().collect();
    let n = ids.len();
    if n < 2 {
        return 0.0;
    }
    let index = |id: AgentId| ids.binary_search(&id).expect("node of the graph");
    let mut worst = 0.0f64;
    for z in 0..n {
        // (dᵢ + 1)vᵢ − Σⱼ vⱼ = 1 for i ≠ z, v_z = 0.
        let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut rhs = nalgebra::DVector::<f64>::zeros(n);
        for (i, &id) in ids.iter().enumerate() {
            if i == z {
                m[(i, i)] = 1.0;
                continue;
            }
            m[(i, i)] = graph.degree(id) as f64 + 1.0;
            for j in graph.neighbors(id) {
                m[(i, index(j))] -= 1.0;
            }
            rhs[i] = 1.0;
        }
        if let Some(v) = m.lu().solve(&rhs) {
            worst = worst.max(v.iter().copied().fold(0.0, f64::max));
        }
    }
    worst
}

/// σ̄ = η̄ halfway between [`stuck_agent_fixed_point`] and 1: no agent
/// switches while another is stuck, with margin for rounding.
pub fn safe_averaging_threshold(graph: &Graph) -> f64 {
    let fp = stuck_agent_fixed_point(graph);
    fp + (1.0 - fp) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_are_ordered_as_algorithm_1_runs() {
        let p0 = Phase::START;
        let p1 = p0.next();
        let p2 = p1.next();
        assert_eq!(
            p1,
            Phase {
                k: 0,
                mode: Mode::Execute
            }
        );
        assert_eq!(
            p2,
            Phase {
                k: 1,
                mode: Mode::Assemble
            }
        );
        assert!(p0 < p1 && p1 < p2);
    }

    #[test]
    fn fixed_point_of_the_threshold_trap() {
        let ids: Vec<AgentId> = (0..8).map(AgentId).collect();
        // docs/design.md §3 measured 0.9984 (path), 0.957 (cycle), 0.5 (complete).
        let path = stuck_agent_fixed_point(&Graph::line(&ids));
        assert!((path - 0.9984).abs() < 5e-4, "{path}");
        let cycle = stuck_agent_fixed_point(&Graph::cycle(&ids));
        assert!((cycle - 0.957).abs() < 5e-3, "{cycle}");
        let complete = stuck_agent_fixed_point(&Graph::complete(&ids));
        assert!((complete - 0.5).abs() < 0.05, "{complete}");
    }
}
