//! The books of a run: what happened, kept apart from the loops that make
//! it happen.
//!
//! - [`tracker`]: [`Tracker`], team phase events, transitions against the
//!   finite-time bound, distances, connectivity and keeps, control effort;
//!   [`Tracker::finish`] makes the [`crate::report::RunReport`].
//! - [`collector`]: [`Collector`], the books of a run with the world: the
//!   world's tick reports and the agents' decoded states and telemetry, put
//!   in tick order, fed to a tracker; the one end-of-run path
//!   ([`Collector::finish`]) of the local and Zenoh transports and of
//!   `baton world`.
//! - `connectivity`: required edges of running behaviors too long or cut
//!   by a wall.
//! - [`outcome`]: a mission's outcome on its map (target, phases,
//!   sightings, where everyone ended).
//! - [`provenance`]: what produced a report (version, plan, parameters).

pub mod collector;
mod connectivity;
pub mod outcome;
pub mod provenance;
pub mod tracker;

pub use collector::Collector;
pub use tracker::{
    COLLISION_TOLERANCE, CONNECTIVITY_TOLERANCE, Tracker, brain_counters, describe_phases,
};
