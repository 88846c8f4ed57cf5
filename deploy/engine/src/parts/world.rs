//! The world part (`baton world`): the world node of a scenario, alone in
//! its process, and the run's books.
//!
//! It builds the scenario's world ([`Scenario::world`]), opens a session
//! listening on the endpoints given (default: a free `tcp/127.0.0.1`
//! port, announced first as `listening on <endpoint>`; none as a client of
//! a router), serves its plan ([`crate::plan::serve`]), waits until every
//! robot's agent is ready (see the [parent module](super)) and, with
//! `wait_for_viz` N, until N viz bridges are ready (their
//! `baton/S/ready/viz/<id>` tokens), and runs the [`WorldNode`] in lockstep
//! (default) or real time. It keeps the run's books like `baton run`
//! (team phase events said as they happen, a summary at the end), says
//! `tick <n> (t = <s> s)` every 100 ticks, and stops when every agent is
//! past its plan, at the time limit, when every agent is gone, or when
//! interrupted; the report (its `stopped` says which, `lost` names the
//! agents lost on the way) is written to `report` if given, in every case.

use super::{Interrupt, PartError, STARTUP, Say, announced_listen};
use crate::books::Collector;
use crate::options::Clock;
use crate::report::{LostAgent, RunReport, Stopped, TeamEvent};
use crate::scenario::Scenario;
use crate::transport::books_loop::{self, Counted, Input, Listener, Monitor};
use crate::transport::zenoh::WORLD_DEADLINE;
use mission_kit::AgentId;
use net::NetConfig;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use wire::{Keys, Role, Topic};
use world::node::RunEnd;
use world::{NodeOptions, TickReport, WorldNode};
use zenoh::sample::SampleKind;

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
    /// Write the run's report here when it ends, however it ends
    /// (finished, time limit, everyone left, interrupted).
    pub report: Option<PathBuf>,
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
    /// An agent was lost and the plan aborts on that.
    AgentLost,
}

/// The world part's end: why it stopped and the run's report.
#[derive(Clone, Debug)]
pub struct WorldEnd {
    pub stop: WorldStop,
    pub report: RunReport,
    /// Agents lost during the run, with the tick they were lost at.
    pub lost: Vec<(AgentId, u64)>,
    /// Under `on_agent_lost = "drop"`: why the plan could not go on.
    pub drop_refused: Option<String>,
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
            WorldStop::AgentLost => {
                let lost: Vec<String> = (self.lost.iter())
                    .map(|(id, tick)| format!("agent {} was lost at tick {tick}", id.0))
                    .collect();
                let why = match &self.drop_refused {
                    Some(e) => format!("the plan says on_agent_lost = \"drop\" but {e}"),
                    None => "the plan says on_agent_lost = \"abort\"".into(),
                };
                Err(PartError::Unfinished(format!(
                    "aborted: {} and {why}; no robot moved after that tick",
                    lost.join(", ")
                )))
            }
        }
    }
}

/// A `ready` token of an agent or a viz bridge changed.
struct Token {
    topic: Topic,
    up: bool,
}

/// The world part's listener: `tick …` lines and the team's events. (Who
/// is alive is the world node's to say: it ends the run when the last
/// agent is lost, `RunEnd::EveryoneLeft`, with each one in its `lost`.)
struct Books<'b> {
    say: Say<'b>,
}

impl Listener<Token> for Books<'_> {
    fn tick(&mut self, r: &TickReport) {
        if r.tick.is_multiple_of(100) && r.tick > 0 {
            (self.say)(&format!("tick {} (t = {:.2} s)", r.tick, r.time));
        }
    }

    fn counted(&mut self, events: &[TeamEvent], _ticks: u64) {
        for e in events {
            (self.say)(&e.line());
        }
    }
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
        report: report_path,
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
    let (listen, lines) = announced_listen(&net)?;
    let session = net::open_session(&NetConfig { listen, ..net })
        .await
        .map_err(|e| PartError::Setup(e.to_string()))?;
    for line in &lines {
        say(line);
    }
    tracing::info!(
        target: "baton::world",
        swarm = keys.swarm(),
        zid = %session.zid(),
        "session open; waiting for {} agents",
        ids.len()
    );
    let plan_served =
        (crate::plan::serve(&session, &keys, &scenario).await).map_err(PartError::Setup)?;
    let (tx, mut rx) = mpsc::unbounded_channel::<Input<Token>>();
    let zerr = PartError::setup;
    let monitor = (Monitor::start(&session, &keys, &tx).await).map_err(PartError::Setup)?;
    let mut token_subs = Vec::new();
    for key in [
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
                        tracing::debug!(target: "baton::world", key = %s.key_expr(), up, "token");
                        let _ = t.send(Input::Other(Token { topic, up }));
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
    let mut ready = BTreeSet::new();
    let mut viz_ready = BTreeSet::new();
    let until = tokio::time::Instant::now() + STARTUP;
    while !ids.is_subset(&ready) || viz_ready.len() < wait_for_viz {
        tokio::select! {
            input = rx.recv() => match input {
                Some(Input::Other(Token { topic, up })) => {
                    let (set, id) = match topic {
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
        .with_deadline(WORLD_DEADLINE)
        .with_on_agent_lost(scenario.config.on_agent_lost);
    if clock == Clock::Realtime {
        options.clock = NodeOptions::realtime().clock;
    }
    let mut node = WorldNode::new(world, keys.clone(), session.clone(), options)
        .with_plan(scenario.plan.clone());
    let t = tx;
    node.on_tick(move |r| {
        let _ = t.send(Input::tick(r));
    });
    let stop = node.stop_handle();
    let wall = Instant::now();
    let world_task = tokio::spawn(node.run(Some(max_ticks)));
    let mut listener = Books { say };
    let Counted {
        books,
        decode,
        world: node_end,
        interrupted,
    } = books_loop::keep_books(
        Collector::new(&scenario),
        &mut rx,
        world_task,
        &stop,
        interrupt.wait(),
        &mut listener,
    )
    .await;
    for sub in token_subs {
        let _ = sub.undeclare().await;
    }
    let _ = world_ready.undeclare().await;
    let _ = plan_served.undeclare().await;
    monitor.close().await;
    let _ = session.close().await;
    let summary = node_end.map_err(|e| PartError::Setup(format!("the world node failed: {e}")))?;
    tracing::info!(target: "baton::world", end = ?summary.end, ticks = summary.ticks, "the world node stopped");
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
    let mut report = books.finish(
        dt,
        wall.elapsed().as_secs_f64(),
        &Default::default(),
        transport,
    );
    report.messages = Some(crate::transport::zenoh::messages(&summary, &[], decode));
    let lost: Vec<(AgentId, u64)> = summary.lost.iter().map(|l| (l.id, l.tick)).collect();
    report.lost = (lost.iter())
        .map(|&(id, tick)| LostAgent {
            id: id.0,
            tick,
            time: tick as f64 * dt,
        })
        .collect();
    report.drop_refused = summary.drop_refused.clone();
    say(&report.summary());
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
    } else if summary.end == RunEnd::AgentLost {
        WorldStop::AgentLost
    } else if summary.end == RunEnd::MaxTicks {
        // Agents leaving after that (the world's token went) are the end
        // of the run, not its cause.
        WorldStop::MaxTime
    } else if summary.end == RunEnd::EveryoneLeft {
        WorldStop::EveryoneLeft
    } else {
        WorldStop::MaxTime
    };
    report.stopped = match stop {
        WorldStop::Finished => Stopped::Finished,
        WorldStop::Interrupted => Stopped::Interrupted,
        WorldStop::EveryoneLeft => Stopped::EveryoneLeft,
        WorldStop::MaxTime => Stopped::MaxTime,
        WorldStop::AgentLost => Stopped::AgentLost,
    };
    if let Some(path) = &report_path {
        report.write(path).map_err(PartError::Unfinished)?;
        say(&format!("report written to {}", path.display()));
    }
    Ok(WorldEnd {
        stop,
        report,
        lost,
        drop_refused: summary.drop_refused.clone(),
        max_time,
    })
}
