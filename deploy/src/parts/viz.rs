//! `baton viz`: the Rerun bridge in a process of its own, joining a swarm
//! that runs elsewhere (DESIGN §7, §8).
//!
//! It opens a session from `--connect`/`--listen`/`--zenoh-config`
//! (listening on `tcp/127.0.0.1:0` by default, so agents reach it through
//! gossip), builds the scenario's scene (same name and seed as the other
//! parts), starts the bridge (subscribers, then `baton/S/alive/viz/<id>`)
//! and prints `recording to <target>`. Once it has heard the liveliness
//! of the world and of every agent it declares `baton/S/ready/viz/<id>`
//! and prints `ready`: `baton world --wait-for-viz N` waits for N such
//! tokens before its first tick, so a bridge started first records the
//! whole run. It stops when the world's token goes away (the run ended),
//! or on Ctrl-C; then it flushes the recording and prints the bridge's
//! counters and how to open the file.

use super::{NetOpts, STARTUP, ScenarioOpts, say};
use crate::recording::{Recorder, how_to_open, scene_of};
use clap::Args;
use mission_kit::AgentId;
use mission_kit::wire::{Role, Topic};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::ExitCode;
use tokio::sync::mpsc;
use viz::{BridgeOptions, Target};
use zenoh::sample::SampleKind;

#[derive(Args, Clone, Debug)]
pub struct VizArgs {
    #[command(flatten)]
    pub scenario: ScenarioOpts,
    #[command(flatten)]
    pub net: NetOpts,
    /// Save the recording to this file (default: <scenario>.rrd).
    #[arg(long, value_name = "FILE.rrd", group = "recording")]
    pub save: Option<PathBuf>,
    /// Start a Rerun viewer and stream to it (`rerun` on the PATH).
    #[arg(long, group = "recording")]
    pub spawn: bool,
    /// Stream to a running Rerun viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL", group = "recording")]
    pub viewer: Option<String>,
    /// This bridge's id in its tokens (several bridges may record a swarm).
    #[arg(long, default_value_t = 0)]
    pub viz_id: u32,
}

/// `baton/<swarm>/ready/viz/<id>`: the bridge hears the world and every agent.
pub fn ready_key(keys: &mission_kit::wire::Keys, id: u32) -> String {
    format!("baton/{}/ready/viz/{id}", keys.swarm())
}

/// `baton/<swarm>/ready/viz/*`
pub fn all_ready(keys: &mission_kit::wire::Keys) -> String {
    format!("baton/{}/ready/viz/*", keys.swarm())
}

/// Runs `baton viz`; returns the process's exit code.
pub fn main(args: VizArgs) -> ExitCode {
    super::block_on_part("viz", run(args))
}

async fn run(args: VizArgs) -> Result<(), (u8, String)> {
    let setup = |e: String| (2u8, e);
    let (scenario, keys) = args.scenario.build().map_err(setup)?;
    let target = if args.spawn {
        Target::Spawn
    } else if let Some(url) = &args.viewer {
        Target::Connect(url.clone())
    } else {
        let default = PathBuf::from(format!("{}.rrd", scenario.name));
        Target::Save(args.save.clone().unwrap_or(default))
    };
    let listen = if args.net.listen.is_empty() {
        vec!["tcp/127.0.0.1:0".to_string()]
    } else {
        args.net.listen.clone()
    };
    let session = net::open_session(&args.net.to_net(listen))
        .await
        .map_err(|e| setup(e.to_string()))?;
    let options = BridgeOptions {
        id: args.viz_id,
        ..BridgeOptions::default()
    };
    let shown = target.to_string();
    let recorder = Recorder::start(&session, &keys, scene_of(&scenario), target, options)
        .await
        .map_err(setup)?;

    // Whom we hear: the world's and the agents' liveliness tokens.
    let (tx, mut rx) = mpsc::unbounded_channel();
    let parse_keys = keys.clone();
    let tokens = (session.liveliness().declare_subscriber(keys.all_alive()))
        .history(true)
        .callback(move |s| {
            let up = s.kind() == SampleKind::Put;
            if let Some(Topic::Alive(role, id)) = parse_keys.parse(s.key_expr().as_str()) {
                let _ = tx.send((role, id, up));
            }
        })
        .await
        .map_err(|e| setup(format!("subscribing to liveliness: {e}")))?;
    say(&format!("recording to {shown}"));

    let robots: BTreeSet<AgentId> = scenario.start.iter().map(|(id, _)| *id).collect();
    let mut agents = BTreeSet::new();
    let mut world_seen = false;
    let mut ready = None;
    let until = tokio::time::Instant::now() + STARTUP;
    let outcome = loop {
        tokio::select! {
            t = rx.recv() => match t {
                Some((Role::World, _, up)) => {
                    if up {
                        world_seen = true;
                    } else if world_seen {
                        break Ok(());
                    }
                }
                Some((Role::Agent, id, up)) => {
                    if up { agents.insert(AgentId(id)); } else { agents.remove(&AgentId(id)); }
                }
                Some(_) => {}
                None => break Ok(()),
            },
            _ = tokio::time::sleep_until(until), if !world_seen => {
                break Err((1, format!("no world of swarm {} heard within {} s", keys.swarm(), STARTUP.as_secs())));
            }
            _ = tokio::signal::ctrl_c() => break Err((1, "interrupted".to_string())),
        }
        if ready.is_none() && world_seen && robots.is_subset(&agents) {
            let token = (session
                .liveliness()
                .declare_token(ready_key(&keys, args.viz_id)))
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
        return Err((1, format!("flushing the recording failed: {e}")));
    }
    say(&how_to_open(&target));
    outcome
}
