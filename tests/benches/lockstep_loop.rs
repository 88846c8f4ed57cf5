//! The lockstep loop over Zenoh, measured: a real
//! world node and agent hosts on 127.0.0.1, each host with its own session.
//! One loop = the world publishes tick t → every agent hears it and its
//! linked neighbours' states of t−1, steps its brain (QP and consensus) and
//! answers → the world has every command of t, steps physics and publishes
//! t+1. Reported: p50, p99 and max of the time between consecutive ticks
//! (the world's `on_tick` hook, wall clock), after 20 warm-up ticks.
//!
//! N = 5 and 8: one host (one session) per agent. N = 64: 8 hosts of 8
//! agents (`--ids`-style sharding). Robots stand on a grid 0.4 m apart
//! with Δ = 0.5 m (4-neighbour links) and run a long Hold on that grid
//! graph, so every tick carries real rows and consensus.
//!
//! What secure mode costs (docs/security.md), at N = 5 and 8 in one run:
//! the open swarm (TCP, peers of each other), the same through a router
//! (TCP, everyone its client: the hop secure mode adds), and secure (a
//! router, QUIC with mutual TLS, access control by certificate), with the
//! ratios of their p50 and p99 to the open swarm's.
//!
//! Run: `cargo bench --workspace --bench lockstep_loop` (the workspace's
//! features: `-p baton-tests` alone leaves the agent's `node` off).

use agent::consensus::ConsensusRule;
use agent::node::{AgentHost, HostConfig};
use agent::{BarrierParams, BrainConfig};
use behaviors::Hold;
use mission_kit::{AgentId, Behavior, Graph, Plan, Pose};
use net::secure::{Identity, Secure, certs};
use net::{NetConfig, free_loopback_endpoint_for, open_session, scheme_of};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use wire::Keys;
use world::node::{NodeOptions, WorldNode};
use world::{Arena, World, WorldConfig};

const TICKS: u64 = 320;
const WARM_UP: usize = 20;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// How the sessions link.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Topology {
    /// TCP; agents connect to the world and gossip makes them peers.
    Open,
    /// TCP; a router session, the world and every host its clients.
    Router,
    /// QUIC with mutual TLS and access control; a router as the hub.
    Secure,
}

impl Topology {
    fn name(self) -> &'static str {
        match self {
            Topology::Open => "open (tcp peers)",
            Topology::Router => "open via a router (tcp)",
            Topology::Secure => "secure (quic mTLS + ACL, router)",
        }
    }
}

async fn measure(n: usize, per_host: usize, topology: Topology, certs: &Path) -> Vec<f64> {
    let ids: Vec<AgentId> = (1..=n as u32).map(AgentId).collect();
    let side = (n as f64).sqrt().ceil() as usize;
    let robots: Vec<(AgentId, Pose)> = ids
        .iter()
        .enumerate()
        .map(|(k, &id)| {
            let (r, c) = (k / side, k % side);
            (
                id,
                Pose::new(
                    0.4 * c as f64 - 0.2 * side as f64,
                    0.4 * r as f64 - 0.2 * side as f64,
                    0.0,
                ),
            )
        })
        .collect();
    let mut graph = Graph::empty(ids.iter().copied());
    for (a, pa) in &robots {
        for (b, pb) in &robots {
            if a < b && (pa.position - pb.position).norm() < 0.45 {
                graph.add_pair(*a, *b);
            }
        }
    }
    let arena = Arena::centered(0.4 * side as f64 + 2.0, 0.4 * side as f64 + 2.0);
    let config = WorldConfig::single_integrator(arena, 0.2)
        .with_radio_range(0.5)
        .with_dt(0.05);
    let world = World::new(config, &robots).unwrap();
    let hold: Arc<dyn Behavior> = Arc::new(Hold::new(graph, 1e6));
    let plan = Arc::new(Plan::new(ids.clone(), vec![hold]).unwrap());
    let brain = BrainConfig::new(
        BarrierParams::default(),
        ConsensusRule::MinPlus { n: n as u32 },
    );
    let keys = Keys::new(&format!("bench-{n}-{topology:?}")).unwrap();
    let secure = |who| (topology == Topology::Secure).then(|| Secure::new(certs, who));
    let endpoint = free_loopback_endpoint_for(scheme_of(topology == Topology::Secure)).unwrap();
    let client = |who| NetConfig::client_of(&endpoint).with_secure(secure(who));
    let router = match topology {
        Topology::Open => None,
        _ => Some(
            open_session(
                &NetConfig::router(vec![endpoint.clone()]).with_secure(secure(Identity::Router)),
            )
            .await
            .unwrap(),
        ),
    };
    let world_net = match topology {
        Topology::Open => NetConfig::listening_on(&endpoint),
        _ => client(Identity::World),
    };
    let world_session = open_session(&world_net).await.unwrap();
    let mut hosts = Vec::new();
    for chunk in ids.chunks(per_host) {
        let net = match topology {
            Topology::Open => NetConfig::loopback_connecting_to(&endpoint),
            _ => client(Identity::Agent(chunk[0])),
        };
        let session = open_session(&net).await.unwrap();
        hosts.push(
            AgentHost::start(
                session,
                HostConfig::new(keys.clone()),
                plan.clone(),
                brain.clone(),
                chunk,
            )
            .await
            .unwrap(),
        );
    }
    for h in &hosts {
        assert!(h.wait_for_peers(&ids, Duration::from_secs(30)).await);
    }
    let mut node = WorldNode::new(world, keys, world_session, NodeOptions::lockstep());
    let stamps = Arc::new(Mutex::new(Vec::with_capacity(TICKS as usize + 1)));
    let sink = stamps.clone();
    node.on_tick(move |_| sink.lock().unwrap().push(Instant::now()));
    let summary = node.run(Some(TICKS)).await.unwrap();
    assert_eq!(
        summary.deadline_steps, 0,
        "N={n}: some tick waited for its deadline"
    );
    for h in hosts {
        h.shutdown().await;
    }
    if let Some(r) = router {
        let _ = r.close().await;
    }
    let stamps = stamps.lock().unwrap();
    let mut gaps: Vec<f64> = stamps
        .windows(2)
        .skip(WARM_UP)
        .map(|w| (w[1] - w[0]).as_secs_f64() * 1e3)
        .collect();
    gaps.sort_by(f64::total_cmp);
    gaps
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing
    // useful: in both cases run the whole measurement.
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    let certs = std::env::temp_dir().join(format!("baton-bench-certs-{}", std::process::id()));
    let ids: Vec<AgentId> = (1..=8).map(AgentId).collect();
    certs::issue(&certs, &ids, false).unwrap();
    println!("lockstep loop over Zenoh on 127.0.0.1 ({TICKS} ticks, first {WARM_UP} dropped)");
    let line = |n: usize, hosts: usize, topology: Topology, gaps: &[f64]| {
        println!(
            "N = {n:>2} ({hosts} hosts), {}: p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms, {:.0} ticks/s",
            topology.name(),
            percentile(gaps, 0.50),
            percentile(gaps, 0.99),
            gaps.last().copied().unwrap_or(0.0),
            1e3 / percentile(gaps, 0.50)
        );
    };
    for n in [5, 8] {
        let mut open = None;
        for topology in [Topology::Open, Topology::Router, Topology::Secure] {
            let gaps = rt.block_on(measure(n, 1, topology, &certs));
            line(n, n, topology, &gaps);
            let (p50, p99) = (percentile(&gaps, 0.50), percentile(&gaps, 0.99));
            match open {
                None => open = Some((p50, p99)),
                Some((o50, o99)) => println!(
                    "        {} / open: p50 {:.2}x, p99 {:.2}x",
                    topology.name(),
                    p50 / o50,
                    p99 / o99
                ),
            }
        }
    }
    let gaps = rt.block_on(measure(64, 8, Topology::Open, &certs));
    line(64, 8, Topology::Open, &gaps);
    let _ = std::fs::remove_dir_all(&certs);
}
