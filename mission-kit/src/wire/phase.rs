//! Where an agent is in its plan, as it travels on the wire.
//!
//! The sequencer lives in the `agent` crate, which depends on this one, so
//! these types mirror `agent::consensus::{Phase, Mode}` field for field and
//! serialize the same way; the agent crate converts with `From` impls.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Mirrors `agent::consensus::Mode`: assembling the graph 𝒢ₖ or executing
/// behavior k. Python sees the strings `"assemble"` and `"execute"`.
/// Ordered as Algorithm 1 runs: assemble 𝒢ₖ, then execute bₖ.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum WireMode {
    #[default]
    Assemble,
    Execute,
}

impl WireMode {
    pub fn as_str(self) -> &'static str {
        match self {
            WireMode::Assemble => "assemble",
            WireMode::Execute => "execute",
        }
    }
}

/// Mirrors `agent::consensus::Phase`: behavior index `k` and mode, ordered
/// as time goes on. Python sees `{"k": 2, "mode": "execute"}`.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
pub struct WirePhase {
    pub k: u32,
    pub mode: WireMode,
}

impl WirePhase {
    pub fn new(k: u32, mode: WireMode) -> Self {
        WirePhase { k, mode }
    }
}

impl fmt::Display for WirePhase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.mode.as_str(), self.k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_like_algorithm_1() {
        let a0 = WirePhase::new(0, WireMode::Assemble);
        let e0 = WirePhase::new(0, WireMode::Execute);
        let a1 = WirePhase::new(1, WireMode::Assemble);
        assert!(a0 < e0 && e0 < a1);
        assert_eq!(WirePhase::default(), a0);
        assert_eq!(e0.to_string(), "execute 0");
    }
}
