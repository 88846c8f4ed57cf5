//! The swarm in one loop, no network: `baton run --transport local`.
//!
//! The same parts as the Zenoh run ([`super::zenoh`]), minus the wire
//! between them: the scenario's rapier [`World`] (bodies, walls, doors,
//! the link graph with occlusion, the map's sensors and subject, built by
//! [`Scenario::world`]) and one [`HostedAgent`] per agent, the very code an agent
//! host runs (radio, relayed estimates, facts, brain). Each tick, in the
//! order of the lockstep world node:
//!
//! 1. the world's report of tick t becomes the [`WorldTick`] the world
//!    node would publish ([`world::node::publish::world_tick`]);
//! 2. every agent steps tick t, hearing the states its neighbours shared
//!    after tick t − 1 (delivered by its radio against tick t's links);
//! 3. the books count tick t while the world steps to t + 1 under the
//!    agents' commands (the two at once: nothing the books do feeds the
//!    world), and every state of tick t is kept for the agents it can
//!    reach (handed to them as they step t + 1).
//!
//! Agents step in parallel on every core (rayon, from 16 agents up): each
//! step reads only the tick, the states kept and its own agent, and what
//! they return is taken in id order, so the run does not depend on the
//! thread count (docs/scale.md has what this and the rest of issue 13's
//! work bought). With a perfect radio (no
//! delay, no loss) a state of tick t is handed only to its sender's
//! neighbours in tick t + 1's link graph, the only agents whose radio
//! would deliver it (it checks range at delivery, tick t + 1), so each
//! agent hears O(degree) states, not N − 1; with delay or loss every agent
//! gets every state as a network would deliver it, since a delayed state
//! may reach a robot that comes in range later and every state heard draws
//! from the receiver's loss stream.
//!
//! The books are kept by the same [`Collector`] as the Zenoh run, handed
//! the states and telemetry as they are (nothing is encoded), so the
//! report is the same report. With a recording target the same bridge
//! worker as the Zenoh run's records it, handed each tick's world tick,
//! states, telemetry and events ([`LocalRecorder`]). What is left out is
//! only what needs a network: message counters, delays other than the
//! radio model's. Deterministic: the same seed gives the same run, bit for
//! bit (recording or not).
//!
//! `RunOptions::kills` stops agents at a simulated time as a killed process
//! would stop (the world node sees its token go within the tick): from that
//! tick it takes no step, its robot gets no command (the world holds it
//! still), the others and the books see it lost, and the plan's
//! `on_agent_lost` decides the rest, as the world node does: `abort` ends
//! the run before the next step, `drop` goes on without it unless the plan
//! cannot ([`mission_kit::Plan::without`]).

use crate::books::Collector;
use crate::options::{RunError, RunOptions};
use crate::recording::{LocalRecorder, scene_of};
use crate::report::{
    LoopWork, LostAgent, RecordingSummary, RunEvent, RunReport, Stopped, WallTimes,
};
use crate::scenario::Scenario;
use agent::AgentBrain;
use agent::hosted::{ESTIMATE_MAX_AGE, ESTIMATE_MAX_EXTRAPOLATION, HostedAgent, Outbox};
use mission_kit::{AgentId, OnAgentLost};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::time::Instant;
use wire::AgentState;
use world::World;
use world::node::inbox::world_command;
use world::node::publish::world_tick;

/// Agents stepped per rayon task at least: below this a team steps on
/// one thread (a thread hand-off costs more than a few agents' steps).
const PARALLEL_MIN: usize = 16;

/// Runs `scenario` to the end of its plan (or `options.max_time`).
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    on_event: &mut (dyn FnMut(RunEvent<'_>) + Send),
) -> Result<RunReport, RunError> {
    let wall = Instant::now();
    let mut world: World =
        (scenario.world(options.dt)).map_err(RunError::setup("the scenario's world"))?;
    let new_agent = |id: AgentId| {
        let brain = AgentBrain::new(id, scenario.plan.clone(), scenario.config.clone());
        HostedAgent::new(
            brain,
            options.radio,
            ESTIMATE_MAX_AGE,
            ESTIMATE_MAX_EXTRAPOLATION,
        )
        .map_err(|e| RunError::Setup(format!("agent {}: {e}", id.0)))
    };
    let mut agents = BTreeMap::new();
    for &(id, _) in &scenario.start {
        agents.insert(id, new_agent(id)?);
    }
    let at_tick = |list: &[(AgentId, f64)]| -> Vec<(u64, AgentId)> {
        let mut ticks: Vec<_> = (list.iter())
            .map(|&(id, at)| ((at / options.dt).round() as u64, id))
            .collect();
        ticks.sort();
        ticks
    };
    let (kills, restarts) = (at_tick(&options.kills), at_tick(&options.restarts));
    let mut recorder = match &options.recording {
        Some(target) => Some(
            LocalRecorder::start(scene_of(scenario), target.clone())
                .map_err(|e| RunError::Setup(format!("the recording: {e}")))?,
        ),
        None => None,
    };
    let mut books = Collector::new(scenario).keep_series(options.series);
    let mut report = world.snapshot();
    let max_ticks = options.max_ticks();
    let mut lost: Vec<LostAgent> = Vec::new();
    let mut stopped: Option<(Stopped, Option<String>)> = None;
    let perfect_radio = options.radio.is_perfect();
    // The states of the tick before, by sender, for its neighbours now.
    let mut sent: BTreeMap<AgentId, Arc<AgentState>> = BTreeMap::new();
    // How long each tick's control step took (the report's `control_wall`).
    let mut control: Vec<std::time::Duration> = Vec::new();
    // The agents' brains alone, summed over the agents (`brain_time`).
    let mut brains: Vec<std::time::Duration> = Vec::new();
    let mut work = LoopWork::default();
    loop {
        let now = world.tick();
        // Agents started this tick (restarts): they heard nothing of the
        // tick before, as when every state was handed out as it was sent.
        let mut fresh: BTreeSet<AgentId> = BTreeSet::new();
        for (_, id) in kills.iter().filter(|(at, _)| *at == now) {
            if agents.remove(id).is_none() {
                continue;
            }
            tracing::warn!(target: "baton::run", agent = id.0, "agent {} killed at tick {now}", id.0);
            lost.push(LostAgent {
                id: id.0,
                tick: now,
                time: now as f64 * options.dt,
            });
            for a in agents.values_mut() {
                // The plan's check below says why a drop is refused.
                let _ = a.mark_lost(*id);
            }
            books.lost(*id);
            world.mark_lost(*id);
            if let Some(r) = &recorder {
                r.lost(*id, now as f64 * options.dt);
            }
            let gone: BTreeSet<AgentId> = lost.iter().map(|l| AgentId(l.id)).collect();
            stopped = match scenario.config.on_agent_lost {
                OnAgentLost::Abort => Some((Stopped::AgentLost, None)),
                OnAgentLost::Drop => (scenario.plan.without(&gone).err())
                    .map(|e| (Stopped::AgentLost, Some(e.to_string()))),
                OnAgentLost::Continue => None,
            }
            .or(stopped);
        }
        for (_, id) in restarts.iter().filter(|(at, _)| *at == now) {
            if agents.contains_key(id) {
                continue;
            }
            if scenario.config.on_agent_lost == OnAgentLost::Drop {
                // As the world node: a dropped agent is not taken back,
                // its robot stays still.
                tracing::warn!(target: "baton::run", agent = id.0, "agent {} is back, but it was dropped from the plan: its robot stays still", id.0);
                continue;
            }
            tracing::warn!(target: "baton::run", agent = id.0, "agent {} restarted at tick {now}", id.0);
            for a in agents.values_mut() {
                a.mark_alive(*id);
            }
            books.alive(*id);
            agents.insert(*id, new_agent(*id)?);
            fresh.insert(*id);
        }
        if stopped.is_some() {
            // No step after the loss: the books take this tick's poses.
            books.tick(report);
            for e in books.advance() {
                on_event(RunEvent::Team(&e));
            }
            break;
        }
        let tick = world_tick(&report, &world.counters().contacts);
        let links = tick.link_graph();
        if let Some(r) = &mut recorder {
            r.world(&report, &tick);
        }
        // Each agent hears its neighbours' states of the tick before and
        // steps, in parallel (module docs).
        let control_began = Instant::now();
        let step_one = |id: AgentId, agent: &mut HostedAgent| {
            if !fresh.contains(&id) {
                for j in links.neighbors(id) {
                    if let Some(state) = sent.get(&j) {
                        agent.hear(state.clone());
                    }
                }
            }
            agent.step(&tick, &links).map(|out| (id, out))
        };
        let outs: Vec<(AgentId, Outbox)> = if agents.len() >= PARALLEL_MIN {
            let mut stepping: Vec<(&AgentId, &mut HostedAgent)> = agents.iter_mut().collect();
            (stepping.par_iter_mut())
                .with_min_len(PARALLEL_MIN)
                .filter_map(|(id, agent)| step_one(**id, agent))
                .collect()
        } else {
            (agents.iter_mut())
                .filter_map(|(id, agent)| step_one(*id, agent))
                .collect()
        };
        control.push(control_began.elapsed());
        brains.push(agents.values().map(HostedAgent::brain_time).sum());
        work.ticks += 1;
        work.agent_steps += outs.len() as u64;
        work.rows += (outs.iter())
            .map(|(_, o)| o.telemetry.rows as u64)
            .sum::<u64>();
        let commands: BTreeMap<AgentId, world::Command> = (outs.iter())
            .map(|(id, out)| (*id, world_command(&out.command.control)))
            .collect();
        for (id, out) in &outs {
            if let Some(ask) = out.command.hand_over {
                world.ask_hand_over(*id, ask);
            }
        }
        if let Some(r) = &recorder {
            for (_, out) in &outs {
                r.agent(&out.state, &out.telemetry, out.event.as_ref());
            }
        }
        // The books count tick t while the world steps to t + 1, on the
        // two cores (nothing the books do feeds the world). If the books
        // end the run at t, that step is dropped unseen: after the loop
        // only the world's work counters are read (`report.work`, which
        // then counts that step too).
        let last = world.tick() >= max_ticks || options.interrupt.is_set();
        let count = |books: &mut Collector| {
            books.tick(report);
            for (_, out) in &outs {
                books.state(&out.state);
                books.telemetry(&out.telemetry);
            }
            books.advance()
        };
        let step = |world: &mut World| (!last).then(|| world.step(&commands));
        let (events, next) = if agents.len() >= PARALLEL_MIN {
            rayon::join(|| count(&mut books), || step(&mut world))
        } else {
            (count(&mut books), step(&mut world))
        };
        for e in &events {
            on_event(RunEvent::Team(e));
        }
        on_event(RunEvent::Progress {
            time: books.ticks() as f64 * options.dt,
        });
        sent.clear();
        if perfect_radio {
            sent.extend(outs.into_iter().map(|(id, out)| (id, Arc::new(out.state))));
        } else {
            for (_, out) in outs {
                let state = Arc::new(out.state);
                for (&id, agent) in agents.iter_mut() {
                    if id != state.id {
                        agent.hear(state.clone());
                    }
                }
            }
        }
        match next {
            Some(next) if books.end().is_none() => report = next,
            _ => break,
        }
    }
    let solver_faults: BTreeMap<AgentId, u64> = (agents.iter())
        .map(|(&id, a)| (id, a.brain().counters().solver_faults))
        .collect();
    let mut report = books.finish(
        options.dt,
        wall.elapsed().as_secs_f64(),
        &solver_faults,
        options.report_name(),
    );
    if !report.finished && options.interrupt.is_set() {
        report.stopped = Stopped::Interrupted;
    }
    report.lost = lost;
    report.control_wall = WallTimes::of(&control);
    report.brain_time = WallTimes::of(&brains);
    let world_work = world.counters().work;
    work.link_pairs_examined = world_work.link_pairs_examined;
    work.ray_casts = world_work.ray_casts;
    work.states_heard = (agents.values()).map(|a| a.radio_counters().sent).sum();
    report.work = Some(work);
    if let Some(r) = recorder {
        let (bridge, target) = r.finish();
        report.recording = Some(RecordingSummary::new(&bridge, &target));
    }
    if let Some((why, refused)) = stopped {
        report.stopped = why;
        report.drop_refused = refused;
    }
    Ok(report)
}
