//! The viz part (`baton viz`): the Rerun bridge in a process of its own,
//! joining a swarm that runs elsewhere.
//!
//! It opens its session (a client of the world or router it connects to,
//! unless it listens), takes the world's plan or checks its own against it
//! ([`super::join::join`]), builds the scenario's scene, starts the bridge (subscribers, then
//! `baton/S/alive/viz/<id>`) and says `recording to <target>`. Once it has
//! heard the world (the world part's `baton/S/ready/world/0`, declared
//! while it waits for its parts, or the node's `alive/world/0`) and the
//! liveliness of every agent it declares `baton/S/ready/viz/<id>` and says
//! `ready`: the world part's
//! `wait_for_viz` N waits for N such tokens before its first tick, so a
//! bridge started first records the whole run. It stops once the world's
//! token went (the run ended) and every agent's after it, or a few seconds
//! after the world's (the agents' last states travel on other links than
//! the world's token), or when interrupted; then it flushes the recording
//! and says the bridge's counters and how to open the file.

use super::join::Joining;
use super::{Interrupt, PartError, STARTUP, Say};
use crate::recording::{Recorder, default_target, how_to_open, scene_of};
use mission_kit::AgentId;
use net::NetConfig;
use std::collections::BTreeSet;
use tokio::sync::mpsc;
use viz::{BridgeOptions, Target};
use wire::{Role, Topic};
use zenoh::sample::SampleKind;

/// How long the bridge keeps recording after the world's node went, at
/// most, for the agents' last messages.
const AFTER_THE_WORLD: std::time::Duration = std::time::Duration::from_secs(5);

/// What the viz part runs.
#[derive(Clone, Debug)]
pub struct VizPart {
    /// The plan it was given, if any, and the swarm.
    pub joining: Joining,
    /// Its session ([`super::default_listen`] when it names no endpoint).
    pub net: NetConfig,
    /// Where to record (default: `<scenario>.rrd`).
    pub target: Option<Target>,
    /// This bridge's id in its tokens (several bridges may record a swarm).
    pub viz_id: u32,
}

/// Runs the viz part until the world's token goes or `interrupt` fires.
pub async fn run(part: VizPart, say: Say<'_>, mut interrupt: Interrupt) -> Result<(), PartError> {
    let VizPart {
        joining,
        mut net,
        target,
        viz_id,
    } = part;
    let setup = PartError::Setup;
    net.listen = super::default_listen(&net);
    let session = net::open_session(&net)
        .await
        .map_err(|e| setup(e.to_string()))?;
    let (scenario, keys) =
        match super::join::join(&session, joining, &format!("viz {viz_id}"), say).await {
            Ok(j) => j,
            Err(e) => {
                let _ = session.close().await;
                return Err(e);
            }
        };
    let target = target.unwrap_or_else(|| default_target(&scenario.name));
    let options = BridgeOptions {
        id: viz_id,
        ..BridgeOptions::default()
    };
    let shown = target.to_string();
    let recorder = Recorder::start(&session, &keys, scene_of(&scenario), target, options)
        .await
        .map_err(setup)?;

    // Whom we hear: the world's and the agents' tokens (alive, and the
    // world part's ready token, declared while it waits for its parts).
    let (tx, mut rx) = mpsc::unbounded_channel();
    let parse_keys = keys.clone();
    let tokens = (session.liveliness().declare_subscriber(keys.everything()))
        .history(true)
        .callback(move |s| {
            let up = s.kind() == SampleKind::Put;
            if let Some(topic) = parse_keys.parse(s.key_expr().as_str()) {
                let _ = tx.send((topic, up));
            }
        })
        .await
        .map_err(|e| setup(format!("subscribing to liveliness: {e}")))?;
    say(&format!("recording to {shown}"));

    let robots: BTreeSet<AgentId> = scenario.start.iter().map(|(id, _)| *id).collect();
    let mut agents = BTreeSet::new();
    // The world's node is alive (its token going means the run ended), and
    // the world was heard at all (its part's ready token, or the node's).
    let mut world_seen = false;
    let mut world_heard = false;
    // When the world's node went: the agents' last states may still be on
    // their way (on other links than the world's), so the bridge records
    // until every agent's token is gone too, or AFTER_THE_WORLD passed.
    let mut world_gone: Option<tokio::time::Instant> = None;
    let mut ready = None;
    let until = tokio::time::Instant::now() + STARTUP;
    let outcome = loop {
        tokio::select! {
            t = rx.recv() => match t {
                Some((Topic::Alive(Role::World, _), up)) => {
                    if up {
                        world_seen = true;
                        world_heard = true;
                        world_gone = None;
                    } else if world_seen {
                        world_gone = Some(tokio::time::Instant::now() + AFTER_THE_WORLD);
                    }
                }
                Some((Topic::Ready(Role::World, _), true)) => world_heard = true,
                Some((Topic::Alive(Role::Agent, id), up)) => {
                    if up { agents.insert(AgentId(id)); } else { agents.remove(&AgentId(id)); }
                }
                Some(_) => {}
                None => break Ok(()),
            },
            _ = tokio::time::sleep_until(until), if !world_heard => {
                break Err(PartError::Unfinished(format!("no world of swarm {} heard within {} s", keys.swarm(), STARTUP.as_secs())));
            }
            _ = tokio::time::sleep_until(world_gone.unwrap_or(until)), if world_gone.is_some() => {
                break Ok(());
            }
            _ = interrupt.wait() => break Err(PartError::Unfinished("interrupted".to_string())),
        }
        if world_gone.is_some() && agents.is_empty() {
            // Every agent's last messages came before its token went (one
            // link, in order): the recording is complete.
            break Ok(());
        }
        if ready.is_none() && world_heard && robots.is_subset(&agents) {
            let token = (session
                .liveliness()
                .declare_token(keys.ready(Role::Viz, viz_id)))
            .await
            .map_err(|e| setup(format!("declaring the ready token: {e}")))?;
            ready = Some(token);
            say("ready");
        }
    };
    let _ = tokens.undeclare().await;
    if let Some(token) = ready {
        let _ = token.undeclare().await;
    }
    let (report, target) = recorder.finish().await;
    let _ = session.close().await;
    say(&report.line());
    if let Some(e) = &report.flush_error {
        return Err(PartError::Unfinished(format!(
            "flushing the recording failed: {e}"
        )));
    }
    say(&how_to_open(&target));
    outcome
}
