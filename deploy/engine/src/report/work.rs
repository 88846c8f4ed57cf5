//! What an in-process run did, counted (not timed): the quantities a
//! complexity test holds to linear growth in N.

/// Totals over a run of the local transport.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoopWork {
    /// Ticks stepped.
    pub ticks: u64,
    /// Agent steps taken (agents × ticks, less the lost).
    pub agent_steps: u64,
    /// Robot pairs the world measured for its link graphs.
    pub link_pairs_examined: u64,
    /// Line-of-sight ray casts of the link graphs.
    pub ray_casts: u64,
    /// States handed to agents' radios.
    pub states_heard: u64,
    /// Constraint rows the agents' QPs were given.
    pub rows: u64,
}
