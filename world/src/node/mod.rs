//! The world node: [`World`] on Zenoh (docs/design.md §5, §6).
//!
//! [`WorldNode`] owns a [`World`] and a zenoh session and runs the protocol
//! the agent nodes follow, under swarm keys [`Keys`]:
//!
//! 1. It declares its liveliness token `alive/world/0`, subscribes to the
//!    agents' tokens (`alive/agent/*`, with history, so tokens that exist
//!    already are seen) and to every agent's `cmd` key.
//! 2. Startup: it waits up to [`NodeOptions::startup_timeout`] for the
//!    token of every robot in the world. A robot whose token never showed
//!    is marked dead (not waited for), logged, and announced on `events`
//!    with a note naming it and an `AgentLost` event.
//! 3. It publishes [`WorldTick`](wire::WorldTick) 0 (the
//!    starting poses and link graph) on `world/tick`, then steps:
//!    - lockstep ([`ClockMode::Lockstep`]): it collects `Command{tick}`
//!      for the published tick from every live agent and steps as soon as
//!      all have answered, or when the deadline passes; an agent that did
//!      not answer gets no command (the core stops its robot and counts it
//!      missing). Commands for other ticks, duplicates and commands from
//!      dead agents are counted and ignored;
//!    - real time ([`ClockMode::Realtime`]): it steps every dt of wall
//!      time with each agent's latest command.
//!
//!    After each step it publishes the next tick (carrying, in `sensed`,
//!    the facts each robot's sensors taught it this tick), then an
//!    `Event{Detection}` for each sighting that began this tick (a robot
//!    and kind not detected the tick before; see
//!    [`publish::new_sightings`]).
//! 4. An agent whose token vanishes is marked dead at once (the world stops
//!    waiting for it) and an `Event{AgentLost{id}}` is published; a token
//!    that comes back revives the agent. A live agent silent for
//!    [`SILENCE_WARNING`] is named in a warning; the run ends
//!    ([`RunEnd::EveryoneLeft`]) when the last live agent is lost.
//!
//! Payloads that do not decode are dropped and counted, never a panic.
//! The run ends after `max_ticks` steps, when a [`StopHandle`] is used, or
//! when the session closes, and returns a [`WorldRunSummary`]. A hook set
//! with [`WorldNode::on_tick`] sees every [`TickReport`] (tick 0 included),
//! for progress and reports.
//!
//! # Layout
//! - this file: [`WorldNode`], [`NodeOptions`], [`ClockMode`],
//!   [`StopHandle`], [`WorldRunSummary`], [`NodeError`].
//! - `run`: the startup wait and the lockstep and real-time loops.
//! - [`inbox`]: decoding and checking commands and liveliness samples,
//!   [`CommandCounters`].
//! - [`answers`]: who answered each step (fresh, reused, held per robot),
//!   and the warning that names a live agent silent for
//!   [`SILENCE_WARNING`].
//! - [`publish`]: [`TickReport`] → wire tick and events, and the
//!   [`publish::Outbox`] that puts them.

pub mod answers;
pub mod inbox;
pub mod publish;
mod run;

pub use answers::{AgentAnswers, Answers, SILENCE_WARNING};
pub use inbox::{CommandCounters, Inbox, Liveness, Received};
pub use publish::WORLD_REPORTER;

use crate::world::{TickReport, World, WorldCounters};
use mission_kit::AgentId;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::watch;
use wire::{DecodeCounters, Keys};

/// When the world steps.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ClockMode {
    /// Once every live agent has answered the published tick, or after
    /// `deadline`.
    Lockstep { deadline: Duration },
    /// Every dt (the world config's) of wall time with the latest
    /// commands; commands older than `max_command_age` are not used; at
    /// most `max_catch_up` late steps are run at once (the rest skipped).
    Realtime {
        max_command_age: Option<Duration>,
        max_catch_up: u64,
    },
}

/// How a [`WorldNode`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeOptions {
    pub clock: ClockMode,
    /// How long to wait for every robot's liveliness token before tick 0.
    pub startup_timeout: Duration,
    /// What to do when an agent's token vanishes mid-run (the plan's).
    pub on_agent_lost: mission_kit::OnAgentLost,
}

impl NodeOptions {
    /// Lockstep with a 1 s deadline, 10 s startup timeout.
    pub fn lockstep() -> Self {
        NodeOptions {
            clock: ClockMode::Lockstep {
                deadline: Duration::from_secs(1),
            },
            startup_timeout: Duration::from_secs(10),
            on_agent_lost: mission_kit::OnAgentLost::Continue,
        }
    }

    /// Real time, commands used until 0.5 s old, up to 5 catch-up steps.
    pub fn realtime() -> Self {
        NodeOptions {
            clock: ClockMode::Realtime {
                max_command_age: Some(Duration::from_millis(500)),
                max_catch_up: 5,
            },
            ..NodeOptions::lockstep()
        }
    }

    /// Lockstep with this deadline.
    pub fn with_deadline(mut self, deadline: Duration) -> Self {
        self.clock = ClockMode::Lockstep { deadline };
        self
    }

    pub fn with_startup_timeout(mut self, timeout: Duration) -> Self {
        self.startup_timeout = timeout;
        self
    }

    /// With this reaction to a lost agent.
    pub fn with_on_agent_lost(mut self, on_agent_lost: mission_kit::OnAgentLost) -> Self {
        self.on_agent_lost = on_agent_lost;
        self
    }
}

impl Default for NodeOptions {
    fn default() -> Self {
        NodeOptions::lockstep()
    }
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RunEnd {
    /// `max_ticks` steps were taken.
    MaxTicks,
    /// A [`StopHandle`] asked it to stop.
    Stopped,
    /// The zenoh session closed under it.
    SessionClosed,
    /// An agent was lost and the plan says `on_agent_lost = "abort"`, or
    /// says `"drop"` and cannot go on without it: no step was taken after
    /// the tick it was noticed at.
    AgentLost,
    /// Every robot's agent was gone, the last lost during the run (its
    /// token went; each is in [`WorldRunSummary::lost`] with its tick).
    EveryoneLeft,
}

/// An agent whose liveliness token vanished during the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LostAgent {
    pub id: AgentId,
    /// The tick published when it was noticed.
    pub tick: u64,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldRunSummary {
    /// Steps taken (the last tick published).
    pub ticks: u64,
    pub end: RunEnd,
    /// Lockstep steps taken because every live agent answered.
    pub complete_steps: u64,
    /// Lockstep steps taken because the deadline passed.
    pub deadline_steps: u64,
    /// Sum over deadline steps of the live agents that had not answered.
    pub missed_answers: u64,
    /// Real-time steps skipped because the node fell behind.
    pub realtime_skipped: u64,
    /// Agents dead at the end (lost or never seen), in id order.
    pub dead_agents: Vec<AgentId>,
    /// Agents whose token vanished, in the order noticed.
    pub lost: Vec<LostAgent>,
    /// Agents whose token never showed up before tick 0.
    pub never_seen: Vec<AgentId>,
    /// Under `on_agent_lost = "drop"`: why the plan could not go on
    /// without the agents lost (then `end` is `AgentLost`).
    #[serde(default)]
    pub drop_refused: Option<String>,
    /// Command payloads received and dropped by reason.
    pub decode: DecodeCounters,
    /// Commands refused by source (also in `decode.refused_source`) by
    /// kind, and tokens refused (`net::trust`).
    #[serde(default)]
    pub trust: net::TrustCounters,
    pub commands: CommandCounters,
    /// Per robot: its agent's commands used, the steps its robot took on a
    /// fresh or an older command or held still with none, its longest
    /// silence ([`answers`]).
    #[serde(default)]
    pub answers: std::collections::BTreeMap<AgentId, AgentAnswers>,
    /// Puts (ticks, events) that failed.
    pub publish_failures: u64,
    pub final_report: TickReport,
    pub counters: WorldCounters,
}

/// Asks a running [`WorldNode`] to stop; cheap to clone, usable from any
/// thread. The run stops before its next step and returns its summary.
#[derive(Clone, Debug)]
pub struct StopHandle(Arc<watch::Sender<bool>>);

impl StopHandle {
    pub fn stop(&self) {
        self.0.send_replace(true);
    }

    pub fn is_stopped(&self) -> bool {
        *self.0.borrow()
    }
}

/// Why a node could not run.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error("world node: declaring {what} on {key} failed: {reason}")]
    Declare {
        what: &'static str,
        key: String,
        reason: String,
    },
}

/// A hook that sees every tick report.
pub type TickHook = Box<dyn FnMut(&TickReport) + Send>;

/// The world on the network; see the module docs.
pub struct WorldNode {
    world: World,
    keys: Keys,
    session: zenoh::Session,
    options: NodeOptions,
    hook: Option<TickHook>,
    /// The plan the agents run, for `on_agent_lost = "drop"`: whether it
    /// can go on without the agents lost ([`WorldNode::with_plan`]).
    plan: Option<Arc<mission_kit::Plan>>,
    stop: StopHandle,
}

impl WorldNode {
    pub fn new(world: World, keys: Keys, session: zenoh::Session, options: NodeOptions) -> Self {
        WorldNode {
            world,
            keys,
            session,
            options,
            hook: None,
            plan: None,
            stop: StopHandle(Arc::new(watch::channel(false).0)),
        }
    }

    /// The plan the agents run. Under `on_agent_lost = "drop"` the world
    /// checks, for each loss, that the plan can go on without the agents
    /// lost ([`mission_kit::Plan::without`]); if it cannot, the run ends as
    /// under `abort`, with the reason in the summary (`drop_refused`).
    /// Without a plan a drop is taken as possible.
    pub fn with_plan(mut self, plan: Arc<mission_kit::Plan>) -> Self {
        self.plan = Some(plan);
        self
    }

    /// A handle that stops the run (before or during it).
    pub fn stop_handle(&self) -> StopHandle {
        self.stop.clone()
    }

    /// Calls `hook` with every tick report, tick 0 included, after the tick
    /// is published. It runs on the node's task: keep it quick (e.g. send
    /// into a channel).
    pub fn on_tick(&mut self, hook: impl FnMut(&TickReport) + Send + 'static) {
        self.hook = Some(Box::new(hook));
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn options(&self) -> &NodeOptions {
        &self.options
    }

    /// Runs until `max_ticks` steps have been taken (`None`: until stopped
    /// or the session closes). Fails only if a subscriber or the liveliness
    /// token cannot be declared.
    pub async fn run(self, max_ticks: Option<u64>) -> Result<WorldRunSummary, NodeError> {
        run::run(self, max_ticks).await
    }
}

impl std::fmt::Debug for WorldNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorldNode")
            .field("world", &self.world)
            .field("swarm", &self.keys.swarm())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}
