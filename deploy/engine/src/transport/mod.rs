//! The transports a scenario runs on ([`crate::Transport`]), and [`run`],
//! which picks one.
//!
//! - [`zenoh`]: the world node and one agent host per agent as Zenoh peers
//!   on 127.0.0.1 in this process, lockstep or real time, optionally
//!   recorded;
//! - [`local`]: the same world and agent code stepped in one loop without
//!   the wire (bit-identical reports to Zenoh lockstep, much faster);
//! - [`kinematic`]: the brains alone with Euler integration, no physics;
//! - [`books_loop`]: the loop that keeps a Zenoh run's books while the
//!   world node runs, shared by [`zenoh`] and the world part.
//!
//! All three end the same way: an `Ok` report, `finished: false` (and
//! `unfinished` saying where the agents were) when the plan did not finish
//! within the time limit; `Err` only when the run could not start.

pub mod books_loop;
pub mod kinematic;
pub mod local;
pub mod zenoh;

use crate::options::{RunError, RunOptions, Transport};
use crate::report::{RunEvent, RunReport};
use crate::scenario::Scenario;

/// Runs `scenario` as `options` say, calling `on_event` as it goes (team
/// phase changes in tick order, progress, and for Zenoh the swarm's name
/// and endpoint first). Blocking: the Zenoh transport gets a tokio runtime
/// of its own (use [`zenoh::run`] from async code).
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    on_event: &mut (dyn FnMut(RunEvent<'_>) + Send),
) -> Result<RunReport, RunError> {
    options.check()?;
    match options.transport {
        Transport::Kinematic => kinematic::run(scenario, options, on_event),
        Transport::Local => local::run(scenario, options, on_event),
        Transport::Zenoh => {
            let runtime = tokio::runtime::Builder::new_multi_thread()
                .enable_all()
                .build()
                .map_err(RunError::setup("tokio runtime"))?;
            runtime.block_on(zenoh::run(scenario, options, on_event))
        }
    }
}
