//! Tests across crates, one binary.
//!
//! - `python_listener`: the official Python Zenoh client reads a real
//!   swarm's states (`deploy/examples/listen_states.py`).
//! - `one_build`: `cargo run` and `cargo test` build third-party crates
//!   with the same features (one build for the README's two commands).
//! - `module_cycles`: no crate has modules that import each other in a
//!   circle of three or more.
//! - `shared_target`: test data is read from the checkout under test, with
//!   a target folder shared between two checkouts and after a move.

mod module_cycles;
mod one_build;
mod python_listener;
mod shared_target;
