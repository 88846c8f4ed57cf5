//! The `baton` binary's tests, one binary: the command line as a user
//! runs it, in separate processes.
//!
//! - `common`: the binary, swarm names, scratch folders, reports.
//! - `losses`: an agent lost under `on_agent_lost = "abort"`, a killed
//!   world, a killed viz.
//! - `attach`: `baton viz` joins a running `baton run` from the line it
//!   prints.
//! - `processes`: `baton world`, five `baton agent`s and `baton router` as
//!   processes; a killed agent is noticed by the world and its neighbours.
//! - `recording`: the Rerun recording of `baton run` and of `baton viz`,
//!   checked with Rerun's own tools.
//! - `logging`: `RUST_LOG` shows Baton's and Zenoh's events.
//! - `multi_host`: router, world and agents on three hosts (network
//!   namespaces), with latency, loss and a cut cable.
//! - `cut`: the same hosts in real time, one host's cable pulled mid-run:
//!   the others go on (open and secure, the world beside the router or on
//!   a host of its own).
//! - `signals`: SIGTERM and Ctrl-C end every part cleanly, reports written.
//! - `plans`: parts with another plan or seed are refused; a plan-less
//!   agent takes the world's.
//! - `study`: `--set` and `--seeds` (a report per seed, a CSV row each).
//! - `plots`: `--plots` (figures not blank, their numbers the report's)
//!   and a local run's recording.
//! - `bench`: `baton bench`'s rows are its runs' reports; its figures
//!   are drawn.
//! - `secure`: secure mode: a stranger cannot join, agent 2's certificate
//!   cannot drive agent 3 (`rogue`: the spoofing session).
//! - `trust`: the open mode: the same rogue, on the router with no
//!   certificates, is refused by source.

mod attach;
mod bench;
mod common;
mod cut;
mod logging;
mod losses;
mod multi_host;
mod plans;
mod plots;
mod processes;
mod recording;
mod rogue;
mod secure;
mod signals;
mod study;
mod trust;
