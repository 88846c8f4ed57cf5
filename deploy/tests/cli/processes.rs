//! The swarm's parts as separate processes: `baton world` and one
//! `baton agent --id k` per robot, talking over Zenoh on 127.0.0.1.
//!
//! - the five agents and the world complete robotarium-5 in lockstep and
//!   all exit 0;
//! - an agent killed (SIGKILL) mid-run is noticed by the world and by its
//!   neighbours within 1 s (an `AgentLost` event from each on
//!   `baton/<swarm>/events`, heard by the test's own session, and stderr
//!   lines naming it), the world keeps ticking
//!   with the survivors, nobody collides, and every process ends.
//!
//! Every wait has a deadline; a [`Part`] that is dropped (a failed
//! assertion included) kills its process, so nothing is left running.

use mission_kit::AgentId;
use net::{NetConfig, decode_sample, open_session};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use test_support::process::Part;
use wire::{DecodeCounters, Event, EventKind, Keys, WorldTick};
use world::node::WORLD_REPORTER;

use crate::common::{BATON, swarm};

const SCENARIO: &str = "robotarium-5";

fn world(swarm: &str, extra: &[&str]) -> (Part, String) {
    let mut args = vec!["world", SCENARIO, "--swarm", swarm];
    args.extend_from_slice(extra);
    let mut w = Part::spawn(BATON, "world", &args);
    let endpoint = w.wait_line("listening on", Duration::from_secs(20));
    assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{endpoint}");
    (w, endpoint)
}

fn agents(swarm: &str, endpoint: &str) -> Vec<Part> {
    agents_with(swarm, endpoint, &[])
}

fn agents_with(swarm: &str, endpoint: &str, extra: &[&str]) -> Vec<Part> {
    (1..=5u32)
        .map(|k| {
            let id = k.to_string();
            let args = [
                "agent",
                SCENARIO,
                "--swarm",
                swarm,
                "--id",
                &id,
                "--connect",
                endpoint,
            ];
            let mut args = args.to_vec();
            args.extend_from_slice(extra);
            Part::spawn(BATON, &format!("agent {k}"), &args)
        })
        .collect()
}

#[test]
fn world_and_five_agent_processes_complete_robotarium_5() {
    let swarm = swarm("complete");
    let (mut world, endpoint) = world(&swarm, &[]);
    let mut agents = agents(&swarm, &endpoint);
    let status = world.wait_exit(Duration::from_secs(180));
    assert!(status.success(), "world: {status}\n{}", world.transcript());
    assert!(
        world.out.iter().any(|l| l.contains("collisions: 0 ticks")),
        "{}",
        world.transcript()
    );
    for a in &mut agents {
        let status = a.wait_exit(Duration::from_secs(20));
        assert!(status.success(), "{}: {status}\n{}", a.name, a.transcript());
    }
}

/// Through an embedded router: `baton router`, then the world and five
/// agent processes connecting only to it, the world in real time with a
/// lossy, delayed radio on the agents. The router brings the peers
/// together (gossip); the world steps on the wall clock, 5 s of sim time.
#[test]
fn a_real_time_multi_process_run_through_baton_router() {
    let swarm = swarm("router");
    let mut router = Part::spawn(BATON, "router", &["router"]);
    let hub = router.wait_line("listening on", Duration::from_secs(20));
    assert!(hub.starts_with("tcp/127.0.0.1:"), "{hub}");
    // Connecting to the router only, the world is its client: it listens
    // nowhere and announces nothing.
    let mut world = Part::spawn(
        BATON,
        "world",
        &[
            "world",
            SCENARIO,
            "--swarm",
            &swarm,
            "--connect",
            &hub,
            "--realtime",
            "--max-time",
            "5",
        ],
    );
    let radio = [
        "--delay-min",
        "0.01",
        "--delay-max",
        "0.05",
        "--loss",
        "0.05",
    ];
    let mut agents = agents_with(&swarm, &hub, &radio);
    let started = Instant::now();
    let status = world.wait_exit(Duration::from_secs(120));
    let wall = started.elapsed();
    // Not finished at --max-time (the plan takes about a minute): exit 1,
    // with the summary printed and no collision.
    assert_eq!(
        status.code(),
        Some(1),
        "world: {status}\n{}",
        world.transcript()
    );
    let out = world.out.join("\n");
    assert!(
        out.contains("tick 400"),
        "the world ticked on the wall clock\n{out}"
    );
    assert!(out.contains("collisions: 0 ticks"), "{out}");
    assert!(
        out.contains("execute 0"),
        "the team started the pursuit\n{out}"
    );
    // Real time: 5 s of sim time cannot take much less than 5 s.
    assert!(wall >= Duration::from_millis(4500), "{wall:?}");
    for a in &mut agents {
        let status = a.wait_exit(Duration::from_secs(20));
        assert_eq!(
            status.code(),
            Some(1),
            "{}: {status}\n{}",
            a.name,
            a.transcript()
        );
    }
    drop(router);
}

enum Heard {
    Tick(WorldTick),
    Event(Event),
}

#[test]
fn a_killed_agent_is_lost_within_a_second_and_the_rest_go_on() {
    let swarm = swarm("kill");
    let (mut world, endpoint) = world(&swarm, &["--max-time", "8"]);
    let keys = Keys::new(&swarm).unwrap();
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let (tx, heard) = mpsc::channel();
    let (session, _subs) = runtime.block_on(async {
        let session = open_session(&NetConfig::loopback_connecting_to(&endpoint))
            .await
            .unwrap();
        let t = tx.clone();
        let ticks = (session.declare_subscriber(keys.world_tick()))
            .callback(move |s| {
                if let Some(m) = decode_sample(&s, &mut DecodeCounters::default()) {
                    let _ = t.send(Heard::Tick(m));
                }
            })
            .await
            .unwrap();
        let events = (session.declare_subscriber(keys.events()))
            .callback(move |s| {
                if let Some(m) = decode_sample(&s, &mut DecodeCounters::default()) {
                    let _ = tx.send(Heard::Event(m));
                }
            })
            .await
            .unwrap();
        (session, (ticks, events))
    });
    let mut agents = agents(&swarm, &endpoint);
    let victim = AgentId(3);
    let next = |what: &str, until: Instant| -> Heard {
        let left = until.saturating_duration_since(Instant::now());
        heard
            .recv_timeout(left)
            .unwrap_or_else(|_| panic!("nothing heard in time while waiting for {what}"))
    };

    // Kill agent 3 once the world is 200 ticks in.
    let until = Instant::now() + Duration::from_secs(60);
    let kill_tick = loop {
        if let Heard::Tick(t) = next("tick 200", until)
            && t.tick >= 200
        {
            break t.tick;
        }
    };
    agents[2].kill();
    let killed = Instant::now();
    let until = killed + Duration::from_secs(5);
    let mut last_tick = kill_tick;
    // The world, and every hosted agent linked to the victim in the newest
    // tick, publish an `AgentLost` event. The victim's cycle neighbours 2
    // and 4 are kept in range by the barrier, so they must be among them.
    let expected = [WORLD_REPORTER, AgentId(2), AgentId(4)];
    let mut noticed: Vec<(AgentId, Duration)> = Vec::new();
    while !expected
        .iter()
        .all(|by| noticed.iter().any(|(n, _)| n == by))
    {
        match next("AgentLost from the world and the neighbours", until) {
            Heard::Event(Event {
                kind: EventKind::AgentLost { id },
                agent,
                ..
            }) if id == victim => noticed.push((agent, killed.elapsed())),
            Heard::Tick(t) => last_tick = last_tick.max(t.tick),
            Heard::Event(_) => {}
        }
    }
    for (by, after) in &noticed {
        assert!(
            *after < Duration::from_secs(1),
            "agent {} lost after {after:?} for {}",
            victim.0,
            if *by == WORLD_REPORTER {
                "the world".to_string()
            } else {
                format!("agent {}", by.0)
            }
        );
    }

    // The world keeps ticking with the survivors, and nobody collides.
    // Survivors still waiting for the dead agent's states would take their
    // 2 s wait deadline on every tick (200 ticks: 400 s); 30 s says they
    // dropped it.
    let after_loss = Instant::now();
    let until = after_loss + Duration::from_secs(30);
    while last_tick < kill_tick + 200 {
        if let Heard::Tick(t) = next("ticks after the kill", until) {
            assert_eq!(t.collisions.agent_agent, 0, "tick {}", t.tick);
            assert_eq!(t.collisions.agent_wall, 0, "tick {}", t.tick);
            last_tick = t.tick;
        }
    }

    // Everything ends: the world at --max-time, the survivors with it.
    let status = world.wait_exit(Duration::from_secs(120));
    assert_eq!(
        status.code(),
        Some(1),
        "world: {status}\n{}",
        world.transcript()
    );
    let named = format!("agent {} lost", victim.0);
    assert!(
        world.err.iter().any(|l| l.contains(&named)),
        "the world names the lost agent\n{}",
        world.transcript()
    );
    for (i, a) in agents.iter_mut().enumerate() {
        let status = a.wait_exit(Duration::from_secs(20));
        if i != 2 {
            assert!(status.code().is_some(), "{}: {status}", a.name);
        }
        if i == 1 || i == 3 {
            let named = format!("agent {}: neighbour {} lost", i + 1, victim.0);
            assert!(
                a.err.iter().any(|l| l.contains(&named)),
                "{} says it lost its neighbour\n{}",
                a.name,
                a.transcript()
            );
        }
    }
    runtime.block_on(async { session.close().await.unwrap() });
}
