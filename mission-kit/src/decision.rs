//! Decisions: what a plan decides at run time (docs/design.md §7, "decided
//! at run time"): which team searches which building in a FIND round (the
//! paper's task allocation), which team takes which role in ISOLATE.
//!
//! A decision is a deterministic function of the live team and the facts
//! an agent knows; its answers are *derived facts*. Every brain computes
//! them itself, when it builds its plan, on every drop and whenever its
//! facts change, exactly as it rebuilds its plan without a lost agent
//! ([`crate::Plan::without`]): so no decision is ever sent over the radio,
//! and two agents that know the same facts and the same losses decide the
//! same. Derived facts are never gossiped (they would be stale the moment
//! a loss changes them); behaviors read them like any other fact, and a
//! plan's branch on one is taken when the plan is rebuilt
//! ([`crate::Behavior::resolve`]), so that a branch's graph may depend on
//! the decision.

use crate::facts::{FactValue, Facts};
use crate::ids::AgentId;
use std::collections::BTreeSet;
use std::fmt;

/// One decision of a plan (module docs).
pub trait Decision: Send + Sync + fmt::Debug {
    /// A short name for errors and reports, e.g. `"task-allocation"`.
    fn name(&self) -> &str;

    /// The derived facts this decision gives the agents in `live`, who
    /// know `facts` (the sensed and gossiped facts, and the answers of the
    /// plan's earlier decisions): names and values. Nothing while an input
    /// it needs is unknown (e.g. roles before anyone saw the target).
    fn decide(&self, live: &BTreeSet<AgentId>, facts: &Facts) -> Vec<(String, FactValue)>;
}
