//! One team's behavior from its [`BehaviorDoc`]: graphs in the team's id
//! order, ids checked against the team, points and buildings resolved on
//! the map ([`Places`]). Errors are plain messages; the stage builder puts
//! the file, line and column in front.

use super::FrameworkSpec;
use super::doc::{BehaviorDoc, Direction, GoalsDoc, GraphDoc, OrderDoc, RelayDoc, Ring, ShapeDoc};
use super::places::Places;
use behaviors::voronoi::Domain;
use behaviors::{
    Containment, Coverage, CyclicPursuit, FormationWithLeader, GoToGoal, HandOver, Hold,
    LeaderFollower, PerimeterPatrol, PersistentCoverage, RelativeCyclicPursuit, Rendezvous,
    Scatter, cyclic_pursuit_around,
};
use mission_kit::behavior::Behavior;
use mission_kit::geometry::{Polygon, Vec2};
use mission_kit::graph::Graph;
use mission_kit::ids::AgentId;
use std::collections::BTreeMap;
use std::sync::Arc;

fn ids_list(ids: &[AgentId]) -> String {
    ids.iter()
        .map(|i| i.0.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The graph a behavior entry names over its team's `members` (a family
/// name or a list of edges), `default` when the entry gives none.
pub(crate) fn graph_by_name(
    doc: Option<&GraphDoc>,
    members: &[AgentId],
    default: &str,
) -> Result<Graph, String> {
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

pub(super) fn point([x, y]: [f64; 2], what: &str) -> Result<Vec2, String> {
    if x.is_finite() && y.is_finite() {
        Ok(Vec2::new(x, y))
    } else {
        Err(format!("{what} must be finite, got [{x}, {y}]"))
    }
}

pub(super) fn polygon(points: &[[f64; 2]], what: &str) -> Result<Polygon, String> {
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

/// Agent id keys (`"3"`) of a table of points, each in the team.
fn id_keyed(
    table: &BTreeMap<String, super::doc::PointDoc>,
    members: &[AgentId],
    places: &Places<'_>,
    what: &str,
) -> Result<BTreeMap<AgentId, Vec2>, String> {
    let mut out = BTreeMap::new();
    for (key, p) in table {
        let id: u32 = key
            .parse()
            .map_err(|_| format!("{what} key `{key}` is not an agent id"))?;
        out.insert(member(id, members)?, places.point(p, what)?);
    }
    Ok(out)
}

/// A team's points: by id, or a list for the members in the team's order
/// (all
/// of them with `tail = false`, the last ones with `tail = true`).
fn goals_of(
    doc: &GoalsDoc,
    members: &[AgentId],
    places: &Places<'_>,
    what: &str,
    tail: bool,
) -> Result<BTreeMap<AgentId, Vec2>, String> {
    match doc {
        GoalsDoc::ById(table) => id_keyed(table, members, places, what),
        GoalsDoc::InOrder(list) => {
            let fits = if tail {
                list.len() <= members.len()
            } else {
                list.len() == members.len()
            };
            if !fits {
                return Err(format!(
                    "{what} lists {} points for a team of {}",
                    list.len(),
                    members.len()
                ));
            }
            let ids = &members[members.len() - list.len()..];
            (ids.iter().zip(list))
                .map(|(&id, p)| Ok((id, places.point(p, what)?)))
                .collect()
        }
    }
}

/// A team going somewhere, as [`with_relay`] needs it: its members in
/// team order, the entry's order, where it goes, its spacing and speed.
struct Going<'a> {
    members: &'a [AgentId],
    order: &'a [AgentId],
    to: Vec2,
    spacing: f64,
    max_speed: f64,
}

/// The team `going`, built by `make`; if `relay` is given and its place
/// is beyond the base link's reach ([`RelayDoc`]), the team's last robot
/// stays at the relay's spot (a beacon of persistent coverage; waiting
/// for the others, in the entry that names `relay.to`) and `make` builds
/// the others' part, in the entry's order without it.
fn with_relay(
    relay: Option<&RelayDoc>,
    going: Going<'_>,
    places: &Places<'_>,
    make: impl Fn(&[AgentId]) -> Result<Arc<dyn Behavior>, String>,
) -> Result<Arc<dyn Behavior>, String> {
    let Going {
        members,
        order,
        to,
        spacing,
        max_speed,
    } = going;
    let Some(relay) = relay else {
        return make(order);
    };
    if !(relay.within.is_finite() && relay.within > 0.0) {
        return Err(format!(
            "`relay.within` must be a positive distance, got {}",
            relay.within
        ));
    }
    let base = places.point(&relay.of, "`relay.of`")?;
    let to = match &relay.to {
        Some(p) => places.point(p, "`relay.to`")?,
        None => to,
    };
    let reach = relay.within + order.len().saturating_sub(1) as f64 * spacing;
    let (Some(&last), true) = (members.last(), order.len() >= 2) else {
        return make(order);
    };
    if (to - base).norm() <= reach {
        return make(order);
    }
    let out: Vec<AgentId> = order.iter().copied().filter(|&a| a != last).collect();
    let spots = BTreeMap::from([(last, places.point(&relay.at, "`relay.at`")?)]);
    let relayed =
        PersistentCoverage::new(spots, make(&out)?, max_speed, super::doc::goal_epsilon())
            .map_err(|x| x.to_string())?;
    // The entry that brings the team back (it names `to`) waits for them.
    Ok(Arc::new(if relay.to.is_some() {
        relayed.waiting(last)
    } else {
        relayed
    }))
}

/// Whether the axes of the place `frame` names are the world's mirrored
/// (no frame: the world's own).
fn mirrored_in(frame: &Option<String>, places: &Places<'_>) -> Result<bool, String> {
    match frame {
        Some(place) => places.mirrored(place, "`frame`"),
        None => Ok(false),
    }
}

/// A ring's order counter-clockwise in the world: the order as written,
/// reversed if its ids run `clockwise` (in `frame`'s axes, if given).
fn ring_order(
    order: &Option<OrderDoc>,
    clockwise: bool,
    frame: &Option<String>,
    members: &[AgentId],
    places: &Places<'_>,
) -> Result<Vec<AgentId>, String> {
    let mut order = order_of(order, members)?;
    if clockwise != mirrored_in(frame, places)? {
        order.reverse();
    }
    Ok(order)
}

fn order_of(order: &Option<OrderDoc>, members: &[AgentId]) -> Result<Vec<AgentId>, String> {
    match order {
        Some(OrderDoc::Ids(o)) => o.iter().map(|&i| member(i, members)).collect(),
        Some(OrderDoc::Named(word)) if word == "reverse" => {
            Ok(members.iter().rev().copied().collect())
        }
        Some(OrderDoc::Named(word)) => Err(format!(
            "`order = \"{word}\"` is not known; give ids or \"reverse\""
        )),
        None => Ok(members.to_vec()),
    }
}

/// The behavior `doc` describes for a team of `members`.
pub(super) fn behavior_of(
    doc: &BehaviorDoc,
    members: &[AgentId],
    framework: &FrameworkSpec,
    places: &Places<'_>,
) -> Result<Arc<dyn Behavior>, String> {
    let speed = |s: &Option<f64>| s.unwrap_or(framework.u_max);
    let e = |e: &dyn std::fmt::Display| e.to_string();
    Ok(match doc {
        BehaviorDoc::TaskAllocation { .. } => {
            return Err("a task allocation is a decision of the plan, built with its stage".into());
        }
        BehaviorDoc::Hold { graph, dwell } => Arc::new(Hold::new(
            graph_by_name(graph.as_ref(), members, "none")?,
            *dwell,
        )),
        BehaviorDoc::HandOver {
            building,
            direction,
            graph,
        } => {
            let (index, inset) = places.inset(building, "`building`")?;
            Arc::new(HandOver::new(
                graph_by_name(graph.as_ref(), members, "complete")?,
                index,
                *direction == Direction::In,
                inset.yard.clone(),
            ))
        }
        BehaviorDoc::Rendezvous {
            graph,
            gain,
            epsilon,
        } => Arc::new(Rendezvous::new(
            graph_by_name(graph.as_ref(), members, "complete")?,
            *gain,
            *epsilon,
        )),
        BehaviorDoc::CyclicPursuit {
            center,
            around,
            ring,
            radius,
            order,
            angular_speed,
            min_time,
            clockwise,
            frame,
        } => {
            let mut b = CyclicPursuit::new(
                &order_of(order, members)?,
                places.point(center, "center")?,
                *radius,
            )
            .map_err(|e| e.to_string())?;
            if let Some(w) = angular_speed {
                b.angular_speed = *w;
            }
            if *clockwise != mirrored_in(frame, places)? {
                b = b.clockwise();
            }
            if let Some(t) = min_time {
                b.min_time = *t;
            }
            b.center_fact = around.clone();
            Arc::new(if *ring == Ring::Open { b.open() } else { b })
        }
        BehaviorDoc::PersistentCoverage {
            beacons,
            others,
            max_speed,
            epsilon,
        } => {
            let spots = goals_of(beacons, members, places, "beacons", true)?;
            let rest: Vec<AgentId> = (members.iter())
                .filter(|a| !spots.contains_key(a))
                .copied()
                .collect();
            if rest.is_empty() {
                return Err(
                    "every robot of the team is a beacon: `others` would run on nobody".into(),
                );
            }
            let others = behavior_of(others, &rest, framework, places)
                .map_err(|m| format!("`others`: {m}"))?;
            Arc::new(
                PersistentCoverage::new(spots, others, speed(max_speed), *epsilon)
                    .map_err(|x| e(&x))?,
            )
        }
        BehaviorDoc::RelativeCyclicPursuit {
            order,
            gain,
            phi,
            min_time,
        } => {
            let order = order_of(order, members)?;
            let mut b = RelativeCyclicPursuit::new(&order).map_err(|e| e.to_string())?;
            if let Some(k) = gain {
                b.gain = *k;
            }
            if let Some(p) = phi {
                b.phi = *p;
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
            let g = graph_by_name(Some(edges), members, "complete")?;
            let mut at = BTreeMap::new();
            match shape {
                ShapeDoc::ById(table) => {
                    for (key, p) in table {
                        let id: u32 = key
                            .parse()
                            .map_err(|_| format!("shape key `{key}` is not an agent id"))?;
                        at.insert(member(id, members)?, point(*p, "a shape position")?);
                    }
                }
                ShapeDoc::InOrder(list) if list.len() == members.len() => {
                    for (&id, p) in members.iter().zip(list) {
                        at.insert(id, point(*p, "a shape position")?);
                    }
                }
                ShapeDoc::InOrder(list) => {
                    return Err(format!(
                        "`shape` lists {} positions for a team of {}",
                        list.len(),
                        members.len()
                    ));
                }
            }
            let leader = match leader {
                Some(id) => member(*id, members)?,
                None => members[0],
            };
            Arc::new(
                FormationWithLeader::from_shape(g, &at, leader, places.point(goal, "goal")?)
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
                graph_by_name(graph.as_ref(), members, "none")?,
                goals_of(goals, members, places, "goals", false)?,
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
            relay,
        } => {
            let order = order_of(order, members)?;
            let goal = places.point(goal, "goal")?;
            let chain = |ids: &[AgentId]| {
                LeaderFollower::chain(ids, goal, *spacing, *leader_speed, speed(max_speed))
                    .map_err(|x| e(&x))
            };
            let going = Going {
                members,
                order: &order,
                to: goal,
                spacing: *spacing,
                max_speed: speed(max_speed),
            };
            with_relay(relay.as_deref(), going, places, |ids| {
                Ok(Arc::new(chain(ids)?))
            })?
        }
        BehaviorDoc::PerimeterPatrol {
            outline,
            building,
            offset,
            start,
            order,
            spacing,
            speed: v,
            max_speed,
            clockwise,
            frame,
            relay,
        } => {
            let clockwise = *clockwise != mirrored_in(frame, places)?;
            let order = order_of(order, members)?;
            let start = places.point(start, "start")?;
            let outline = places.outline(outline, building, "`outline`")?;
            let patrol = |ids: &[AgentId]| {
                let b = PerimeterPatrol::new(
                    ids,
                    &outline,
                    *offset,
                    start,
                    *spacing,
                    *v,
                    speed(max_speed),
                )
                .map_err(|x| e(&x))?;
                Ok::<_, String>(if clockwise { b.clockwise() } else { b })
            };
            let going = Going {
                members,
                order: &order,
                to: start,
                spacing: *spacing,
                max_speed: speed(max_speed),
            };
            with_relay(relay.as_deref(), going, places, |ids| {
                Ok(Arc::new(patrol(ids)?))
            })?
        }
        BehaviorDoc::PursuitAroundBuilding {
            ring,
            outline,
            building,
            clearance,
            order,
            clockwise,
            frame,
            park,
        } => {
            let mut b = cyclic_pursuit_around(
                &order_of(order, members)?,
                &places.outline(outline, building, "`outline`")?,
                *clearance,
                framework.delta,
            )
            .map_err(|x| e(&x))?;
            if *clockwise != mirrored_in(frame, places)? {
                b = b.clockwise();
            }
            if let Some(at) = park {
                let d = places.point(at, "park")? - b.center;
                b = b.parked(d.y.atan2(d.x));
            }
            Arc::new(if *ring == Ring::Open { b.open() } else { b })
        }
        BehaviorDoc::Scatter {
            graph,
            distance,
            region,
            building,
            yard,
            max_speed,
        } => Arc::new(
            Scatter::new(
                graph_by_name(graph.as_ref(), members, "none")?,
                *distance,
                match (region, building, yard) {
                    // A building's region is where robots can spread: its rooms.
                    (None, Some(name), None) => places.rooms(name, "`building`")?,
                    (None, None, Some(name)) => places.yard(name, "`yard`")?,
                    (_, _, Some(_)) => {
                        return Err("give `region`, `building` or `yard`, one of them".into());
                    }
                    _ => places.outline(region, building, "`region`")?,
                },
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
            clockwise,
            frame,
        } => Arc::new(
            Containment::new(
                &ring_order(order, *clockwise, frame, members, places)?,
                subject.clone(),
                places.point(goal, "goal")?,
                *radius,
                *escort_speed,
            )
            .map_err(|x| e(&x))?,
        ),
        BehaviorDoc::Coverage {
            graph,
            domain,
            building,
            holes,
        } => {
            let domain = match (domain, building) {
                (Some(outer), None) => {
                    let holes = holes
                        .iter()
                        .map(|h| polygon(h, "a hole"))
                        .collect::<Result<Vec<_>, _>>()?;
                    let outer = outer
                        .iter()
                        .map(|p| places.point(p, "a domain vertex").map(|v| [v.x, v.y]))
                        .collect::<Result<Vec<_>, _>>()?;
                    Domain::new(polygon(&outer, "domain")?, holes).map_err(|x| e(&x))?
                }
                (None, Some(name)) if holes.is_empty() => {
                    places.building_domain(name, "`building`")?
                }
                (None, Some(_)) => {
                    return Err("`holes` go with `domain`; a building's holes are its walls".into());
                }
                (Some(_), Some(_)) => return Err("give `domain` or `building`, not both".into()),
                (None, None) => return Err("missing field: give `domain` or `building`".into()),
            };
            Arc::new(Coverage::new(
                graph_by_name(graph.as_ref(), members, "none")?,
                domain,
            ))
        }
    })
}
