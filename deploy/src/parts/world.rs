//! `baton world`: the world node of a scenario, alone in its process.
//!
//! It builds the scenario's world ([`crate::swarm::world_of`]), opens a
//! session listening on `--listen` (default: a free `tcp/127.0.0.1` port,
//! printed first as `listening on <endpoint>`), waits until every robot's
//! agent is ready (see the [parent module](super)) and, with
//! `--wait-for-viz N`, until N `baton viz` bridges are ready (their
//! `baton/S/ready/viz/<id>` tokens, [`super::viz`]), and runs the
//! [`WorldNode`] in lockstep (default) or real time. It keeps the run's
//! books like `baton run` (team phase events on stdout, a summary at the
//! end), prints `tick <n> (t = <s> s)` every 100 ticks, and stops when
//! every agent is past its plan, at `--max-time`, when every agent is gone,
//! or on Ctrl-C.

use super::{NetOpts, STARTUP, ScenarioOpts, WORLD_DEADLINE, all_ready, listen_or_free, say};
use crate::collect::Collector;
use crate::swarm::world_of;
use clap::Args;
use mission_kit::AgentId;
use mission_kit::wire::Role;
use std::collections::BTreeSet;
use std::process::ExitCode;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use world::{NodeOptions, TickReport, WorldNode, WorldRunSummary};
use zenoh::sample::SampleKind;

/// How long, after the world stopped, to wait for messages in flight.
const DRAIN: Duration = Duration::from_secs(2);

#[derive(Args, Clone, Debug)]
pub struct WorldArgs {
    #[command(flatten)]
    pub scenario: ScenarioOpts,
    #[command(flatten)]
    pub net: NetOpts,
    /// Step when every live agent answered (the default).
    #[arg(long, conflicts_with = "realtime")]
    pub lockstep: bool,
    /// Step every dt of wall time with the latest commands.
    #[arg(long)]
    pub realtime: bool,
    /// Stop after this much simulated time (default: the scenario's).
    #[arg(long, value_name = "SECONDS")]
    pub max_time: Option<f64>,
    /// Before the first tick, also wait for this many `baton viz` bridges
    /// to be ready (so they record the whole run).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub wait_for_viz: usize,
}

enum Input {
    Tick(TickReport),
    State(Vec<u8>),
    Telemetry(Vec<u8>),
    /// An agent's liveliness token (true) or ready token (false) changed.
    Token {
        id: AgentId,
        ready: bool,
        up: bool,
    },
    /// A `baton viz` bridge's ready token changed.
    VizReady {
        id: u32,
        up: bool,
    },
}

fn id_of(key: &str) -> Option<AgentId> {
    key.rsplit('/').next()?.parse().ok().map(AgentId)
}

/// Runs `baton world`; returns the process's exit code.
pub fn main(args: WorldArgs) -> ExitCode {
    super::block_on_part("world", run(args))
}

async fn run(args: WorldArgs) -> Result<(), (u8, String)> {
    let setup = |e: String| (2u8, e);
    let (scenario, keys) = args.scenario.build().map_err(setup)?;
    let dt = scenario.dt;
    let max_time = args.max_time.unwrap_or(scenario.max_time);
    if !max_time.is_finite() || max_time <= 0.0 {
        return Err(setup(format!("--max-time {max_time}: must be > 0")));
    }
    let max_ticks = (max_time / dt).ceil() as u64;
    let ids: BTreeSet<AgentId> = scenario.start.iter().map(|(id, _)| *id).collect();
    let world = world_of(&scenario, dt).map_err(|e| setup(e.to_string()))?;
    let (listen, chosen) = listen_or_free(args.net.listen.clone()).map_err(setup)?;
    let session = net::open_session(&args.net.to_net(listen))
        .await
        .map_err(|e| setup(e.to_string()))?;
    if let Some(ep) = chosen {
        say(&format!("listening on {ep}"));
    }
    let (tx, mut rx) = mpsc::unbounded_channel();
    let zerr = |what: &'static str| move |e: zenoh::Error| (2u8, format!("{what}: {e}"));
    let t = tx.clone();
    let _states = (session.declare_subscriber(keys.all_agent_states()))
        .callback(move |s| {
            let _ = t.send(Input::State(s.payload().to_bytes().into_owned()));
        })
        .await
        .map_err(zerr("subscribing to agent states"))?;
    let t = tx.clone();
    let _telemetry = (session.declare_subscriber(keys.all_agent_telemetry()))
        .callback(move |s| {
            let _ = t.send(Input::Telemetry(s.payload().to_bytes().into_owned()));
        })
        .await
        .map_err(zerr("subscribing to telemetry"))?;
    let mut token_subs = Vec::new();
    for (key, ready) in [
        (keys.alive_of_role(Role::Agent), false),
        (all_ready(&keys), true),
    ] {
        let t = tx.clone();
        token_subs.push(
            (session.liveliness().declare_subscriber(&key))
                .history(true)
                .callback(move |s| {
                    if let Some(id) = id_of(s.key_expr().as_str()) {
                        let up = s.kind() == SampleKind::Put;
                        let _ = t.send(Input::Token { id, ready, up });
                    }
                })
                .await
                .map_err(zerr("subscribing to liveliness"))?,
        );
    }

    let t = tx.clone();
    token_subs.push(
        (session
            .liveliness()
            .declare_subscriber(super::viz::all_ready(&keys)))
        .history(true)
        .callback(move |s| {
            if let Some(id) = id_of(s.key_expr().as_str()) {
                let up = s.kind() == SampleKind::Put;
                let _ = t.send(Input::VizReady { id: id.0, up });
            }
        })
        .await
        .map_err(zerr("subscribing to liveliness"))?,
    );

    // Startup: wait until every robot's agent (and --wait-for-viz
    // bridges) is ready.
    let mut alive = BTreeSet::new();
    let mut ready = BTreeSet::new();
    let mut viz_ready = BTreeSet::new();
    let until = tokio::time::Instant::now() + STARTUP;
    while !ids.is_subset(&ready) || viz_ready.len() < args.wait_for_viz {
        tokio::select! {
            input = rx.recv() => match input {
                Some(Input::Token { id, ready: r, up }) => {
                    let set = if r { &mut ready } else { &mut alive };
                    if up { set.insert(id); } else { set.remove(&id); }
                }
                Some(Input::VizReady { id, up }) => {
                    if up { viz_ready.insert(id); } else { viz_ready.remove(&id); }
                }
                Some(_) => {}
                None => break,
            },
            _ = tokio::time::sleep_until(until) => {
                let missing: Vec<String> =
                    ids.difference(&ready).map(|id| id.0.to_string()).collect();
                eprintln!(
                    "baton world: agents [{}] and {} of {} viz bridges not ready after {} s; starting without waiting for them",
                    missing.join(", "),
                    args.wait_for_viz.saturating_sub(viz_ready.len()),
                    args.wait_for_viz,
                    STARTUP.as_secs()
                );
                break;
            }
            _ = tokio::signal::ctrl_c() => return Err((1, "interrupted before the start".into())),
        }
    }

    let mut options = NodeOptions::lockstep()
        .with_startup_timeout(Duration::from_secs(5))
        .with_deadline(WORLD_DEADLINE);
    if args.realtime {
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
                    match done {
                        Ok(Ok(s)) => summary = Some(s),
                        Ok(Err(e)) => world_error = Some(e.to_string()),
                        Err(e) => world_error = Some(e.to_string()),
                    }
                    continue;
                }
                _ = tokio::signal::ctrl_c(), if !interrupted => {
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
            Input::State(b) => books.state(&b),
            Input::Telemetry(b) => books.telemetry(&b),
            Input::Token {
                id,
                ready: false,
                up,
            } => {
                if up {
                    alive.insert(id);
                } else if alive.remove(&id) && alive.is_empty() && !stop.is_stopped() {
                    everyone_left = true;
                    stop.stop();
                }
            }
            Input::Token { .. } | Input::VizReady { .. } => {}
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
        match world_task.await {
            Ok(Ok(s)) => summary = Some(s),
            Ok(Err(e)) => world_error = Some(e.to_string()),
            Err(e) => world_error = Some(e.to_string()),
        }
    }
    for sub in token_subs {
        let _ = sub.undeclare().await;
    }
    if let Some(e) = world_error {
        let _ = session.close().await;
        return Err((2, format!("the world node failed: {e}")));
    }
    let summary = summary.expect("the world ended with a summary");
    let mut report = books.finish(dt, wall.elapsed().as_secs_f64(), &Default::default());
    report.transport = if args.realtime {
        "zenoh-realtime (world process)"
    } else {
        "zenoh-lockstep (world process)"
    }
    .to_string();
    say(&report.summary());
    let lost: Vec<String> = (summary.lost.iter())
        .map(|l| format!("{} (tick {})", l.id.0, l.tick))
        .collect();
    if !lost.is_empty() {
        say(&format!("agents lost: {}", lost.join(", ")));
    }
    let _ = session.close().await;
    if report.finished {
        Ok(())
    } else if interrupted {
        Err((1, format!("interrupted at tick {}", summary.ticks)))
    } else if everyone_left {
        Err((
            1,
            format!(
                "every agent left before the plan finished (tick {})",
                summary.ticks
            ),
        ))
    } else {
        Err((
            1,
            format!("the run did not finish within --max-time {max_time} s"),
        ))
    }
}
