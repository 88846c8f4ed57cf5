//! The Rerun bridge's integration tests, one binary.
//!
//! - `bridge_loopback`: a synthetic swarm over real Zenoh sessions:
//!   everything sent is logged once, garbage counted, the `.rrd` read back
//!   with Rerun's own reader.
//! - `throughput`: 64 agents at 30 Hz in real time, every message recorded.
//! - `common`: the synthetic swarm both use.

mod bridge_loopback;
mod common;
mod throughput;
