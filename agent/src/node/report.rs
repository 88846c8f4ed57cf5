//! What a host reports while it runs: counters and per-agent progress.

use crate::consensus::Phase;
use crate::radio::RadioCounters;
use crate::safety::FilterCounters;
use mission_kit::AgentId;
use net::TrustCounters;
use std::collections::{BTreeMap, BTreeSet};
use wire::DecodeCounters;

/// One hosted agent's progress and counters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentReport {
    pub phase: Phase,
    pub finished: bool,
    /// Ticks stepped.
    pub steps: u64,
    pub last_tick: Option<u64>,
    /// Ticks stepped at the wait deadline, some linked neighbour's state
    /// of the previous tick still missing.
    pub deadline_waits: u64,
    pub radio: RadioCounters,
    pub filter: FilterCounters,
}

/// The state of a host, published when a tick, a liveliness change or a
/// timer comes or an agent steps (the counters of states heard in between
/// catch up then), and at the end.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HostReport {
    /// Every payload decoded (world ticks and agent states); malformed
    /// ones are dropped and counted here.
    pub decode: DecodeCounters,
    /// Ticks and states refused by source (also in `decode.refused_source`)
    /// by kind, and tokens refused (`net::trust`).
    pub trust: TrustCounters,
    /// World ticks fully stepped by every hosted agent in them.
    pub ticks: u64,
    pub last_tick: Option<u64>,
    /// Ticks that arrived when a later one had already been seen.
    pub stale_ticks: u64,
    /// Ticks whose wait was cut short because the next tick arrived.
    pub superseded_ticks: u64,
    /// Agent-ticks stepped at the deadline (sum over agents).
    pub deadline_waits: u64,
    /// States published on one agent's key claiming another id, or on a
    /// key that names no agent: dropped.
    pub misaddressed: u64,
    pub publish_errors: u64,
    /// No tick for `world_silence` after the last one, or the world's
    /// liveliness token went away.
    pub world_stopped: bool,
    /// The world's liveliness token has been seen (and bound to its key).
    pub world_seen: bool,
    /// Agents whose liveliness token is alive (hosted ones included).
    pub alive: BTreeSet<AgentId>,
    /// (hosted agent, lost neighbour): a neighbour in the newest link
    /// graph whose liveliness token went away, in the order noticed.
    pub lost_neighbors: Vec<(AgentId, AgentId)>,
    pub agents: BTreeMap<AgentId, AgentReport>,
}

impl HostReport {
    /// Every hosted agent has reported its plan done.
    pub fn all_finished(&self) -> bool {
        !self.agents.is_empty() && self.agents.values().all(|a| a.finished)
    }

    /// Radio counters summed over the hosted agents.
    pub fn radio_total(&self) -> RadioCounters {
        let mut total = RadioCounters::default();
        for a in self.agents.values() {
            total.sent += a.radio.sent;
            total.delivered += a.radio.delivered;
            total.lost += a.radio.lost;
            total.out_of_range += a.radio.out_of_range;
        }
        total
    }
}

/// How [`super::AgentHost::run_until_finished`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunOutcome {
    /// Every hosted agent finished its plan.
    Finished(HostReport),
    /// The world stopped ticking first.
    WorldStopped(HostReport),
    /// Neither happened within the timeout.
    TimedOut(HostReport),
    /// The host's task ended (shut down, or its session closed).
    Stopped(HostReport),
}

impl RunOutcome {
    pub fn report(&self) -> &HostReport {
        match self {
            RunOutcome::Finished(r)
            | RunOutcome::WorldStopped(r)
            | RunOutcome::TimedOut(r)
            | RunOutcome::Stopped(r) => r,
        }
    }

    pub fn is_finished(&self) -> bool {
        matches!(self, RunOutcome::Finished(_))
    }
}
