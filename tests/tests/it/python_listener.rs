//! The Python example `deploy/examples/listen_states.py`
//! (the official `eclipse-zenoh` client plus `cbor2`, no Baton code) decodes
//! the states of all 5 agents of a live run: a real world node and five
//! agent hosts, each with its own Zenoh session on 127.0.0.1.
//!
//! Ordering without sleeps: the listener prints `READY` after declaring its
//! subscriber and a liveliness token; each agent session waits until it sees
//! that token (declarations travel in order on a link, so it then knows the
//! subscriber too) before its host starts; the world starts once every host
//! is up. The run is a Hold plan of 4 s on a cycle graph (lockstep, 0.05 s
//! ticks), so 80 states per agent are published.

use agent::consensus::ConsensusRule;
use agent::node::{AgentHost, HostConfig};
use agent::{BarrierParams, BrainConfig};
use behaviors::Hold;
use mission_kit::{AgentId, Behavior, Graph, Plan, Pose};
use net::{NetConfig, free_loopback_endpoint, open_session};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::Duration;
use test_support::python::python_with_zenoh;
use wire::{Keys, Role};
use world::node::{NodeOptions, WorldNode};
use world::{Arena, World, WorldConfig};

const SWARM: &str = "py-interop";
const WAIT: Duration = Duration::from_secs(20);

#[tokio::test(flavor = "multi_thread")]
async fn the_python_client_decodes_every_agents_state() {
    let python = python_with_zenoh().unwrap_or_else(|e| panic!("{e}"));
    let ids: Vec<AgentId> = (1..=5).map(AgentId).collect();
    let keys = Keys::new(SWARM).unwrap();
    let endpoint = free_loopback_endpoint().unwrap();
    let world_session = open_session(&NetConfig::listening_on(&endpoint))
        .await
        .unwrap();

    // The third-party listener, connected to the world's endpoint only.
    let script = test_support::repo::path("deploy/examples/listen_states.py");
    let script = script.to_str().expect("a UTF-8 path");
    let mut child = Command::new(&python)
        .args([
            script,
            "--connect",
            &endpoint,
            "--swarm",
            SWARM,
            "--seconds",
            "60",
            "--quiet",
        ])
        .args([
            "--count",
            "250",
            "--ready-token",
            "baton/py-interop/alive/viz/1",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python starts");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let ready = tokio::task::spawn_blocking(move || {
        let first = lines.next().and_then(Result::ok);
        (first, lines)
    });
    let (first, lines) = tokio::time::timeout(WAIT, ready)
        .await
        .expect("listener ready")
        .unwrap();
    assert_eq!(first.as_deref(), Some("READY"), "listener's first line");

    // Five robots on a pentagon of radius 0.35 m: the cycle is in range.
    let robots: Vec<(AgentId, Pose)> = ids
        .iter()
        .enumerate()
        .map(|(k, &id)| {
            let t = std::f64::consts::TAU * k as f64 / 5.0;
            (id, Pose::new(0.35 * t.cos(), 0.35 * t.sin(), 0.0))
        })
        .collect();
    let config = WorldConfig::single_integrator(Arena::centered(3.2, 2.0), 0.2)
        .with_radio_range(0.5)
        .with_dt(0.05);
    let world = World::new(config, &robots).unwrap();
    let hold: Arc<dyn Behavior> = Arc::new(Hold::new(Graph::cycle(&ids), 4.0));
    let plan = Arc::new(Plan::new(ids.clone(), vec![hold]).unwrap());
    let brain = BrainConfig::new(BarrierParams::default(), ConsensusRule::MinPlus { n: 5 });

    let mut hosts = Vec::new();
    for &id in &ids {
        let session = open_session(&NetConfig::loopback_connecting_to(&endpoint))
            .await
            .unwrap();
        // Wait until this session knows the listener (and so its subscriber).
        let tokens = session
            .liveliness()
            .declare_subscriber(keys.alive_of_role(Role::Viz))
            .history(true)
            .await
            .unwrap();
        tokio::time::timeout(WAIT, tokens.recv_async())
            .await
            .unwrap_or_else(|_| panic!("{id}'s session never saw the listener"))
            .unwrap();
        let host = AgentHost::start(
            session,
            HostConfig::new(keys.clone()),
            plan.clone(),
            brain.clone(),
            &[id],
        )
        .await
        .unwrap();
        hosts.push(host);
    }
    for h in &hosts {
        assert!(h.wait_for_peers(&ids, WAIT).await, "agents see each other");
    }
    let node = WorldNode::new(world, keys.clone(), world_session, NodeOptions::lockstep());
    let stop = node.stop_handle();
    let world_task = tokio::spawn(async move { node.run(Some(400)).await });
    for h in &hosts {
        let outcome = h.run_until_finished(Duration::from_secs(60)).await;
        assert!(outcome.report().all_finished(), "{outcome:?}");
    }
    stop.stop();
    world_task.await.unwrap().unwrap();

    let out = tokio::task::spawn_blocking(move || {
        let rest: Vec<String> = lines.map_while(Result::ok).collect();
        let status = child.wait().unwrap();
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        (rest, status, err)
    })
    .await
    .unwrap();
    let (rest, status, err) = out;
    assert!(status.success(), "listener failed: {err}");
    let summary = rest
        .iter()
        .find(|l| l.starts_with("SUMMARY "))
        .unwrap_or_else(|| panic!("no summary line in {rest:?} (stderr: {err})"));
    assert!(summary.contains("agents=1,2,3,4,5"), "{summary}");
    assert!(summary.contains("undecodable=0"), "{summary}");
    let states: usize = summary
        .split_whitespace()
        .find_map(|w| w.strip_prefix("states="))
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(states >= 250, "{summary}");
    for h in hosts {
        h.shutdown().await;
    }
}
