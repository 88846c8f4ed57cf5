//! How to run a scenario: [`RunOptions`] (time step, time limit,
//! [`Transport`], [`Clock`], radio, recording) and [`RunError`], the one
//! error of a run, for set-up failures only: a run that starts and does
//! not finish is an `Ok` report with `finished: false`.

use crate::interrupt::Interrupt;
use crate::scenario::Scenario;
use agent::radio::RadioConfig;
use thiserror::Error;

/// What carries the swarm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transport {
    /// The world node (rapier2d bodies, walls, link graph with occlusion)
    /// and one agent host per agent, each with its own Zenoh session on
    /// 127.0.0.1, all in this process. Report: `zenoh-lockstep` or
    /// `zenoh-realtime`.
    Zenoh,
    /// No network: the same world and the same agent code as `Zenoh`,
    /// stepped in one loop in lockstep; bit-identical reports, no message
    /// counters. Report: `local-lockstep`.
    Local,
    /// No network, no physics: every agent's brain stepped in one loop,
    /// Euler integration of single integrators, a range radio with a
    /// gossip stand-in for future neighbours; no walls, sensors or contact
    /// counters. Report: `kinematic`.
    Kinematic,
}

/// How the world's clock runs (Zenoh transport).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Clock {
    /// The world steps once every agent answered (deterministic).
    Lockstep,
    /// The world steps every dt of wall time with the latest commands.
    Realtime,
}

/// How to run a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// dt (s), the tick of the world and of every agent.
    pub dt: f64,
    /// Simulated seconds after which an unfinished run stops.
    pub max_time: f64,
    pub transport: Transport,
    /// Lockstep or real time (only the Zenoh transport runs real time).
    pub clock: Clock,
    /// Every agent's radio: delay and loss on top of range (Zenoh and
    /// local transports; the kinematic one has a perfect range radio).
    pub radio: RadioConfig,
    /// Where the Rerun bridge records (Zenoh and local transports; the
    /// kinematic one has no world to show), `None` for no recording.
    pub recording: Option<viz::Target>,
    /// Stops the run early (its report says `stopped: interrupted`).
    pub interrupt: Interrupt,
    /// Secure mode (Zenoh transport only): the folder `baton certs` wrote;
    /// every session links by mutual TLS with its part's certificate and
    /// enforces the access control (docs/security.md).
    pub secure: Option<std::path::PathBuf>,
    /// Agents whose process stops at a simulated time (s), as if killed
    /// (local transport only; over Zenoh, kill the process): from that
    /// tick on the agent takes no step, the world holds its robot still
    /// and every other agent and the books see it lost, and the plan's
    /// `on_agent_lost` decides what follows (docs/deploy.md).
    pub kills: Vec<(mission_kit::AgentId, f64)>,
    /// Agents whose process starts again at a simulated time (s), after a
    /// kill (local transport only): a new agent, knowing nothing but the
    /// plan, that joins the running team (docs/deploy.md).
    pub restarts: Vec<(mission_kit::AgentId, f64)>,
    /// Keep the run's numbers tick by tick (the report's `series`, behind
    /// `baton run --plots`).
    pub series: bool,
}

impl RunOptions {
    /// The scenario's own dt and time limit, over Zenoh in lockstep, a
    /// perfect radio seeded by the scenario's seed, no recording.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        RunOptions {
            dt: scenario.dt,
            max_time: scenario.max_time,
            transport: Transport::Zenoh,
            clock: Clock::Lockstep,
            radio: RadioConfig {
                seed: scenario.seed,
                ..RadioConfig::default()
            },
            recording: None,
            interrupt: Interrupt::never(),
            secure: None,
            kills: Vec::new(),
            restarts: Vec::new(),
            series: false,
        }
    }

    /// The same, stopped early by `interrupt`.
    pub fn with_interrupt(mut self, interrupt: Interrupt) -> Self {
        self.interrupt = interrupt;
        self
    }

    /// The same, on `transport`.
    pub fn with_transport(mut self, transport: Transport) -> Self {
        self.transport = transport;
        self
    }

    /// Checks the numbers and that the transport can do what is asked.
    pub fn check(&self) -> Result<(), RunError> {
        let bad = |m: String| Err(RunError::BadOptions(m));
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad(format!(
                "dt must be a positive number of seconds, got {}",
                self.dt
            ));
        }
        if !(self.max_time.is_finite() && self.max_time > 0.0) {
            return bad(format!(
                "max-time must be a positive number of seconds, got {}",
                self.max_time
            ));
        }
        if self.recording.is_some() && self.transport == Transport::Kinematic {
            return bad("the kinematic transport cannot be recorded (it has no world); use --transport local or zenoh".into());
        }
        if self.secure.is_some() && self.transport != Transport::Zenoh {
            return bad("secure mode needs the zenoh transport (it secures Zenoh's links)".into());
        }
        let faults = [
            ("--kill-agent", &self.kills),
            ("--restart-agent", &self.restarts),
        ];
        for (flag, list) in faults {
            if !list.is_empty() && self.transport != Transport::Local {
                return bad(format!(
                    "{flag} needs the local transport (over zenoh, kill or start the agent's process)"
                ));
            }
            if let Some((id, at)) = list.iter().find(|(_, at)| !(at.is_finite() && *at >= 0.0)) {
                return bad(format!(
                    "{flag} {}@{at}: the time must be a non-negative number of seconds",
                    id.0
                ));
            }
        }
        for &(id, at) in &self.restarts {
            if !self.kills.iter().any(|&(k, killed)| k == id && killed < at) {
                return bad(format!(
                    "--restart-agent {}@{at}: agent {} is not killed before then (--kill-agent {}@SECONDS)",
                    id.0, id.0, id.0
                ));
            }
        }
        if self.clock == Clock::Realtime && self.transport != Transport::Zenoh {
            return bad("real time needs the zenoh transport".into());
        }
        let r = &self.radio;
        if !r.is_perfect() && self.transport == Transport::Kinematic {
            return bad("radio delay and loss need the zenoh or local transport".into());
        }
        if let Err(e) = r.validate() {
            return bad(e);
        }
        Ok(())
    }

    /// Ticks of dt within the time limit.
    pub fn max_ticks(&self) -> u64 {
        (self.max_time / self.dt).ceil() as u64
    }

    /// What the run reports as its transport (`docs/report.md`).
    pub fn report_name(&self) -> &'static str {
        match (self.transport, self.clock) {
            (Transport::Zenoh, Clock::Lockstep) => "zenoh-lockstep",
            (Transport::Zenoh, Clock::Realtime) => "zenoh-realtime",
            (Transport::Local, _) => "local-lockstep",
            (Transport::Kinematic, _) => "kinematic",
        }
    }
}

/// Why a run could not start. A run that started always ends in a report.
#[derive(Debug, Error)]
pub enum RunError {
    #[error("invalid option: {0}")]
    BadOptions(String),
    /// The world, the sessions or the hosts could not be set up.
    #[error("{0}")]
    Setup(String),
}

impl RunError {
    /// A set-up error naming what failed: `"{what}: {e}"`.
    pub fn setup<E: std::fmt::Display>(what: &'static str) -> impl Fn(E) -> RunError {
        move |e| RunError::Setup(format!("{what}: {e}"))
    }
}
