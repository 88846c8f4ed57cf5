//! # baton-tests: tests across crates
//!
//! Tests that cross crates and processes and fit no single crate live in
//! `tests/tests/` (a third-party Python client reading a real swarm) and
//! `tests/benches/` (the lockstep loop over Zenoh, measured). What every
//! crate's tests share is the `test-support` crate in `tests/support/`;
//! the recorded fixtures are in `tests/fixtures/`.
