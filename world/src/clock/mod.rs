//! When to step: the world's two clocks (docs/design.md §6).
//!
//! Both only *decide*; they never sleep, spawn or read the system clock.
//! The caller (the world's network node) hands them `Instant`s and acts on
//! the answer, which keeps them deterministic and testable with made-up
//! times.
//! - [`LockstepClock`]: step once every live agent has answered the last
//!   published tick, or when a deadline passes. Deterministic and as fast as
//!   the agents allow.
//! - [`RealtimeClock`]: step every dt of wall time, with whatever commands
//!   are latest ([`LatestCommands`]).

mod lockstep;
mod realtime;

pub use lockstep::{Answer, LockstepClock, LockstepCounters, StepReason};
pub use realtime::{LatestCommands, RealtimeClock};
