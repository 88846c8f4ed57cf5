//! Plans: the ordered sequence of behaviors a team runs (paper, Section II:
//! a mission is a sequence b₁, b₂, …, b_M with graphs 𝒢₁, 𝒢₂, …).
//!
//! This first plan type is an in-memory list; plan files with teams,
//! stages, loops and branches build on it. A plan is checked when it is
//! made, so nothing runs with an edge to a robot that is not in the team.

use crate::behavior::Behavior;
use crate::graph::Graph;
use crate::ids::AgentId;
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
}

/// An ordered list of behaviors run by a team, one after another.
#[derive(Clone, Debug)]
pub struct Plan {
    team: BTreeSet<AgentId>,
    behaviors: Vec<Arc<dyn Behavior>>,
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
        Ok(Plan { team, behaviors })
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

    /// 𝒢ₖ, or the empty graph past the end of the plan.
    pub fn required_graph(&self, k: usize) -> Graph {
        self.behaviors
            .get(k)
            .map(|b| b.required_graph().clone())
            .unwrap_or_else(|| Graph::empty(self.team.iter().copied()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behaviors::Hold;

    #[test]
    fn refuses_edges_to_agents_outside_the_team() {
        let b: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 9)]), 1.0));
        let err = Plan::new([1, 2, 3].map(AgentId), vec![b]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "behavior 0 (hold) requires an edge to agent 9, which is not in the team"
        );
        assert_eq!(Plan::new([], vec![]).unwrap_err(), PlanError::EmptyTeam);
        assert_eq!(
            Plan::new([AgentId(1)], vec![]).unwrap_err(),
            PlanError::NoBehaviors
        );
    }
}
