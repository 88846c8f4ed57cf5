//! # test-support: what Baton's tests share
//!
//! A small crate of its own, with no Baton crate among its dependencies,
//! so every crate's tests can use it without a dependency cycle.
//!
//! - [`process`]: [`process::Part`], a child process (the `baton` binary,
//!   `rerun`, a Python client) whose stdout and stderr lines arrive through
//!   a channel, with deadlines on every wait; killed when dropped.
//! - [`python`]: the Python venv with the real third-party clients
//!   (`eclipse-zenoh` 1.10, `cbor2`, `rerun-sdk`), made on first use.
//! - [`rng`]: [`rng::seeded`], the one seeded generator of the tests
//!   (`rand`'s ChaCha8, documented as portable: a seed means the same
//!   numbers on every machine and after a `rand` upgrade).
//! - [`netns`]: [`netns::Hosts`], hosts made of network namespaces on one
//!   switch (root only), with a cable to cut.
//! - [`relay`]: [`relay::DelayRelay`], a TCP relay adding latency.
//! - [`repo`]: the checkout under test, found when the test runs (never a
//!   path compiled into the binary).
//! - [`log_lines`]: [`log_lines::LogLines`], what a `tracing` subscriber
//!   logged, for tests that read log lines.
//! - [`fixtures`]: where the recorded Robotarium fixtures live
//!   (`tests/fixtures/`, or `$BATON_FIXTURES`).

pub mod fixtures;
pub mod log_lines;
pub mod netns;
pub mod process;
pub mod python;
pub mod relay;
pub mod repo;
pub mod rng;
