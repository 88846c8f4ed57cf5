//! The swarm's parts as separate processes: the loops behind `baton
//! world`, `baton agent`, `baton viz` and `baton router`, as library
//! functions (the command line only turns flags into these calls).
//!
//! `baton run` starts the world node and every agent host in one process;
//! these start them one by one, so a swarm can span processes and
//! machines. Every part opens its own Zenoh session from a
//! [`net::NetConfig`] and uses the swarm's [`Keys`] (by default the
//! scenario's name, [`crate::scenario::default_swarm_name`]; `baton run`
//! appends its process id and a counter so runs on one machine never mix).
//!
//! # Startup
//! The world part ([`world`]) says `listening on <endpoint>` first when it
//! chose its endpoint itself; agents connect to it (gossip makes them
//! peers of each other). Each agent part ([`agent`]) starts an
//! [`agent::node::AgentHost`] for its agents, waits until it sees the
//! liveliness token of every agent of the scenario, and then declares
//! `baton/<swarm>/ready/agent/<id>` for each of its agents. The world
//! starts ticking once every robot is ready (or after the startup timeout,
//! naming the robots that are not), so no agent misses tick 0 or its
//! neighbours' first states.
//!
//! A viz bridge ([`viz`]) started before the agents declares
//! `baton/<swarm>/ready/viz/<id>` once it hears the world's and every
//! agent's liveliness token (so it has a link to each); the world part's
//! `wait_for_viz` also waits for that many of those, so the bridges record
//! tick 0 on. (The bridge's subscriber declarations are sent to an agent
//! when their link opens, so they are on the way before the bridge
//! declares ready and long before the world's first tick reaches the
//! agent; Zenoh does not promise that order across links, the test of it
//! checks it.)
//!
//! # When an agent dies
//! An agent process that dies (crash, SIGKILL) loses its Zenoh session;
//! its liveliness tokens vanish within the TCP link's close (well under a
//! second on loopback). Then:
//! - the world logs `agent <id> lost …` (a `tracing` warning), publishes
//!   `Event{AgentLost{id}}` on `baton/<swarm>/events`, stops waiting for
//!   the agent's commands and stops its robot (no command: zero velocity;
//!   the body stays in the world as an obstacle);
//! - the other agents drop it from their waits at once and keep running;
//!   its consensus values and sightings stop arriving and count as not
//!   heard. Required edges to it can no longer be kept by it: the
//!   survivors' safety filters still treat its last estimate as an
//!   obstacle, but a behavior that needs it (a consensus, a formation
//!   including it) does not complete, so the plan usually stops short of
//!   the end and the world runs on until its time limit;
//! - the world stops early when every agent is gone.
//!
//! # Ends
//! Every part returns `Ok` when its part of the plan finished,
//! [`PartError::Unfinished`] when it ran but the plan did not finish (time
//! limit, everyone left, interrupted, the world stopped first) and
//! [`PartError::Setup`] when it could not start; the command line turns
//! them into exit codes 0, 1 and 2 ([`PartError::exit_code`]).
//!
//! # Layout
//! - this file: what the parts share ([`Interrupt`], [`Say`],
//!   [`PartError`], [`STARTUP`], [`listen_or_free`], [`swarm_keys`]).
//! - [`world`]: the world node and the run's books.
//! - [`agent`]: a host of some agents.
//! - [`viz`]: the Rerun bridge joining a running swarm.
//! - [`router`]: an embedded Zenoh router.

pub mod agent;
pub mod router;
pub mod viz;
pub mod world;

use crate::scenario::{Scenario, default_swarm_name};
use std::time::Duration;
use thiserror::Error;
use tokio::sync::watch;
use wire::Keys;

/// How long parts wait for each other at startup.
pub const STARTUP: Duration = Duration::from_secs(60);

/// Where a part says what others (people, scripts, tests) read: one line
/// at a time (`listening on …`, the team's phase events, the summary).
pub type Say<'a> = &'a (dyn Fn(&str) + Send + Sync);

/// Why a part stopped short.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum PartError {
    /// It could not start (a bad scenario, id, endpoint or config file).
    #[error("{0}")]
    Setup(String),
    /// It ran, but its part of the plan did not finish.
    #[error("{0}")]
    Unfinished(String),
}

impl PartError {
    /// The process exit code: 2 for set-up errors, 1 for an unfinished run.
    pub fn exit_code(&self) -> u8 {
        match self {
            PartError::Setup(_) => 2,
            PartError::Unfinished(_) => 1,
        }
    }

    fn setup<E: std::fmt::Display>(what: &'static str) -> impl Fn(E) -> PartError {
        move |e| PartError::Setup(format!("{what}: {e}"))
    }
}

/// A request to stop, from outside the part (Ctrl-C in the command line).
/// Cloned freely; every clone sees the same request.
#[derive(Clone, Debug)]
pub struct Interrupt(Option<watch::Receiver<bool>>);

/// The sending side of an [`Interrupt`].
#[derive(Debug)]
pub struct InterruptTrigger(watch::Sender<bool>);

impl InterruptTrigger {
    /// Asks every part holding the interrupt to stop.
    pub fn interrupt(&self) {
        let _ = self.0.send(true);
    }
}

impl Interrupt {
    /// A new interrupt and its trigger.
    pub fn channel() -> (InterruptTrigger, Interrupt) {
        let (tx, rx) = watch::channel(false);
        (InterruptTrigger(tx), Interrupt(Some(rx)))
    }

    /// One that never fires.
    pub fn never() -> Interrupt {
        Interrupt(None)
    }

    /// Whether a stop was asked for.
    pub fn is_set(&self) -> bool {
        self.0.as_ref().is_some_and(|rx| *rx.borrow())
    }

    /// Waits until a stop is asked for (forever if it never is, or if the
    /// trigger is dropped without firing).
    pub async fn wait(&mut self) {
        let fired = match &mut self.0 {
            Some(rx) => rx.wait_for(|&stop| stop).await.is_ok(),
            None => false,
        };
        if !fired {
            std::future::pending::<()>().await;
        }
    }
}

/// `listen`, or a free loopback endpoint (also returned, to be announced)
/// when `listen` is empty.
pub fn listen_or_free(listen: Vec<String>) -> Result<(Vec<String>, Option<String>), PartError> {
    if !listen.is_empty() {
        return Ok((listen, None));
    }
    let ep = net::free_loopback_endpoint().map_err(PartError::setup("a free loopback port"))?;
    Ok((vec![ep.clone()], Some(ep)))
}

/// The keys of the swarm `swarm` (default: the scenario's name).
pub fn swarm_keys(scenario: &Scenario, swarm: Option<&str>) -> Result<Keys, PartError> {
    let name = swarm.map_or_else(|| default_swarm_name(&scenario.name), str::to_string);
    Keys::new(&name).map_err(|e| PartError::Setup(format!("swarm name {name:?}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn an_interrupt_reaches_every_clone() {
        let (trigger, mut a) = Interrupt::channel();
        let mut b = a.clone();
        assert!(!a.is_set());
        trigger.interrupt();
        a.wait().await;
        b.wait().await;
        assert!(b.is_set());
        let never = Interrupt::never();
        assert!(!never.is_set());
    }
}
