//! A synthetic swarm for the bridge's tests: a "world" session and some
//! "host" sessions publish what the real nodes publish (world ticks,
//! states with relayed estimates, telemetry with Voronoi cells, phase
//! events), paced by a clock, without running any agent. Every session
//! connects to the bridge's session and waits until it sees the bridge's
//! liveliness token before publishing (declarations travel in order on a
//! link, so it then knows the bridge's subscribers).

use mission_kit::{AgentId, Pose, Vec2};
use net::{Delivery, NetConfig, free_loopback_endpoint, open_session, put_message};
use std::time::{Duration, Instant};
use viz::{Scene, Stage};
use wire::{
    AgentPose, AgentState, Event, EventKind, Keys, Mode, Phase, RelayedEstimate, Role, Telemetry,
    WorldTick,
};

/// Δ of the scene, and the (shorter) range of the fake world's links.
pub const DELTA: f64 = 0.6;
pub const LINK_RANGE: f64 = 0.4;
pub const WAIT: Duration = Duration::from_secs(20);

/// The fake swarm's sessions.
pub struct Fake {
    pub keys: Keys,
    pub ids: Vec<AgentId>,
    pub bridge_session: zenoh::Session,
    world: zenoh::Session,
    hosts: Vec<(zenoh::Session, Vec<AgentId>)>,
}

/// What the fake swarm sent.
#[derive(Debug, Default)]
pub struct Sent {
    pub ticks: u64,
    pub states: u64,
    pub telemetry: u64,
    pub events: u64,
    /// Per tick, when its last message was put.
    pub done_at: Vec<Instant>,
}

/// Where robot `i` of `n` is at tick `t`: on a circle turning slowly.
pub fn position(i: usize, n: usize, t: u64) -> Vec2 {
    let r = 0.15 * n as f64 / std::f64::consts::PI;
    let a = std::f64::consts::TAU * i as f64 / n as f64 + 0.01 * t as f64;
    Vec2::new(r * a.cos(), r * a.sin())
}

/// A scene for `n` robots: a square arena, a building, base and safe
/// zone, and a two-stage plan (cycle, then the cycle plus chords (i, i+2)).
pub fn scene(name: &str, n: usize) -> Scene {
    let ids: Vec<AgentId> = (1..=n as u32).map(AgentId).collect();
    let mut s = Scene::bare(name, &ids, DELTA);
    let half = 0.3 * n as f64 / std::f64::consts::PI + 0.5;
    s.walls = vec![viz::scene::rectangle(
        Vec2::new(-half, -half),
        Vec2::new(half, half),
    )];
    s.buildings = vec![viz::Area {
        name: "b0".into(),
        outline: viz::scene::rectangle(Vec2::new(-0.1, -0.1), Vec2::new(0.1, 0.1)),
    }];
    s.base = Some(viz::Area {
        name: "base".into(),
        outline: viz::scene::rectangle(
            Vec2::new(-half, -half),
            Vec2::new(-half + 0.3, -half + 0.3),
        ),
    });
    s.safe_zone = Some(viz::Area {
        name: "safe zone".into(),
        outline: viz::scene::rectangle(Vec2::new(half - 0.3, half - 0.3), Vec2::new(half, half)),
    });
    let cycle: Vec<(AgentId, AgentId)> = (0..n).map(|i| (ids[i], ids[(i + 1) % n])).collect();
    let mut chords = cycle.clone();
    chords.extend((0..n).map(|i| (ids[i], ids[(i + 2) % n])));
    s.stages = vec![
        Stage {
            behavior: "cyclic_pursuit".into(),
            required: cycle,
        },
        Stage {
            behavior: "coverage".into(),
            required: chords,
        },
    ];
    s
}

/// The phase of robot `i` at tick `t`: assemble 0, execute 0 from tick
/// 5 + i, assemble 1 from 40 + i, execute 1 from 60 + i.
pub fn phase(i: usize, t: u64) -> Phase {
    let i = i as u64;
    match t {
        _ if t >= 60 + i => Phase::new(1, Mode::Execute),
        _ if t >= 40 + i => Phase::new(1, Mode::Assemble),
        _ if t >= 5 + i => Phase::new(0, Mode::Execute),
        _ => Phase::new(0, Mode::Assemble),
    }
}

impl Fake {
    /// The bridge's session (listening) and the publishers connected to it.
    pub async fn new(swarm: &str, n: usize, hosts: usize) -> Fake {
        let keys = Keys::new(swarm).unwrap();
        let endpoint = free_loopback_endpoint().unwrap();
        let bridge_session = open_session(&NetConfig::listening_on(&endpoint))
            .await
            .unwrap();
        let world = open_session(&NetConfig::loopback_connecting_to(&endpoint))
            .await
            .unwrap();
        let ids: Vec<AgentId> = (1..=n as u32).map(AgentId).collect();
        let mut host_sessions = Vec::new();
        for chunk in ids.chunks(n.div_ceil(hosts)) {
            let s = open_session(&NetConfig::loopback_connecting_to(&endpoint))
                .await
                .unwrap();
            host_sessions.push((s, chunk.to_vec()));
        }
        Fake {
            keys,
            ids,
            bridge_session,
            world,
            hosts: host_sessions,
        }
    }

    /// Waits until every publishing session sees the bridge's token.
    pub async fn wait_for_bridge(&self) {
        let sessions = std::iter::once(&self.world).chain(self.hosts.iter().map(|(s, _)| s));
        for s in sessions {
            let tokens = s
                .liveliness()
                .declare_subscriber(self.keys.alive(Role::Viz, 0))
                .history(true)
                .await
                .unwrap();
            tokio::time::timeout(WAIT, tokens.recv_async())
                .await
                .expect("a publisher never saw the bridge's token")
                .unwrap();
        }
    }

    /// Publishes `ticks` ticks, one every `period` (zero: as fast as the
    /// puts go).
    pub async fn publish(&self, ticks: u64, period: Duration) -> Sent {
        let n = self.ids.len();
        let mut sent = Sent::default();
        let mut clock = (!period.is_zero()).then(|| tokio::time::interval(period));
        let dt = if period.is_zero() {
            0.01
        } else {
            period.as_secs_f64()
        };
        for t in 0..ticks {
            if let Some(c) = clock.as_mut() {
                c.tick().await;
            }
            let time = t as f64 * dt;
            let poses: Vec<AgentPose> = (self.ids.iter().enumerate())
                .map(|(i, &id)| {
                    let p = position(i, n, t);
                    AgentPose {
                        id,
                        pose: Pose::new(p.x, p.y, 0.0),
                    }
                })
                .collect();
            let mut links = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if (poses[a].pose.position - poses[b].pose.position).norm() <= LINK_RANGE {
                        links.push((self.ids[a], self.ids[b]));
                    }
                }
            }
            let tick = WorldTick {
                tick: t,
                time,
                poses: poses.clone(),
                links,
                ..WorldTick::default()
            };
            put_message(&self.world, &self.keys.world_tick(), &tick, Delivery::Each)
                .await
                .unwrap();
            sent.ticks += 1;
            for (session, mine) in &self.hosts {
                for &id in mine {
                    let i = (id.0 - 1) as usize;
                    let p = poses[i].pose;
                    let ph = phase(i, t);
                    let state = AgentState {
                        id,
                        seq: t,
                        time,
                        pose: p,
                        velocity: Vec2::new(0.1, 0.05 * (i % 3) as f64),
                        phase: ph,
                        consensus: (t % 50) as f64 / 50.0,
                        relayed: (poses.iter())
                            .map(|q| RelayedEstimate {
                                id: q.id,
                                position: q.pose.position,
                                velocity: Vec2::zeros(),
                                time_measured: time,
                                hops: 1,
                            })
                            .collect(),
                        ..AgentState::default()
                    };
                    put_message(session, &self.keys.agent_state(id), &state, Delivery::Each)
                        .await
                        .unwrap();
                    sent.states += 1;
                    let c = p.position;
                    let telemetry = Telemetry {
                        id,
                        tick: t,
                        rows: 12,
                        active: vec!["input_bound".into()],
                        solve_ns: 800 + 10 * i as u64,
                        cell: Some(vec![
                            [(-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (-0.05, 0.05)]
                                .map(|(dx, dy)| c + Vec2::new(dx, dy))
                                .to_vec(),
                        ]),
                        ..Telemetry::default()
                    };
                    put_message(
                        session,
                        &self.keys.agent_telemetry(id),
                        &telemetry,
                        Delivery::Each,
                    )
                    .await
                    .unwrap();
                    sent.telemetry += 1;
                    if t > 0 && phase(i, t - 1) != ph {
                        let event = Event {
                            time,
                            agent: id,
                            kind: EventKind::PhaseEntered {
                                k: ph.k,
                                mode: ph.mode,
                                behavior: "b".into(),
                            },
                            ..Event::default()
                        };
                        put_message(session, &self.keys.events(), &event, Delivery::Event)
                            .await
                            .unwrap();
                        sent.events += 1;
                    }
                }
            }
            sent.done_at.push(Instant::now());
        }
        sent
    }

    /// A detection, a note and a garbage state payload (to be counted).
    pub async fn publish_oddities(&self, time: f64) {
        let (session, mine) = &self.hosts[0];
        let event = Event {
            time,
            agent: mine[0],
            kind: EventKind::Detection {
                what: "target".into(),
                position: Vec2::new(0.5, 0.5),
            },
            ..Event::default()
        };
        put_message(session, &self.keys.events(), &event, Delivery::Event)
            .await
            .unwrap();
        let note = Event {
            time,
            agent: mine[0],
            kind: EventKind::Note {
                text: "hello".into(),
            },
            ..Event::default()
        };
        put_message(session, &self.keys.events(), &note, Delivery::Event)
            .await
            .unwrap();
        session
            .put(self.keys.agent_state(mine[0]), vec![0xffu8, 0x00, 0x13])
            .await
            .unwrap();
    }

    pub async fn close(self) {
        for (s, _) in self.hosts {
            let _ = s.close().await;
        }
        let _ = self.world.close().await;
        let _ = self.bridge_session.close().await;
    }
}
