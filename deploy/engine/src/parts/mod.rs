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
//! listens (unless it is a client of a router); agents connect to it or to
//! the router, as clients unless they listen themselves
//! ([`net::NetConfig::default_mode`]; docs/deploy.md gives the
//! topologies). Each agent part ([`agent`]) starts an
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
//! second on loopback); a host cut off, within the Zenoh lease
//! (`net::LEASE_MS`, 3 s). Then:
//! - the world logs `agent <id> lost …` (a `tracing` warning), publishes
//!   `Event{AgentLost{id}}` on `baton/<swarm>/events`, stops waiting for
//!   the agent's commands and stops its robot (no command: zero velocity;
//!   the body stays in the world as an obstacle);
//! - the other agents drop it from their waits at once and keep running;
//!   its consensus values and sightings stop arriving and count as not
//!   heard. Its robot, held still by the world, stays in every survivor's
//!   safety filter as an obstacle (a collision row from the tick's poses,
//!   `agent::HostedAgent::mark_lost`), but a behavior that needs it (a
//!   consensus, a formation including it) does not complete, so the plan
//!   usually stops short of the end and the world runs on until its time
//!   limit (a plan with `on_agent_lost = "abort"` ends the run instead: no
//!   step after the loss, `stopped: agent_lost`);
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
//! - this file: what the parts share ([`Say`],
//!   [`PartError`], [`STARTUP`], [`default_listen`], [`announced_listen`],
//!   [`swarm_keys`]).
//! - [`world`]: the world node and the run's books.
//! - [`agent`]: a host of some agents.
//! - [`viz`]: the Rerun bridge joining a running swarm.
//! - [`join`]: the plan a joining part (agent, viz) runs: the world's, or
//!   its own checked against the world's ([`crate::plan`]).
//! - [`router`]: an embedded Zenoh router.

pub mod agent;
pub mod join;
pub mod router;
pub mod viz;
pub mod world;

use crate::scenario::{Scenario, default_swarm_name};
use net::{NetConfig, SessionMode};
use std::time::Duration;
use thiserror::Error;

pub use crate::interrupt::{Interrupt, InterruptTrigger};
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

/// Where a part with nothing to announce listens when not told: nowhere
/// as a client; as a peer on a system-chosen port of loopback when every
/// endpoint it connects to is on loopback, else of every interface (so the
/// peers gossip tells about it can reach it from other hosts).
pub fn default_listen(net: &NetConfig) -> Vec<String> {
    if net.mode == SessionMode::Client || !net.listen.is_empty() {
        return net.listen.clone();
    }
    let local = |ep: &String| ep.contains("/127.") || ep.contains("/localhost:");
    let scheme = net.scheme();
    if net.connect.iter().all(local) {
        vec![format!("{scheme}/127.0.0.1:0")]
    } else {
        vec![format!("{scheme}/0.0.0.0:0")]
    }
}

/// Where a part others connect to (world, router) listens: nowhere as a
/// client; the endpoints given with their ports made concrete; with none
/// given, a free loopback port. Returns the endpoints and the lines that
/// announce them (`listening on EP`, `(reachable as …)` for `0.0.0.0`).
pub fn announced_listen(net: &NetConfig) -> Result<(Vec<String>, Vec<String>), PartError> {
    if net.mode == SessionMode::Client {
        return Ok((Vec::new(), Vec::new()));
    }
    let listen = if net.listen.is_empty() {
        vec![
            net::free_loopback_endpoint_for(net.scheme())
                .map_err(PartError::setup("a free loopback port"))?,
        ]
    } else {
        let concrete: Result<Vec<String>, _> = net
            .listen
            .iter()
            .map(|ep| net::concrete_endpoint(ep))
            .collect();
        concrete.map_err(PartError::setup("--listen"))?
    };
    let lines = (listen.iter())
        .map(|ep| {
            let reach = net::reachable(ep);
            if reach.len() == 1 && &reach[0] == ep {
                format!("listening on {ep}")
            } else {
                format!("listening on {ep} (reachable as {})", reach.join(", "))
            }
        })
        .collect();
    Ok((listen, lines))
}

/// The keys of the swarm `swarm` (default: the scenario's name).
pub fn swarm_keys(scenario: &Scenario, swarm: Option<&str>) -> Result<Keys, PartError> {
    let name = swarm.map_or_else(|| default_swarm_name(&scenario.name), str::to_string);
    Keys::new(&name).map_err(|e| PartError::Setup(format!("swarm name {name:?}: {e}")))
}
