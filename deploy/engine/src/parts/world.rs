//! The world part (`baton world`): the world node of a scenario, alone in
//! its process, and the run's books.
//!
//! It builds the scenario's world ([`Scenario::world`]), opens a session
//! listening on the endpoints given (default: a free `tcp/127.0.0.1`
//! port, announced first as `listening on <endpoint>`), waits until every
//! robot's agent is ready (see the [parent module](super)) and, with
//! `wait_for_viz` N, until N viz bridges are ready (their
//! `baton/S/ready/viz/<id>` tokens), and runs the [`WorldNode`] in lockstep
//! (default) or real time. It keeps the run's books like `baton run`
//! (team phase events said as they happen, a summary at the end), says
//! `tick <n> (t = <s> s)` every 100 ticks, and stops when every agent is
//! past its plan, at the time limit, when every agent is gone, or when
//! interrupted.

use super::{Interrupt, PartError, STARTUP, Say, listen_or_free};
use crate::books::Collector;
use crate::options::Clock;
use crate::report::RunReport;
use crate::scenario::Scenario;
use crate::transport::zenoh::{WORLD_DEADLINE, world_ended};
use mission_kit::AgentId;
use net::NetConfig;
use std::collections::BTreeSet;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use wire::{AgentState, DecodeCounters, Keys, Role, Telemetry, Topic};
use world::{NodeOptions, TickReport, WorldNode, WorldRunSummary};
use zenoh::sample::SampleKind;

/// How long, after the world stopped, to wait for messages in flight.
const DRAIN: Duration = Duration::from_secs(2);

/// What the world part runs.
#[derive(Clone, Debug)]
pub struct WorldPart {
    pub scenario: Scenario,
    pub keys: Keys,
    /// Its session; with no `listen` endpoint a free loopback port.
    pub net: NetConfig,
    pub clock: Clock,
    /// Stop after this much simulated time (default: the scenario's).
    pub max_time: Option<f64>,
    /// Before the first tick, also wait for this many viz bridges.
    pub wait_for_viz: usize,
}

/// Why the world stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorldStop {
    /// Every agent is past its plan.
    Finished,
    /// The time limit passed first.
    MaxTime,
    /// Every agent left before the plan finished.
    EveryoneLeft,
    /// Interrupted (Ctrl-C).
    Interrupted,
}

/// The world part's end: why it stopped and the run's report.
#[derive(Clone, Debug)]
pub struct WorldEnd {
    pub stop: WorldStop,
    pub report: RunReport,
    /// Agents lost during the run, with the tick they were lost at.
    pub lost: Vec<(AgentId, u64)>,
    /// The time limit the world ran under (s).
    pub max_time: f64,
}

impl WorldEnd {
    /// `Ok` when the plan finished, else what stopped it.
    pub fn outcome(&self) -> Result<(), PartError> {
        let ticks = self.report.ticks;
        match self.stop {
            WorldStop::Finished => Ok(()),
            WorldStop::Interrupted => Err(PartError::Unfinished(format!(
                "interrupted at tick {ticks}"
            ))),
            WorldStop::EveryoneLeft => Err(PartError::Unfinished(format!(
                "every agent left before the plan finished (tick {ticks})"
            ))),
            WorldStop::MaxTime => Err(PartError::Unfinished(format!(
                "the run did not finish within --max-time {} s",
                self.max_time
            ))),
        }
    }
}

enum Input {
    Tick(TickReport),
    State(Vec<u8>),
    Telemetry(Vec<u8>),
    /// A liveliness (`alive`) or `ready` token of a role changed.
    Token {
        topic: Topic,
        up: bool,
    },
}

/// Runs the world part. `say` gets `listening on …`, the team's events,
/// `tick …` lines and the summary.
pub async fn run(
    part: WorldPart,
    say: Say<'_>,
    mut interrupt: Interrupt,
) -> Result<WorldEnd, PartError> {
    let WorldPart {
        scenario,
        keys,
        net,
        clock,
        max_time,
        wait_for_viz,
    } = part;
    let dt = scenario.dt;
    let max_time = max_time.unwrap_or(scenario.max_time);
    if !max_time.is_finite() || max_time <= 0.0 {
        return Err(PartError::Setup(format!(
            "--max-time {max_time}: must be > 0"
        )));
    }
    let max_ticks = (max_time / dt).ceil() as u64;
    let ids: BTreeSet<AgentId> = scenario.ids().into_iter().collect();
    let world = (scenario.world(dt)).map_err(PartError::setup("the scenario's world"))?;
    let (listen, chosen) = listen_or_free(net.listen.clone())?;
    let session = net::open_session(&NetConfig { listen, ..net })
        .await
        .map_err(|e| PartError::Setup(e.to_string()))?;
    if let Some(ep) = chosen {
        say(&format!("listening on {ep}"));
    }
    tracing::info!(
        target: "baton::world",
        swarm = keys.swarm(),
        zid = %session.zid(),
        "session open; waiting for {} agents",
        ids.len()
    );
    let (tx, mut rx) = mpsc::unbounded_channel();
    let zerr = PartError::setup;
    let t = tx.clone();
    let states = (session.declare_subscriber(keys.all_agent_states()))
        .callback(move |s| {
            let _ = t.send(Input::State(s.payload().to_bytes().into_owned()));
        })
        .await
        .map_err(zerr("subscribing to agent states"))?;
    let t = tx.clone();
    let telemetry = (session.declare_subscriber(keys.all_agent_telemetry()))
        .callback(move |s| {
            let _ = t.send(Input::Telemetry(s.payload().to_bytes().into_owned()));
        })
        .await
        .map_err(zerr("subscribing to telemetry"))?;
    let mut token_subs = Vec::new();
    for key in [
        keys.alive_of_role(Role::Agent),
        keys.ready_of_role(Role::Agent),
        keys.ready_of_role(Role::Viz),
    ] {
        let (t, parse) = (tx.clone(), keys.clone());
        token_subs.push(
            (session.liveliness().declare_subscriber(&key))
                .history(true)
                .callback(move |s| {
                    if let Some(topic) = parse.parse(s.key_expr().as_str()) {
                        let up = s.kind() == SampleKind::Put;
                        let _ = t.send(Input::Token { topic, up });
                    }
                })
                .await
                .map_err(zerr("subscribing to liveliness"))?,
        );
    }

    // Heard while it waits: a viz bridge declares itself ready only once it
    // hears the world, and the node's own `alive/world/0` comes later.
    let world_ready = (session
        .liveliness()
        .declare_token(keys.ready(Role::World, 0)))
    .await
    .map_err(zerr("declaring the world's ready token"))?;

    // Startup: wait until every robot's agent (and `wait_for_viz`
    // bridges) is ready.
    let mut alive = BTreeSet::new();
    let mut ready = BTreeSet::new();
    let mut viz_ready = BTreeSet::new();
    let until = tokio::time::Instant::now() + STARTUP;
    while !ids.is_subset(&ready) || viz_ready.len() < wait_for_viz {
        tokio::select! {
            input = rx.recv() => match input {
                Some(Input::Token { topic, up }) => {
                    let (set, id) = match topic {
                        Topic::Alive(Role::Agent, id) => (&mut alive, id),
                        Topic::Ready(Role::Agent, id) => (&mut ready, id),
                        Topic::Ready(Role::Viz, id) => (&mut viz_ready, id),
                        _ => continue,
                    };
                    if up { set.insert(AgentId(id)); } else { set.remove(&AgentId(id)); }
                }
                Some(_) => {}
                None => break,
            },
            _ = tokio::time::sleep_until(until) => {
                let missing: Vec<String> =
                    ids.difference(&ready).map(|id| id.0.to_string()).collect();
                tracing::warn!(
                    target: "baton::world",
                    "agents [{}] and {} of {} viz bridges not ready after {} s; starting without waiting for them",
                    missing.join(", "),
                    wait_for_viz.saturating_sub(viz_ready.len()),
                    wait_for_viz,
                    STARTUP.as_secs()
                );
                break;
            }
            _ = interrupt.wait() => {
                let _ = session.close().await;
                return Err(PartError::Unfinished("interrupted before the start".into()));
            }
        }
    }
    tracing::info!(target: "baton::world", agents = ready.len(), viz = viz_ready.len(), "starting");

    let mut options = NodeOptions::lockstep()
        .with_startup_timeout(Duration::from_secs(5))
        .with_deadline(WORLD_DEADLINE);
    if clock == Clock::Realtime {
        options.clock = NodeOptions::realtime().clock;
    }
    let mut node = WorldNode::new(world, keys.clone(), session.clone(), options);
    let t = tx;
    node.on_tick(move |r| {
        let _ = t.send(Input::Tick(r.clone()));
    });
    let stop = node.stop_handle();
    let wall = Instant::now();
    let mut world_task = tokio::spawn(node.run(Some(max_ticks)));
    let mut summary: Option<WorldRunSummary> = None;
    let mut books = Collector::new(&scenario);
    let mut decode = DecodeCounters::default();
    let mut everyone_left = false;
    let mut interrupted = false;
    let mut world_error = None;
    while books.end().is_none() {
        let input = if summary.is_some() || world_error.is_some() {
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
                    (summary, world_error) = world_ended(done);
                    continue;
                }
                _ = interrupt.wait(), if !interrupted => {
                    interrupted = true;
                    stop.stop();
                    continue;
                }
            }
        };
        match input {
            Input::Tick(r) => {
                if r.tick % 100 == 0 && r.tick > 0 {
                    say(&format!("tick {} (t = {:.2} s)", r.tick, r.time));
                }
                books.tick(r)
            }
            Input::State(b) => {
                if let Some(s) = decode.decode::<AgentState>(&b) {
                    books.state(&s);
                }
            }
            Input::Telemetry(b) => {
                if let Some(t) = decode.decode::<Telemetry>(&b) {
                    books.telemetry(&t);
                }
            }
            Input::Token {
                topic: Topic::Alive(Role::Agent, id),
                up,
            } => {
                if up {
                    alive.insert(AgentId(id));
                } else if alive.remove(&AgentId(id)) && alive.is_empty() && !stop.is_stopped() {
                    everyone_left = true;
                    stop.stop();
                }
            }
            Input::Token { .. } => {}
        }
        for e in books.advance() {
            say(&e.line());
        }
        if summary.as_ref().is_some_and(|s| books.ticks() >= s.ticks) {
            break;
        }
    }
    stop.stop();
    if summary.is_none() && world_error.is_none() {
        (summary, world_error) = world_ended(world_task.await);
    }
    for sub in token_subs {
        let _ = sub.undeclare().await;
    }
    let _ = world_ready.undeclare().await;
    let _ = states.undeclare().await;
    let _ = telemetry.undeclare().await;
    let _ = session.close().await;
    if let Some(e) = world_error {
        return Err(PartError::Setup(format!("the world node failed: {e}")));
    }
    let Some(summary) = summary else {
        return Err(PartError::Setup(
            "the world node ended without a summary".into(),
        ));
    };
    if decode.dropped() > 0 {
        tracing::warn!(
            target: "baton::world",
            dropped = decode.dropped(),
            "states and telemetry that did not decode were dropped"
        );
    }
    let transport = match clock {
        Clock::Lockstep => "zenoh-lockstep (world process)",
        Clock::Realtime => "zenoh-realtime (world process)",
    };
    let report = books.finish(
        dt,
        wall.elapsed().as_secs_f64(),
        &Default::default(),
        transport,
    );
    say(&report.summary());
    let lost: Vec<(AgentId, u64)> = summary.lost.iter().map(|l| (l.id, l.tick)).collect();
    if !lost.is_empty() {
        let list: Vec<String> = (lost.iter())
            .map(|(id, tick)| format!("{} (tick {tick})", id.0))
            .collect();
        say(&format!("agents lost: {}", list.join(", ")));
    }
    let stop = if report.finished {
        WorldStop::Finished
    } else if interrupted {
        WorldStop::Interrupted
    } else if everyone_left {
        WorldStop::EveryoneLeft
    } else {
        WorldStop::MaxTime
    };
    Ok(WorldEnd {
        stop,
        report,
        lost,
        max_time,
    })
}
