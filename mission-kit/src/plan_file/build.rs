//! From a [`PlanDoc`] to a [`MissionPlan`]: every check that needs more
//! than the TOML types (ids that exist, teams that exist, sensible numbers,
//! graphs inside their teams), each failing with the place in the file.

use super::doc::{BehaviorDoc, FrameworkDoc, GraphDoc, PlanDoc, StageDoc};
use super::{ConsensusSpec, FrameworkSpec, MissionPlan, StartSpec};
use crate::behavior::Behavior;
use crate::behaviors::{
    Containment, Coverage, CyclicPursuit, FormationWithLeader, GoToGoal, Hold, LeaderFollower,
    PerimeterPatrol, Rendezvous, Scatter, Stage, TeamPart, cyclic_pursuit_around,
};
use crate::geometry::Polygon;
use crate::geometry::Vec2;
use crate::graph::Graph;
use crate::ids::AgentId;
use crate::plan::Plan;
use crate::source::SourceError;
use crate::voronoi::Domain;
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

pub(super) fn build(src: &Source<'_>, doc: PlanDoc) -> Result<MissionPlan, SourceError> {
    let agents = agents(src, &doc)?;
    let teams = teams(src, &doc, &agents)?;
    let framework = framework(src, &doc.framework, agents.len())?;
    if doc.stages.is_empty() {
        return Err(src.err(
            doc.mission.name.span(),
            "the plan has no stages: add at least one [[stage]] with a `teams` table",
        ));
    }
    let mut behaviors: Vec<Arc<dyn Behavior>> = Vec::new();
    for stage in &doc.stages {
        behaviors.push(Arc::new(stage_of(src, stage, &teams, &framework)?));
    }
    let plan = Plan::new(agents.iter().copied(), behaviors)
        .map_err(|e| src.err(doc.mission.name.span(), e.to_string()))?;
    let start = start(src, &doc, &agents)?;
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
        agents,
        teams: teams
            .into_iter()
            .map(|(k, v)| (k, v.into_iter().collect()))
            .collect(),
        plan,
        framework,
        start,
        arena,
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
    })
}

fn stage_of(
    src: &Source<'_>,
    stage: &Spanned<StageDoc>,
    teams: &Teams,
    framework: &FrameworkSpec,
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
        let b = behavior_of(behavior.get_ref(), members, framework).map_err(here)?;
        parts.push(TeamPart {
            team: team.get_ref().clone(),
            members: members.iter().copied().collect(),
            behavior: b,
        });
    }
    let until = doc.until.as_ref().map(|u| u.get_ref().clone());
    Stage::new(name.clone(), parts, until).map_err(|e| src.err(stage.span(), e.to_string()))
}

fn graph_of(doc: Option<&GraphDoc>, members: &[AgentId], default: &str) -> Result<Graph, String> {
    let family = |name: &str| -> Result<Graph, String> {
        Ok(match name {
            "complete" => Graph::complete(members),
            "cycle" if members.len() >= 3 => Graph::cycle(members),
            "cycle" => {
                return Err(format!(
                    "a cycle needs at least 3 agents, the team has {}",
                    members.len()
                ));
            }
            "line" => Graph::line(members),
            "star" => Graph::star(members[0], &members[1..]),
            "none" => Graph::empty(members.iter().copied()),
            other => {
                return Err(format!(
                    "graph `{other}` is not known; expected complete, cycle, line, star, none or a list of edges"
                ));
            }
        })
    };
    match doc {
        None => family(default),
        Some(GraphDoc::Family(name)) => family(name),
        Some(GraphDoc::Edges(edges)) => {
            let mut g = Graph::empty(members.iter().copied());
            for &[a, b] in edges {
                g.add_pair(member(a, members)?, member(b, members)?);
            }
            Ok(g)
        }
    }
}

fn member(id: u32, members: &[AgentId]) -> Result<AgentId, String> {
    let id = AgentId(id);
    if members.contains(&id) {
        Ok(id)
    } else {
        Err(format!(
            "{id} is not in the team (members: {})",
            ids_list(members)
        ))
    }
}

fn point([x, y]: [f64; 2], what: &str) -> Result<Vec2, String> {
    if x.is_finite() && y.is_finite() {
        Ok(Vec2::new(x, y))
    } else {
        Err(format!("{what} must be finite, got [{x}, {y}]"))
    }
}

fn polygon(points: &[[f64; 2]], what: &str) -> Result<Polygon, String> {
    let vertices = points
        .iter()
        .map(|&p| point(p, what))
        .collect::<Result<Vec<_>, _>>()?;
    if vertices.len() < 3 {
        return Err(format!(
            "{what} needs at least 3 vertices, got {}",
            vertices.len()
        ));
    }
    let polygon = Polygon::new(vertices);
    if !polygon.is_simple() {
        return Err(format!("{what} is not a simple polygon (its edges cross)"));
    }
    Ok(polygon)
}

/// Agent id keys (`"3"`) of a table, each in the team.
fn id_keyed(
    table: &BTreeMap<String, [f64; 2]>,
    members: &[AgentId],
    what: &str,
) -> Result<BTreeMap<AgentId, Vec2>, String> {
    let mut out = BTreeMap::new();
    for (key, p) in table {
        let id: u32 = key
            .parse()
            .map_err(|_| format!("{what} key `{key}` is not an agent id"))?;
        out.insert(member(id, members)?, point(*p, what)?);
    }
    Ok(out)
}

fn order_of(order: &Option<Vec<u32>>, members: &[AgentId]) -> Result<Vec<AgentId>, String> {
    match order {
        Some(o) => o.iter().map(|&i| member(i, members)).collect(),
        None => Ok(members.to_vec()),
    }
}

fn behavior_of(
    doc: &BehaviorDoc,
    members: &[AgentId],
    framework: &FrameworkSpec,
) -> Result<Arc<dyn Behavior>, String> {
    let speed = |s: &Option<f64>| s.unwrap_or(framework.u_max);
    let e = |e: &dyn std::fmt::Display| e.to_string();
    Ok(match doc {
        BehaviorDoc::Hold { graph, dwell } => Arc::new(Hold::new(
            graph_of(graph.as_ref(), members, "none")?,
            *dwell,
        )),
        BehaviorDoc::Rendezvous {
            graph,
            gain,
            epsilon,
        } => Arc::new(Rendezvous::new(
            graph_of(graph.as_ref(), members, "complete")?,
            *gain,
            *epsilon,
        )),
        BehaviorDoc::CyclicPursuit {
            center,
            radius,
            order,
            angular_speed,
            min_time,
        } => {
            let order: Vec<AgentId> = match order {
                Some(o) => o
                    .iter()
                    .map(|&i| member(i, members))
                    .collect::<Result<_, _>>()?,
                None => members.to_vec(),
            };
            let mut b = CyclicPursuit::new(&order, point(*center, "center")?, *radius)
                .map_err(|e| e.to_string())?;
            if let Some(w) = angular_speed {
                b.angular_speed = *w;
            }
            if let Some(t) = min_time {
                b.min_time = *t;
            }
            Arc::new(b)
        }
        BehaviorDoc::FormationWithLeader {
            leader,
            goal,
            edges,
            shape,
        } => {
            let mut g = Graph::empty(members.iter().copied());
            for &[a, b] in edges {
                g.add_pair(member(a, members)?, member(b, members)?);
            }
            let mut at = BTreeMap::new();
            for (key, p) in shape {
                let id: u32 = key
                    .parse()
                    .map_err(|_| format!("shape key `{key}` is not an agent id"))?;
                at.insert(member(id, members)?, point(*p, "a shape position")?);
            }
            Arc::new(
                FormationWithLeader::from_shape(
                    g,
                    &at,
                    member(*leader, members)?,
                    point(*goal, "goal")?,
                )
                .map_err(|e| e.to_string())?,
            )
        }
        BehaviorDoc::GoToGoal {
            graph,
            goals,
            max_speed,
            epsilon,
        } => Arc::new(
            GoToGoal::new(
                graph_of(graph.as_ref(), members, "none")?,
                id_keyed(goals, members, "goals")?,
                speed(max_speed),
                *epsilon,
            )
            .map_err(|x| e(&x))?,
        ),
        BehaviorDoc::LeaderFollower {
            order,
            goal,
            spacing,
            leader_speed,
            max_speed,
        } => Arc::new(
            LeaderFollower::chain(
                &order_of(order, members)?,
                point(*goal, "goal")?,
                *spacing,
                *leader_speed,
                speed(max_speed),
            )
            .map_err(|x| e(&x))?,
        ),
        BehaviorDoc::PerimeterPatrol {
            outline,
            offset,
            start,
            spacing,
            speed: v,
            max_speed,
        } => Arc::new(
            PerimeterPatrol::new(
                members,
                &polygon(outline, "outline")?,
                *offset,
                point(*start, "start")?,
                *spacing,
                *v,
                speed(max_speed),
            )
            .map_err(|x| e(&x))?,
        ),
        BehaviorDoc::PursuitAroundBuilding {
            outline,
            clearance,
            order,
        } => Arc::new(
            cyclic_pursuit_around(
                &order_of(order, members)?,
                &polygon(outline, "outline")?,
                *clearance,
                framework.delta,
            )
            .map_err(|x| e(&x))?,
        ),
        BehaviorDoc::Scatter {
            graph,
            distance,
            region,
            max_speed,
        } => Arc::new(
            Scatter::new(
                graph_of(graph.as_ref(), members, "none")?,
                *distance,
                polygon(region, "region")?,
                speed(max_speed),
            )
            .map_err(|x| e(&x))?,
        ),
        BehaviorDoc::Containment {
            subject,
            goal,
            radius,
            escort_speed,
            order,
        } => Arc::new(
            Containment::new(
                &order_of(order, members)?,
                subject.clone(),
                point(*goal, "goal")?,
                *radius,
                *escort_speed,
            )
            .map_err(|x| e(&x))?,
        ),
        BehaviorDoc::Coverage {
            graph,
            domain,
            holes,
        } => {
            let holes = holes
                .iter()
                .map(|h| polygon(h, "a hole"))
                .collect::<Result<Vec<_>, _>>()?;
            let domain = Domain::new(polygon(domain, "domain")?, holes).map_err(|x| e(&x))?;
            Arc::new(Coverage::new(
                graph_of(graph.as_ref(), members, "none")?,
                domain,
            ))
        }
    })
}

fn start(src: &Source<'_>, doc: &PlanDoc, agents: &[AgentId]) -> Result<StartSpec, SourceError> {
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
