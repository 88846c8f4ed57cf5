//! The world node on loopback zenoh, driven by fake agents written here.
//!
//! The world session listens on a free loopback port; the fake agents share
//! one session connected to it (multicast off). The fake agents subscribe to
//! `world/tick` and `events`, wait for the world's liveliness token (so the
//! world already hears them), then declare one token per agent and answer
//! every tick with a velocity toward a goal. Nothing sleeps to synchronise:
//! every wait is on a channel with a deadline.

use mission_kit::{AgentId, Pose, Vec2};
use net::{NetConfig, Party, encoding_of, free_loopback_endpoint, open_session};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tokio::time::timeout;
use wire::{Command, Control, Event, EventKind, Keys, Role, WireMessage, WorldTick};
use world::node::{NodeOptions, RunEnd, WorldNode, WorldRunSummary};
use world::{Arena, TickReport, World, WorldConfig};
use zenoh::liveliness::LivelinessToken;

const SPEED: f64 = 0.1;
const WAIT: Duration = Duration::from_secs(10);

fn ids() -> Vec<AgentId> {
    vec![AgentId(1), AgentId(2), AgentId(3)]
}

/// Three single-integrator robots on a column at x = −1, spaced 0.4 m.
fn world() -> World {
    let config = WorldConfig::single_integrator(Arena::centered(3.2, 2.0), 0.2);
    let robots: Vec<(AgentId, Pose)> = ids()
        .into_iter()
        .map(|id| (id, Pose::new(-1.0, 0.4 * (id.0 as f64 - 2.0), 0.0)))
        .collect();
    World::new(config, &robots).unwrap()
}

fn goal(id: AgentId) -> Vec2 {
    Vec2::new(1.0, 0.4 * (id.0 as f64 - 2.0))
}

/// What the fake agents do besides answering.
#[derive(Clone, Default)]
struct Script {
    /// Agent → first tick it no longer answers.
    silent_from: BTreeMap<AgentId, u64>,
    /// At this tick, put garbage on agent 1's cmd key and answer twice.
    misbehave_at: Option<u64>,
    /// At this tick agent 2 first sends commands that decode but carry
    /// NaN, +∞ and 1e9 m/s (from its own, trusted session), then its real
    /// one.
    poison_at: Option<u64>,
}

struct Fake {
    /// Kept open for the whole test.
    _session: zenoh::Session,
    tokens: BTreeMap<AgentId, LivelinessToken>,
    ticks: mpsc::UnboundedReceiver<WorldTick>,
    events: mpsc::UnboundedReceiver<Event>,
}

struct Setup {
    node: WorldNode,
    reports: mpsc::UnboundedReceiver<TickReport>,
    fake_session: zenoh::Session,
    keys: Keys,
}

async fn setup(swarm: &str, options: NodeOptions) -> Setup {
    let endpoint = free_loopback_endpoint().unwrap();
    let listen = NetConfig {
        listen: vec![endpoint.clone()],
        ..NetConfig::default()
    };
    let world_session = open_session(&listen).await.unwrap();
    let fake_session = open_session(&NetConfig::loopback_connecting_to(&endpoint))
        .await
        .unwrap();
    let keys = Keys::new(swarm).unwrap();
    let mut node = WorldNode::new(world(), keys.clone(), world_session, options);
    let (tx, reports) = mpsc::unbounded_channel();
    node.on_tick(move |r| {
        let _ = tx.send(r.clone());
    });
    Setup {
        node,
        reports,
        fake_session,
        keys,
    }
}

/// Starts the fake agents `alive` on `session`; returns once their tokens
/// are declared (the world node must be running).
async fn start_fake(
    session: zenoh::Session,
    keys: Keys,
    alive: &[AgentId],
    script: Script,
) -> Fake {
    let (tick_tx, ticks) = mpsc::unbounded_channel();
    let tick_sub = session.declare_subscriber(keys.world_tick()).await.unwrap();
    let (event_tx, events) = mpsc::unbounded_channel();
    let event_sub = session.declare_subscriber(keys.events()).await.unwrap();
    tokio::spawn(async move {
        while let Ok(s) = event_sub.recv_async().await {
            let _ = event_tx.send(Event::decode(&s.payload().to_bytes()).unwrap());
        }
    });
    let answering: BTreeSet<AgentId> = alive.iter().copied().collect();
    // The fake agents speak with a session key, as a host does (net::trust).
    let party = Arc::new(Party::join(&session, &keys).await.unwrap());
    let (p2, k2) = (party.clone(), keys.clone());
    tokio::spawn(async move {
        while let Ok(s) = tick_sub.recv_async().await {
            let tick = WorldTick::decode(&s.payload().to_bytes()).unwrap();
            answer(&p2, &k2, &tick, &answering, &script).await;
            if tick_tx.send(tick).is_err() {
                break;
            }
        }
    });
    assert!(
        party.wait_bound(Role::World, 0, WAIT).await,
        "the world's token"
    );
    let mut tokens = BTreeMap::new();
    for &id in alive {
        tokens.insert(id, party.declare(Role::Agent, id.0).await.unwrap());
    }
    Fake {
        _session: session,
        tokens,
        ticks,
        events,
    }
}

async fn put_cmd(party: &Party, keys: &Keys, id: AgentId, payload: Vec<u8>) {
    (party.put_raw(&keys.agent_cmd(id), payload, encoding_of::<Command>()))
        .await
        .unwrap();
}

async fn answer(
    party: &Party,
    keys: &Keys,
    tick: &WorldTick,
    answering: &BTreeSet<AgentId>,
    script: &Script,
) {
    for &id in answering {
        if script.silent_from.get(&id).is_some_and(|&t| tick.tick >= t) {
            continue;
        }
        let Some(pose) = tick.pose_of(id) else {
            continue;
        };
        let to_goal = goal(id) - pose.position;
        let u = to_goal * (SPEED / to_goal.norm().max(SPEED));
        let cmd = Command {
            id,
            tick: tick.tick,
            seq: tick.tick,
            control: Control::Velocity { u },
            ..Command::default()
        };
        if script.poison_at == Some(tick.tick) && id == AgentId(2) {
            for u in [
                Vec2::new(f64::NAN, 0.0),
                Vec2::new(0.0, f64::INFINITY),
                Vec2::new(1e9, 0.0),
            ] {
                let bad = Command {
                    control: Control::Velocity { u },
                    ..cmd
                };
                put_cmd(party, keys, id, bad.encode()).await;
            }
        }
        let misbehave = script.misbehave_at == Some(tick.tick) && id == AgentId(1);
        if misbehave {
            put_cmd(party, keys, id, b"\xffnot cbor at all".to_vec()).await;
        }
        put_cmd(party, keys, id, cmd.encode()).await;
        if misbehave {
            put_cmd(party, keys, id, cmd.encode()).await;
        }
    }
}

impl Fake {
    async fn tick(&mut self) -> WorldTick {
        timeout(WAIT, self.ticks.recv()).await.unwrap().unwrap()
    }

    async fn event(&mut self, within: Duration) -> Event {
        timeout(within, self.events.recv())
            .await
            .expect("no event in time")
            .unwrap()
    }
}

async fn finish(
    run: tokio::task::JoinHandle<Result<WorldRunSummary, world::node::NodeError>>,
) -> WorldRunSummary {
    timeout(Duration::from_secs(30), run)
        .await
        .unwrap()
        .unwrap()
        .unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn fake_agents_drive_the_world_for_50_ticks() {
    let s = setup("node-drive", NodeOptions::lockstep()).await;
    let start = world().snapshot();
    let mut reports = s.reports;
    let run = tokio::spawn(s.node.run(Some(50)));
    let mut fake = start_fake(s.fake_session, s.keys, &ids(), Script::default()).await;

    let first = fake.tick().await;
    assert_eq!(first.tick, 0);
    assert_eq!(
        first.pose_of(AgentId(1)),
        start.poses.get(&AgentId(1)).copied()
    );
    assert_eq!(
        first.links,
        vec![(AgentId(1), AgentId(2)), (AgentId(2), AgentId(3))]
    );
    let mut last = first;
    while last.tick < 50 {
        let t = fake.tick().await;
        assert_eq!(t.tick, last.tick + 1, "ticks arrive in order, none lost");
        last = t;
    }
    let summary = finish(run).await;
    assert_eq!(summary.end, RunEnd::MaxTicks);
    assert_eq!(summary.ticks, 50);
    assert_eq!((summary.complete_steps, summary.deadline_steps), (50, 0));
    assert_eq!(summary.commands.accepted, 150);
    assert_eq!(summary.counters.commands.missing, 0);
    assert_eq!(summary.decode.dropped(), 0);
    assert!(summary.dead_agents.is_empty());

    let travelled = 50.0 * world().config().dt * SPEED;
    for id in ids() {
        let p0 = start.poses[&id].position;
        let p = last.pose_of(id).unwrap().position;
        assert!(
            (p.x - p0.x - travelled).abs() < 1e-3,
            "{id}: {p0:?} -> {p:?}"
        );
        assert!((p.y - p0.y).abs() < 1e-4, "{id}: moved sideways");
        assert_eq!(summary.final_report.poses[&id], last.pose_of(id).unwrap());
    }
    // The hook saw every report, tick 0 included.
    let seen: Vec<u64> = std::iter::from_fn(|| reports.try_recv().ok().map(|r| r.tick)).collect();
    assert_eq!(seen, (0..=50).collect::<Vec<_>>());
}

#[tokio::test(flavor = "multi_thread")]
async fn lost_agent_is_announced_within_a_second_and_not_waited_for() {
    // A long deadline: waiting for the lost agent would show as slow ticks.
    let options = NodeOptions::lockstep().with_deadline(Duration::from_secs(5));
    let s = setup("node-lost", options).await;
    let run = tokio::spawn(s.node.run(Some(40)));
    let script = Script {
        silent_from: BTreeMap::from([(AgentId(3), 10)]),
        ..Script::default()
    };
    let mut fake = start_fake(s.fake_session, s.keys, &ids(), script).await;
    while fake.tick().await.tick < 10 {}
    let dropped_at = Instant::now();
    let token = fake.tokens.remove(&AgentId(3)).unwrap();
    token.undeclare().await.unwrap();
    let event = fake.event(Duration::from_secs(2)).await;
    let noticed = dropped_at.elapsed();
    assert_eq!(event.kind, EventKind::AgentLost { id: AgentId(3) });
    assert_eq!(event.agent, world::node::WORLD_REPORTER);
    assert!(
        noticed < Duration::from_secs(1),
        "noticed after {noticed:?}"
    );

    let mut after_loss = Vec::new();
    loop {
        let t = fake.tick().await;
        let done = t.tick == 40;
        after_loss.push(t);
        if done {
            break;
        }
    }
    let remaining = dropped_at.elapsed();
    let summary = finish(run).await;
    assert!(
        remaining < Duration::from_secs(5),
        "world waited: {remaining:?}"
    );
    assert!(summary.deadline_steps == 0, "{summary:?}");
    assert_eq!(summary.dead_agents, vec![AgentId(3)]);
    assert_eq!(summary.lost.len(), 1);
    assert_eq!(summary.lost[0].id, AgentId(3));
    // Agent 3's robot stopped; the others kept going.
    let (a, b) = (&after_loss[0], after_loss.last().unwrap());
    assert_eq!(a.pose_of(AgentId(3)), b.pose_of(AgentId(3)));
    let moved =
        b.pose_of(AgentId(1)).unwrap().position.x - a.pose_of(AgentId(1)).unwrap().position.x;
    assert!(moved > 0.5 * 29.0 * world().config().dt * SPEED, "{moved}");
    assert!(
        summary.counters.commands.missing >= 30,
        "{:?}",
        summary.counters
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn garbage_and_duplicate_commands_are_counted_and_ignored() {
    let s = setup("node-garbage", NodeOptions::lockstep()).await;
    let run = tokio::spawn(s.node.run(Some(10)));
    let script = Script {
        misbehave_at: Some(5),
        ..Script::default()
    };
    let mut fake = start_fake(s.fake_session, s.keys, &ids(), script).await;
    while fake.tick().await.tick < 10 {}
    let summary = finish(run).await;
    assert_eq!(summary.decode.malformed, 1, "{:?}", summary.decode);
    assert_eq!(summary.decode.dropped(), 1);
    assert_eq!(summary.commands.duplicate, 1, "{:?}", summary.commands);
    assert_eq!(summary.commands.accepted, 30);
    assert_eq!(summary.deadline_steps, 0);
}

/// A trusted agent's commands with NaN, ∞ and an impossible speed reach
/// the world's decoder (its own session tags them, so the trust gate lets
/// them through) and are dropped there, each counted by its reason; the
/// real command of the same tick is used and no pose goes non-finite.
#[tokio::test(flavor = "multi_thread")]
async fn a_trusted_agent_s_nan_commands_are_dropped_and_counted() {
    let s = setup("node-nan", NodeOptions::lockstep()).await;
    let run = tokio::spawn(s.node.run(Some(10)));
    let script = Script {
        poison_at: Some(5),
        ..Script::default()
    };
    let mut fake = start_fake(s.fake_session, s.keys, &ids(), script).await;
    loop {
        let t = fake.tick().await;
        for p in &t.poses {
            assert!(p.pose.position.x.is_finite() && p.pose.position.y.is_finite());
        }
        if t.tick == 10 {
            break;
        }
    }
    let summary = finish(run).await;
    let d = summary.decode;
    assert_eq!((d.non_finite, d.out_of_range), (2, 1), "{d:?}");
    assert_eq!(d.dropped(), 3);
    assert_eq!(d.refused_source, 0, "trusted, so decoded: {d:?}");
    assert_eq!(summary.commands.accepted, 30);
    assert_eq!(summary.deadline_steps, 0);
}

#[tokio::test(flavor = "multi_thread")]
async fn an_agent_never_seen_is_named_and_not_waited_for() {
    let options = NodeOptions::lockstep()
        .with_deadline(Duration::from_secs(5))
        .with_startup_timeout(Duration::from_millis(300));
    let s = setup("node-never", options).await;
    let run = tokio::spawn(s.node.run(Some(5)));
    let two = [AgentId(1), AgentId(2)];
    let mut fake = start_fake(s.fake_session, s.keys, &two, Script::default()).await;
    let note = fake.event(WAIT).await;
    let EventKind::Note { text } = &note.kind else {
        panic!("{note:?}")
    };
    assert!(text.contains("agent 3 never came alive"), "{text}");
    let lost = fake.event(WAIT).await;
    assert_eq!(lost.kind, EventKind::AgentLost { id: AgentId(3) });
    while fake.tick().await.tick < 5 {}
    let summary = finish(run).await;
    assert_eq!(summary.never_seen, vec![AgentId(3)]);
    assert_eq!(summary.dead_agents, vec![AgentId(3)]);
    // Not waited for: no step waited out its deadline for agent 3 (a
    // count, not a clock, so a loaded machine cannot fail it).
    assert_eq!(summary.deadline_steps, 0);
}

#[tokio::test(flavor = "multi_thread")]
async fn realtime_steps_with_latest_commands_until_stopped() {
    let s = setup("node-realtime", NodeOptions::realtime()).await;
    let started = Instant::now();
    let stop = s.node.stop_handle();
    let mut reports = s.reports;
    let run = tokio::spawn(s.node.run(None));
    let mut fake = start_fake(s.fake_session, s.keys, &ids(), Script::default()).await;
    let stop_tick = loop {
        let r = timeout(WAIT, reports.recv()).await.unwrap().unwrap();
        if r.tick >= 15 {
            stop.stop();
            break r.tick;
        }
    };
    let summary = finish(run).await;
    assert_eq!(summary.end, RunEnd::Stopped);
    assert!(summary.ticks >= stop_tick && summary.ticks <= stop_tick + 5);
    // Real time: 15 ticks of 33 ms take about half a second.
    assert!(
        started.elapsed() >= Duration::from_millis(300),
        "{:?}",
        started.elapsed()
    );
    assert!(summary.commands.accepted > 0);
    let x0 = world().snapshot().poses[&AgentId(1)].position.x;
    assert!(summary.final_report.poses[&AgentId(1)].position.x > x0 + 0.01);
    while fake.ticks.try_recv().is_ok() {}
}
