//! The agent part (`baton agent`): one Zenoh session hosting some of a
//! scenario's agents (in secure mode one session per agent, each with its
//! own certificate).
//!
//! The host connects where its [`NetConfig`] says (the world's or a
//! router's endpoint; a client unless it listens, see
//! [`super::default_listen`]), takes the world's plan or checks its own
//! against it ([`super::join::join`]), checks its agents against the
//! scenario ([`agents_of`]), waits to see every agent of the scenario,
//! declares its ready tokens and then steps its agents on every world tick
//! until the world stops (its token vanishes or it goes silent for 5 s).
//! `Ok` if all its agents finished the plan by then. Interrupted (Ctrl-C,
//! SIGTERM), the host leaves at once: its liveliness tokens go, and the
//! world holds its robots still (no command: zero velocity).

use super::join::Joining;
use super::{Interrupt, PartError, STARTUP, Say};
use crate::scenario::Scenario;
use crate::transport::zenoh::HOST_WAIT_DEADLINE;
use agent::node::{AgentHost, HostConfig};
use agent::radio::RadioConfig;
use mission_kit::AgentId;
use net::{Identity, NetConfig};
use std::collections::BTreeMap;
use std::sync::Arc;
use tokio::sync::Notify;
use wire::Role;

/// What the agent part runs.
#[derive(Clone, Debug)]
pub struct AgentPart {
    /// The plan it was given, if any, and the swarm.
    pub joining: Joining,
    /// Its session ([`super::default_listen`] when it names no endpoint).
    pub net: NetConfig,
    /// The hosted agents' radio (delay and loss on top of range); its seed
    /// is set to the scenario's (as in `baton run`).
    pub radio: RadioConfig,
    /// The agents to host ([`agents_of`] checks them).
    pub ids: Vec<u32>,
}

/// `wanted`, checked: every id is one of the scenario's, none twice.
pub fn agents_of(scenario: &Scenario, wanted: &[u32]) -> Result<Vec<AgentId>, PartError> {
    let all = scenario.ids();
    let mut mine = Vec::new();
    for &n in wanted {
        let id = AgentId(n);
        if !all.contains(&id) {
            let known: Vec<String> = all.iter().map(|i| i.0.to_string()).collect();
            return Err(PartError::Setup(format!(
                "scenario {} has no agent {n} (its agents: {})",
                scenario.name,
                known.join(", ")
            )));
        }
        if mine.contains(&id) {
            return Err(PartError::Setup(format!("agent {n} is given twice")));
        }
        mine.push(id);
    }
    if mine.is_empty() {
        return Err(PartError::Setup("no agent to host".into()));
    }
    Ok(mine)
}

/// Runs the agent part until the world stops or `interrupt` fires.
pub async fn run(part: AgentPart, say: Say<'_>, mut interrupt: Interrupt) -> Result<(), PartError> {
    let AgentPart {
        joining,
        mut net,
        mut radio,
        ids: wanted,
    } = part;
    net.listen = super::default_listen(&net);
    let session = net::open_session(&net)
        .await
        .map_err(|e| PartError::Setup(e.to_string()))?;
    let label = format!(
        "agents {}",
        wanted
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    );
    let joined = super::join::join(&session, joining, &label, say).await;
    let (scenario, keys) = match joined {
        Ok(j) => j,
        Err(e) => {
            let _ = session.close().await;
            return Err(e);
        }
    };
    let mine = agents_of(&scenario, &wanted)?;
    radio.seed = scenario.seed;
    let all = scenario.ids();
    let mut config = HostConfig::new(keys.clone());
    config.wait_deadline = HOST_WAIT_DEADLINE;
    config.radio = radio;
    // Open mode: one session hosts every agent. Secure mode: one session
    // per agent, each presenting its own certificate (the access control
    // lets agent K's certificate publish only agent K's keys).
    let groups: Vec<Vec<AgentId>> = if net.secure.is_some() {
        mine.iter().map(|&id| vec![id]).collect()
    } else {
        vec![mine.clone()]
    };
    let mut hosts: Vec<(AgentHost, zenoh::Session)> = Vec::new();
    for (n, group) in groups.iter().enumerate() {
        let s = if n == 0 {
            session.clone()
        } else {
            let own = NetConfig {
                secure: (net.secure.as_ref()).map(|s| s.as_part(Identity::Agent(group[0]))),
                ..net.clone()
            };
            net::open_session(&own)
                .await
                .map_err(|e| PartError::Setup(format!("agent {}: {e}", group[0].0)))?
        };
        let host = AgentHost::start(
            s.clone(),
            config.clone(),
            scenario.plan.clone(),
            scenario.config.clone(),
            group,
        )
        .await
        .map_err(|e| PartError::Setup(e.to_string()))?;
        hosts.push((host, s));
    }
    let outcome = steer(&hosts, &all, &keys, &mut interrupt).await;
    let mut finished = BTreeMap::new();
    let mut refused = net::TrustCounters::default();
    for (host, s) in hosts {
        let report = host.shutdown().await;
        let _ = s.close().await;
        refused.merge(&report.trust);
        finished.extend(
            report
                .agents
                .into_iter()
                .map(|(id, a)| (id, (a.finished, a.phase))),
        );
    }
    if refused != net::TrustCounters::default() {
        say(&format!("refused by source: {}", refused.summary()));
    }
    outcome?;
    let unfinished: Vec<String> = (finished.iter())
        .filter(|(_, (done, _))| !done)
        .map(|(id, (_, phase))| {
            let (_, label) = scenario.plan.phase_label(*phase);
            format!("{} ({label})", id.0)
        })
        .collect();
    let names = names_of(&mine);
    if unfinished.is_empty() {
        say(&format!("agents {names} finished; the world stopped"));
        Ok(())
    } else {
        Err(PartError::Unfinished(format!(
            "the world stopped before agents {} finished the plan",
            unfinished.join(", ")
        )))
    }
}

fn names_of(ids: &[AgentId]) -> String {
    let names: Vec<String> = ids.iter().map(|i| i.0.to_string()).collect();
    names.join(", ")
}

/// Declares the hosts' ready tokens once every agent of the scenario is
/// seen, then follows their reports (logging lost neighbours) until the
/// world stops or `interrupt` fires.
async fn steer(
    hosts: &[(AgentHost, zenoh::Session)],
    all: &[AgentId],
    keys: &wire::Keys,
    interrupt: &mut Interrupt,
) -> Result<(), PartError> {
    let mine: Vec<AgentId> = hosts.iter().flat_map(|(h, _)| h.ids().to_vec()).collect();
    let names = names_of(&mine);
    for (host, _) in hosts {
        if !host.wait_for_peers(all, STARTUP).await {
            tracing::warn!(
                target: "baton::agent",
                "agents {names}: not every agent seen within {} s; going on",
                STARTUP.as_secs()
            );
            break;
        }
    }
    let mut ready = Vec::new();
    for (host, s) in hosts {
        for id in host.ids() {
            let token = (s.liveliness().declare_token(keys.ready(Role::Agent, id.0)))
                .await
                .map_err(|e| PartError::Setup(format!("declaring the ready token: {e}")))?;
            ready.push(token);
        }
    }
    tracing::info!(target: "baton::agent", agents = %names, "ready");
    // Every host's report change wakes the loop below.
    let changed = Arc::new(Notify::new());
    let forwarders: Vec<_> = (hosts.iter())
        .map(|(host, _)| {
            let mut rx = host.watch();
            let changed = changed.clone();
            tokio::spawn(async move {
                while rx.changed().await.is_ok() {
                    changed.notify_one();
                }
                changed.notify_one();
            })
        })
        .collect();
    let first = &hosts[0].0;
    // The world's first tick, then its end.
    let started = tokio::select! {
        r = first.wait_for(STARTUP, |r| r.last_tick.is_some() || r.world_stopped) => r,
        _ = interrupt.wait() => None,
    };
    let outcome = match started {
        None if interrupt.is_set() => Err(PartError::Unfinished(format!(
            "agents {names}: interrupted before the first tick"
        ))),
        None => Err(PartError::Unfinished(format!(
            "agents {names}: no world tick within {} s",
            STARTUP.as_secs()
        ))),
        Some(_) => {
            let mut said = vec![0; hosts.len()];
            loop {
                let mut stopped = false;
                for ((host, _), said) in hosts.iter().zip(&mut said) {
                    let report = host.report();
                    for (by, lost) in &report.lost_neighbors[*said..] {
                        tracing::warn!(
                            target: "baton::agent",
                            agent = by.0,
                            neighbour = lost.0,
                            "agent {}: neighbour {} lost (liveliness token gone); it is no longer waited for",
                            by.0,
                            lost.0
                        );
                    }
                    *said = report.lost_neighbors.len();
                    stopped |= report.world_stopped;
                }
                if stopped {
                    break Ok(());
                }
                tokio::select! {
                    _ = changed.notified() => {}
                    _ = interrupt.wait() => {
                        break Err(PartError::Unfinished(format!("agents {names}: interrupted")))
                    }
                }
            }
        }
    };
    for f in forwarders {
        f.abort();
    }
    for token in ready {
        let _ = token.undeclare().await;
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hosted_agents_must_be_the_scenarios_once_each() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        assert_eq!(
            agents_of(&s, &[1, 3]).unwrap(),
            vec![AgentId(1), AgentId(3)]
        );
        let e = agents_of(&s, &[9]).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(
            e.to_string()
                .contains("has no agent 9 (its agents: 1, 2, 3, 4, 5)"),
            "{e}"
        );
        assert!(
            agents_of(&s, &[2, 2])
                .unwrap_err()
                .to_string()
                .contains("twice")
        );
        assert!(agents_of(&s, &[]).is_err());
    }
}
