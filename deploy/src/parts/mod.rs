//! The swarm's parts as separate processes: `baton world`, `baton agent`,
//! `baton viz` and `baton router` (DESIGN §8).
//!
//! `baton run` starts the world node and every agent host in one process;
//! these commands start them one by one, so a swarm can span processes and
//! machines. Every part opens its own Zenoh session from [`NetOpts`]
//! (`--listen`, `--connect`, `--zenoh-config`) and uses the swarm name
//! `--swarm` (default: the scenario's name, [`crate::swarm::default_swarm_name`];
//! `baton run` appends its process id and a counter to that name so runs
//! in one machine never mix).
//!
//! # Startup
//! The world process ([`world`]) prints `listening on <endpoint>` first
//! when it chose its endpoint itself; agents connect to it (gossip makes
//! them peers of each other). Each agent process ([`agent`]) starts an
//! [`agent::node::AgentHost`] for its agents, waits until it sees the
//! liveliness token of every agent of the scenario, and then declares
//! `baton/<swarm>/ready/agent/<id>` for each of its agents. The world
//! starts ticking once every robot is ready (or after the startup timeout,
//! naming the robots that are not), so no agent misses tick 0 or its
//! neighbours' first states.
//!
//! A `baton viz` bridge ([`viz`]) started before the agents declares
//! `baton/<swarm>/ready/viz/<id>` once it hears the world's and every
//! agent's liveliness token (so it has a link to each); `baton world
//! --wait-for-viz N` also waits for N of those, so the bridges record tick
//! 0 on. (The bridge's subscriber declarations are sent to an agent when
//! their link opens, so they are on the way before the bridge declares
//! ready and long before the world's first tick reaches the agent; Zenoh
//! does not promise that order across links, the test of it checks it.)
//!
//! # When an agent dies
//! An agent process that dies (crash, SIGKILL) loses its Zenoh session;
//! its liveliness tokens vanish within the TCP link's close (well under a
//! second on loopback). Then:
//! - the world logs `baton world: agent <id> lost …` on stderr, publishes
//!   `Event{AgentLost{id}}` on `baton/<swarm>/events`, stops waiting for
//!   the agent's commands and stops its robot (no command: zero velocity;
//!   the body stays in the world as an obstacle);
//! - the other agents drop it from their waits at once and keep running;
//!   its consensus values and sightings stop arriving and count as not
//!   heard. Required edges to it can no longer be kept by it: the
//!   survivors' safety filters still treat its last estimate as an
//!   obstacle, but a behavior that needs it (a consensus, a formation
//!   including it) does not complete, so the plan usually stops short of
//!   the end and the world runs on until `--max-time`;
//! - the world stops early when every agent is gone.
//!
//! # Ends and exit codes
//! - `baton world`: 0 when every agent finished the plan (the world stops
//!   then and prints the run's summary); 1 when `--max-time` passed, or
//!   every agent left, before that; 2 on a setup error. Ctrl-C stops it
//!   (exit 1).
//! - `baton agent`: 0 when the world stopped after all its agents finished
//!   the plan; 1 when the world stopped (or never came) before that; 2 on
//!   a setup error (e.g. an id the scenario does not have).
//!
//! # Layout
//! - this file: the shared options, [`router`].
//! - [`world`]: `baton world`.
//! - [`agent`]: `baton agent` and its id ranges.
//! - [`viz`]: `baton viz`, the Rerun bridge joining a running swarm.

pub mod agent;
pub mod viz;
pub mod world;

use ::agent::radio::RadioConfig;
use clap::Args;
use mission_kit::wire::Keys;
use net::NetConfig;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// How long parts wait for each other at startup.
pub const STARTUP: Duration = Duration::from_secs(60);
/// Lockstep deadlines as in `baton run`: generous, so the run does not
/// depend on the machine's load.
pub const HOST_WAIT_DEADLINE: Duration = Duration::from_secs(2);
pub const WORLD_DEADLINE: Duration = Duration::from_secs(4);

/// Zenoh options every part takes.
#[derive(Args, Clone, Debug, Default)]
pub struct NetOpts {
    /// Endpoint to listen on (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Endpoint to connect to (repeatable), e.g. the world's.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A Zenoh JSON5 config file to start from (listen/connect are added).
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
}

impl NetOpts {
    pub fn to_net(&self, listen: Vec<String>) -> NetConfig {
        NetConfig {
            listen,
            connect: self.connect.clone(),
            config_file: self.zenoh_config.clone(),
        }
    }
}

/// The paper's communication imperfections (Section V's robustness
/// test), applied by each agent's radio to what it hears from neighbours:
/// a uniformly distributed delay and independent packet loss. Range (the
/// world's link graph) always applies. `baton run` and `baton agent` take
/// them; the seed is `--seed`, mixed with each agent's id.
#[derive(Args, Clone, Debug, Default)]
pub struct RadioOpts {
    /// Smallest delay added to a neighbour's message (s of sim time).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    pub delay_min: f64,
    /// Largest delay added to a neighbour's message (s of sim time);
    /// delays are uniform in [--delay-min, --delay-max].
    #[arg(long, value_name = "SECONDS")]
    pub delay_max: Option<f64>,
    /// Probability that a neighbour's message is lost, in [0, 1).
    #[arg(long, value_name = "P", default_value_t = 0.0)]
    pub loss: f64,
}

impl RadioOpts {
    /// The radio these options describe, or an error naming the flag.
    pub fn to_config(&self, seed: u64) -> Result<RadioConfig, String> {
        let delay_max = self.delay_max.unwrap_or(self.delay_min);
        if !(self.delay_min >= 0.0 && self.delay_min.is_finite()) {
            return Err(format!(
                "--delay-min must be a finite number ≥ 0 s, got {}",
                self.delay_min
            ));
        }
        if !(delay_max >= self.delay_min && delay_max.is_finite()) {
            return Err(format!(
                "--delay-max must be finite and ≥ --delay-min ({} s), got {delay_max}",
                self.delay_min
            ));
        }
        if !(0.0..1.0).contains(&self.loss) {
            return Err(format!("--loss must be in [0, 1), got {}", self.loss));
        }
        let config = RadioConfig {
            delay_min: self.delay_min,
            delay_max,
            loss: self.loss,
            seed,
        };
        config.validate()?;
        Ok(config)
    }

    /// Whether the radio is imperfect at all.
    pub fn is_perfect(&self) -> bool {
        self.delay_min == 0.0 && self.delay_max.unwrap_or(0.0) == 0.0 && self.loss == 0.0
    }
}

/// Scenario options every part takes.
#[derive(Args, Clone, Debug)]
pub struct ScenarioOpts {
    /// The scenario's name (e.g. robotarium-5).
    pub scenario: String,
    /// Seed of the scenario's random start (must match across parts).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The swarm's name (default: the scenario's name; must match across
    /// parts).
    #[arg(long, value_name = "NAME")]
    pub swarm: Option<String>,
}

impl ScenarioOpts {
    pub fn build(&self) -> Result<(crate::Scenario, Keys), String> {
        let scenario = crate::scenarios::build(&self.scenario, self.seed).map_err(|e| {
            let known: Vec<String> = (crate::scenarios::SCENARIOS.iter())
                .map(|s| format!("  {:<16} {}", s.name, s.summary))
                .collect();
            format!("{e}\n{}", known.join("\n"))
        })?;
        let name = (self.swarm.clone())
            .unwrap_or_else(|| crate::swarm::default_swarm_name(&scenario.name));
        let keys = Keys::new(&name).map_err(|e| format!("swarm name {name:?}: {e}"))?;
        Ok((scenario, keys))
    }
}

/// `baton/<swarm>/ready/agent/<id>`: the agent sees every agent's token.
pub fn ready_key(keys: &Keys, id: u32) -> String {
    format!("baton/{}/ready/agent/{id}", keys.swarm())
}

/// `baton/<swarm>/ready/agent/*`
pub fn all_ready(keys: &Keys) -> String {
    format!("baton/{}/ready/agent/*", keys.swarm())
}

/// Prints a line on stdout and flushes it (others parse it).
pub fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

/// A multi-threaded runtime for a part, or exit code 2.
pub fn runtime() -> Result<tokio::runtime::Runtime, ExitCode> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| {
            eprintln!("baton: tokio runtime: {e}");
            ExitCode::from(2)
        })
}

/// Runs a part's async main on a fresh runtime and turns its outcome into
/// the process exit code: `Err((code, message))` prints
/// `baton <part>: <message>` on stderr.
pub fn block_on_part<F>(part: &str, future: F) -> ExitCode
where
    F: std::future::Future<Output = Result<(), (u8, String)>>,
{
    let rt = match runtime() {
        Ok(rt) => rt,
        Err(code) => return code,
    };
    match rt.block_on(future) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, msg)) => {
            eprintln!("baton {part}: {msg}");
            ExitCode::from(code)
        }
    }
}

/// `baton router`: an embedded Zenoh router (mode router, multicast
/// scouting off) listening on `listen` (default: a free loopback port,
/// printed as `listening on <endpoint>`), until Ctrl-C.
pub fn router(listen: Vec<String>) -> ExitCode {
    let rt = match runtime() {
        Ok(rt) => rt,
        Err(code) => return code,
    };
    rt.block_on(async move {
        let (listen, chosen) = match listen_or_free(listen) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("baton router: {e}");
                return ExitCode::from(2);
            }
        };
        let mut cfg = zenoh::Config::default();
        let list: Vec<String> = listen.iter().map(|s| format!("{s:?}")).collect();
        let settings = [
            ("mode", "\"router\"".to_string()),
            ("scouting/multicast/enabled", "false".to_string()),
            ("listen/endpoints", format!("[{}]", list.join(","))),
        ];
        for (key, value) in settings {
            if let Err(e) = cfg.insert_json5(key, &value) {
                eprintln!("baton router: zenoh setting {key} = {value}: {e}");
                return ExitCode::from(2);
            }
        }
        let session = match zenoh::open(cfg).await {
            Ok(s) => s,
            Err(e) => {
                eprintln!("baton router: opening the zenoh router failed: {e}");
                return ExitCode::from(2);
            }
        };
        if let Some(ep) = chosen {
            say(&format!("listening on {ep}"));
        }
        let _ = tokio::signal::ctrl_c().await;
        let _ = session.close().await;
        ExitCode::SUCCESS
    })
}

/// `listen`, or a free loopback endpoint (also returned) when empty.
pub fn listen_or_free(listen: Vec<String>) -> Result<(Vec<String>, Option<String>), String> {
    if !listen.is_empty() {
        return Ok((listen, None));
    }
    let ep = net::free_loopback_endpoint().map_err(|e| e.to_string())?;
    Ok((vec![ep.clone()], Some(ep)))
}
