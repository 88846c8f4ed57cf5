//! From a [`PlanDoc`] to a [`MissionPlan`]: every check that needs more
//! than the TOML types (ids that exist, teams that exist, sensible numbers,
//! graphs inside their teams), each failing with the place in the file.

use super::behavior::{behavior_of, point};
use super::doc::{FrameworkDoc, PlanDoc, StageDoc};
use super::places::Places;
use super::{
    ConsensusSpec, FrameworkSpec, MapLoader, MissionPlan, StageTeam, StartSpec, TransitionSpec,
};
use crate::entry::{BehaviorArgs, Entries, Resolved};
use behaviors::{ByFact, Stage, TeamPart};
use mission_kit::behavior::{Behavior, Keep};
use mission_kit::ids::AgentId;
use mission_kit::map::{FACT_TARGET, Map};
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
    let mut behaviors: Vec<Arc<dyn Behavior>> = Vec::new();
    let mut stage_teams = Vec::new();
    for stage in &doc.stages {
        let stage = stage_of(src, stage, &teams, &framework, map.as_deref(), compiler)?;
        stage_teams.push(
            (stage.parts().iter())
                .map(|p| StageTeam {
                    name: p.team.clone(),
                    members: p.members.iter().copied().collect(),
                })
                .collect(),
        );
        behaviors.push(Arc::new(stage));
    }
    let phases = doc
        .stages
        .iter()
        .map(|s| s.get_ref().phase.as_ref().map(|p| p.get_ref().clone()))
        .collect();
    let plan = Plan::new(agents.iter().copied(), behaviors)
        .map_err(|e| src.err(doc.mission.name.span(), e.to_string()))?;
    let start = start(src, &doc, &agents, map.as_deref())?;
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
    Ok(MissionPlan {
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

fn stage_of(
    src: &Source<'_>,
    stage: &Spanned<StageDoc>,
    teams: &Teams,
    framework: &FrameworkSpec,
    map: Option<&Map>,
    compiler: &dyn Entries,
) -> Result<Stage, SourceError> {
    let doc = stage.get_ref();
    let name = doc.name.get_ref();
    if doc.teams.is_empty() {
        return Err(src.err(
            stage.span(),
            format!("stage `{name}` gives no team a behavior"),
        ));
    }
    let mut parts = Vec::new();
    for (team, behavior) in &doc.teams {
        let Some(members) = teams.get(team.get_ref()) else {
            let known: Vec<&str> = teams.keys().map(String::as_str).collect();
            return Err(src.err(
                team.span(),
                format!(
                    "stage `{name}` names team `{}`, which is not defined; teams: {}",
                    team.get_ref(),
                    known.join(", ")
                ),
            ));
        };
        let here = |msg: String| {
            src.err(
                behavior.span(),
                format!("stage `{name}`, team `{}`: {msg}", team.get_ref()),
            )
        };
        let b = match compiler.resolve(behavior.get_ref()).map_err(here)? {
            Resolved::Shipped(shipped) => {
                let places = Places::new(map, None);
                match behavior_of(&shipped, members, framework, &places) {
                    Ok(b) => b,
                    Err(_) if places.wanted_target() => {
                        target_variants(&shipped, members, framework, map).map_err(here)?
                    }
                    Err(m) => return Err(here(m)),
                }
            }
            Resolved::Custom {
                name,
                builder,
                params,
            } => builder(&BehaviorArgs {
                name: &name,
                params: &params,
                members,
                framework,
            })
            .map_err(here)?,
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
        keeps.push(keep_of(k.get_ref(), &members, teams, map).map_err(here)?);
    }
    Ok(Stage::new(name.clone(), parts, until)
        .map_err(|e| src.err(stage.span(), e.to_string()))?
        .with_keeps(keeps))
}

/// `r`, unless it failed for naming `$target`: keeps are fixed at build time.
fn no_target<T>(places: &Places<'_>, r: Result<T, String>) -> Result<T, String> {
    if places.wanted_target() {
        Err("a keep cannot depend on `$target` (it is built before anyone knows it)".into())
    } else {
        r
    }
}

/// One `[[stage.keep]]` (Section IV-B's extra constraints).
fn keep_of(
    doc: &super::doc::KeepDoc,
    members: &[AgentId],
    teams: &Teams,
    map: Option<&Map>,
) -> Result<Keep, String> {
    use super::doc::AreaDoc;
    let places = Places::new(map, None);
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

/// A behavior that names `$target`, once per target candidate of the map,
/// chosen at run time by the `target` fact.
fn target_variants(
    doc: &super::doc::BehaviorDoc,
    members: &[AgentId],
    framework: &FrameworkSpec,
    map: Option<&Map>,
) -> Result<Arc<dyn Behavior>, String> {
    let Some(map) = map.filter(|m| !m.target_candidates.is_empty()) else {
        return Err("`$target` needs a map with target candidates (`mission.map`)".into());
    };
    let mut variants = BTreeMap::new();
    for &i in &map.target_candidates {
        let name = map.buildings[i].name.as_str();
        let places = Places::new(Some(map), Some(name));
        let b = behavior_of(doc, members, framework, &places)
            .map_err(|m| format!("with the target in `{name}`: {m}"))?;
        variants.insert(name.to_string(), b);
    }
    Ok(Arc::new(
        ByFact::new(FACT_TARGET, variants).map_err(|e| e.to_string())?,
    ))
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
