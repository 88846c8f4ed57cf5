//! # baton-tests: workspace integration tests
//!
//! Tests that cross crates and processes live in `tests/tests/`: loopback
//! Zenoh peers, separate OS processes, third-party clients. This library
//! holds what they share.
//!
//! # Layout
//! - [`python`]: a Python 3 virtual environment with the real third-party
//!   clients (`eclipse-zenoh` 1.10, `cbor2`), made on first use.

pub mod python;
