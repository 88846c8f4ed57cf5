//! The world crate's integration tests, one binary.
//!
//! - `clock`: the lockstep and real-time clocks decide when to step.
//! - `links`: the link graph (range, occlusion) against the ray cast.
//! - `map`: the world built from the one-scale map (tests/fixtures/maps).
//! - `node`: the world node on loopback Zenoh, driven by fake agents.
//! - `physics`: walls and robots stop robots; dynamics.
//! - `two_scales`: the world of the two-scale map: teams handed over
//!   between a small door and its inset's, markers seen only from behind.
//! - `validation_and_sensors`: bad input is refused by name; sensors.

mod clock;
mod links;
mod map;
mod node;
mod physics;
mod two_scales;
mod validation_and_sensors;
