//! Where an agent is in its plan (paper, Algorithm 1): assembling the
//! graph 𝒢ₖ of behavior k, or executing bₖ.
//!
//! One definition for the whole of Baton: the sequencer (`agent`), the wire
//! (`AgentState.phase`, which Python sees as `{"k": 2, "mode": "execute"}`),
//! the books of a run and the viewer all use these types.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Whether the agent is assembling a graph or executing a behavior. The
/// order is the order of Algorithm 1: assemble 𝒢ₖ, then execute bₖ. On the
/// wire: the strings `"assemble"` and `"execute"`.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    #[default]
    Assemble,
    Execute,
}

impl Mode {
    /// `"assemble"` or `"execute"`, as on the wire and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Assemble => "assemble",
            Mode::Execute => "execute",
        }
    }
}

/// Where an agent is in the plan: (k, mode), ordered as time goes on.
/// `k` equal to the plan's length means the plan is finished.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
pub struct Phase {
    pub k: u32,
    pub mode: Mode,
}

impl Phase {
    /// The first phase: assemble the first behavior's graph.
    pub const START: Phase = Phase {
        k: 0,
        mode: Mode::Assemble,
    };

    pub fn new(k: u32, mode: Mode) -> Self {
        Phase { k, mode }
    }

    /// The phase after this one.
    pub fn next(self) -> Phase {
        match self.mode {
            Mode::Assemble => Phase {
                k: self.k,
                mode: Mode::Execute,
            },
            Mode::Execute => Phase {
                k: self.k + 1,
                mode: Mode::Assemble,
            },
        }
    }
}

/// `execute 0`, `assemble 2`: for people (the plan's
/// `Plan::phase_label` adds the behavior's name).
impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.mode.as_str(), self.k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_like_algorithm_1() {
        let a0 = Phase::new(0, Mode::Assemble);
        let e0 = Phase::new(0, Mode::Execute);
        let a1 = Phase::new(1, Mode::Assemble);
        assert!(a0 < e0 && e0 < a1);
        assert_eq!(Phase::default(), a0);
        assert_eq!(Phase::START.next(), e0);
        assert_eq!(e0.next(), a1);
        assert_eq!(e0.to_string(), "execute 0");
    }
}
