//! From a [`PlanDoc`] to a [`MissionPlan`]: every check that needs more
//! than the TOML types (ids that exist, teams that exist, sensible numbers,
//! graphs inside their teams), each failing with the place in the file.

use super::behavior::point;
use super::decisions::{Decided, ROLES, RoundContext, fact_variants};
use super::doc::{BehaviorDoc, FrameworkDoc, PlanDoc, StageDoc};
use super::places::{BuildingFacts, Places};
use super::{
    ConsensusSpec, FrameworkSpec, MapLoader, MissionPlan, StageTeam, StartSpec, TransitionSpec,
};
use crate::entry::{BehaviorArgs, Entries, Resolved};
use behaviors::{Absent, ByFact, Stage, TeamPart, Until};
use mission_kit::behavior::{Behavior, Keep};
use mission_kit::geometry::Vec2;
use mission_kit::ids::AgentId;
use mission_kit::map::Map;
use mission_kit::plan::Plan;
use mission_kit::source::SourceError;
use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;
use std::sync::Arc;
use toml::Spanned;

/// Where errors point: the file's name and text.
pub(super) struct Source<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl Source<'_> {
    fn err(&self, span: Range<usize>, message: impl Into<String>) -> SourceError {
        SourceError::at(self.file, self.text, span, message)
    }
}

fn ids_list(ids: &[AgentId]) -> String {
    ids.iter()
        .map(|i| i.0.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn build(
    src: &Source<'_>,
    doc: PlanDoc,
    load_map: &MapLoader<'_>,
    compiler: &dyn Entries,
) -> Result<MissionPlan, SourceError> {
    let agents = agents(src, &doc)?;
    let map = match &doc.mission.map {
        Some(path) => Some(Arc::new(load_map(path.get_ref()).map_err(|e| {
            src.err(
                path.span(),
                format!("mission.map `{}`: {e}", path.get_ref()),
            )
        })?)),
        None => None,
    };
    let teams = teams(src, &doc, &agents)?;
    let framework = framework(src, &doc.framework, agents.len())?;
    if doc.stages.is_empty() {
        return Err(src.err(
            doc.mission.name.span(),
            "the plan has no stages: add at least one [[stage]] with a `teams` table",
        ));
    }
    let start = start(src, &doc, &agents, map.as_deref())?;
    let start_at: BTreeMap<AgentId, Vec2> =
        agents.iter().copied().zip(start.written(&agents)).collect();
    let mut decided = Decided::new(
        map.as_deref(),
        doc.roles.as_ref().map(|r| r.get_ref()),
        &teams,
    )
    .map_err(|(span, m)| src.err(span, m))?;
    let builder = StageBuilder {
        src,
        teams: &teams,
        framework: &framework,
        map: map.as_deref(),
        compiler,
        start: &start_at,
    };
    let mut behaviors: Vec<Arc<dyn Behavior>> = Vec::new();
    let mut stage_teams = Vec::new();
    for stage in &doc.stages {
        let (stage, parts) = builder.stage(stage, &mut decided)?;
        stage_teams.push(parts);
        behaviors.push(stage);
    }
    let phases = doc
        .stages
        .iter()
        .map(|s| s.get_ref().phase.as_ref().map(|p| p.get_ref().clone()))
        .collect();
    let plan = Plan::new(agents.iter().copied(), behaviors)
        .map_err(|e| src.err(doc.mission.name.span(), e.to_string()))?
        .with_decisions(decided.decisions);
    let arena = match &doc.mission.arena {
        Some(a) => {
            let [w, h] = *a.get_ref();
            if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
                return Err(src.err(
                    a.span(),
                    format!("arena must be [width, height] > 0 m, got [{w}, {h}]"),
                ));
            }
            Some((w, h))
        }
        None => None,
    };
    let positive = |v: &Spanned<f64>, what: &str| -> Result<f64, SourceError> {
        let x = *v.get_ref();
        if x > 0.0 && x.is_finite() {
            Ok(x)
        } else {
            Err(src.err(
                v.span(),
                format!("{what} must be a positive number of seconds, got {x}"),
            ))
        }
    };
    let target = match (&doc.mission.target, map.as_deref()) {
        (None, _) => None,
        (Some(t), None) => {
            return Err(src.err(t.span(), "mission.target needs a map (`mission.map`)"));
        }
        (Some(t), Some(m)) => {
            let i = m
                .building_index(t.get_ref())
                .filter(|i| m.target_candidates.contains(i));
            let candidates: Vec<&str> = (m.target_candidates.iter())
                .map(|&i| m.buildings[i].name.as_str())
                .collect();
            Some(i.ok_or_else(|| {
                src.err(
                    t.span(),
                    format!(
                        "mission.target `{}` is not a target candidate of map `{}`; candidates: {}",
                        t.get_ref(),
                        m.name,
                        candidates.join(", ")
                    ),
                )
            })?)
        }
    };
    Ok(MissionPlan {
        target,
        name: doc.mission.name.get_ref().clone(),
        description: doc.mission.description.clone(),
        dt: positive(&doc.mission.dt, "dt")?,
        max_time: positive(&doc.mission.max_time, "max_time")?,
        on_agent_lost: doc.mission.on_agent_lost,
        robots: doc.mission.robots,
        agents,
        teams: teams
            .into_iter()
            .map(|(k, v)| (k, v.into_iter().collect()))
            .collect(),
        plan,
        framework,
        start,
        arena,
        map,
        phases,
        stage_teams,
    })
}

fn agents(src: &Source<'_>, doc: &PlanDoc) -> Result<Vec<AgentId>, SourceError> {
    let list = &doc.mission.agents;
    if list.get_ref().is_empty() {
        return Err(src.err(
            list.span(),
            "the mission has no agents: `agents` must list at least one id",
        ));
    }
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for a in list.get_ref() {
        if !seen.insert(*a.get_ref()) {
            return Err(src.err(a.span(), format!("agent {} is listed twice", a.get_ref())));
        }
        out.push(AgentId(*a.get_ref()));
    }
    Ok(out)
}

/// Team name → members in the order written.
type Teams = BTreeMap<String, Vec<AgentId>>;

fn teams(src: &Source<'_>, doc: &PlanDoc, agents: &[AgentId]) -> Result<Teams, SourceError> {
    if doc.teams.is_empty() {
        return Ok(BTreeMap::from([("all".to_string(), agents.to_vec())]));
    }
    let mut out = BTreeMap::new();
    for (name, members) in &doc.teams {
        if members.get_ref().is_empty() {
            return Err(src.err(
                members.span(),
                format!("team `{}` is empty", name.get_ref()),
            ));
        }
        let mut list = Vec::new();
        for m in members.get_ref() {
            let id = AgentId(*m.get_ref());
            if !agents.contains(&id) {
                return Err(src.err(
                    m.span(),
                    format!(
                        "team `{}` lists agent {}, which is not in the mission (agents: {})",
                        name.get_ref(),
                        id.0,
                        ids_list(agents)
                    ),
                ));
            }
            if list.contains(&id) {
                return Err(src.err(
                    m.span(),
                    format!("team `{}` lists agent {} twice", name.get_ref(), id.0),
                ));
            }
            list.push(id);
        }
        out.insert(name.get_ref().clone(), list);
    }
    Ok(out)
}

fn framework(
    src: &Source<'_>,
    f: &FrameworkDoc,
    team: usize,
) -> Result<FrameworkSpec, SourceError> {
    let check = |v: &Spanned<f64>, name: &str, ok: fn(f64) -> bool, expected: &str| {
        let x = *v.get_ref();
        if ok(x) {
            Ok(x)
        } else {
            Err(src.err(
                v.span(),
                format!("framework.{name} must be {expected}, got {x}"),
            ))
        }
    };
    let positive = |x: f64| x > 0.0 && x.is_finite();
    let delta = check(&f.delta, "delta", positive, "a positive distance (m)")?;
    let safety_distance = check(
        &f.safety_distance,
        "safety_distance",
        positive,
        "a positive distance (m)",
    )?;
    if safety_distance >= delta {
        return Err(src.err(
            f.safety_distance.span(),
            format!(
                "framework.safety_distance ({safety_distance} m) must be below delta ({delta} m)"
            ),
        ));
    }
    let consensus = match f.consensus.get_ref().as_str() {
        "min-plus" => ConsensusSpec::MinPlus { n: team as u32 },
        "averaging" => ConsensusSpec::Averaging,
        other => {
            return Err(src.err(
                f.consensus.span(),
                format!(
                    "framework.consensus `{other}` is not known; expected `min-plus` or `averaging`"
                ),
            ));
        }
    };
    let transition = match f.transition.get_ref().as_str() {
        "fcbf" => TransitionSpec::Fcbf,
        "rendezvous-glue" => TransitionSpec::RendezvousGlue,
        other => {
            return Err(src.err(
                f.transition.span(),
                format!(
                    "framework.transition `{other}` is not known; expected `fcbf` or `rendezvous-glue`"
                ),
            ));
        }
    };
    Ok(FrameworkSpec {
        delta,
        safety_distance,
        u_max: check(&f.u_max, "u_max", positive, "a positive speed (m/s)")?,
        gamma: check(&f.gamma, "gamma", positive, "a positive number")?,
        rho: check(&f.rho, "rho", |x| (0.0..1.0).contains(&x), "in [0, 1)")?,
        collision_gamma: check(
            &f.collision_gamma,
            "collision_gamma",
            positive,
            "a positive number",
        )?,
        consensus,
        transition,
    })
}

/// What every stage is built with.
struct StageBuilder<'a> {
    src: &'a Source<'a>,
    teams: &'a Teams,
    framework: &'a FrameworkSpec,
    map: Option<&'a Map>,
    compiler: &'a dyn Entries,
    /// Each agent's start as written (for a round's travel costs).
    start: &'a BTreeMap<AgentId, Vec2>,
}

impl StageBuilder<'_> {
    /// A `[[stage]]` and its teams (for the books): one [`Stage`], or for
    /// a stage that names roles one per way the teams may take them,
    /// branched on the roles decision.
    fn stage(
        &self,
        stage: &Spanned<StageDoc>,
        decided: &mut Decided,
    ) -> Result<(Arc<dyn Behavior>, Vec<StageTeam>), SourceError> {
        let doc = stage.get_ref();
        let name = doc.name.get_ref();
        if doc.teams.is_empty() {
            return Err(self.src.err(
                stage.span(),
                format!("stage `{name}` gives no team a behavior"),
            ));
        }
        let roles = decided.roles.clone();
        let roles = roles.as_ref();
        let is_role = |t: &str| roles.is_some_and(|r| r.names(t));
        if !doc.teams.keys().any(|t| is_role(t.get_ref())) {
            let lookup = |t: &str| self.teams.get(t).cloned();
            let stage = self.parts(stage, &lookup, decided)?;
            let teams = (stage.parts().iter())
                .map(|p| stage_team(&p.team, &p.members))
                .collect();
            return Ok((Arc::new(stage), teams));
        }
        let spec = roles.expect("a role was named");
        let allocates = (doc.teams.values()).any(|e| {
            e.get_ref().get("behavior").and_then(|b| b.as_str()) == Some("task-allocation")
        });
        if allocates {
            return Err(self.src.err(
                stage.span(),
                format!("stage `{name}`: a task allocation cannot run in a stage that names roles"),
            ));
        }
        let bindings = spec.bindings();
        let mut variants = BTreeMap::new();
        for (value, table) in &bindings {
            // A role's robots in its team's order, as written.
            let lookup = |t: &str| {
                (spec.members(t, table, self.teams))
                    .filter(|m| !m.is_empty())
                    .or_else(|| self.teams.get(t).cloned())
            };
            let built = self
                .parts(stage, &lookup, decided)
                .map_err(|e| SourceError {
                    message: format!("with roles `{value}`: {}", e.message),
                    ..e
                })?;
            variants.insert(value.clone(), Arc::new(built) as Arc<dyn Behavior>);
        }
        let branch = ByFact::decided(ROLES, variants, Absent::Wait)
            .map_err(|e| self.src.err(stage.span(), e.to_string()))?;
        // The books time each plan team: the roles' teams as the plan names them.
        let teams = (doc.teams.keys())
            .flat_map(|t| match is_role(t.get_ref()) {
                true => spec
                    .teams
                    .iter()
                    .map(|d| (d.name.clone(), d.members.clone()))
                    .collect(),
                false => (self.teams.get(t.get_ref()).into_iter())
                    .map(|m| (t.get_ref().clone(), m.iter().copied().collect()))
                    .collect::<Vec<_>>(),
            })
            .collect::<BTreeMap<_, _>>();
        let teams = teams.iter().map(|(n, m)| stage_team(n, m)).collect();
        Ok((Arc::new(branch), teams))
    }

    /// The stage with each team (or role, through `lookup`) given its
    /// behavior.
    fn parts(
        &self,
        stage: &Spanned<StageDoc>,
        lookup: &dyn Fn(&str) -> Option<Vec<AgentId>>,
        decided: &mut Decided,
    ) -> Result<Stage, SourceError> {
        let src = self.src;
        let doc = stage.get_ref();
        let name = doc.name.get_ref();
        let mut parts = Vec::new();
        for (team, behavior) in &doc.teams {
            let Some(members) = lookup(team.get_ref()) else {
                let known: Vec<&str> = self.teams.keys().map(String::as_str).collect();
                let roles = decided.roles.as_ref().map_or(String::new(), |r| {
                    format!("; roles: {}", r.roles.join(", "))
                });
                return Err(src.err(
                    team.span(),
                    format!(
                        "stage `{name}` names team `{}`, which is not defined; teams: {}{roles}",
                        team.get_ref(),
                        known.join(", ")
                    ),
                ));
            };
            let members = &members[..];
            let here = |msg: String| {
                src.err(
                    behavior.span(),
                    format!("stage `{name}`, team `{}`: {msg}", team.get_ref()),
                )
            };
            // A team's own `until`: done once it knows the fact ([`Until`]).
            let mut entry = behavior.get_ref().clone();
            let until = match entry.remove("until") {
                None => None,
                Some(toml::Value::String(f)) => Some(f),
                Some(other) => {
                    return Err(here(format!("`until` must be a fact's name, got {other}")));
                }
            };
            let b = match self.compiler.resolve(&entry).map_err(here)? {
                Resolved::Shipped(shipped @ BehaviorDoc::TaskAllocation { .. }) => {
                    let context = RoundContext {
                        map: self.map,
                        teams: self.teams,
                        start: self.start,
                        clearance: self.framework.safety_distance / 2.0,
                    };
                    decided.round(&shipped, members, &context).map_err(here)?
                }
                Resolved::Shipped(shipped) => fact_variants(
                    &shipped,
                    members,
                    self.framework,
                    self.map,
                    &decided.facts,
                    &BTreeMap::new(),
                )
                .map_err(here)?,
                Resolved::Custom {
                    name,
                    builder,
                    params,
                } => builder(&BehaviorArgs {
                    name: &name,
                    params: &params,
                    members,
                    framework: self.framework,
                })
                .map_err(here)?,
            };
            let b = match until {
                Some(fact) => Arc::new(Until::new(b, fact)),
                None => b,
            };
            parts.push(TeamPart {
                team: team.get_ref().clone(),
                members: members.iter().copied().collect(),
                behavior: b,
            });
        }
        let until = doc.until.as_ref().map(|u| u.get_ref().clone());
        let members: Vec<AgentId> = parts
            .iter()
            .flat_map(|p| p.members.iter().copied())
            .collect();
        let mut keeps = Vec::new();
        for k in &doc.keep {
            let here = |m: String| src.err(k.span(), format!("stage `{name}`, keep: {m}"));
            keeps.push(
                keep_of(k.get_ref(), &members, self.teams, self.map, &decided.facts)
                    .map_err(here)?,
            );
        }
        Ok(Stage::new(name.clone(), parts, until)
            .map_err(|e| src.err(stage.span(), e.to_string()))?
            .with_keeps(keeps))
    }
}

fn stage_team(name: &str, members: &BTreeSet<AgentId>) -> StageTeam {
    StageTeam {
        name: name.to_string(),
        members: members.iter().copied().collect(),
    }
}

/// `r`, unless it failed for naming a `$<fact>`: keeps are fixed at
/// build time.
fn no_target<T>(places: &Places<'_>, r: Result<T, String>) -> Result<T, String> {
    match places.wanted() {
        Some(fact) => Err(format!(
            "a keep cannot depend on `${fact}` (it is built before anyone knows it)"
        )),
        None => r,
    }
}

/// One `[[stage.keep]]` (Section IV-B's extra constraints).
fn keep_of(
    doc: &super::doc::KeepDoc,
    members: &[AgentId],
    teams: &Teams,
    map: Option<&Map>,
    facts: &BuildingFacts,
) -> Result<Keep, String> {
    use super::doc::AreaDoc;
    let places = Places::with_facts(map, facts, BTreeMap::new());
    let every: Vec<AgentId> = teams.values().flatten().copied().collect();
    let agent = |id: u32| -> Result<AgentId, String> {
        let id = AgentId(id);
        if every.contains(&id) {
            Ok(id)
        } else {
            Err(format!("{id} is not in the mission"))
        }
    };
    let positive = |v: f64, what: &str| -> Result<f64, String> {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(format!("`{what}` must be a positive distance (m), got {v}"))
        }
    };
    match doc {
        super::doc::KeepDoc {
            within: Some(range),
            of: Some(point),
            away: None,
            from: None,
            agent: Some(id),
            agents: None,
        } => Ok(Keep::Near {
            agent: agent(*id)?,
            point: no_target(&places, places.point(point, "`of`"))?,
            range: positive(*range, "within")?,
        }),
        super::doc::KeepDoc {
            within: None,
            of: None,
            away: Some(distance),
            from: Some(area),
            agent: None,
            agents,
        } => {
            let agents = match agents {
                Some(list) => list.iter().map(|&i| agent(i)).collect::<Result<_, _>>()?,
                None => members.to_vec(),
            };
            let area = match area {
                AreaDoc::Building(name) => no_target(&places, places.building(name, "`from`"))?
                    .outline
                    .clone(),
                AreaDoc::Polygon(points) => super::behavior::polygon(points, "`from`")?,
            };
            Ok(Keep::Away {
                agents,
                area,
                distance: positive(*distance, "away")?,
            })
        }
        _ => Err(
            "give `agent`, `within` and `of` (stay in range of a point), or `away`, `from` and optionally `agents` (keep off an area)"
                .into(),
        ),
    }
}

fn start(
    src: &Source<'_>,
    doc: &PlanDoc,
    agents: &[AgentId],
    map: Option<&Map>,
) -> Result<StartSpec, SourceError> {
    let Some(start) = &doc.start else {
        return Err(src.err(
            doc.mission.name.span(),
            "the plan has no [start]: give `positions` or an `arc` for the agents",
        ));
    };
    let s = start.get_ref();
    let jitter = s.jitter;
    if !(jitter >= 0.0 && jitter.is_finite()) {
        return Err(src.err(
            start.span(),
            format!("start.jitter must be ≥ 0 m, got {jitter}"),
        ));
    }
    if let Some(spacing) = &s.base_spacing {
        let here = |m: String| src.err(spacing.span(), m);
        if s.arc.is_some() || !s.positions.is_empty() {
            return Err(here(
                "[start] takes one of `positions`, `arc` or `base_spacing`".into(),
            ));
        }
        let Some(map) = map else {
            return Err(here(
                "start.base_spacing needs a map (`mission.map`)".into(),
            ));
        };
        let step = *spacing.get_ref();
        let at = map.base_positions(agents.len(), step);
        if at.len() < agents.len() {
            return Err(here(format!(
                "the base of map `{}` holds {} robots {step} m apart, the mission has {}",
                map.name,
                at.len(),
                agents.len()
            )));
        }
        return Ok(StartSpec::Positions {
            at: agents.iter().copied().zip(at).collect(),
            jitter,
        });
    }
    match (&s.arc, s.positions.is_empty()) {
        (Some(arc), true) => {
            let a = arc.get_ref();
            let center = point(a.center, "start.arc.center").map_err(|m| src.err(arc.span(), m))?;
            if !(a.radius > 0.0 && a.radius.is_finite() && a.step_deg.is_finite()) {
                return Err(src.err(
                    arc.span(),
                    "start.arc needs a positive radius and a finite step_deg",
                ));
            }
            Ok(StartSpec::Arc {
                center,
                radius: a.radius,
                step_deg: a.step_deg,
                jitter,
            })
        }
        (None, false) => {
            let mut at = BTreeMap::new();
            for (key, p) in &s.positions {
                let id = key.get_ref().parse::<u32>().ok().map(AgentId);
                let Some(id) = id.filter(|id| agents.contains(id)) else {
                    return Err(src.err(
                        key.span(),
                        format!(
                            "start position for `{}`, which is not an agent of the mission (agents: {})",
                            key.get_ref(),
                            ids_list(agents)
                        ),
                    ));
                };
                let x =
                    point(*p.get_ref(), "a start position").map_err(|m| src.err(p.span(), m))?;
                at.insert(id, x);
            }
            if let Some(missing) = agents.iter().find(|a| !at.contains_key(a)) {
                return Err(src.err(
                    start.span(),
                    format!("start.positions has no position for {missing}"),
                ));
            }
            Ok(StartSpec::Positions { at, jitter })
        }
        (Some(_), false) => {
            Err(src.err(start.span(), "[start] takes `positions` or `arc`, not both"))
        }
        (None, true) => Err(src.err(start.span(), "[start] needs `positions` or an `arc`")),
    }
}
