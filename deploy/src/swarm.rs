//! The swarm over Zenoh in one process (DESIGN §8): `baton run`'s default.
//!
//! [`run`] builds the scenario's rapier [`World`] (single integrators at
//! the scenario's u_max, radio range Δ, occlusion on, bodies that touch at
//! Dₐ: see [`world_config`]), opens the world's session listening on a
//! free `tcp/127.0.0.1` port, and one [`AgentHost`] per agent, each on its
//! own session connecting to the world's endpoint (gossip makes the hosts
//! peers of each other). Once every host sees every agent's token, the
//! [`WorldNode`] starts (so no host misses tick 0) and runs in lockstep
//! ([`SwarmClock::Lockstep`]: deterministic, as fast as the CPU allows) or
//! on the wall clock ([`SwarmClock::Realtime`]).
//!
//! The run's books are kept by a [`Collector`] from the world's tick
//! reports and the agents' states and telemetry, heard on the world's
//! session. The run ends when every agent is past its plan (as those
//! states say) or after `max_time` simulated seconds; then the world is
//! stopped, the hosts are shut down and their counters go into the
//! report's `messages`. With a recording target ([`run_recorded`]) the
//! Rerun bridge ([`crate::recording`]) listens on the world's session as
//! well, from before the first tick, and its counters go into the
//! report's `recording`.

use crate::collect::Collector;
use crate::recording::{Recorder, RecordingSummary, scene_of};
use crate::report::{MessageCounters, RunReport, TeamEvent};
use crate::scenarios::Scenario;
use crate::sim::{SimError, SimOptions, describe_phases};
use agent::node::{AgentHost, HostConfig, HostReport};
use agent::radio::RadioConfig;
use mission_kit::AgentId;
use mission_kit::wire::Keys;
use net::{NetConfig, free_loopback_endpoint, open_session};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use world::{NodeOptions, TickReport, World, WorldConfig, WorldNode, WorldRunSummary};

/// Robot radius = Dₐ/2 minus this (m): bodies touch just inside Dₐ, so a
/// contact in the world means the safety distance was broken.
pub const RADIUS_MARGIN: f64 = 0.005;
/// How long hosts wait to see each other, and the world waits for them.
const STARTUP: Duration = Duration::from_secs(20);
/// How long, after the world stopped, to wait for messages still in flight.
const DRAIN: Duration = Duration::from_secs(2);

/// How the world's clock runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwarmClock {
    /// The world steps once every agent answered (deterministic).
    Lockstep,
    /// The world steps every dt of wall time with the latest commands.
    Realtime,
}

/// How to run the swarm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwarmOptions {
    pub sim: SimOptions,
    pub clock: SwarmClock,
    /// Let the world node log to stderr (lost agents, put failures).
    pub log: bool,
    /// Every agent's radio (delay and loss on top of range).
    pub radio: RadioConfig,
}

impl SwarmOptions {
    /// The scenario's dt and time limit, lockstep, logging on.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        SwarmOptions {
            sim: SimOptions::for_scenario(scenario),
            clock: SwarmClock::Lockstep,
            log: true,
            radio: RadioConfig {
                seed: scenario.seed,
                ..RadioConfig::default()
            },
        }
    }
}

/// The world `scenario` runs in with time step `dt`: its map's buildings,
/// doors and walls if it has a map (`world::map_load`), else the bare arena.
pub fn world_config(scenario: &Scenario, dt: f64) -> WorldConfig {
    let barrier = &scenario.config.barrier;
    let u_max = barrier.u_max.unwrap_or(1.0);
    let template = WorldConfig {
        robot_radius: barrier.safety_distance / 2.0 - RADIUS_MARGIN,
        ..WorldConfig::single_integrator(scenario.arena, u_max)
            .with_radio_range(barrier.delta)
            .with_dt(dt)
            .with_occlusion(true)
    };
    match &scenario.map {
        Some((map, _)) => world::map_load::world_config(map, template),
        None => template,
    }
}

/// The world of `scenario` with its robots at the start, and with a map,
/// the mission sensor of the seed's target (markers, entrance, subject).
pub fn world_of(scenario: &Scenario, dt: f64) -> Result<World, SimError> {
    let config = world_config(scenario, dt);
    let sensor = (scenario.map.as_ref())
        .map(|(map, choice)| world::map_load::mission_sensor(map, choice, &config));
    let mut world = World::new(config, &scenario.start).map_err(setup("the scenario's world"))?;
    if let Some(sensor) = sensor {
        world.add_sensor(sensor);
    }
    Ok(world)
}

fn setup<E: std::fmt::Display>(what: &'static str) -> impl Fn(E) -> SimError {
    move |e| SimError::Setup(format!("{what}: {e}"))
}

/// The swarm name of a scenario's parts (`baton world`, `baton agent`)
/// unless `--swarm` says otherwise: the scenario's name. `baton run`
/// extends it (see [`swarm_name`]).
pub fn default_swarm_name(scenario: &str) -> String {
    scenario.to_string()
}

/// A swarm name no other run in this process (or another) uses:
/// [`default_swarm_name`], the process id and a counter.
fn swarm_name(scenario: &str) -> String {
    static RUNS: AtomicU64 = AtomicU64::new(0);
    let n = RUNS.fetch_add(1, Ordering::Relaxed);
    format!(
        "{}-{}-{n}",
        default_swarm_name(scenario),
        std::process::id()
    )
}

/// What reaches the run's loop.
enum Input {
    Tick(TickReport),
    State(Vec<u8>),
    Telemetry(Vec<u8>),
}

/// Runs `scenario` over Zenoh, calling `on_event` for every team phase
/// change in tick order. Needs a multi-threaded tokio runtime.
pub async fn run(
    scenario: &Scenario,
    options: &SwarmOptions,
    on_event: &mut (dyn FnMut(&TeamEvent) + Send),
) -> Result<RunReport, SimError> {
    run_recorded(scenario, options, on_event, None).await
}

/// [`run`], recorded by the Rerun bridge to `recording` if given: the
/// bridge listens on the world's session from before the first tick, and
/// the report's `recording` says what it logged.
pub async fn run_recorded(
    scenario: &Scenario,
    options: &SwarmOptions,
    on_event: &mut (dyn FnMut(&TeamEvent) + Send),
    recording: Option<viz::Target>,
) -> Result<RunReport, SimError> {
    options.sim.check()?;
    let SimOptions { dt, max_time } = options.sim;
    let wall = Instant::now();
    let ids: Vec<AgentId> = scenario.start.iter().map(|(id, _)| *id).collect();
    let world = world_of(scenario, dt)?;
    let keys = Keys::new(&swarm_name(&scenario.name)).map_err(setup("swarm keys"))?;
    let endpoint = free_loopback_endpoint().map_err(setup("world endpoint"))?;
    let world_net = NetConfig {
        listen: vec![endpoint.clone()],
        ..NetConfig::loopback()
    };
    let session = open_session(&world_net)
        .await
        .map_err(setup("world session"))?;

    // The monitor listens before any agent exists, so it hears seq 0.
    let (tx, mut rx) = mpsc::unbounded_channel();
    let t = tx.clone();
    let states = session
        .declare_subscriber(keys.all_agent_states())
        .callback(move |s| {
            let _ = t.send(Input::State(s.payload().to_bytes().into_owned()));
        })
        .await
        .map_err(setup("subscribing to agent states"))?;
    let t = tx.clone();
    let telemetry = session
        .declare_subscriber(keys.all_agent_telemetry())
        .callback(move |s| {
            let _ = t.send(Input::Telemetry(s.payload().to_bytes().into_owned()));
        })
        .await
        .map_err(setup("subscribing to telemetry"))?;
    let recorder = match recording {
        Some(target) => Some(
            Recorder::start(
                &session,
                &keys,
                scene_of(scenario),
                target,
                Default::default(),
            )
            .await
            .map_err(SimError::Setup)?,
        ),
        None => None,
    };

    let mut host_config = HostConfig::new(keys.clone());
    host_config.radio = options.radio;
    let mut node_options = NodeOptions::lockstep()
        .with_startup_timeout(STARTUP)
        .with_log(options.log);
    match options.clock {
        SwarmClock::Lockstep => {
            // Generous deadlines: a deadline step would make the run
            // depend on the machine's load.
            host_config.wait_deadline = Duration::from_secs(2);
            node_options = node_options.with_deadline(Duration::from_secs(4));
        }
        SwarmClock::Realtime => {
            node_options.clock = NodeOptions::realtime().clock;
        }
    }
    let mut hosts = Vec::with_capacity(ids.len());
    let mut sessions = vec![session.clone()];
    for &id in &ids {
        let s = open_session(&NetConfig::loopback_connecting_to(&endpoint))
            .await
            .map_err(setup("agent session"))?;
        sessions.push(s.clone());
        let host = AgentHost::start(
            s,
            host_config.clone(),
            scenario.plan.clone(),
            scenario.config.clone(),
            &[id],
        )
        .await
        .map_err(setup("agent host"))?;
        hosts.push(host);
    }
    for host in &hosts {
        if !host.wait_for_peers(&ids, STARTUP).await {
            return Err(SimError::Setup(format!(
                "agent {} did not see every agent within {} s",
                host.ids()[0].0,
                STARTUP.as_secs()
            )));
        }
    }

    let mut node = WorldNode::new(world, keys, session.clone(), node_options);
    let t = tx;
    node.on_tick(move |r| {
        let _ = t.send(Input::Tick(r.clone()));
    });
    let stop = node.stop_handle();
    let mut world_task = tokio::spawn(node.run(Some(options.sim.max_ticks())));
    let mut summary: Option<WorldRunSummary> = None;
    let mut books = Collector::new(scenario);
    let mut world_error = None;
    while books.end().is_none() {
        let input = if summary.is_some() || world_error.is_some() {
            // The world is done: take what is still in flight.
            match tokio::time::timeout(DRAIN, rx.recv()).await {
                Ok(Some(input)) => input,
                _ => break,
            }
        } else {
            tokio::select! {
                input = rx.recv() => match input {
                    Some(input) => input,
                    None => break,
                },
                done = &mut world_task => {
                    match done {
                        Ok(Ok(s)) => summary = Some(s),
                        Ok(Err(e)) => world_error = Some(e.to_string()),
                        Err(e) => world_error = Some(e.to_string()),
                    }
                    continue;
                }
            }
        };
        match input {
            Input::Tick(r) => books.tick(r),
            Input::State(b) => books.state(&b),
            Input::Telemetry(b) => books.telemetry(&b),
        }
        for e in books.advance() {
            on_event(&e);
        }
        if summary.as_ref().is_some_and(|s| books.ticks() >= s.ticks) {
            break;
        }
    }
    stop.stop();
    if summary.is_none() && world_error.is_none() {
        match world_task.await {
            Ok(Ok(s)) => summary = Some(s),
            Ok(Err(e)) => world_error = Some(e.to_string()),
            Err(e) => world_error = Some(e.to_string()),
        }
    }
    let mut reports = Vec::with_capacity(hosts.len());
    for host in hosts {
        reports.push(host.shutdown().await);
    }
    let recorded = match recorder {
        Some(r) => Some(r.finish().await),
        None => None,
    };
    let _ = states.undeclare().await;
    let _ = telemetry.undeclare().await;
    for s in sessions {
        let _ = s.close().await;
    }
    if let Some(e) = world_error {
        return Err(SimError::Setup(format!("the world node failed: {e}")));
    }
    let summary = summary.expect("the world ended with a summary");
    let solver_faults: BTreeMap<AgentId, u64> = (reports.iter())
        .flat_map(|r| r.agents.iter().map(|(&id, a)| (id, a.filter.solver_faults)))
        .collect();
    let monitor = books.decode;
    let where_ = describe_phases(scenario, &books.phases());
    let mut report = books.finish(dt, wall.elapsed().as_secs_f64(), &solver_faults);
    report.transport = match options.clock {
        SwarmClock::Lockstep => "zenoh-lockstep",
        SwarmClock::Realtime => "zenoh-realtime",
    }
    .to_string();
    report.messages = Some(messages(&summary, &reports, monitor));
    report.radio = Some(crate::report::RadioSettings {
        delay_min: options.radio.delay_min,
        delay_max: options.radio.delay_max,
        loss: options.radio.loss,
    });
    report.recording = recorded.map(|(r, target)| RecordingSummary::new(&r, &target));
    if report.finished {
        Ok(report)
    } else {
        Err(SimError::NotFinished {
            max_time,
            where_,
            report: Box::new(report),
        })
    }
}

fn messages(
    world: &WorldRunSummary,
    hosts: &[HostReport],
    monitor: mission_kit::wire::DecodeCounters,
) -> MessageCounters {
    let mut m = MessageCounters {
        world_ticks: world.ticks,
        world_commands_received: world.decode.received,
        world_commands_accepted: world.commands.accepted,
        world_commands_ignored: world.commands.ignored(),
        world_commands_dropped: world.decode.dropped(),
        world_deadline_steps: world.deadline_steps,
        world_missed_answers: world.missed_answers,
        realtime_skipped: world.realtime_skipped,
        monitor_received: monitor.received,
        monitor_dropped: monitor.dropped(),
        ..MessageCounters::default()
    };
    for h in hosts {
        let radio = h.radio_total();
        m.host_received += h.decode.received;
        m.host_dropped += h.decode.dropped();
        m.radio_sent += radio.sent;
        m.radio_delivered += radio.delivered;
        m.radio_lost += radio.lost;
        m.radio_out_of_range += radio.out_of_range;
        m.host_deadline_waits += h.deadline_waits;
    }
    m
}

/// [`run_recorded`] on a runtime of its own, for the command line.
pub fn run_blocking(
    scenario: &Scenario,
    options: &SwarmOptions,
    on_event: &mut (dyn FnMut(&TeamEvent) + Send),
    recording: Option<viz::Target>,
) -> Result<RunReport, SimError> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(setup("tokio runtime"))?;
    runtime.block_on(run_recorded(scenario, options, on_event, recording))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robotarium_5_world_holds_the_start_and_touches_at_the_safety_distance() {
        let s = crate::scenarios::build("robotarium-5", 0).unwrap();
        let config = world_config(&s, 0.02);
        let b = &s.config.barrier;
        assert!(2.0 * config.robot_radius < b.safety_distance);
        assert!(2.0 * config.robot_radius > b.safety_distance - 0.02);
        assert_eq!((config.radio_range, config.dt), (b.delta, 0.02));
        assert!(config.occlusion);
        assert_eq!(config.max_speed(), b.u_max.unwrap());
        // The world accepts the start: every robot inside, none overlapping.
        World::new(config, &s.start).unwrap();
    }
}
