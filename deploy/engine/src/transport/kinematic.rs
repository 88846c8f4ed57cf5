//! The kinematic transport (`baton run --transport kinematic`): one
//! [`AgentBrain`] per robot, all stepped in lockstep each tick, then Euler
//! integration xᵢ ← xᵢ + dt·uᵢ of single integrators. No physics, walls,
//! sensors or wire: the framework's mathematics alone, the quickest check
//! of a plan's transitions (the `local` transport runs the real world).
//!
//! # Radio
//! Each tick agent i hears, from every robot j within Δ of it, the report
//! NeighborReport { id, position, consensus } with j's position now and
//! the consensus value j shared after the previous tick.
//!
//! A transition needs edges whose ends are *not* in range yet, and the
//! brain can only build a connectivity row for a neighbour it hears. The
//! agent node will learn such future neighbours by multi-hop gossip of the
//! team's latest states (docs/design.md §4); the simulation stands in for it: if a
//! neighbour that i's constrained graph needs (this phase or the next) is
//! out of range but reachable over h hops of the link graph, i gets j's
//! position as it was h − 1 ticks ago (one tick per relay hop) as a
//! [`PositionEstimate`], which the brain uses for connectivity rows only.
//! Nothing is invented: an unreachable neighbour stays unknown.
//!
//! # Hand-overs
//! A team asking to be handed over between a building and its inset
//! (docs/design.md §6) is moved as the world moves it, by the same rule
//! ([`world::hand_over::complete_groups`]) at the start of the next step;
//! with no walls or bodies here, no landing is refused.

use crate::books::{Tracker, brain_counters};
use crate::options::{RunError, RunOptions};
use crate::report::{RunEvent, RunReport, Series, Stopped};
use crate::scenario::Scenario;
use agent::{AgentBrain, NeighborReport, Percept, PositionEstimate};
use mission_kit::map::{HandOver, HandOverAsk};
use mission_kit::{AgentId, Phase, Pose, Vec2};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::time::Instant;
use world::map_load::hand_over_doors;

/// The radio of one tick: who is in range of whom, and hop counts.
struct Links {
    adjacency: Vec<Vec<usize>>,
}

impl Links {
    fn new(x: &[Vec2], delta: f64) -> Self {
        let n = x.len();
        let adjacency = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| j != i && (x[i] - x[j]).norm() <= delta)
                    .collect()
            })
            .collect();
        Links { adjacency }
    }

    /// Hop distances from `source` (BFS); `None` for unreachable robots.
    fn hops(&self, source: usize) -> Vec<Option<usize>> {
        let mut dist = vec![None; self.adjacency.len()];
        dist[source] = Some(0);
        let mut queue = VecDeque::from([source]);
        while let Some(i) = queue.pop_front() {
            let d = dist[i].unwrap_or(0);
            for &j in &self.adjacency[i] {
                if dist[j].is_none() {
                    dist[j] = Some(d + 1);
                    queue.push_back(j);
                }
            }
        }
        dist
    }
}

/// The robots this tick's hand-over asks move (taking the asks) and
/// where they land.
fn hand_over(
    asks: &mut BTreeMap<AgentId, HandOverAsk>,
    doors: &BTreeMap<u16, HandOver>,
    ids: &[AgentId],
    x: &[Vec2],
) -> Vec<(AgentId, Vec2)> {
    let asks = std::mem::take(asks);
    if asks.is_empty() {
        return Vec::new();
    }
    let poses = (ids.iter().zip(x))
        .map(|(&id, p)| (id, Pose::new(p.x, p.y, 0.0)))
        .collect();
    let (moves, _) = world::hand_over::complete_groups(&asks, doors, &poses);
    (moves.into_iter())
        .flat_map(|m| m.landings)
        .map(|(id, pose)| (id, pose.position))
        .collect()
}

/// Runs `scenario` to the end of its plan or `options.max_time`, calling
/// `on_event` for every team phase change as it happens.
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    on_event: &mut (dyn FnMut(RunEvent<'_>) + Send),
) -> Result<RunReport, RunError> {
    if scenario.config.unicycle.is_some() {
        return Err(RunError::BadOptions(
            "unicycle robots need the local or zenoh transport (the kinematic one integrates single integrators)".into(),
        ));
    }
    let dt = options.dt;
    let wall = Instant::now();
    let ids: Vec<AgentId> = scenario.start.iter().map(|(id, _)| *id).collect();
    let n = ids.len();
    let mut x: Vec<Vec2> = scenario.start.iter().map(|(_, p)| p.position).collect();
    let headings: Vec<f64> = scenario.start.iter().map(|(_, p)| p.heading).collect();
    let mut brains: Vec<AgentBrain> = ids
        .iter()
        .map(|&id| AgentBrain::new(id, scenario.plan.clone(), scenario.config.clone()))
        .collect();
    let radio_range = scenario.config.barrier.delta;
    let mut tracker = Tracker::new(
        scenario.plan.clone(),
        ids.clone(),
        scenario.config.barrier,
        &x,
    );
    for e in tracker.events() {
        on_event(RunEvent::Team(e));
    }
    // history[0]: this tick's positions; history[h]: h ticks older.
    let mut history: VecDeque<Vec<Vec2>> = VecDeque::with_capacity(n + 1);
    let max_ticks = options.max_ticks();
    let mut tick: u64 = 0;
    let mut finished = false;
    let mut heard: Vec<NeighborReport> = Vec::with_capacity(n);
    let mut relayed: Vec<PositionEstimate> = Vec::with_capacity(n);
    let mut commands = vec![Vec2::zeros(); n];
    let doors = (scenario.map.as_ref()).map_or_else(BTreeMap::new, |(m, _)| hand_over_doors(m));
    let mut asks: BTreeMap<AgentId, HandOverAsk> = BTreeMap::new();
    let mut series = (options.series).then(|| Series::new(ids.iter().map(|id| id.0).collect()));
    while tick < max_ticks {
        let time = tick as f64 * dt;
        history.push_front(x.clone());
        history.truncate(n.max(1));
        let reports: Vec<NeighborReport> = (0..n)
            .map(|i| NeighborReport {
                id: ids[i],
                position: x[i],
                consensus: brains[i].shared(),
            })
            .collect();
        let links = Links::new(&x, radio_range);
        let mut all_finished = true;
        for i in 0..n {
            heard.clear();
            heard.extend(links.adjacency[i].iter().map(|&j| reports[j]));
            relayed.clear();
            // Gossip stand-in for required neighbours out of range.
            let phase = brains[i].phase();
            let needed: BTreeSet<AgentId> = brains[i]
                .constrained_graph(phase)
                .union(brains[i].constrained_graph(phase.next()))
                .neighbors(ids[i])
                .collect();
            let mut hops = None;
            for (j, id) in ids.iter().enumerate() {
                if j == i || !needed.contains(id) || links.adjacency[i].contains(&j) {
                    continue;
                }
                let h = hops.get_or_insert_with(|| links.hops(i));
                if let Some(h) = h[j] {
                    let age = (h - 1).min(history.len() - 1);
                    relayed.push(PositionEstimate {
                        id: *id,
                        position: history[age][j],
                        age: age as f64 * dt,
                    });
                }
            }
            let out = brains[i].step(&Percept {
                time,
                pose: Pose {
                    position: x[i],
                    heading: headings[i],
                },
                neighbors: &heard,
                estimates: &relayed,
                silent: &[],
            });
            commands[i] = out.command;
            if let Some(ask) = out.hand_over {
                asks.insert(ids[i], ask);
            }
            all_finished &= out.finished;
        }
        let phases: Vec<(AgentId, Phase)> = brains.iter().map(|b| (b.id(), b.phase())).collect();
        for event in tracker.observe_phases(tick, time, &x, &phases) {
            on_event(RunEvent::Team(&event));
        }
        let (relaxed, braked) = brains.iter().fold((0, 0), |(r, b), brain| {
            (r + brain.counters().relaxed, b + brain.counters().braked)
        });
        tracker.observe_filter(relaxed, braked);
        for (id, landed) in hand_over(&mut asks, &doors, &ids, &x) {
            let i = ids.iter().position(|&a| a == id).expect("one of the ids");
            x[i] = landed;
            tracker.carried(id, landed);
        }
        let before = series.as_ref().map(|_| x.clone());
        for (xi, ui) in x.iter_mut().zip(&commands) {
            *xi += dt * ui;
        }
        if let (Some(series), Some(before)) = (&mut series, before) {
            let values: Vec<_> = (brains.iter())
                .map(|b| {
                    let c = b.shared();
                    Some((c.phase, c.value))
                })
                .collect();
            series.push((tick, time, dt), &before, &x, &values, scenario.plan.len());
        }
        tick += 1;
        tracker.observe_positions(tick as f64 * dt, &x, None);
        on_event(RunEvent::Progress {
            time: tick as f64 * dt,
        });
        if all_finished {
            finished = true;
            break;
        }
        if options.interrupt.is_set() {
            break;
        }
    }
    let mut report = tracker.finish(
        scenario,
        (dt, tick),
        wall.elapsed().as_secs_f64(),
        finished,
        brain_counters(&brains),
    );
    report.transport = options.report_name().to_string();
    report.series = series;
    if !finished && options.interrupt.is_set() {
        report.stopped = Stopped::Interrupted;
    }
    Ok(report)
}
