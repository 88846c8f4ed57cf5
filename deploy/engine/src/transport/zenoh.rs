//! The swarm over Zenoh in one process: `baton run`'s default transport.
//!
//! [`run`] builds the scenario's rapier world ([`Scenario::world`]), opens
//! the world's session listening on a free `tcp/127.0.0.1` port, and one
//! [`AgentHost`] for every agent on that same session (as `baton agent
//! --ids` hosts a machine's share), its keys declared once
//! ([`HostConfig::declare_keys`]). Zenoh hands a session's puts to its own
//! subscribers without a socket: each message is still encoded, tagged,
//! routed by key, checked and decoded, but no longer crosses loopback TCP
//! (a session per agent, each with its runtime's threads on the same two
//! cores, made the lockstep tick of swarm-64 take 143 ms at the median;
//! one host on a session of its own 4.4–7.3 ms; on the world's session
//! with declared keys 1.5–2.4 ms: docs/scale.md). `baton viz` and other
//! processes still attach on the endpoint. In secure mode ([`RunOptions::secure`])
//! a router session listens on a `quic/` port instead and the world and
//! every agent are its clients, each agent on its own session with its
//! own certificate. Once
//! every host sees every agent's token, the [`WorldNode`] starts (so no
//! host misses tick 0) and runs in lockstep ([`Clock::Lockstep`]:
//! deterministic, as fast as the CPU allows) or on the wall clock
//! ([`Clock::Realtime`]).
//!
//! The swarm's name and the world's endpoint are announced first
//! ([`RunEvent::Swarm`]), so a `baton viz` or the Python listener can
//! attach. The run's books are kept by a [`Collector`] from the world's
//! tick reports and the agents' states and telemetry, heard (and decoded,
//! garbage counted) on the world's session. The run ends when every agent
//! is past its plan (as those states say) or after `max_time` simulated
//! seconds; then the world is stopped, the hosts are shut down and their
//! counters go into the report's `messages`. With a recording target the
//! Rerun bridge ([`crate::recording`]) listens on the world's session as
//! well, from before the first tick, and its counters go into the report's
//! `recording`.

use super::books_loop::{self, Counted, Input, Listener, Monitor};
use crate::books::Collector;
use crate::options::{Clock, RunError, RunOptions};
use crate::recording::{Recorder, scene_of};
use crate::report::{
    MessageCounters, RadioSettings, RecordingSummary, RunEvent, RunReport, Stopped, TeamEvent,
};
use crate::scenario::{Scenario, default_swarm_name};
use agent::node::{AgentHost, HostConfig, HostReport};
use mission_kit::AgentId;
use net::{Identity, NetConfig, Secure, free_loopback_endpoint_for, open_session, scheme_of};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use wire::{DecodeCounters, Keys};
use world::{NodeOptions, WorldNode, WorldRunSummary};

/// How long hosts wait to see each other, and the world waits for them.
const STARTUP: Duration = Duration::from_secs(20);
/// Lockstep deadlines: generous, so that a deadline step (which would make
/// the run depend on the machine's load) never happens on a sane machine.
pub const HOST_WAIT_DEADLINE: Duration = Duration::from_secs(2);
pub const WORLD_DEADLINE: Duration = Duration::from_secs(4);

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

/// Runs `scenario` over Zenoh on loopback, calling `on_event` for every
/// team phase change in tick order. Needs a multi-threaded tokio runtime.
pub async fn run(
    scenario: &Scenario,
    options: &RunOptions,
    on_event: &mut (dyn FnMut(RunEvent<'_>) + Send),
) -> Result<RunReport, RunError> {
    let dt = options.dt;
    let wall = Instant::now();
    let ids: Vec<AgentId> = scenario.ids();
    let world = (scenario.world(dt)).map_err(RunError::setup("the scenario's world"))?;
    let keys = Keys::new(&swarm_name(&scenario.name)).map_err(RunError::setup("swarm keys"))?;
    // Secure mode: QUIC links, each session with its part's certificate.
    let secure = |who| (options.secure.as_ref()).map(|dir| Secure::new(dir, who));
    let scheme = scheme_of(options.secure.is_some());
    let endpoint = free_loopback_endpoint_for(scheme).map_err(RunError::setup("world endpoint"))?;
    // Secure mode: a router session is the hub everyone is a client of
    // (the deployment docs/security.md describes: per-link access control
    // is only sound with one hub, since peers pass on what they heard from
    // others).
    let router = match options.secure {
        None => None,
        Some(_) => Some(
            open_session(
                &NetConfig::router(vec![endpoint.clone()]).with_secure(secure(Identity::Router)),
            )
            .await
            .map_err(RunError::setup("router session"))?,
        ),
    };
    let client_of = |who| NetConfig::client_of(&endpoint).with_secure(secure(who));
    let world_net = match options.secure {
        None => NetConfig::listening_on(&endpoint),
        Some(_) => client_of(Identity::World),
    };
    let session = open_session(&world_net)
        .await
        .map_err(RunError::setup("world session"))?;
    // Parts that join (`baton viz --connect …`) check their plan against it.
    let plan_served =
        (crate::plan::serve(&session, &keys, scenario).await).map_err(RunError::Setup)?;
    on_event(RunEvent::Swarm {
        name: keys.swarm(),
        endpoint: &endpoint,
    });

    let (tx, mut rx) = mpsc::unbounded_channel::<Input<()>>();
    let monitor = (Monitor::start(&session, &keys, &tx).await).map_err(RunError::Setup)?;
    let recorder = match &options.recording {
        Some(target) => Some(
            Recorder::start(
                &session,
                &keys,
                scene_of(scenario),
                target.clone(),
                Default::default(),
            )
            .await
            .map_err(RunError::Setup)?,
        ),
        None => None,
    };

    let mut host_config = HostConfig::new(keys.clone());
    host_config.radio = options.radio;
    // One session for the world, the books and the agents (open mode):
    // declared keys route their puts without matching them again.
    host_config.declare_keys = options.secure.is_none();
    let mut node_options = NodeOptions::lockstep().with_startup_timeout(STARTUP);
    match options.clock {
        Clock::Lockstep => {
            host_config.wait_deadline = HOST_WAIT_DEADLINE;
            node_options = node_options.with_deadline(WORLD_DEADLINE);
        }
        Clock::Realtime => node_options.clock = NodeOptions::realtime().clock,
    }
    // Open mode: every agent in one host on the world's session (what
    // `baton agent --ids` does for a machine's share, minus the socket to
    // the world): one session's runtime on this process's cores, its puts
    // handed to its own subscribers. Secure mode: a session per agent,
    // each with its own certificate (the access rules are per agent),
    // clients of the router.
    let shares: Vec<Vec<AgentId>> = match options.secure {
        None => vec![ids.clone()],
        Some(_) => ids.iter().map(|&id| vec![id]).collect(),
    };
    let mut hosts = Vec::with_capacity(shares.len());
    let mut sessions = vec![session.clone()];
    for share in &shares {
        let s = match options.secure {
            None => session.clone(),
            Some(_) => {
                let s = open_session(&client_of(Identity::Agent(share[0])))
                    .await
                    .map_err(RunError::setup("agent session"))?;
                sessions.push(s.clone());
                s
            }
        };
        let host = AgentHost::start(
            s,
            host_config.clone(),
            scenario.plan.clone(),
            scenario.config.clone(),
            share,
        )
        .await
        .map_err(RunError::setup("agent host"))?;
        hosts.push(host);
    }
    for host in &hosts {
        if !host.wait_for_peers(&ids, STARTUP).await {
            return Err(RunError::Setup(format!(
                "agent {} did not see every agent within {} s",
                host.ids()[0].0,
                STARTUP.as_secs()
            )));
        }
    }

    let mut node = WorldNode::new(world, keys, session.clone(), node_options);
    let t = tx;
    node.on_tick(move |r| {
        let _ = t.send(Input::tick(r));
    });
    let stop = node.stop_handle();
    let world_task = tokio::spawn(node.run(Some(options.max_ticks())));
    let mut listener = Events { on_event, dt };
    let mut interrupt = options.interrupt.clone();
    let Counted {
        books,
        decode,
        world: node_end,
        interrupted,
    } = books_loop::keep_books(
        Collector::new(scenario).keep_series(options.series),
        &mut rx,
        world_task,
        &stop,
        interrupt.wait(),
        &mut listener,
    )
    .await;
    let mut reports = Vec::with_capacity(hosts.len());
    for host in hosts {
        reports.push(host.shutdown().await);
    }
    let recorded = match recorder {
        Some(r) => Some(r.finish().await),
        None => None,
    };
    let _ = plan_served.undeclare().await;
    monitor.close().await;
    for s in sessions {
        let _ = s.close().await;
    }
    if let Some(router) = router {
        let _ = router.close().await;
    }
    let summary = node_end.map_err(|e| RunError::Setup(format!("the world node failed: {e}")))?;
    let solver_faults: BTreeMap<AgentId, u64> = (reports.iter())
        .flat_map(|r| r.agents.iter().map(|(&id, a)| (id, a.filter.solver_faults)))
        .collect();
    let mut report = books.finish(
        dt,
        wall.elapsed().as_secs_f64(),
        &solver_faults,
        options.report_name(),
    );
    report.messages = Some(messages(&summary, &reports, decode));
    report.radio = Some(RadioSettings {
        delay_min: options.radio.delay_min,
        delay_max: options.radio.delay_max,
        loss: options.radio.loss,
    });
    report.recording = recorded.map(|(r, target)| RecordingSummary::new(&r, &target));
    if !report.finished && interrupted {
        report.stopped = Stopped::Interrupted;
    }
    Ok(report)
}

/// `baton run`'s listener: team events and progress to `on_event`.
struct Events<'a, 'b> {
    on_event: &'a mut (dyn FnMut(RunEvent<'_>) + Send + 'b),
    dt: f64,
}

impl Listener<()> for Events<'_, '_> {
    fn counted(&mut self, events: &[TeamEvent], ticks: u64) {
        for e in events {
            (self.on_event)(RunEvent::Team(e));
        }
        (self.on_event)(RunEvent::Progress {
            time: ticks as f64 * self.dt,
        });
    }
}

/// The report's message counters: the world's, the monitor's and every
/// host's (none for a world process: its agents run elsewhere).
pub(crate) fn messages(
    world: &WorldRunSummary,
    hosts: &[HostReport],
    monitor: DecodeCounters,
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
        world_refused_source: world.decode.refused_source,
        world_tokens_refused: world.trust.tokens_refused,
        world_inbox_full: world.trust.inbox_full,
        world_answers: (world.answers.iter()).map(|(id, a)| (id.0, *a)).collect(),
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
        m.host_refused_source += h.decode.refused_source;
        m.host_tokens_refused += h.trust.tokens_refused;
        m.host_inbox_full += h.trust.inbox_full;
    }
    m
}
