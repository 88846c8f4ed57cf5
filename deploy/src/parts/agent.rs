//! `baton agent`: one Zenoh session hosting some of a scenario's agents.
//!
//! `--id N` (repeatable) or `--ids A..B` (A inclusive, B exclusive: `0..5`
//! is agents 0 to 4; `A..=B` includes B) pick the agents; ids the scenario
//! does not have are rejected before anything runs. The host connects to
//! `--connect` (the world's endpoint), listens on `--listen` (default
//! `tcp/127.0.0.1:0`: other agents reach it through gossip), waits to see
//! every agent of the scenario, declares its ready tokens and then steps
//! its agents on every world tick until the world stops (its token
//! vanishes or it goes silent for 5 s). Exit 0 if all its agents finished
//! the plan by then, 1 otherwise.

use super::{HOST_WAIT_DEADLINE, NetOpts, RadioOpts, STARTUP, ScenarioOpts, ready_key};
use agent::node::{AgentHost, HostConfig};
use clap::Args;
use mission_kit::AgentId;
use std::process::ExitCode;

#[derive(Args, Clone, Debug)]
pub struct AgentArgs {
    #[command(flatten)]
    pub scenario: ScenarioOpts,
    #[command(flatten)]
    pub net: NetOpts,
    #[command(flatten)]
    pub radio: RadioOpts,
    /// An agent to host (repeatable).
    #[arg(long, value_name = "N", required_unless_present = "ids")]
    pub id: Vec<u32>,
    /// A range of agents to host: A..B (B excluded) or A..=B.
    #[arg(long, value_name = "A..B", conflicts_with = "id")]
    pub ids: Option<String>,
}

/// Parses `A..B` (B excluded) or `A..=B` (B included).
pub fn parse_range(text: &str) -> Result<Vec<u32>, String> {
    let bad = || format!("--ids {text:?}: expected A..B (B excluded) or A..=B");
    let (a, b, inclusive) = match text.split_once("..=") {
        Some((a, b)) => (a, b, true),
        None => {
            let (a, b) = text.split_once("..").ok_or_else(bad)?;
            (a, b, false)
        }
    };
    let a: u32 = a.trim().parse().map_err(|_| bad())?;
    let b: u32 = b.trim().parse().map_err(|_| bad())?;
    let ids: Vec<u32> = if inclusive {
        (a..=b).collect()
    } else {
        (a..b).collect()
    };
    if ids.is_empty() {
        return Err(format!("--ids {text:?} is empty"));
    }
    Ok(ids)
}

/// Runs `baton agent`; returns the process's exit code.
pub fn main(args: AgentArgs) -> ExitCode {
    super::block_on_part("agent", run(args))
}

async fn run(args: AgentArgs) -> Result<(), (u8, String)> {
    let setup = |e: String| (2u8, e);
    let (scenario, keys) = args.scenario.build().map_err(setup)?;
    let wanted = match &args.ids {
        Some(range) => parse_range(range).map_err(setup)?,
        None => args.id.clone(),
    };
    let all: Vec<AgentId> = scenario.start.iter().map(|(id, _)| *id).collect();
    let mut mine = Vec::new();
    for n in wanted {
        let id = AgentId(n);
        if !all.contains(&id) {
            let known: Vec<String> = all.iter().map(|i| i.0.to_string()).collect();
            return Err(setup(format!(
                "scenario {} has no agent {n} (its agents: {})",
                scenario.name,
                known.join(", ")
            )));
        }
        if mine.contains(&id) {
            return Err(setup(format!("agent {n} is given twice")));
        }
        mine.push(id);
    }
    let listen = if args.net.listen.is_empty() {
        vec!["tcp/127.0.0.1:0".to_string()]
    } else {
        args.net.listen.clone()
    };
    let session = net::open_session(&args.net.to_net(listen))
        .await
        .map_err(|e| setup(e.to_string()))?;
    let mut config = HostConfig::new(keys.clone());
    config.wait_deadline = HOST_WAIT_DEADLINE;
    config.radio = args.radio.to_config(args.scenario.seed).map_err(setup)?;
    let host = AgentHost::start(
        session.clone(),
        config,
        scenario.plan.clone(),
        scenario.config.clone(),
        &mine,
    )
    .await
    .map_err(|e| setup(e.to_string()))?;
    let names: Vec<String> = mine.iter().map(|i| i.0.to_string()).collect();
    let names = names.join(", ");
    if !host.wait_for_peers(&all, STARTUP).await {
        eprintln!(
            "baton agent: agents {names}: not every agent seen within {} s; going on",
            STARTUP.as_secs()
        );
    }
    let mut ready = Vec::new();
    for id in &mine {
        let token = (session.liveliness().declare_token(ready_key(&keys, id.0)))
            .await
            .map_err(|e| setup(format!("declaring the ready token: {e}")))?;
        ready.push(token);
    }
    // The world's first tick, then its end.
    let started = tokio::select! {
        r = host.wait_for(STARTUP, |r| r.last_tick.is_some() || r.world_stopped) => r,
        _ = tokio::signal::ctrl_c() => None,
    };
    let outcome = match started {
        None => Err((
            1,
            format!(
                "agents {names}: no world tick within {} s",
                STARTUP.as_secs()
            ),
        )),
        Some(_) => {
            let mut rx = host.watch();
            let mut said = 0;
            loop {
                let report = rx.borrow_and_update().clone();
                for (by, lost) in &report.lost_neighbors[said..] {
                    eprintln!(
                        "baton agent: agent {}: neighbour {} lost (liveliness token gone); \
                         it is no longer waited for",
                        by.0, lost.0
                    );
                }
                said = report.lost_neighbors.len();
                if report.world_stopped {
                    break Ok(());
                }
                tokio::select! {
                    changed = rx.changed() => if changed.is_err() { break Ok(()) },
                    _ = tokio::signal::ctrl_c() => {
                        break Err((1, format!("agents {names}: interrupted")))
                    }
                }
            }
        }
    };
    for token in ready {
        let _ = token.undeclare().await;
    }
    let report = host.shutdown().await;
    let _ = session.close().await;
    outcome?;
    let unfinished: Vec<String> = (report.agents.iter())
        .filter(|(_, a)| !a.finished)
        .map(|(id, a)| format!("{} (phase {:?})", id.0, a.phase))
        .collect();
    if unfinished.is_empty() {
        super::say(&format!("agents {names} finished; the world stopped"));
        Ok(())
    } else {
        Err((
            1,
            format!(
                "the world stopped before agents {} finished the plan",
                unfinished.join(", ")
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::parse_range;

    #[test]
    fn ranges_exclude_or_include_the_end() {
        assert_eq!(parse_range("0..3").unwrap(), vec![0, 1, 2]);
        assert_eq!(parse_range("2..=3").unwrap(), vec![2, 3]);
        assert!(parse_range("3..3").is_err());
        assert!(parse_range("a..3").is_err());
    }
}
