//! The engine's integration tests, one binary (one link of Zenoh and
//! Rerun): scenarios run end to end on each transport.
//!
//! - `robotarium_5`: the kinematic transport, safety, connectivity and the
//!   formation's assembly; a short time limit ends in a partial report.
//! - `local`: the local transport equals Zenoh lockstep bit for bit;
//!   securing-a-building completes for ten seeds; both missions under the
//!   paper's averaging consensus.
//! - `keeps`: Section V-B's extra constraints in a run: kept, reached
//!   within T, gating their behavior.
//! - `glue`: `glue-7` under FCBF and rendezvous-glue transitions.
//! - `unicycle`: robotarium-5 on differential-drive robots.
//! - `swarm_n`: the generated `swarm-N` scenarios.
//! - `swarm_run`: the Zenoh transport in lockstep (reproducible) and real
//!   time, and with the paper's radio delay and loss.
//! - `secure`: secure mode (QUIC, mutual TLS, access control) runs both
//!   missions and equals the local run.
//! - `bounds`: a finite-time bound the input bound cannot meet is reported.
//! - `occlusion`: a required edge cut by a wall is counted broken.
//! - `two_scales`: a team handed over into a building's inset and out.
//! - `decided`: FIND's rounds and ISOLATE's roles decided at run time by
//!   every robot alike (and by the books), local equal to Zenoh.
//! - `scale`: the work per robot and tick (pairs, ray casts, states,
//!   rows) does not grow from N = 64 to 1024; the parallel loop is
//!   deterministic.
//! - `golden`: the deterministic part of robotarium-5's and
//!   securing-a-building's reports equals the recorded one.

mod bounds;
mod decided;
mod glue;
mod golden;
mod keeps;
mod local;
mod losses;
mod occlusion;
mod radio_faults;
mod robotarium_5;
mod scale;
mod secure;
mod swarm_n;
mod swarm_run;
mod two_scales;
mod unicycle;
