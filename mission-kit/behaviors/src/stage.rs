//! [`Stage`]: one step of a plan in which each team runs its own behavior.
//!
//! docs/design.md §7: "a stage gives each team its behavior; required graph = union
//! of the teams'". For the framework a stage is just another behavior: the
//! sequencer assembles the union graph, then each agent runs its team's
//! controller and reports its team's completion test. Agents that belong to
//! no team of the stage hold still and count as done.
//!
//! A stage may end early on a fact (`until`): once agent i knows it (its
//! own sensor or gossip), sᵢ = 1 and ûᵢ = 0, so "patrol the next building
//! until the target is found" stops every team as the news spreads.

use mission_kit::behavior::{Behavior, BehaviorContext, Keep, Parameter, Without};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use mission_kit::map::HandOverAsk;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use thiserror::Error;

/// One team's part of a stage.
#[derive(Clone, Debug)]
pub struct TeamPart {
    pub team: String,
    pub members: BTreeSet<AgentId>,
    pub behavior: Arc<dyn Behavior>,
}

/// Why a stage was refused.
#[derive(Debug, Error, PartialEq)]
pub enum StageError {
    #[error("stage `{stage}` gives no team a behavior")]
    NoTeams { stage: String },
    #[error("stage `{stage}`: {agent} is in teams `{first}` and `{second}`")]
    AgentInTwoTeams {
        stage: String,
        agent: AgentId,
        first: String,
        second: String,
    },
    #[error(
        "stage `{stage}`: team `{team}`'s behavior {behavior} requires an edge to {agent}, who is not in the team"
    )]
    EdgeOutsideTeam {
        stage: String,
        team: String,
        behavior: String,
        agent: AgentId,
    },
}

/// A plan step: each team with its behavior, the union of their graphs.
#[derive(Clone, Debug)]
pub struct Stage {
    name: String,
    parts: Vec<TeamPart>,
    /// Each member's part (an index into `parts`): a stage of a thousand
    /// robots in two hundred teams finds an agent's part in O(log N).
    owner: BTreeMap<AgentId, usize>,
    graph: Graph,
    until: Option<String>,
    keeps: Vec<Keep>,
}

/// Each member's part in `parts`.
fn owners(parts: &[TeamPart]) -> BTreeMap<AgentId, usize> {
    (parts.iter().enumerate())
        .flat_map(|(i, p)| p.members.iter().map(move |&m| (m, i)))
        .collect()
}

impl Stage {
    /// Checks that there is at least one team, that no agent is in two
    /// teams and that each team's behavior only needs edges inside it.
    pub fn new(
        name: impl Into<String>,
        parts: Vec<TeamPart>,
        until: Option<String>,
    ) -> Result<Stage, StageError> {
        let name = name.into();
        if parts.is_empty() {
            return Err(StageError::NoTeams { stage: name });
        }
        for (i, a) in parts.iter().enumerate() {
            for b in &parts[i + 1..] {
                if let Some(&agent) = a.members.intersection(&b.members).next() {
                    return Err(StageError::AgentInTwoTeams {
                        stage: name,
                        agent,
                        first: a.team.clone(),
                        second: b.team.clone(),
                    });
                }
            }
            if let Some(agent) =
                (a.behavior.required_graph().nodes()).find(|n| !a.members.contains(n))
            {
                return Err(StageError::EdgeOutsideTeam {
                    stage: name,
                    team: a.team.clone(),
                    behavior: a.behavior.name().to_string(),
                    agent,
                });
            }
        }
        let graph = parts.iter().fold(Graph::default(), |g, p| {
            g.union(p.behavior.required_graph())
        });
        Ok(Stage {
            name,
            owner: owners(&parts),
            parts,
            graph,
            until,
            keeps: Vec::new(),
        })
    }

    /// The stage with extra constraints ([`Keep`], Section IV-B) that hold
    /// while it runs.
    pub fn with_keeps(mut self, keeps: Vec<Keep>) -> Stage {
        self.keeps = keeps;
        self
    }

    pub fn parts(&self) -> &[TeamPart] {
        &self.parts
    }

    /// The fact that ends the stage early, if any.
    pub fn until(&self) -> Option<&str> {
        self.until.as_deref()
    }

    /// The part agent `id` runs, if it is in one of the stage's teams.
    pub fn part_of(&self, id: AgentId) -> Option<&TeamPart> {
        self.owner.get(&id).map(|&i| &self.parts[i])
    }

    fn ended_by_fact(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.until.as_deref().is_some_and(|f| ctx.facts.is_known(f))
    }
}

impl Behavior for Stage {
    fn name(&self) -> &str {
        &self.name
    }

    /// The behavior of `me`'s team; the stage's name for an agent in none.
    fn name_for(&self, me: AgentId) -> &str {
        self.part_of(me)
            .map_or(&self.name, |p| p.behavior.name_for(me))
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        if self.ended_by_fact(ctx) {
            return Vec2::zeros();
        }
        match self.part_of(ctx.me) {
            Some(p) => p.behavior.nominal_control(ctx),
            None => Vec2::zeros(),
        }
    }

    fn cell(&self, ctx: &BehaviorContext<'_>) -> Option<Vec<Vec<Vec2>>> {
        if self.ended_by_fact(ctx) {
            return None;
        }
        self.part_of(ctx.me).and_then(|p| p.behavior.cell(ctx))
    }

    fn hand_over(&self, ctx: &BehaviorContext<'_>) -> Option<HandOverAsk> {
        if self.ended_by_fact(ctx) {
            return None;
        }
        self.part_of(ctx.me).and_then(|p| p.behavior.hand_over(ctx))
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.ended_by_fact(ctx)
            || self
                .part_of(ctx.me)
                .is_none_or(|p| p.behavior.is_complete(ctx))
    }

    fn parameters(&self) -> Vec<Parameter> {
        self.parts
            .iter()
            .flat_map(|p| p.behavior.parameters())
            .collect()
    }

    fn keeps(&self) -> &[Keep] {
        &self.keeps
    }

    /// Each team's behavior with its decided branches taken (the graph
    /// follows); `None` if no part has one.
    fn resolve(&self, view: &mission_kit::facts::Facts) -> Option<Arc<dyn Behavior>> {
        let resolved: Vec<_> = self
            .parts
            .iter()
            .map(|p| p.behavior.resolve(view))
            .collect();
        if resolved.iter().all(Option::is_none) {
            return None;
        }
        let parts: Vec<TeamPart> = (self.parts.iter().zip(resolved))
            .map(|(p, r)| TeamPart {
                behavior: r.unwrap_or_else(|| p.behavior.clone()),
                ..p.clone()
            })
            .collect();
        let graph = parts.iter().fold(Graph::default(), |g, p| {
            g.union(p.behavior.required_graph())
        });
        Some(Arc::new(Stage {
            name: self.name.clone(),
            owner: self.owner.clone(),
            parts,
            graph,
            until: self.until.clone(),
            keeps: self.keeps.clone(),
        }))
    }

    /// Each team's behavior without its lost members; a team with nobody
    /// left leaves the stage (a stage with no team left holds everyone).
    fn without(&self, lost: &BTreeSet<AgentId>) -> Without {
        if !lost
            .iter()
            .any(|&a| self.parts.iter().any(|p| p.members.contains(&a)))
        {
            return Without::SameLaw;
        }
        let mut parts = Vec::new();
        for p in &self.parts {
            let members: BTreeSet<AgentId> = p.members.difference(lost).copied().collect();
            if members.is_empty() {
                continue;
            }
            match mission_kit::behavior::without(&p.behavior, lost) {
                Ok(behavior) => parts.push(TeamPart {
                    team: p.team.clone(),
                    members,
                    behavior,
                }),
                Err(why) => return Without::Cannot(format!("team `{}`: {why}", p.team)),
            }
        }
        let graph = parts.iter().fold(Graph::default(), |g, p| {
            g.union(p.behavior.required_graph())
        });
        Without::Replaced(Arc::new(Stage {
            name: self.name.clone(),
            owner: owners(&parts),
            parts,
            graph,
            until: self.until.clone(),
            keeps: self.keeps.clone(),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Hold, Rendezvous};
    use mission_kit::NeighborState;
    use mission_kit::facts::{Fact, FactValue, Facts};

    fn team(name: &str, ids: &[u32], b: Arc<dyn Behavior>) -> TeamPart {
        TeamPart {
            team: name.into(),
            members: ids.iter().map(|&i| AgentId(i)).collect(),
            behavior: b,
        }
    }

    fn ctx<'a>(me: u32, x: Vec2, n: &'a [NeighborState], facts: &'a Facts) -> BehaviorContext<'a> {
        BehaviorContext {
            me: AgentId(me),
            position: x,
            heading: 0.0,
            elapsed: 0.0,
            neighbors: n,
            facts,
        }
    }

    #[test]
    fn each_team_runs_its_own_behavior_and_the_graph_is_the_union() {
        let a: Arc<dyn Behavior> =
            Arc::new(Rendezvous::new(Graph::from_pairs([(1, 2)]), 1.0, 0.01));
        let b: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(3, 4)]), 0.0));
        let s = Stage::new(
            "split",
            vec![team("a", &[1, 2], a), team("b", &[3, 4], b)],
            None,
        )
        .unwrap();
        assert_eq!(s.required_graph(), &Graph::from_pairs([(1, 2), (3, 4)]));
        let heard = [
            NeighborState {
                id: AgentId(2),
                position: Vec2::new(1.0, 0.0),
            },
            NeighborState {
                id: AgentId(4),
                position: Vec2::new(0.0, 1.0),
            },
        ];
        let none = Facts::new();
        // Agent 1 rendezvous towards 2; agent 3 holds (û = 0).
        assert!(s.nominal_control(&ctx(1, Vec2::zeros(), &heard, &none)).x > 0.0);
        assert_eq!(
            s.nominal_control(&ctx(3, Vec2::zeros(), &heard, &none)),
            Vec2::zeros()
        );
        // An agent in no team holds and is done.
        assert!(s.is_complete(&ctx(9, Vec2::zeros(), &heard, &none)));
        assert!(!s.is_complete(&ctx(1, Vec2::zeros(), &heard, &none)));
    }

    #[test]
    fn a_known_until_fact_ends_the_stage() {
        let a: Arc<dyn Behavior> =
            Arc::new(Rendezvous::new(Graph::from_pairs([(1, 2)]), 1.0, 0.01));
        let s = Stage::new("find", vec![team("a", &[1, 2], a)], Some("target".into())).unwrap();
        let heard = [NeighborState {
            id: AgentId(2),
            position: Vec2::new(1.0, 0.0),
        }];
        let mut facts = Facts::new();
        assert!(!s.is_complete(&ctx(1, Vec2::zeros(), &heard, &facts)));
        facts.learn(
            "target",
            Fact {
                value: FactValue::Name("b4".into()),
                learned_at: 3.0,
                by: AgentId(2),
                tracking: false,
            },
        );
        assert!(s.is_complete(&ctx(1, Vec2::zeros(), &heard, &facts)));
        assert_eq!(
            s.nominal_control(&ctx(1, Vec2::zeros(), &heard, &facts)),
            Vec2::zeros()
        );
    }

    #[test]
    fn overlapping_teams_and_edges_outside_a_team_are_refused() {
        let h = |pairs: &[(u32, u32)]| -> Arc<dyn Behavior> {
            Arc::new(Hold::new(Graph::from_pairs(pairs.iter().copied()), 0.0))
        };
        let err = Stage::new(
            "s",
            vec![team("a", &[1, 2], h(&[])), team("b", &[2, 3], h(&[]))],
            None,
        )
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "stage `s`: agent 2 is in teams `a` and `b`"
        );
        let err = Stage::new("s", vec![team("a", &[1, 2], h(&[(2, 5)]))], None).unwrap_err();
        assert!(
            err.to_string().contains("requires an edge to agent 5"),
            "{err}"
        );
        assert!(matches!(
            Stage::new("s", vec![], None),
            Err(StageError::NoTeams { .. })
        ));
    }
}
