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
//! 3. every state of tick t is handed to every other agent (held until
//!    it steps t + 1), and every command goes to the world, which steps.
//!
//! The books are kept by the same [`Collector`] as the Zenoh run, handed
//! the states and telemetry as they are (nothing is encoded), so the
//! report is the same report. What is left out is only what needs a
//! network: message counters, a Rerun recording, delays other than the
//! radio model's. Deterministic: the same seed gives the same run, bit for
//! bit.

use crate::books::Collector;
use crate::options::{RunError, RunOptions};
use crate::report::{RunEvent, RunReport, Stopped};
use crate::scenario::Scenario;
use agent::AgentBrain;
use agent::hosted::{ESTIMATE_MAX_AGE, ESTIMATE_MAX_EXTRAPOLATION, HostedAgent};
use mission_kit::AgentId;
use std::collections::BTreeMap;
use std::time::Instant;
use world::World;
use world::node::inbox::world_command;
use world::node::publish::world_tick;

/// Runs `scenario` to the end of its plan (or `options.max_time`).
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    on_event: &mut (dyn FnMut(RunEvent<'_>) + Send),
) -> Result<RunReport, RunError> {
    let wall = Instant::now();
    let mut world: World =
        (scenario.world(options.dt)).map_err(RunError::setup("the scenario's world"))?;
    let mut agents = BTreeMap::new();
    for &(id, _) in &scenario.start {
        let brain = AgentBrain::new(id, scenario.plan.clone(), scenario.config.clone());
        let agent = HostedAgent::new(
            brain,
            options.radio,
            ESTIMATE_MAX_AGE,
            ESTIMATE_MAX_EXTRAPOLATION,
        )
        .map_err(|e| RunError::Setup(format!("agent {}: {e}", id.0)))?;
        agents.insert(id, agent);
    }
    let mut books = Collector::new(scenario);
    let mut report = world.snapshot();
    let max_ticks = options.max_ticks();
    loop {
        let tick = world_tick(&report, &world.counters().contacts);
        let links = tick.link_graph();
        books.tick(report);
        let mut commands = BTreeMap::new();
        let mut states = Vec::with_capacity(agents.len());
        for (&id, agent) in agents.iter_mut() {
            let Some(out) = agent.step(&tick, &links) else {
                continue;
            };
            books.state(&out.state);
            books.telemetry(&out.telemetry);
            commands.insert(id, world_command(&out.command.control));
            states.push(out.state);
        }
        for state in states {
            for (&id, agent) in agents.iter_mut() {
                if id != state.id {
                    agent.hear(state.clone());
                }
            }
        }
        for e in books.advance() {
            on_event(RunEvent::Team(&e));
        }
        on_event(RunEvent::Progress {
            time: books.ticks() as f64 * options.dt,
        });
        if books.end().is_some() || world.tick() >= max_ticks || options.interrupt.is_set() {
            break;
        }
        report = world.step(&commands);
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
    Ok(report)
}
