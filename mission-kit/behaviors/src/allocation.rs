//! Decisions of Securing a Building taken at run time (paper, Section V,
//! "Case Study"; [`mission_kit::decision`]): FIND's task allocation of
//! buildings to search teams, round by round ([`BuildingRound`]), ISOLATE's
//! split into maneuvering and security teams ([`Roles`]), and the
//! behavior a stage runs while the team agrees on an allocation
//! ([`TeamAllocation`]).
//!
//! Both decisions are functions of the live team and the facts an agent
//! knows, with every number that depends on the map fixed when the plan is
//! built, so every brain that knows the same decides the same: no
//! allocation is ever sent over the radio.
//!
//! # A round's answers
//! Round `search-2` answers `search-2.<team>` = the building that team
//! searches (a `Name` fact) for each team that got one, and `search-2` =
//! the whole round, `"team-1=north team-2=south-east"` (for reports and
//! for [`TeamAllocation`]'s test). A team left without a building gets no
//! `search-2.<team>`: its branch on it holds and is done
//! ([`crate::Absent::Done`]).
//!
//! # Losses
//! Every round is decided again for the live team whenever a robot is
//! dropped, as [`mission_kit::Plan::without`] rebuilds every behavior: a
//! team with a live member keeps its buildings; a team with none left
//! gets none, and the buildings it would have searched go to the others
//! in the rounds that follow.

use super::task_allocation::{ASSIGNMENT_RESOLUTION, matching};
use mission_kit::behavior::{Behavior, BehaviorContext, Parameter};
use mission_kit::decision::Decision;
use mission_kit::facts::{FactValue, Facts};
use mission_kit::geometry::Vec2;
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeSet;
use std::convert::Infallible;

/// A team as a decision sees it: its name in the plan and its members.
#[derive(Clone, Debug, PartialEq)]
pub struct DecidingTeam {
    pub name: String,
    pub members: BTreeSet<AgentId>,
}

impl DecidingTeam {
    fn is_live(&self, live: &BTreeSet<AgentId>) -> bool {
        !self.members.is_disjoint(live)
    }
}

/// One FIND round's task allocation (module docs): the buildings that no
/// earlier round gave out, one to each live team, least total travel
/// first (Kuhn–Munkres over `cost`).
#[derive(Clone, Debug)]
pub struct BuildingRound {
    fact: String,
    teams: Vec<DecidingTeam>,
    buildings: Vec<String>,
    /// cost[t][b]: how far team t travels to building b (m).
    cost: Vec<Vec<f64>>,
    earlier: Vec<String>,
}

impl BuildingRound {
    /// Round `fact` over `teams` and `buildings`, `cost[t][b]` the travel
    /// from team t's place to building b (finite, ≥ 0), after the rounds
    /// `earlier` (their facts, in order).
    ///
    /// # Panics
    /// If `cost` is not `teams.len()` rows of `buildings.len()` finite
    /// distances ≥ 0: the plan builder checks them.
    pub fn new(
        fact: impl Into<String>,
        teams: Vec<DecidingTeam>,
        buildings: Vec<String>,
        cost: Vec<Vec<f64>>,
        earlier: Vec<String>,
    ) -> BuildingRound {
        assert_eq!(cost.len(), teams.len(), "a cost row per team");
        for row in &cost {
            assert_eq!(row.len(), buildings.len(), "a cost per building");
            assert!(row.iter().all(|c| c.is_finite() && *c >= 0.0), "{row:?}");
        }
        BuildingRound {
            fact: fact.into(),
            teams,
            buildings,
            cost,
            earlier,
        }
    }

    /// The fact team `team`'s building is under: `<round>.<team>`.
    pub fn team_fact(round: &str, team: &str) -> String {
        format!("{round}.{team}")
    }

    /// The round's fact.
    pub fn fact(&self) -> &str {
        &self.fact
    }
}

impl Decision for BuildingRound {
    fn name(&self) -> &str {
        "task-allocation"
    }

    fn decide(&self, live: &BTreeSet<AgentId>, facts: &Facts) -> Vec<(String, FactValue)> {
        let given: BTreeSet<&str> = (self.earlier.iter())
            .flat_map(|round| {
                (self.teams.iter())
                    .filter_map(move |t| facts.name(&Self::team_fact(round, &t.name)))
            })
            .collect();
        let teams: Vec<usize> = (0..self.teams.len())
            .filter(|&t| self.teams[t].is_live(live))
            .collect();
        let open: Vec<usize> = (0..self.buildings.len())
            .filter(|&b| !given.contains(self.buildings[b].as_str()))
            .collect();
        let cost = |i: usize, k: usize| -> Result<i64, Infallible> {
            Ok((self.cost[teams[i]][open[k]] / ASSIGNMENT_RESOLUTION).round() as i64)
        };
        let Ok(mut pairs) = matching(teams.len(), open.len(), cost);
        pairs.sort();
        let mut out = Vec::new();
        let mut summary = Vec::new();
        for (i, k) in pairs {
            let (team, building) = (&self.teams[teams[i]].name, &self.buildings[open[k]]);
            out.push((
                Self::team_fact(&self.fact, team),
                FactValue::Name(building.clone()),
            ));
            summary.push(format!("{team}={building}"));
        }
        out.push((self.fact.clone(), FactValue::Name(summary.join(" "))));
        out
    }
}

/// ISOLATE's roles (module docs): the first role goes to the team of the
/// robot that first saw the target (the `finder` fact's reporter), the
/// others to the remaining live teams in the plan's order. Undecided
/// until the fact is known or while fewer teams than roles are live.
#[derive(Clone, Debug)]
pub struct Roles {
    fact: String,
    finder: String,
    teams: Vec<DecidingTeam>,
    roles: Vec<String>,
}

impl Roles {
    /// Roles `roles` over `teams`, answered under `fact`; the first role
    /// is the team whose robot reported `finder` first.
    pub fn new(
        fact: impl Into<String>,
        finder: impl Into<String>,
        teams: Vec<DecidingTeam>,
        roles: Vec<String>,
    ) -> Roles {
        Roles {
            fact: fact.into(),
            finder: finder.into(),
            teams,
            roles,
        }
    }

    /// The value of the roles fact for teams taking the roles in order:
    /// their names, space-separated.
    pub fn binding(teams: &[&str]) -> String {
        teams.join(" ")
    }
}

impl Decision for Roles {
    fn name(&self) -> &str {
        "roles"
    }

    /// `<fact>` = the binding ([`Roles::binding`]) and `<fact>.<role>` =
    /// that role's team.
    fn decide(&self, live: &BTreeSet<AgentId>, facts: &Facts) -> Vec<(String, FactValue)> {
        let Some(seen) = facts.get(&self.finder) else {
            return Vec::new();
        };
        let live_teams: Vec<&DecidingTeam> =
            self.teams.iter().filter(|t| t.is_live(live)).collect();
        let Some(first) = (live_teams.iter())
            .find(|t| t.members.contains(&seen.by))
            .or(live_teams.first())
        else {
            return Vec::new();
        };
        let order: Vec<&str> = std::iter::once(first.name.as_str())
            .chain(
                (live_teams.iter())
                    .filter(|t| t.name != first.name)
                    .map(|t| t.name.as_str()),
            )
            .take(self.roles.len())
            .collect();
        if order.len() < self.roles.len() {
            return Vec::new();
        }
        let mut out = vec![(self.fact.clone(), FactValue::Name(Roles::binding(&order)))];
        for (role, team) in self.roles.iter().zip(&order) {
            out.push((
                format!("{}.{role}", self.fact),
                FactValue::Name(team.to_string()),
            ));
        }
        out
    }
}

/// The stage behavior of a task allocation: the team holds (at the base,
/// where the plan gathers it) over `graph` until this agent knows the
/// round's answer, so the consensus that ends the stage means every
/// robot has decided.
#[derive(Clone, Debug)]
pub struct TeamAllocation {
    graph: Graph,
    fact: String,
}

impl TeamAllocation {
    pub fn new(graph: Graph, fact: impl Into<String>) -> Self {
        TeamAllocation {
            graph,
            fact: fact.into(),
        }
    }
}

impl Behavior for TeamAllocation {
    fn name(&self) -> &str {
        "task-allocation"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, _: &BehaviorContext<'_>) -> Vec2 {
        Vec2::zeros()
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        ctx.facts.is_known(&self.fact)
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![Parameter {
            name: "resolution",
            value: ASSIGNMENT_RESOLUTION,
            unit: "m",
            meaning: "travel distances are rounded to this before the assignment",
        }]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission_kit::facts::Fact;

    fn team(name: &str, ids: &[u32]) -> DecidingTeam {
        DecidingTeam {
            name: name.into(),
            members: ids.iter().map(|&i| AgentId(i)).collect(),
        }
    }

    fn all(ids: &[u32]) -> BTreeSet<AgentId> {
        ids.iter().map(|&i| AgentId(i)).collect()
    }

    /// Two teams, four buildings: team a is near w1 and w2, team b near e1 and e2.
    fn rounds() -> Vec<BuildingRound> {
        let teams = vec![team("a", &[1, 2]), team("b", &[3, 4])];
        let buildings = ["w1", "w2", "e1", "e2"].map(String::from).to_vec();
        let cost = vec![vec![1.0, 2.0, 5.0, 6.0], vec![6.0, 5.0, 1.5, 2.5]];
        (1..=2)
            .map(|r| {
                let earlier = (1..r).map(|e| format!("search-{e}")).collect();
                BuildingRound::new(
                    format!("search-{r}"),
                    teams.clone(),
                    buildings.clone(),
                    cost.clone(),
                    earlier,
                )
            })
            .collect()
    }

    fn decide_all(rounds: &[BuildingRound], live: &BTreeSet<AgentId>, facts: &Facts) -> Facts {
        let mut view = facts.clone();
        for r in rounds {
            for (name, value) in r.decide(live, &view) {
                view.set(
                    name,
                    Fact {
                        value,
                        learned_at: 0.0,
                        by: AgentId(0),
                        tracking: false,
                    },
                );
            }
        }
        view
    }

    #[test]
    fn rounds_give_each_team_its_nearest_building_not_given_before() {
        let view = decide_all(&rounds(), &all(&[1, 2, 3, 4]), &Facts::new());
        assert_eq!(view.name("search-1.a"), Some("w1"));
        assert_eq!(view.name("search-1.b"), Some("e1"));
        assert_eq!(view.name("search-2.a"), Some("w2"));
        assert_eq!(view.name("search-2.b"), Some("e2"));
        assert_eq!(view.name("search-1"), Some("a=w1 b=e1"));
    }

    #[test]
    fn a_team_with_nobody_left_gets_nothing_and_the_others_take_its_buildings() {
        let view = decide_all(&rounds(), &all(&[1, 2]), &Facts::new());
        assert_eq!(view.name("search-1.a"), Some("w1"));
        assert!(!view.is_known("search-1.b"));
        assert_eq!(view.name("search-2.a"), Some("w2"));
        // One robot of a team is enough to keep its buildings.
        let view = decide_all(&rounds(), &all(&[1, 2, 4]), &Facts::new());
        assert_eq!(view.name("search-2.b"), Some("e2"));
    }

    #[test]
    fn the_total_is_least_even_when_one_team_gives_way() {
        // Both teams nearest w1; b is much worse anywhere else, so a goes east.
        let teams = vec![team("a", &[1]), team("b", &[2])];
        let buildings = vec!["w1".to_string(), "e1".to_string()];
        let r = BuildingRound::new(
            "s",
            teams,
            buildings,
            vec![vec![1.0, 2.0], vec![1.0, 9.0]],
            vec![],
        );
        let out = r.decide(&all(&[1, 2]), &Facts::new());
        assert!(
            out.contains(&("s.a".into(), FactValue::Name("e1".into()))),
            "{out:?}"
        );
        assert!(
            out.contains(&("s.b".into(), FactValue::Name("w1".into()))),
            "{out:?}"
        );
    }

    fn seen_by(id: u32) -> Facts {
        let mut f = Facts::new();
        f.learn(
            "target",
            Fact {
                value: FactValue::Name("north".into()),
                learned_at: 3.0,
                by: AgentId(id),
                tracking: false,
            },
        );
        f
    }

    #[test]
    fn the_finders_team_takes_the_first_role() {
        let roles = Roles::new(
            "roles",
            "target",
            vec![team("a", &[1, 2]), team("b", &[3, 4])],
            vec!["maneuvering".into(), "security".into()],
        );
        let live = all(&[1, 2, 3, 4]);
        assert!(roles.decide(&live, &Facts::new()).is_empty());
        let out = roles.decide(&live, &seen_by(4));
        assert_eq!(out[0], ("roles".into(), FactValue::Name("b a".into())));
        assert!(out.contains(&("roles.security".into(), FactValue::Name("a".into()))));
        let out = roles.decide(&live, &seen_by(2));
        assert_eq!(out[0].1, FactValue::Name(Roles::binding(&["a", "b"])));
        // The finder's team is gone: the first live team maneuvers, and
        // with one team for two roles nothing is decided.
        assert!(roles.decide(&all(&[1, 2]), &seen_by(4)).is_empty());
        let three = Roles::new(
            "roles",
            "target",
            vec![team("a", &[1]), team("b", &[2]), team("c", &[3])],
            vec!["maneuvering".into(), "security".into()],
        );
        let out = three.decide(&all(&[1, 3]), &seen_by(2));
        assert_eq!(out[0].1, FactValue::Name("a c".into()));
    }
}
