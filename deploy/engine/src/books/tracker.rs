//! The run's bookkeeping, kept apart from the loop that steps the robots:
//! team phase events, transition timings against the finite-time bound,
//! minimum distance and collisions, connectivity of the running behavior's
//! graph. [`Tracker::finish`] turns it all into a [`RunReport`].

use super::connectivity::{Connectivity, RunningEdge};
use crate::report::{
    AgentCounters, AgentTimeline, BehaviorSpan, EdgeReport, Entry, RunReport, Stopped, TeamEvent,
    TransitionReport,
};
use crate::scenario::Scenario;
use agent::{AgentBrain, BarrierParams};
use mission_kit::spatial::closest_pair;
use mission_kit::{AgentId, Fact, Facts, Graph, Mode, Phase, Plan, Vec2};
use std::collections::{BTreeMap, BTreeSet};

/// Distances this far below Dₐ count as a collision (m): the Euler step
/// holds u over dt, so the discrete barrier can dip a hair below zero.
pub const COLLISION_TOLERANCE: f64 = 1e-3;
/// Edges this far beyond Δ count as a connectivity violation (m), for the
/// same reason (docs/design.md §3: holding u adds −dt²‖uᵢ−uⱼ‖² to h per step).
pub const CONNECTIVITY_TOLERANCE: f64 = 1e-3;

/// Bookkeeping of one run.
#[derive(Debug)]
pub struct Tracker {
    /// The plan run: as written, or without the dropped agents.
    plan: std::sync::Arc<Plan>,
    written: std::sync::Arc<Plan>,
    /// Agents dropped from the plan (`on_agent_lost = "drop"`): their
    /// phases no longer count (for team events and for the end), nor
    /// their edges.
    dropped: BTreeSet<AgentId>,
    /// Every fact any robot sensed (the union the team's gossip tends
    /// to), and what the plan decided from it ([`Plan::as_run`]): the
    /// books run the plan the agents run.
    facts: Facts,
    derived: Facts,
    ids: Vec<AgentId>,
    index: BTreeMap<AgentId, usize>,
    barrier: BarrierParams,
    phases: Vec<Phase>,
    /// Agent phase switches observed (each agent entering a new phase).
    switches: u64,
    events: Vec<TeamEvent>,
    transitions: Vec<TransitionReport>,
    min_distance: f64,
    min_pair: (u32, u32),
    min_time: f64,
    collision_ticks: u64,
    connectivity: Connectivity,
    keep_violations: u64,
    max_keep_excess: f64,
    /// The team's (relaxed, braked) filter totals after the last tick.
    filter_totals: (u64, u64),
    /// Per transition, the totals before its first tick.
    transition_baselines: Vec<(u64, u64)>,
    /// Per transition, the sum of its ticks' mean robot speed and their count.
    transition_speeds: Vec<(f64, u64)>,
    /// Per agent (id order): each phase it entered and when.
    entered: Vec<Vec<(Phase, f64)>>,
    /// Per agent: ∫‖u‖² dt so far, from the executed displacement.
    effort: Vec<f64>,
    /// The positions and time of the previous observation.
    last_positions: Vec<Vec2>,
    last_time: f64,
}

impl Tracker {
    /// Starts the books with every agent in `Phase::START` at `positions`.
    pub fn new(
        plan: std::sync::Arc<Plan>,
        ids: Vec<AgentId>,
        barrier: BarrierParams,
        positions: &[Vec2],
    ) -> Self {
        let index = ids.iter().enumerate().map(|(i, &id)| (id, i)).collect();
        let n = ids.len();
        let mut t = Tracker {
            written: plan.clone(),
            plan,
            dropped: BTreeSet::new(),
            facts: Facts::new(),
            derived: Facts::new(),
            ids,
            index,
            barrier,
            phases: vec![Phase::START; n],
            switches: 0,
            events: Vec::new(),
            transitions: Vec::new(),
            min_distance: f64::INFINITY,
            min_pair: (0, 0),
            min_time: 0.0,
            collision_ticks: 0,
            connectivity: Connectivity::default(),
            keep_violations: 0,
            max_keep_excess: f64::NEG_INFINITY,
            filter_totals: (0, 0),
            transition_baselines: Vec::new(),
            transition_speeds: Vec::new(),
            entered: vec![vec![(Phase::START, 0.0)]; n],
            effort: vec![0.0; n],
            last_positions: positions.to_vec(),
            last_time: 0.0,
        };
        // Decisions that need no sighting (FIND's rounds) are taken now,
        // as every brain takes them when it is built: the books count the
        // graphs the agents keep from the first tick.
        if !t.written.decisions().is_empty() {
            t.rebuild(false);
        }
        let (mode, label) = t.plan.phase_label(Phase::START);
        t.events.push(TeamEvent {
            time: 0.0,
            tick: 0,
            k: 0,
            mode,
            label,
            entry: Entry::All,
            agent: t.ids.first().map_or(0, |a| a.0),
            entered: n,
            team: n,
        });
        t.open_transition(0, 0.0, positions);
        t.observe_positions(0.0, positions, None);
        t
    }

    /// Every agent's phase as last observed, in id order.
    pub fn phases(&self) -> Vec<(AgentId, Phase)> {
        self.ids
            .iter()
            .copied()
            .zip(self.phases.iter().copied())
            .collect()
    }

    /// Agent `id` left the plan (`on_agent_lost = "drop"`): the books go
    /// on with the plan the agents run without it ([`Plan::without`]),
    /// its phase is no longer waited for and the transitions still being
    /// assembled no longer count its edges. A plan that cannot go on
    /// without it is the world's to stop; the books keep the plan then.
    pub fn drop_agent(&mut self, id: AgentId) {
        if !self.index.contains_key(&id) || !self.dropped.insert(id) {
            return;
        }
        self.rebuild(true);
        for t in self
            .transitions
            .iter_mut()
            .filter(|t| t.assembled_at.is_none())
        {
            t.new_edges.retain(|e| e.a != id.0 && e.b != id.0);
        }
    }

    /// Facts sensed this tick: the plan's decisions are taken again if
    /// anything is new.
    pub fn learn(&mut self, sensed: impl IntoIterator<Item = (String, Fact)>) {
        let mut changed = false;
        for (name, fact) in sensed {
            changed |= self.facts.learn(name, fact);
        }
        if changed && !self.written.decisions().is_empty() {
            self.rebuild(false);
        }
    }

    /// What the plan decided, as the books see it.
    pub fn derived(&self) -> &Facts {
        &self.derived
    }

    /// The plan without the dropped agents and with the decisions taken
    /// from what is known ([`Plan::derive`], [`Plan::run_with`]): rebuilt
    /// after a drop, or when a decision changed (not for every new
    /// sighting of a tracked subject); the plan as it was if it cannot go
    /// on.
    fn rebuild(&mut self, dropped: bool) {
        let derived = self.written.derive(AgentId(0), &self.facts, &self.dropped);
        if !dropped && derived == self.derived {
            return;
        }
        if let Ok(plan) = self.written.run_with(&derived, &self.dropped) {
            self.plan = std::sync::Arc::new(plan);
            self.derived = derived;
        }
    }

    /// Whether every agent still in the plan is past its end.
    pub fn all_finished(&self) -> bool {
        let len = self.plan.len() as u32;
        (self.ids.iter().zip(&self.phases)).all(|(id, p)| self.dropped.contains(id) || p.k >= len)
    }

    /// Whether agent `i` (id order) is in the plan still.
    fn counts(&self, i: usize) -> bool {
        !self.dropped.contains(&self.ids[i])
    }

    /// Events recorded so far.
    pub fn events(&self) -> &[TeamEvent] {
        &self.events
    }

    fn distance(&self, positions: &[Vec2], a: AgentId, b: AgentId) -> f64 {
        (positions[self.index[&a]] - positions[self.index[&b]]).norm()
    }

    fn open_transition(&mut self, k: u32, time: f64, positions: &[Vec2]) {
        let kk = k as usize;
        if kk >= self.plan.len() {
            return;
        }
        let graph = self.plan.required_graph(kk);
        let previous = if kk == 0 {
            Graph::default()
        } else {
            self.plan.required_graph(kk - 1).clone()
        };
        let delta2 = self.barrier.delta * self.barrier.delta;
        let new_edges: Vec<EdgeReport> = graph
            .edges_missing_from(&previous)
            .into_iter()
            .map(|e| {
                let (a, b) = e.ends();
                let d = self.distance(positions, a, b);
                let h0 = delta2 - d * d;
                let gap = (d - self.barrier.delta).max(0.0);
                EdgeReport {
                    a: a.0,
                    b: b.0,
                    distance_at_start: d,
                    h0,
                    bound: self.barrier.connectivity.time_bound(h0),
                    input_limited_time: self.barrier.u_max.map_or(0.0, |u| gap / (2.0 * u)),
                    distance_at_first_execute: None,
                    distance_at_last_execute: None,
                }
            })
            .collect();
        let bound = new_edges.iter().map(|e| e.bound).fold(0.0, f64::max);
        let input_limited_time = (new_edges.iter())
            .map(|e| e.input_limited_time)
            .fold(0.0, f64::max);
        let bound_reachable = new_edges.iter().all(|e| e.input_limited_time <= e.bound);
        if !bound_reachable {
            let behavior = self.plan.behavior(kk).map_or("?", |b| b.name());
            tracing::warn!(
                target: "baton::books",
                "transition to {k} ({behavior}): the finite-time bound ({bound:.2} s) cannot hold, \
                 u_max = {:.3} m/s needs at least {input_limited_time:.2} s to close its longest new edge",
                self.barrier.u_max.unwrap_or(f64::INFINITY)
            );
        }
        let assembled = new_edges
            .iter()
            .all(|e| e.distance_at_start <= self.barrier.delta);
        self.transitions.push(TransitionReport {
            k,
            behavior: self.plan.behavior(kk).map_or("?", |b| b.name()).to_string(),
            start: time,
            end: None,
            duration: None,
            assembled_at: assembled.then_some(time),
            bound,
            input_limited_time,
            bound_reachable,
            new_edges,
            relaxed_steps: 0,
            braked_steps: 0,
            needed_slack: false,
            mean_speed: None,
            max_speed: None,
        });
        self.transition_baselines.push(self.filter_totals);
        self.transition_speeds.push((0.0, 0));
    }

    /// Records the phases after tick `tick` (decided at `time` on
    /// `positions`, the tick's positions in id order); returns the team
    /// events it made. Agents entering the same phase in the same tick
    /// make one event. Agents not listed keep their phase; unknown ids are
    /// ignored.
    pub fn observe_phases(
        &mut self,
        tick: u64,
        time: f64,
        positions: &[Vec2],
        phases: &[(AgentId, Phase)],
    ) -> Vec<TeamEvent> {
        let n = self.ids.len() - self.dropped.len();
        let before = self.phases.clone();
        let mut entered_now: BTreeMap<Phase, Vec<usize>> = BTreeMap::new();
        let mut listed: Vec<(usize, Phase)> = phases
            .iter()
            .filter_map(|(id, p)| self.index.get(id).map(|&i| (i, *p)))
            .collect();
        listed.sort_by_key(|&(i, _)| i);
        for (i, phase) in listed {
            // Phases only go forward (Algorithm 1): a restarted agent's
            // first state, before it takes up its team's phase, is not a
            // step back.
            if phase > self.phases[i] {
                self.phases[i] = phase;
                self.entered[i].push((phase, time));
                self.switches += 1;
                entered_now.entry(phase).or_default().push(i);
            }
        }
        let mut made = Vec::new();
        for (phase, agents) in entered_now {
            let at_or_past = |phases: &[Phase]| {
                (phases.iter().enumerate())
                    .filter(|&(i, &p)| self.counts(i) && p >= phase)
                    .count()
            };
            let (was, now) = (at_or_past(&before), at_or_past(&self.phases));
            if agents.iter().all(|&i| !self.counts(i)) {
                continue;
            }
            let (first, last) = (was == 0, now == n);
            if !(first || last) {
                continue;
            }
            if first && phase.mode == Mode::Assemble {
                self.open_transition(phase.k, time, positions);
            }
            if phase.mode == Mode::Execute {
                self.mark_execute(phase.k, time, positions, first, last);
            }
            let (mode, label) = self.plan.phase_label(phase);
            let event = TeamEvent {
                time,
                tick,
                k: phase.k,
                mode,
                label,
                entry: match (first, last) {
                    (true, true) => Entry::All,
                    (true, false) => Entry::First,
                    _ => Entry::Last,
                },
                agent: self.ids[if first {
                    agents[0]
                } else {
                    agents[agents.len() - 1]
                }]
                .0,
                entered: now,
                team: n,
            };
            self.events.push(event.clone());
            made.push(event);
        }
        made
    }

    /// Notes the new edges' lengths when the first / last agent starts bₖ.
    fn mark_execute(&mut self, k: u32, time: f64, positions: &[Vec2], first: bool, last: bool) {
        let at: Vec<f64> = self
            .transition_edges(k)
            .iter()
            .map(|&(a, b)| self.distance(positions, AgentId(a), AgentId(b)))
            .collect();
        if let Some(t) = self.transitions.iter_mut().find(|t| t.k == k) {
            for (e, d) in t.new_edges.iter_mut().zip(at) {
                if first {
                    e.distance_at_first_execute = Some(d);
                }
                if last {
                    e.distance_at_last_execute = Some(d);
                }
            }
            if last {
                t.end = Some(time);
                t.duration = Some(time - t.start);
            }
        }
    }

    fn transition_edges(&self, k: u32) -> Vec<(u32, u32)> {
        self.transitions
            .iter()
            .find(|t| t.k == k)
            .map(|t| t.new_edges.iter().map(|e| (e.a, e.b)).collect())
            .unwrap_or_default()
    }

    /// Records distances at `time`: minimum distance, collisions, edges of
    /// running behaviors beyond Δ, and open assemblies that completed.
    /// Records the team's safety-filter totals (relaxed, braked summed over
    /// agents) after the tick just given to [`Tracker::observe_phases`]: a
    /// transition still open counts the relaxed and braked steps since its
    /// first tick, and is flagged `needed_slack` if any step was relaxed.
    pub fn observe_filter(&mut self, relaxed: u64, braked: u64) {
        self.filter_totals = (relaxed, braked);
        for (t, base) in self.transitions.iter_mut().zip(&self.transition_baselines) {
            if t.end.is_none() {
                t.relaxed_steps = relaxed.saturating_sub(base.0);
                t.braked_steps = braked.saturating_sub(base.1);
                t.needed_slack = t.relaxed_steps > 0;
            }
        }
    }

    /// Agent `id` was carried by a hand-over (docs/design.md §6) in the
    /// interval the next [`Tracker::observe_positions`] books, and drove
    /// from `position` on: the jump is not motion the robot drove, so the
    /// interval counts only what it moved from there in its control effort
    /// and speeds (the Collector passes where it ended: a team handed over
    /// holds).
    pub fn carried(&mut self, id: AgentId, position: Vec2) {
        if let Some(i) = self.ids.iter().position(|&a| a == id) {
            self.last_positions[i] = position;
        }
    }

    /// Books the positions reached at `time`; `links` is the world's link
    /// graph there (range and line of sight), `None` where there is no
    /// world (the kinematic transport: range only, no walls).
    pub fn observe_positions(&mut self, time: f64, positions: &[Vec2], links: Option<&Graph>) {
        let n = self.ids.len();
        // Control effort ∫‖u‖² dt with the velocity the robot executed over
        // the last interval (after the world's clipping and contacts).
        let elapsed = time - self.last_time;
        if elapsed > 0.0 && positions.len() == n {
            let moves = positions.iter().zip(&self.last_positions);
            let (mut sum, mut fastest) = (0.0, 0.0f64);
            for (effort, (x, last)) in self.effort.iter_mut().zip(moves) {
                let dx = x - last;
                if dx.norm_squared().is_finite() {
                    *effort += dx.norm_squared() / elapsed;
                    sum += dx.norm() / elapsed;
                    fastest = fastest.max(dx.norm() / elapsed);
                }
            }
            // The interval's speeds count for every transition still open.
            let mean = sum / n.max(1) as f64;
            let open = (self.transitions.iter_mut().zip(&mut self.transition_speeds))
                .filter(|(t, _)| t.end.is_none());
            for (t, (total, ticks)) in open {
                *total += mean;
                *ticks += 1;
                t.mean_speed = Some(*total / *ticks as f64);
                t.max_speed = Some(t.max_speed.unwrap_or(0.0).max(fastest));
            }
        }
        if positions.len() == n {
            self.last_positions.copy_from_slice(positions);
            self.last_time = time;
        }
        // The tick's closest pair (on a grid, searched within Δ first).
        let closest = closest_pair(&positions[..n.min(positions.len())], self.barrier.delta);
        let tick_min = closest.map_or(f64::INFINITY, |(_, _, d)| d);
        if let Some((i, j, d)) = closest
            && d < self.min_distance
        {
            self.min_distance = d;
            self.min_pair = (self.ids[i].0, self.ids[j].0);
            self.min_time = time;
        }
        if tick_min < self.barrier.safety_distance - COLLISION_TOLERANCE {
            self.collision_ticks += 1;
        }
        let mut running: Vec<RunningEdge> = Vec::new();
        for (i, &phase) in self.phases.iter().enumerate() {
            let Some(graph) = self.plan.running_graph(phase).filter(|_| self.counts(i)) else {
                continue;
            };
            for j in graph.neighbors(self.ids[i]) {
                let d = (positions[i] - positions[self.index[&j]]).norm();
                running.push((self.ids[i], j, phase.k, d));
            }
        }
        let delta = self.barrier.delta;
        self.connectivity
            .observe(time, delta, &running, links, &self.plan);
        // Extra constraints (Section V-B) of each agent's executing stage.
        let mut broken = false;
        for (i, &phase) in self.phases.iter().enumerate() {
            if phase.mode != Mode::Execute || !self.counts(i) {
                continue;
            }
            let Some(b) = self.plan.behavior(phase.k as usize) else {
                continue;
            };
            for keep in b.keeps() {
                let e = keep.excess(self.ids[i], positions[i]);
                if e.is_finite() {
                    self.max_keep_excess = self.max_keep_excess.max(e);
                    broken |= e > CONNECTIVITY_TOLERANCE;
                }
            }
        }
        if broken {
            self.keep_violations += 1;
        }
        for k in 0..self.transitions.len() {
            let t = &self.transitions[k];
            if t.assembled_at.is_none()
                && t.new_edges
                    .iter()
                    .all(|e| self.distance(positions, AgentId(e.a), AgentId(e.b)) <= delta)
            {
                self.transitions[k].assembled_at = Some(time);
            }
        }
    }

    /// The report, given the run's facts the tracker does not see; the
    /// transport-specific parts (`transport`, `world`, `messages`) are
    /// left for the caller to fill in.
    /// Each agent's behaviors with start (it entered Execute(k)) and end
    /// (it entered Assemble(k+1) or finished), and its control effort.
    fn timelines(&self) -> Vec<AgentTimeline> {
        let len = self.plan.len() as u32;
        let name = |k: u32| {
            (self.plan.behavior(k as usize))
                .map_or("?", |b| b.name())
                .to_string()
        };
        self.ids
            .iter()
            .zip(&self.entered)
            .zip(&self.effort)
            .map(|((id, entered), &effort)| {
                let mut behaviors: Vec<BehaviorSpan> = Vec::new();
                for &(phase, at) in entered {
                    if let Some(open) = behaviors.last_mut().filter(|b| b.end.is_none())
                        && phase
                            > (Phase {
                                k: open.k,
                                mode: Mode::Execute,
                            })
                    {
                        open.end = Some(at);
                    }
                    if phase.mode == Mode::Execute && phase.k < len {
                        behaviors.push(BehaviorSpan {
                            k: phase.k,
                            behavior: name(phase.k),
                            ran: (self.plan.behavior(phase.k as usize))
                                .map_or("?", |b| b.name_for(*id))
                                .to_string(),
                            start: at,
                            end: None,
                        });
                    }
                }
                AgentTimeline {
                    id: id.0,
                    control_effort: effort,
                    behaviors,
                }
            })
            .collect()
    }

    /// The report of `scenario`'s run after `ticks` ticks of `dt`; the
    /// transport-specific parts (`transport`, `world`, `messages`, …) are
    /// left for the caller to fill in. `unfinished` says where the agents
    /// are when the run did not finish.
    pub fn finish(
        self,
        scenario: &Scenario,
        clock: (f64, u64),
        wall_time: f64,
        finished: bool,
        agents: Vec<AgentCounters>,
    ) -> RunReport {
        let (dt, ticks) = clock;
        let timelines = self.timelines();
        let unfinished = (!finished).then(|| {
            let left: Vec<(AgentId, Phase)> = (self.phases().into_iter())
                .filter(|(id, _)| !self.dropped.contains(id))
                .collect();
            let mut where_ = describe_phases(&self.plan, &left);
            if !self.dropped.is_empty() {
                let ids: Vec<String> = self.dropped.iter().map(|a| a.0.to_string()).collect();
                where_ += &format!(" (dropped: {})", ids.join(", "));
            }
            where_
        });
        RunReport {
            provenance: super::provenance::provenance(scenario),
            transport: String::new(),
            unfinished,
            stopped: if finished {
                Stopped::Finished
            } else {
                Stopped::MaxTime
            },
            lost: Vec::new(),
            drop_refused: None,
            timelines,
            world: None,
            messages: None,
            radio: None,
            recording: None,
            real_time_factor: if wall_time > 0.0 {
                ticks as f64 * dt / wall_time
            } else {
                0.0
            },
            tick_wall: None,
            control_wall: None,
            brain_time: None,
            work: None,
            mission: None,
            series: None,
            scenario: scenario.name.clone(),
            seed: scenario.seed,
            dt,
            team: self.ids.len(),
            finished,
            sim_time: ticks as f64 * dt,
            ticks,
            wall_time,
            events: self.events,
            switches: self.switches,
            transitions: self.transitions,
            delta: self.barrier.delta,
            safety_distance: self.barrier.safety_distance,
            min_distance: self.min_distance,
            min_distance_pair: self.min_pair,
            min_distance_time: self.min_time,
            collision_ticks: self.collision_ticks,
            collision_tolerance: COLLISION_TOLERANCE,
            connectivity_violations: self.connectivity.violations,
            occluded_required_edges: self.connectivity.occluded,
            first_occluded_edge: self.connectivity.first_occluded,
            connectivity_tolerance: CONNECTIVITY_TOLERANCE,
            max_required_edge: self.connectivity.max_edge,
            keep_violations: self.keep_violations,
            max_keep_excess: self
                .max_keep_excess
                .is_finite()
                .then_some(self.max_keep_excess),
            relaxed: agents.iter().map(|a| a.relaxed).sum(),
            braked: agents.iter().map(|a| a.braked).sum(),
            solver_faults: agents.iter().map(|a| a.solver_faults).sum(),
            agents,
        }
    }
}

/// "agent(s) 1, 2 in execute 1 (formation-with-leader); agent(s) 3 in …".
pub fn describe_phases(plan: &Plan, phases: &[(AgentId, Phase)]) -> String {
    let mut groups: Vec<(Phase, Vec<u32>)> = Vec::new();
    for &(id, phase) in phases {
        match groups.iter_mut().find(|(p, _)| *p == phase) {
            Some((_, ids)) => ids.push(id.0),
            None => groups.push((phase, vec![id.0])),
        }
    }
    groups.sort();
    groups
        .iter()
        .map(|(p, ids)| {
            let list: Vec<String> = ids.iter().map(u32::to_string).collect();
            let (_, label) = plan.phase_label(*p);
            format!("agent(s) {} in {label}", list.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Per-agent counters of in-process brains.
pub fn brain_counters(brains: &[AgentBrain]) -> Vec<AgentCounters> {
    brains
        .iter()
        .map(|b| {
            let c = b.counters();
            AgentCounters {
                id: b.id().0,
                steps: c.steps,
                relaxed: c.relaxed,
                braked: c.braked,
                solver_faults: c.solver_faults,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// robotarium-5's books, driven by hand: a transition opens when the
    /// first agent enters Assemble(1) and closes when the last enters
    /// Execute(1); only relaxed steps in between flag it.
    fn run_transition(relaxed_during: u64) -> TransitionReport {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let ids: Vec<AgentId> = s.start.iter().map(|(id, _)| *id).collect();
        let x: Vec<Vec2> = s.start.iter().map(|(_, p)| p.position).collect();
        let mut t = Tracker::new(s.plan.clone(), ids.clone(), s.config.barrier, &x);
        let all = |k: u32, mode: Mode| -> Vec<(AgentId, Phase)> {
            ids.iter().map(|&id| (id, Phase { k, mode })).collect()
        };
        t.observe_phases(1, 0.01, &x, &all(0, Mode::Execute));
        t.observe_filter(3, 0); // relaxed before the transition: not counted
        t.observe_phases(2, 0.02, &x, &all(1, Mode::Assemble));
        t.observe_filter(3 + relaxed_during, 0);
        t.observe_phases(3, 0.03, &x, &all(1, Mode::Execute));
        t.observe_filter(100, 0); // after it: not counted either
        t.transitions.iter().find(|tr| tr.k == 1).cloned().unwrap()
    }

    /// Securing a Building's FIND rounds are decided from the map
    /// alone, before anything is sensed: the books take them when they
    /// start, as the brains do, so they count the graphs the agents keep.
    /// Round 2's buildings are beyond the base link's reach, so there each
    /// team's chain leaves its last robot as a relay: 3 and 4 share no
    /// edge, where the plan as written (every building a branch, all their
    /// graphs) has one.
    #[test]
    fn decisions_that_need_no_sighting_are_taken_when_the_books_start() {
        let s = crate::scenario::build("securing-a-building", 0).unwrap();
        let ids: Vec<AgentId> = s.start.iter().map(|(id, _)| *id).collect();
        let x: Vec<Vec2> = s.start.iter().map(|(_, p)| p.position).collect();
        let out_2 = 7;
        assert_eq!(s.plan.behavior(out_2).unwrap().name(), "find 2: out");
        let (three, four) = (AgentId(3), AgentId(4));
        assert!(s.plan.required_graph(out_2).has_pair(three, four));
        let t = Tracker::new(s.plan.clone(), ids, s.config.barrier, &x);
        assert_eq!(
            t.derived().name("search-2.team-1"),
            Some("north"),
            "{:?}",
            t.derived()
        );
        assert!(!t.plan.required_graph(out_2).has_pair(three, four));
        assert_eq!(
            t.plan.behavior(out_2).unwrap().name_for(four),
            "persistent-coverage"
        );
    }

    /// Dropping agent 5 of robotarium-5 while (2,5) and (3,5) are being
    /// assembled: the open transition stops waiting for them, the plan
    /// goes on without 5 and the end no longer waits for it; an agent not
    /// in the team, or dropped twice, changes nothing; a transition
    /// already assembled keeps its edges.
    #[test]
    fn a_dropped_agent_leaves_the_books_plan_and_open_transitions() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let ids: Vec<AgentId> = s.start.iter().map(|(id, _)| *id).collect();
        let x: Vec<Vec2> = s.start.iter().map(|(_, p)| p.position).collect();
        let at = |k: u32, mode: Mode, who: &[u32]| -> Vec<(AgentId, Phase)> {
            who.iter()
                .map(|&i| (AgentId(i), Phase { k, mode }))
                .collect()
        };
        let opened = || {
            let mut t = Tracker::new(s.plan.clone(), ids.clone(), s.config.barrier, &x);
            t.observe_phases(1, 0.02, &x, &at(0, Mode::Execute, &[1, 2, 3, 4, 5]));
            t.observe_phases(2, 0.04, &x, &at(1, Mode::Assemble, &[1, 2, 3, 4, 5]));
            t
        };
        let edges = |t: &Tracker, k: u32| -> Vec<(u32, u32)> {
            let tr = t.transitions.iter().find(|tr| tr.k == k).unwrap();
            tr.new_edges.iter().map(|e| (e.a, e.b)).collect()
        };
        let mut t = opened();
        assert_eq!(edges(&t, 1), [(2, 5), (3, 5)]);
        t.drop_agent(AgentId(99));
        assert_eq!(
            edges(&t, 1),
            [(2, 5), (3, 5)],
            "not in the team: nothing changes"
        );
        assert!(t.dropped.is_empty());
        assert!(t.plan.required_graph(1).contains_node(AgentId(5)));
        t.observe_phases(3, 0.06, &x, &at(2, Mode::Assemble, &[1, 2, 3, 4]));
        assert!(!t.all_finished(), "5 is still waited for");
        t.drop_agent(AgentId(5));
        assert!(edges(&t, 1).is_empty(), "{:?}", edges(&t, 1));
        assert!(!t.plan.required_graph(1).contains_node(AgentId(5)));
        assert!(t.all_finished(), "the four left are past the plan");
        t.drop_agent(AgentId(5));
        assert!(t.all_finished() && edges(&t, 1).is_empty());
        // Assembled before the loss (every new edge within Δ: the five on
        // a 0.2 m pentagon): its edges are history and stay.
        let mut t = opened();
        let close: Vec<Vec2> = (0..5)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 5.0;
                Vec2::new(0.2 * a.cos(), 0.2 * a.sin())
            })
            .collect();
        t.observe_positions(0.06, &close, None);
        let tr = t.transitions.iter().find(|tr| tr.k == 1).unwrap();
        assert!(tr.assembled_at.is_some());
        t.drop_agent(AgentId(5));
        assert_eq!(edges(&t, 1), [(2, 5), (3, 5)]);
    }

    /// Three robots on a line plan (1–2–3), Δ = 0.6, Dₐ = 0.17, and a
    /// keep: robot 3 within 1 m of the origin, all executing stage 0.
    fn line_books() -> (Tracker, Vec<Vec2>) {
        let text = r#"[mission]
name = "books"
agents = [1, 2, 3]
arena = [8.0, 4.0]
dt = 0.02
[framework]
delta = 0.6
safety_distance = 0.17
[start]
positions = { 1 = [0.4, 0.0], 2 = [0.0, 0.0], 3 = [-0.4, 0.0] }
[[stage]]
name = "hold"
teams.all = { behavior = "hold", graph = "line" }
[[stage.keep]]
agent = 3
within = 1.0
of = [0.0, 0.0]
"#;
        let source = crate::scenario::PlanSource {
            file: "books.toml".into(),
            text: text.into(),
            maps: Vec::new(),
        };
        let s = crate::scenario::from_source(source, 0, &plan_file::Compiler::new()).unwrap();
        let ids: Vec<AgentId> = s.start.iter().map(|(id, _)| *id).collect();
        let x: Vec<Vec2> = s.start.iter().map(|(_, p)| p.position).collect();
        let mut t = Tracker::new(s.plan.clone(), ids.clone(), s.config.barrier, &x);
        let exec: Vec<(AgentId, Phase)> = (ids.iter())
            .map(|&id| {
                (
                    id,
                    Phase {
                        k: 0,
                        mode: Mode::Execute,
                    },
                )
            })
            .collect();
        t.observe_phases(1, 0.02, &x, &exec);
        (t, x)
    }

    /// The start, with robot 1 at `d` from robot 2 (to the east).
    fn one_at(x: &[Vec2], d: f64) -> Vec<Vec2> {
        let mut y = x.to_vec();
        y[0] = y[1] + Vec2::new(d, 0.0);
        y
    }

    #[test]
    fn a_pair_closer_than_the_safety_distance_counts_a_collision_tick() {
        let (mut t, x) = line_books();
        let d_a = t.barrier.safety_distance;
        // Counted: anywhere below Dₐ less the tolerance, touching included.
        for (i, d) in [0.10, d_a - 2.0 * COLLISION_TOLERANCE, 0.0]
            .iter()
            .enumerate()
        {
            t.observe_positions(0.1 + i as f64 * 0.02, &one_at(&x, *d), None);
        }
        // Not counted: at Dₐ, and within the tolerance below it.
        for (i, d) in [d_a, d_a - 0.5 * COLLISION_TOLERANCE, 0.3]
            .iter()
            .enumerate()
        {
            t.observe_positions(0.2 + i as f64 * 0.02, &one_at(&x, *d), None);
        }
        assert_eq!(t.collision_ticks, 3);
        assert_eq!(t.min_distance, 0.0);
        assert_eq!(t.min_pair, (1, 2));
    }

    #[test]
    fn a_required_edge_too_long_or_cut_by_a_wall_counts_a_violation() {
        let (mut t, x) = line_books();
        let delta = t.barrier.delta;
        let links_without_12 = Graph::from_pairs([(2, 3)]);
        let all_links = Graph::from_pairs([(1, 2), (2, 3)]);
        // Too long: beyond Δ plus the tolerance (twice, the links given or not).
        t.observe_positions(0.1, &one_at(&x, delta + 2.0 * CONNECTIVITY_TOLERANCE), None);
        let long = one_at(&x, delta + 0.05);
        t.observe_positions(0.12, &long, Some(&all_links));
        // Within Δ but cut by a wall (not in the world's link graph).
        t.observe_positions(0.14, &one_at(&x, 0.5), Some(&links_without_12));
        // Not violations: within the tolerance beyond Δ, and a linked edge.
        t.observe_positions(
            0.16,
            &one_at(&x, delta + 0.5 * CONNECTIVITY_TOLERANCE),
            None,
        );
        t.observe_positions(0.18, &one_at(&x, 0.5), Some(&all_links));
        assert_eq!(t.connectivity.violations, 3);
        assert_eq!(t.connectivity.occluded, 1);
        let cut = t
            .connectivity
            .first_occluded
            .clone()
            .expect("one edge was cut");
        assert_eq!((cut.a, cut.b, cut.time), (1, 2, 0.14));
        assert!((t.connectivity.max_edge - (delta + 0.05)).abs() < 1e-12);
    }

    #[test]
    fn a_broken_keep_counts_a_keep_violation_while_executing() {
        let (mut t, x) = line_books();
        let mut far = x.clone();
        // Robot 3 at 1.1 m from the origin (the keep's 1 m): broken by 0.1.
        far[2] = Vec2::new(-1.1, 0.0);
        t.observe_positions(0.1, &far, None);
        t.observe_positions(0.12, &far, None);
        // Within the tolerance beyond 1 m: not broken.
        far[2] = Vec2::new(-1.0005, 0.0);
        t.observe_positions(0.14, &far, None);
        t.observe_positions(0.16, &x, None);
        assert_eq!(t.keep_violations, 2);
        assert!(
            (t.max_keep_excess - 0.1).abs() < 1e-9,
            "{}",
            t.max_keep_excess
        );
    }

    #[test]
    fn a_transition_that_needed_slack_is_flagged() {
        let clean = run_transition(0);
        assert!(!clean.needed_slack && clean.relaxed_steps == 0);
        let slack = run_transition(2);
        assert!(slack.needed_slack);
        assert_eq!(slack.relaxed_steps, 2);
    }
}
