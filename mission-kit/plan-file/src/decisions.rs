//! What a plan decides at run time, as the plan file says it
//! (mission_kit::decision): `[roles]` and the `task-allocation` entries of
//! FIND's rounds become decisions of the plan; `$<fact>` in an entry
//! becomes one variant per value the fact may take.
//!
//! ```toml
//! [roles]                   # the finder's team maneuvers, the other secures
//! teams = ["team-1", "team-2"]
//! first = "maneuvering"
//! others = ["security"]
//!
//! [[stage]]                 # FIND, round 1: a building each, least travel
//! name = "find: allocate round 1"
//! teams.all = { behavior = "task-allocation", fact = "search-1", among = ["team-1", "team-2"] }
//!
//! [[stage]]
//! name = "find: patrol round 1"
//! teams.team-1 = { behavior = "perimeter-patrol", building = "$search-1.team-1", … }
//! ```

use super::FrameworkSpec;
use super::behavior::{behavior_of, graph_by_name};
use super::doc::{BehaviorDoc, RolesDoc};
use super::places::{BuildingFact, BuildingFacts, Places};
use behaviors::{Absent, BuildingRound, ByFact, DecidingTeam, Roles, TeamAllocation};
use mission_kit::behavior::Behavior;
use mission_kit::decision::Decision;
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::map::{DoorFrame, FACT_TARGET, Map};
use std::collections::BTreeMap;
use std::sync::Arc;
use toml::Spanned;

/// The fact `[roles]` is decided under.
pub const ROLES: &str = "roles";

/// `[roles]` as built: the teams, in order, the role names (first the
/// finder's) and the groups of their robots.
#[derive(Clone)]
pub(super) struct RolesSpec {
    pub teams: Vec<DecidingTeam>,
    pub roles: Vec<String>,
    groups: BTreeMap<String, Group>,
}

/// A `[roles.groups]` entry, checked.
#[derive(Clone)]
struct Group {
    of: Vec<String>,
    first: Option<usize>,
    last: Option<usize>,
}

impl RolesSpec {
    /// Whether a stage's team key names a role or a group.
    pub fn names(&self, key: &str) -> bool {
        self.roles.iter().any(|r| r == key) || self.groups.contains_key(key)
    }

    /// The robots of role or group `key` when the teams take the roles
    /// as `binding` says (a team's robots in the order `teams` writes
    /// them); `None` if `key` is neither.
    pub fn members(
        &self,
        key: &str,
        binding: &BTreeMap<String, &DecidingTeam>,
        teams: &BTreeMap<String, Vec<AgentId>>,
    ) -> Option<Vec<AgentId>> {
        if let Some(team) = binding.get(key) {
            return teams.get(&team.name).cloned();
        }
        let g = self.groups.get(key)?;
        let all: Vec<AgentId> = (g.of.iter())
            .flat_map(|k| self.members(k, binding, teams).unwrap_or_default())
            .collect();
        Some(match (g.first, g.last) {
            (Some(n), _) => all.into_iter().take(n).collect(),
            (_, Some(n)) => all[all.len().saturating_sub(n)..].to_vec(),
            _ => all,
        })
    }

    /// Every way the teams may take the roles: (the roles fact's value,
    /// role → team).
    pub fn bindings(&self) -> Vec<(String, BTreeMap<String, &DecidingTeam>)> {
        let mut out = Vec::new();
        let n = self.roles.len();
        let mut pick: Vec<usize> = Vec::new();
        fn walk<'a>(
            spec: &'a RolesSpec,
            n: usize,
            pick: &mut Vec<usize>,
            out: &mut Vec<(String, BTreeMap<String, &'a DecidingTeam>)>,
        ) {
            if pick.len() == n {
                let names: Vec<&str> = pick.iter().map(|&t| spec.teams[t].name.as_str()).collect();
                let table = (spec.roles.iter().cloned())
                    .zip(pick.iter().map(|&t| &spec.teams[t]))
                    .collect();
                out.push((Roles::binding(&names), table));
                return;
            }
            for t in 0..spec.teams.len() {
                if !pick.contains(&t) {
                    pick.push(t);
                    walk(spec, n, pick, out);
                    pick.pop();
                }
            }
        }
        walk(self, n, &mut pick, &mut out);
        out
    }
}

/// What the stages are built with that grows as they are: the facts a
/// `$<fact>` may name and the plan's decisions, in order.
pub(super) struct Decided {
    pub facts: BuildingFacts,
    pub decisions: Vec<Arc<dyn Decision>>,
    pub roles: Option<RolesSpec>,
    rounds: Vec<String>,
    /// Each allocated team's travel to each candidate (m), measured once.
    travel: BTreeMap<String, Vec<f64>>,
}

impl Decided {
    /// `target` (if the map has candidates) and the `[roles]` decision.
    pub fn new(
        map: Option<&Map>,
        roles: Option<&RolesDoc>,
        teams: &BTreeMap<String, Vec<AgentId>>,
    ) -> Result<Decided, (std::ops::Range<usize>, String)> {
        let mut facts = BuildingFacts::new();
        if let Some(map) = map.filter(|m| !m.target_candidates.is_empty()) {
            facts.insert(
                FACT_TARGET.to_string(),
                BuildingFact {
                    values: candidates(map),
                    decided: None,
                },
            );
        }
        let mut decided = Decided {
            facts,
            decisions: Vec::new(),
            roles: None,
            rounds: Vec::new(),
            travel: BTreeMap::new(),
        };
        if let Some(doc) = roles {
            let spec = roles_spec(doc, teams)?;
            decided.decisions.push(Arc::new(Roles::new(
                ROLES,
                doc.finder.clone(),
                spec.teams.clone(),
                spec.roles.clone(),
            )));
            decided.roles = Some(spec);
        }
        Ok(decided)
    }

    /// A `task-allocation` entry (`doc`) run by `members`: its round
    /// becomes a decision after every earlier round and its teams' facts
    /// `$<fact>.<team>` may be named from now on.
    pub fn round(
        &mut self,
        doc: &BehaviorDoc,
        members: &[AgentId],
        context: &RoundContext<'_>,
    ) -> Result<Arc<dyn Behavior>, String> {
        let BehaviorDoc::TaskAllocation { fact, among, graph } = doc else {
            unreachable!("only task-allocation entries are rounds")
        };
        let map = (context.map)
            .filter(|m| !m.target_candidates.is_empty())
            .ok_or("a task allocation of buildings needs a map with target candidates")?;
        if self.rounds.contains(fact) || self.facts.contains_key(fact) || fact == ROLES {
            return Err(format!(
                "`fact = \"{fact}\"` is decided already; give each round its own"
            ));
        }
        if among.is_empty() {
            return Err("`among` lists no team".into());
        }
        let buildings = candidates(map);
        let mut teams = Vec::new();
        let mut cost = Vec::new();
        for name in among {
            let Some(ids) = context.teams.get(name) else {
                return Err(format!("`among` names team `{name}`, which is not defined"));
            };
            if let Some(outside) = ids.iter().find(|a| !members.contains(a)) {
                return Err(format!(
                    "team `{name}` has {outside}, who does not run this stage: \
                     every team allocated must take part"
                ));
            }
            let row = match self.travel.get(name) {
                Some(row) => row.clone(),
                None => {
                    let at = ids.iter().map(|a| context.start[a]).sum::<Vec2>() / ids.len() as f64;
                    let row = travel(map, at, &buildings, context.clearance)
                        .map_err(|m| format!("team `{name}`: {m}"))?;
                    self.travel.insert(name.clone(), row.clone());
                    row
                }
            };
            cost.push(row);
            teams.push(DecidingTeam {
                name: name.clone(),
                members: ids.iter().copied().collect(),
            });
        }
        for t in &teams {
            self.facts.insert(
                BuildingRound::team_fact(fact, &t.name),
                BuildingFact {
                    values: buildings.clone(),
                    decided: Some(Absent::Done),
                },
            );
        }
        let round = BuildingRound::new(fact, teams, buildings, cost, self.rounds.clone());
        self.decisions.push(Arc::new(round));
        self.rounds.push(fact.clone());
        let graph = graph_by_name(graph.as_ref(), members, "complete")?;
        Ok(Arc::new(TeamAllocation::new(graph, fact)))
    }
}

/// What a round needs from the plan: where teams start and what a robot
/// clears.
pub(super) struct RoundContext<'a> {
    pub map: Option<&'a Map>,
    pub teams: &'a BTreeMap<String, Vec<AgentId>>,
    pub start: &'a BTreeMap<AgentId, Vec2>,
    /// A robot's radius (m): Dₐ / 2.
    pub clearance: f64,
}

fn candidates(map: &Map) -> Vec<String> {
    (map.target_candidates.iter())
        .map(|&i| map.buildings[i].name.clone())
        .collect()
}

/// How far a robot of radius `clearance` drives from `at` to just outside
/// each building's door (its diameter and 2 cm out), round the walls.
fn travel(map: &Map, at: Vec2, buildings: &[String], clearance: f64) -> Result<Vec<f64>, String> {
    let mut doors = Vec::new();
    for name in buildings {
        let b = &map.buildings[map.building_index(name).expect("a candidate")];
        let Some(door) = b.entrance else {
            return Err(format!(
                "building `{name}` has no entrance to measure the way to"
            ));
        };
        let f = DoorFrame::of(&b.outline, door);
        doors.push(f.origin + f.out * (2.0 * clearance + 0.02));
    }
    let lengths = map.path_lengths(at, &doors, clearance);
    (buildings.iter().zip(lengths))
        .map(|(name, l)| {
            l.ok_or_else(|| {
                format!(
                    "no way for a robot of radius {clearance} m from its start [{:.2}, {:.2}] to \
                     building `{name}`'s door",
                    at.x, at.y
                )
            })
        })
        .collect()
}

fn roles_spec(
    doc: &RolesDoc,
    teams: &BTreeMap<String, Vec<AgentId>>,
) -> Result<RolesSpec, (std::ops::Range<usize>, String)> {
    let mut out = Vec::new();
    for t in &doc.teams {
        let Some(ids) = teams.get(t.get_ref()) else {
            return Err((
                t.span(),
                format!(
                    "roles.teams names team `{}`, which is not defined",
                    t.get_ref()
                ),
            ));
        };
        if out.iter().any(|d: &DecidingTeam| d.name == *t.get_ref()) {
            return Err((
                t.span(),
                format!("roles.teams lists `{}` twice", t.get_ref()),
            ));
        }
        if let Some(other) = out
            .iter()
            .find(|d: &&DecidingTeam| ids.iter().any(|a| d.members.contains(a)))
        {
            return Err((
                t.span(),
                format!(
                    "teams `{}` and `{}` share robots: each robot takes one role",
                    other.name,
                    t.get_ref()
                ),
            ));
        }
        out.push(DecidingTeam {
            name: t.get_ref().clone(),
            members: ids.iter().copied().collect(),
        });
    }
    let roles: Vec<&Spanned<String>> = std::iter::once(&doc.first).chain(&doc.others).collect();
    for (i, r) in roles.iter().enumerate() {
        if teams.contains_key(r.get_ref()) {
            return Err((
                r.span(),
                format!(
                    "role `{}` has a team's name: name roles apart from teams",
                    r.get_ref()
                ),
            ));
        }
        if roles[..i].iter().any(|q| q.get_ref() == r.get_ref()) {
            return Err((r.span(), format!("role `{}` is named twice", r.get_ref())));
        }
    }
    let groups = groups_of(doc, teams, &roles)?;
    if roles.len() > out.len() {
        return Err((
            doc.first.span(),
            format!(
                "{} roles for {} teams: each role needs a team",
                roles.len(),
                out.len()
            ),
        ));
    }
    Ok(RolesSpec {
        teams: out,
        roles: roles.iter().map(|r| r.get_ref().clone()).collect(),
        groups,
    })
}

/// `[roles.groups]`, checked: names apart from teams and roles, `of`
/// naming roles or groups with no group in its own `of`, at most one of
/// `first` and `last`, at least one robot.
fn groups_of(
    doc: &RolesDoc,
    teams: &BTreeMap<String, Vec<AgentId>>,
    roles: &[&Spanned<String>],
) -> Result<BTreeMap<String, Group>, (std::ops::Range<usize>, String)> {
    let here = |m: String| (doc.first.span(), format!("[roles.groups]: {m}"));
    let is_role = |k: &str| roles.iter().any(|r| r.get_ref() == k);
    let mut out = BTreeMap::new();
    for (name, g) in &doc.groups {
        if teams.contains_key(name) || is_role(name) {
            return Err(here(format!(
                "group `{name}` has a team's or a role's name"
            )));
        }
        if g.first.is_some() && g.last.is_some() {
            return Err(here(format!(
                "group `{name}` takes `first` or `last`, not both"
            )));
        }
        if g.first == Some(0) || g.last == Some(0) || g.of.is_empty() {
            return Err(here(format!("group `{name}` has no robot")));
        }
        if let Some(k) =
            g.of.iter()
                .find(|k| !is_role(k) && !doc.groups.contains_key(*k))
        {
            return Err(here(format!(
                "group `{name}` is of `{k}`, which is not a role or a group"
            )));
        }
        out.insert(
            name.clone(),
            Group {
                of: g.of.clone(),
                first: g.first,
                last: g.last,
            },
        );
    }
    // No group may be of itself, however far down.
    for name in out.keys() {
        let mut seen = vec![name.as_str()];
        let mut todo: Vec<&str> = out[name].of.iter().map(String::as_str).collect();
        while let Some(k) = todo.pop() {
            if k == name {
                return Err(here(format!("group `{name}` is of itself")));
            }
            if let Some(g) = out.get(k).filter(|_| !seen.contains(&k)) {
                seen.push(k);
                todo.extend(g.of.iter().map(String::as_str));
            }
        }
    }
    Ok(out)
}

/// The behavior `doc` describes for `members`, once per value of every
/// `$<fact>` it names (nested [`ByFact`]s, one level per fact, in the order
/// they are asked for), the values in `bound` already fixed.
pub(super) fn fact_variants(
    doc: &BehaviorDoc,
    members: &[AgentId],
    framework: &FrameworkSpec,
    map: Option<&Map>,
    facts: &BuildingFacts,
    bound: &BTreeMap<String, String>,
) -> Result<Arc<dyn Behavior>, String> {
    let places = Places::with_facts(map, facts, bound.clone());
    let m = match behavior_of(doc, members, framework, &places) {
        Ok(b) => return Ok(b),
        Err(m) => m,
    };
    let Some(fact) = places.wanted() else {
        return Err(m);
    };
    let kind = &facts[&fact];
    let mut variants = BTreeMap::new();
    for value in &kind.values {
        let mut more = bound.clone();
        more.insert(fact.clone(), value.clone());
        let b = fact_variants(doc, members, framework, map, facts, &more).map_err(|m| {
            if fact == FACT_TARGET {
                format!("with the target in `{value}`: {m}")
            } else {
                format!("with `${fact}` = `{value}`: {m}")
            }
        })?;
        variants.insert(value.clone(), b);
    }
    let branch = match kind.decided {
        None => ByFact::new(fact, variants),
        Some(absent) => ByFact::decided(fact, variants, absent),
    };
    Ok(Arc::new(branch.map_err(|e| e.to_string())?))
}
