//! Agent hosts over Zenoh on 127.0.0.1, against a fake lockstep world
//! written here: it publishes `WorldTick` t, waits for every agent's
//! `Command` for t, integrates the single integrators with Euler and
//! publishes t + 1.

use agent::BrainConfig;
use agent::consensus::ConsensusRule;
use agent::constraints::BarrierParams;
use agent::node::{AgentHost, HostConfig, RunOutcome};
use behaviors::Hold;
use mission_kit::{AgentId, Behavior, Graph, Plan, Pose, Vec2};
use net::{NetConfig, Party, free_loopback_endpoint, open_session};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use wire::{AgentPose, Command, Control, DecodeCounters, Keys, Role, WireMessage, WorldTick};
use zenoh::sample::SampleKind;

const DT: f64 = 0.05;
const LINK_RANGE: f64 = 0.55;

fn ids(raw: &[u32]) -> Vec<AgentId> {
    raw.iter().copied().map(AgentId).collect()
}

/// Hold on the line 1–2–3, then Hold on the triangle (edge 1–3 to build).
fn plan() -> Arc<Plan> {
    let first: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::from_pairs([(1, 2), (2, 3)]), 0.3));
    let second: Arc<dyn Behavior> =
        Arc::new(Hold::new(Graph::from_pairs([(1, 2), (2, 3), (1, 3)]), 0.3));
    Arc::new(Plan::new(ids(&[1, 2, 3]), vec![first, second]).unwrap())
}

fn brain_config() -> BrainConfig {
    BrainConfig::new(BarrierParams::default(), ConsensusRule::MinPlus { n: 3 })
}

/// The fake world's voice: a session key and the world's token
/// (`net::trust`); returns once `host` has seen the token and the world
/// the host's.
async fn speak_as_world(
    session: &zenoh::Session,
    keys: &Keys,
    host: &AgentHost,
) -> (Party, zenoh::liveliness::LivelinessToken) {
    let party = Party::join(session, keys).await.unwrap();
    let token = party.declare(Role::World, 0).await.unwrap();
    let seen = host.wait_for(Duration::from_secs(10), |r| r.world_seen);
    assert!(seen.await.is_some(), "the host saw the world's token");
    // And the world knows the host's key, so its ticks carry the host's tag.
    for id in host.ids() {
        let bound = party.wait_bound(Role::Agent, id.0, Duration::from_secs(10));
        assert!(bound.await, "the world saw agent {}'s token", id.0);
    }
    (party, token)
}

/// Waits until `session` sees the liveliness tokens of all `agents`.
async fn wait_alive(session: &zenoh::Session, keys: &Keys, agents: &[AgentId]) {
    let sub = session
        .liveliness()
        .declare_subscriber(keys.alive_of_role(Role::Agent))
        .history(true)
        .await
        .unwrap();
    let mut seen = BTreeSet::new();
    while !agents.iter().all(|a| seen.contains(a)) {
        let sample = tokio::time::timeout(Duration::from_secs(10), sub.recv_async())
            .await
            .expect("liveliness tokens within 10 s")
            .unwrap();
        if let (SampleKind::Put, Some(id)) =
            (sample.kind(), keys.agent_of(sample.key_expr().as_str()))
        {
            seen.insert(id);
        }
    }
}

struct WorldRun {
    ticks: u64,
    positions: BTreeMap<AgentId, Vec2>,
    commands: DecodeCounters,
}

/// The fake world: ticks until `stop` is set (checked between ticks) or
/// `max_ticks`; at `garbage_at`, a stranger (`session` without a key)
/// puts garbage on agent 2's state key.
async fn fake_world(
    session: zenoh::Session,
    party: Party,
    keys: Keys,
    start: BTreeMap<AgentId, Vec2>,
    max_ticks: u64,
    garbage_at: Option<u64>,
    stop: Arc<AtomicBool>,
) -> WorldRun {
    let cmds = session
        .declare_subscriber(keys.all_agent_cmds())
        .await
        .unwrap();
    let mut x = start;
    let mut counters = DecodeCounters::default();
    let mut t = 0;
    while t < max_ticks && !stop.load(Ordering::SeqCst) {
        let agents: Vec<AgentId> = x.keys().copied().collect();
        let mut links = Vec::new();
        for (i, a) in agents.iter().enumerate() {
            for b in &agents[i + 1..] {
                if (x[a] - x[b]).norm() <= LINK_RANGE {
                    links.push((*a, *b));
                }
            }
        }
        let tick = WorldTick {
            tick: t,
            time: t as f64 * DT,
            poses: x
                .iter()
                .map(|(&id, p)| AgentPose {
                    id,
                    pose: Pose::new(p.x, p.y, 0.0),
                })
                .collect(),
            links,
            ..WorldTick::default()
        };
        party.put(&keys.world_tick(), &tick).await.unwrap();
        if garbage_at == Some(t) {
            session
                .put(keys.agent_state(AgentId(2)), vec![0xff, 0x00, 0x13, 0x37])
                .encoding(net::encoding_of::<wire::AgentState>())
                .await
                .unwrap();
        }
        let mut u: BTreeMap<AgentId, Vec2> = BTreeMap::new();
        while u.len() < agents.len() {
            let sample = tokio::time::timeout(Duration::from_secs(10), cmds.recv_async())
                .await
                .unwrap_or_else(|_| panic!("commands for tick {t} within 10 s, got {u:?}"))
                .unwrap();
            let bytes = sample.payload().to_bytes();
            if let Some(c) = counters.decode::<Command>(&bytes).filter(|c| c.tick == t) {
                let Control::Velocity { u: v } = c.control else {
                    panic!("a single integrator gets velocities")
                };
                u.insert(c.id, v);
            }
        }
        for (id, xi) in x.iter_mut() {
            *xi += u[id] * DT;
        }
        t += 1;
    }
    WorldRun {
        ticks: t,
        positions: x,
        commands: counters,
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn two_hosts_complete_the_plan_over_zenoh() {
    let keys = Keys::new("node-plan").unwrap();
    let first = free_loopback_endpoint().unwrap();
    let world_net = NetConfig {
        listen: vec![first.clone()],
        ..NetConfig::loopback()
    };
    let world = open_session(&world_net).await.unwrap();
    let sa = open_session(&NetConfig::loopback_connecting_to(&first))
        .await
        .unwrap();
    let sb = open_session(&NetConfig::loopback_connecting_to(&first))
        .await
        .unwrap();
    let config = HostConfig::new(keys.clone());
    let team = ids(&[1, 2, 3]);
    let host_a = AgentHost::start(sa, config.clone(), plan(), brain_config(), &ids(&[1, 2]))
        .await
        .unwrap();
    let host_b = AgentHost::start(sb, config, plan(), brain_config(), &ids(&[3]))
        .await
        .unwrap();
    assert_eq!(host_a.ids(), &ids(&[1, 2])[..]);
    let peers = Duration::from_secs(10);
    assert!(host_a.wait_for_peers(&team, peers).await, "A sees everyone");
    assert!(host_b.wait_for_peers(&team, peers).await, "B sees everyone");
    wait_alive(&world, &keys, &team).await;
    let (party, _token) = speak_as_world(&world, &keys, &host_a).await;
    let seen = host_b.wait_for(peers, |r| r.world_seen);
    assert!(seen.await.is_some(), "B saw the world's token");
    assert!(
        party.wait_bound(Role::Agent, 3, peers).await,
        "the world saw B's token"
    );

    // A bent line: 1–2 and 2–3 in range, 1–3 at 0.8 m (out of range).
    let start: BTreeMap<AgentId, Vec2> = team
        .iter()
        .copied()
        .zip([
            Vec2::new(0.0, 0.0),
            Vec2::new(0.4, 0.15),
            Vec2::new(0.8, 0.0),
        ])
        .collect();
    let stop = Arc::new(AtomicBool::new(false));
    let world_task = tokio::spawn(fake_world(
        world.clone(),
        party,
        keys.clone(),
        start,
        2_000,
        Some(5),
        stop.clone(),
    ));

    let budget = Duration::from_secs(120);
    let (a, b) = tokio::join!(
        host_a.run_until_finished(budget),
        host_b.run_until_finished(budget)
    );
    stop.store(true, Ordering::SeqCst);
    let run = world_task.await.unwrap();
    assert!(a.is_finished(), "host A: {a:?}");
    assert!(b.is_finished(), "host B: {b:?}");
    assert!(run.ticks > 10 && run.ticks < 2_000, "{} ticks", run.ticks);
    assert_eq!(run.commands.dropped(), 0);

    // The triangle was assembled: every pair within Δ = 0.5 m.
    let p = &run.positions;
    for (i, j) in [(1, 2), (2, 3), (1, 3)] {
        let d = (p[&AgentId(i)] - p[&AgentId(j)]).norm();
        assert!(d <= 0.5 + 1e-3, "edge ({i},{j}) is {d} m long at the end");
    }

    let ra = host_a.shutdown().await;
    let rb = host_b.shutdown().await;
    for (name, r) in [("A", &ra), ("B", &rb)] {
        // The stranger's garbage on agent 2's state key was refused by
        // source (it carries no tag) and counted.
        assert_eq!(r.decode.refused_source, 1, "host {name}: {:?}", r.decode);
        assert_eq!(r.trust.unsigned, 1, "host {name}: {:?}", r.trust);
        assert_eq!(r.decode.dropped(), 1, "host {name}: {:?}", r.decode);
        // Nobody ever waited out the deadline: states flowed, including
        // between the two agents of host A (local delivery).
        assert_eq!(r.deadline_waits, 0, "host {name}: {r:?}");
        assert_eq!((r.misaddressed, r.publish_errors), (0, 0), "host {name}");
        assert!(r.ticks >= 10, "host {name}: {} ticks", r.ticks);
    }
    let r1 = ra.agents[&AgentId(1)].radio;
    let r2 = ra.agents[&AgentId(2)].radio;
    let r3 = rb.agents[&AgentId(3)].radio;
    // 1 and 3 start out of range: their states to each other are dropped.
    assert!(r1.out_of_range > 0 && r3.out_of_range > 0, "{r1:?} {r3:?}");
    // 2 hears 1 (same host) and 3 (other host) every tick but the first.
    assert!(
        r2.delivered >= 2 * (ra.ticks - 1),
        "{r2:?} over {}",
        ra.ticks
    );
    assert_eq!(r2.out_of_range, 0);
    for r in [&ra, &rb] {
        assert!(r.agents.values().all(|a| a.phase.k == 2 && a.finished));
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn a_silent_world_ends_the_run() {
    let keys = Keys::new("node-silent").unwrap();
    let first = free_loopback_endpoint().unwrap();
    let world = open_session(&NetConfig {
        listen: vec![first.clone()],
        ..NetConfig::loopback()
    })
    .await
    .unwrap();
    let s = open_session(&NetConfig::loopback_connecting_to(&first))
        .await
        .unwrap();
    let mut config = HostConfig::new(keys.clone());
    config.world_silence = Duration::from_millis(300);
    let host = AgentHost::start(s, config, plan(), brain_config(), &ids(&[1]))
        .await
        .unwrap();
    wait_alive(&world, &keys, &ids(&[1])).await;
    let cmds = world
        .declare_subscriber(keys.agent_cmd(AgentId(1)))
        .await
        .unwrap();
    let tick = WorldTick {
        poses: vec![AgentPose {
            id: AgentId(1),
            pose: Pose::new(0.0, 0.0, 0.0),
        }],
        ..WorldTick::default()
    };
    // Garbage world ticks are dropped, from a stranger (no tag) or from
    // the world itself, and so are the world's own ticks that decode but
    // carry a NaN, an ∞ or a pose 1e9 m away (tagged, so they reach the
    // decoder); the good tick 0 is answered at once.
    let (party, token) = speak_as_world(&world, &keys, &host).await;
    world.put(keys.world_tick(), vec![1, 2, 3]).await.unwrap();
    let encoding = net::encoding_of::<WorldTick>();
    party
        .put_raw(&keys.world_tick(), vec![1, 2, 3], encoding)
        .await
        .unwrap();
    for x in [f64::NAN, f64::INFINITY, 1e9] {
        let mut bad = tick.clone();
        bad.poses[0].pose = Pose::new(x, 0.0, 0.0);
        party.put(&keys.world_tick(), &bad).await.unwrap();
    }
    party.put(&keys.world_tick(), &tick).await.unwrap();
    let sample = tokio::time::timeout(Duration::from_secs(10), cmds.recv_async())
        .await
        .expect("a command for tick 0")
        .unwrap();
    let command = Command::decode(&sample.payload().to_bytes()).unwrap();
    assert_eq!((command.id, command.tick), (AgentId(1), 0));
    let outcome = host.run_until_finished(Duration::from_secs(10)).await;
    assert!(
        matches!(outcome, RunOutcome::WorldStopped(_)),
        "{outcome:?}"
    );
    let report = host.shutdown().await;
    drop(token);
    assert_eq!(report.ticks, 1);
    let d = report.decode;
    assert_eq!(d.refused_source, 1, "{d:?}");
    assert_eq!(
        (d.malformed, d.non_finite, d.out_of_range),
        (1, 2, 1),
        "{d:?}"
    );
    assert_eq!(d.dropped(), 5, "{d:?}");
    assert_eq!(report.deadline_waits, 0);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_silent_live_neighbour_costs_the_deadline_until_its_token_goes() {
    let keys = Keys::new("node-deadline").unwrap();
    let first = free_loopback_endpoint().unwrap();
    let world = open_session(&NetConfig {
        listen: vec![first.clone()],
        ..NetConfig::loopback()
    })
    .await
    .unwrap();
    let s = open_session(&NetConfig::loopback_connecting_to(&first))
        .await
        .unwrap();
    let mut config = HostConfig::new(keys.clone());
    config.wait_deadline = Duration::from_millis(200);
    let host = AgentHost::start(s, config, plan(), brain_config(), &ids(&[1]))
        .await
        .unwrap();
    // Agent 2 is alive (its token is declared here) but never speaks.
    let (party, _world_token) = speak_as_world(&world, &keys, &host).await;
    let token = party.declare(Role::Agent, 2).await.unwrap();
    assert!(
        host.wait_for_peers(&ids(&[1, 2]), Duration::from_secs(10))
            .await
    );
    wait_alive(&world, &keys, &ids(&[1])).await;
    let cmds = world
        .declare_subscriber(keys.agent_cmd(AgentId(1)))
        .await
        .unwrap();
    let tick = |t: u64| WorldTick {
        tick: t,
        time: t as f64 * DT,
        poses: vec![
            AgentPose {
                id: AgentId(1),
                pose: Pose::new(0.0, 0.0, 0.0),
            },
            AgentPose {
                id: AgentId(2),
                pose: Pose::new(0.3, 0.0, 0.0),
            },
        ],
        links: vec![(AgentId(1), AgentId(2))],
        ..WorldTick::default()
    };
    let answer = async |t: u64| {
        party.put(&keys.world_tick(), &tick(t)).await.unwrap();
        let sample = tokio::time::timeout(Duration::from_secs(10), cmds.recv_async())
            .await
            .expect("a command")
            .unwrap();
        Command::decode(&sample.payload().to_bytes()).unwrap().tick
    };
    // Tick 0 waits for nobody; tick 1 waits for 2's state 0 until the deadline.
    assert_eq!(answer(0).await, 0);
    assert_eq!(host.report().deadline_waits, 0);
    assert_eq!(answer(1).await, 1);
    let waited = host.wait_for(Duration::from_secs(10), |r| r.deadline_waits == 1);
    assert!(waited.await.is_some(), "{:?}", host.report());
    // Once 2's token is gone, nobody is waited for.
    token.undeclare().await.unwrap();
    assert!(
        host.wait_for(Duration::from_secs(10), |r| !r.alive.contains(&AgentId(2)))
            .await
            .is_some()
    );
    assert_eq!(answer(2).await, 2);
    let report = host.shutdown().await;
    assert_eq!((report.ticks, report.deadline_waits), (3, 1));
    assert_eq!(report.agents[&AgentId(1)].deadline_waits, 1);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_flood_of_forgeries_is_refused_before_it_queues_and_ticks_go_on() {
    let keys = Keys::new("node-flood").unwrap();
    let first = free_loopback_endpoint().unwrap();
    let world = open_session(&NetConfig {
        listen: vec![first.clone()],
        ..NetConfig::loopback()
    })
    .await
    .unwrap();
    let s = open_session(&NetConfig::loopback_connecting_to(&first))
        .await
        .unwrap();
    let config = HostConfig::new(keys.clone());
    let host = AgentHost::start(s, config, plan(), brain_config(), &ids(&[1]))
        .await
        .unwrap();
    wait_alive(&world, &keys, &ids(&[1])).await;
    let (party, _token) = speak_as_world(&world, &keys, &host).await;
    let cmds = world
        .declare_subscriber(keys.agent_cmd(AgentId(1)))
        .await
        .unwrap();

    // Untagged puts of well-formed states of agent 2 and world ticks, as
    // fast as Zenoh takes them (blocking, so none is lost on the way), on
    // the link the real ticks use (Zenoh 1.10 peers do not relay, so a
    // third peer would reach the host only once gossip linked them), while
    // the world ticks on.
    const FLOOD: u64 = 20_000;
    let (f, k) = (world.clone(), keys.clone());
    let flood = tokio::spawn(async move {
        let state = wire::AgentState {
            id: AgentId(2),
            ..wire::AgentState::default()
        }
        .encode();
        let tick = WorldTick::default().encode();
        for _ in 0..FLOOD {
            for (key, bytes) in [(k.agent_state(AgentId(2)), &state), (k.world_tick(), &tick)] {
                (f.put(key, bytes.clone()))
                    .congestion_control(zenoh::qos::CongestionControl::Block)
                    .await
                    .unwrap();
            }
        }
    });
    let tick = |t: u64| WorldTick {
        tick: t,
        time: t as f64 * DT,
        poses: vec![AgentPose {
            id: AgentId(1),
            pose: Pose::new(0.0, 0.0, 0.0),
        }],
        ..WorldTick::default()
    };
    // Every tick is answered; the loop ends once every forgery is counted
    // (the report is refreshed on each tick handled).
    let mut t = 0;
    loop {
        party.put(&keys.world_tick(), &tick(t)).await.unwrap();
        loop {
            let sample = tokio::time::timeout(Duration::from_secs(10), cmds.recv_async())
                .await
                .unwrap_or_else(|_| panic!("tick {t} answered within 10 s"))
                .unwrap();
            if Command::decode(&sample.payload().to_bytes()).unwrap().tick == t {
                break;
            }
        }
        t += 1;
        if flood.is_finished() && host.report().trust.unsigned == 2 * FLOOD {
            break;
        }
        assert!(t < 1_000_000, "{:?}", host.report().trust);
    }
    let report = host.shutdown().await;
    assert_eq!(report.ticks, t);
    assert_eq!(
        report.decode.refused_source,
        2 * FLOOD,
        "{:?}",
        report.decode
    );
    assert_eq!(report.decode.dropped(), 2 * FLOOD);
    assert_eq!(report.trust.inbox_full, 0, "nothing trusted was dropped");
    assert_eq!(report.stale_ticks, 0, "no forged tick got in");
}
