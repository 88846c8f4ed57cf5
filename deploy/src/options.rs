//! Flags that several subcommands share, and their translation into the
//! engine's types.

use clap::Args;
use engine::Scenario;
use engine::parts::join::Joining;
use engine::parts::{PartError, swarm_keys};
use net::{Identity, NetConfig, Secure, SessionMode};
use std::path::PathBuf;
use viz::Target;
use wire::Keys;

/// Zenoh options every part takes.
#[derive(Args, Clone, Debug, Default)]
pub struct NetOpts {
    /// Zenoh endpoint to listen on (repeatable), e.g. tcp/0.0.0.0:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Zenoh endpoint to connect to (repeatable), e.g. the world's or a
    /// router's: tcp/192.168.1.10:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A Zenoh JSON5 config file to start from (--listen/--connect are
    /// added to it; deploy/zenoh/ has one per topology).
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Zenoh mode: `client` (talks through the router or world it
    /// connects to; the default when it only connects) or `peer` (the
    /// default when it listens: others and gossiped peers connect to its
    /// --listen endpoints, which must be reachable from their hosts).
    #[arg(long, value_name = "MODE", value_parser = ["peer", "client"])]
    pub mode: Option<String>,
    /// Secure mode: mutual TLS and access control with the certificates
    /// `baton certs DIR` wrote (this part's own, the CA's, access.json5);
    /// every endpoint is then tls/… (docs/security.md).
    #[arg(long, value_name = "DIR")]
    pub secure: Option<PathBuf>,
}

impl NetOpts {
    /// The session settings of part `who` (in secure mode its certificate;
    /// an agent host opens one session per agent, each its own).
    pub fn to_net(&self, who: Identity) -> NetConfig {
        let mode = match self.mode.as_deref() {
            Some("client") => SessionMode::Client,
            Some(_) => SessionMode::Peer,
            None => NetConfig::default_mode(&self.listen, &self.connect),
        };
        NetConfig {
            mode,
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            config_file: self.zenoh_config.clone(),
            secure: self.secure.as_ref().map(|dir| Secure::new(dir, who)),
        }
    }
}

/// The paper's communication imperfections (Section V's robustness test),
/// applied by each agent's radio to what it hears from neighbours: a
/// uniformly distributed delay and independent packet loss. Range (the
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
    pub fn to_config(&self, seed: u64) -> Result<agent::radio::RadioConfig, String> {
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
        let config = agent::radio::RadioConfig {
            delay_min: self.delay_min,
            delay_max,
            loss: self.loss,
            seed,
        };
        config.validate()?;
        Ok(config)
    }
}

/// Scenario options every part takes.
#[derive(Args, Clone, Debug)]
pub struct ScenarioOpts {
    /// The scenario's name (e.g. robotarium-5) or a plan file (.toml).
    pub scenario: String,
    /// Seed of the scenario's random start (must match across parts).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Change a plan field before the run, e.g. `--set framework.gamma=1.0`
    /// or `--set stage.3.teams.all.speed=0.1` (repeatable; the edited plan
    /// is the one hashed and served, so every part needs the same).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<engine::PlanSet>,
    /// The swarm's name (default: the scenario's name; must match across
    /// parts).
    #[arg(long, value_name = "NAME")]
    pub swarm: Option<String>,
}

impl ScenarioOpts {
    /// The scenario and its swarm's keys, or a set-up error listing the
    /// known scenarios.
    pub fn build(&self) -> Result<(Scenario, Keys), PartError> {
        let scenario =
            build_scenario(&self.scenario, self.seed, &self.set).map_err(PartError::Setup)?;
        let keys = swarm_keys(&scenario, self.swarm.as_deref())?;
        Ok((scenario, keys))
    }
}

/// The plan options of a part that joins a world (agent, viz): the plan is
/// optional, the world serves its own.
#[derive(Args, Clone, Debug)]
pub struct JoinOpts {
    /// The scenario's name (e.g. robotarium-5) or a plan file (.toml); by
    /// default the world's, fetched from it. Given, it is checked against
    /// the world's (same plan and seed, or the part refuses to run).
    pub scenario: Option<String>,
    /// Seed of the scenario's random start (default: the world's; with a
    /// scenario given, 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Change a plan field of the scenario given (with none, the world's plan is taken as served), e.g. `--set framework.gamma=1.0`
    /// or `--set stage.3.teams.all.speed=0.1` (repeatable; the edited plan
    /// is the one hashed and served, so every part needs the same).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<engine::PlanSet>,
    /// The swarm's name (default: the scenario's; with no scenario, the
    /// one swarm whose world answers).
    #[arg(long, value_name = "NAME")]
    pub swarm: Option<String>,
}

impl JoinOpts {
    /// What the part knows of the plan before it asks the world.
    pub fn to_joining(&self) -> Result<Joining, PartError> {
        let scenario = match &self.scenario {
            Some(name) => Some(
                build_scenario(name, self.seed.unwrap_or(0), &self.set)
                    .map_err(PartError::Setup)?,
            ),
            None => None,
        };
        Ok(Joining {
            scenario,
            swarm: self.swarm.clone(),
            seed: self.seed,
        })
    }
}

/// `A..B` (B excluded) or `A..=B` (B included), the value of option
/// `flag`, as a half-open range; an empty one is an error.
pub fn parse_span(text: &str, flag: &str) -> Result<std::ops::Range<u64>, String> {
    let bad = || format!("{flag} {text:?}: expected A..B (B excluded) or A..=B");
    let (a, b, inclusive) = match text.split_once("..=") {
        Some((a, b)) => (a, b, true),
        None => {
            let (a, b) = text.split_once("..").ok_or_else(bad)?;
            (a, b, false)
        }
    };
    let a: u64 = a.trim().parse().map_err(|_| bad())?;
    let b: u64 = b.trim().parse().map_err(|_| bad())?;
    let end = if inclusive {
        b.checked_add(1).ok_or_else(bad)?
    } else {
        b
    };
    if end <= a {
        return Err(format!("{flag} {text:?} is empty"));
    }
    Ok(a..end)
}

/// The scenario `name` with `seed` and its plan changed by `sets`, or an
/// error that lists the known ones.
pub fn build_scenario(name: &str, seed: u64, sets: &[engine::PlanSet]) -> Result<Scenario, String> {
    engine::scenario::build_set(name, seed, sets).map_err(|e| {
        let known: Vec<String> = (engine::SCENARIOS.iter())
            .map(|s| format!("  {:<20} {}", s.name, s.summary))
            .collect();
        match e {
            engine::ScenarioError::Unknown { .. } => format!("{e}\n{}", known.join("\n")),
            other => other.to_string(),
        }
    })
}

/// Where `baton run` records (one of these, or the default file).
#[derive(Args, Clone, Debug, Default)]
pub struct RecordOpts {
    /// Save the Rerun recording to this file (default: <scenario>.rrd).
    #[arg(long, value_name = "FILE.rrd", group = "recording")]
    pub save: Option<PathBuf>,
    /// Start a Rerun viewer and stream to it (`rerun` on the PATH).
    #[arg(long, group = "recording")]
    pub spawn: bool,
    /// Stream to a running Rerun viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL", group = "recording")]
    pub viewer: Option<String>,
    /// Do not record.
    #[arg(long, group = "recording")]
    pub no_recording: bool,
}

impl RecordOpts {
    /// Whether a target was named (`--save`, `--spawn`, `--viewer`).
    pub fn named(&self) -> bool {
        self.save.is_some() || self.spawn || self.viewer.is_some()
    }

    /// The target, `None` with `--no-recording`.
    pub fn target(&self, scenario: &str) -> Option<Target> {
        if self.no_recording {
            None
        } else if self.spawn {
            Some(Target::Spawn)
        } else if let Some(url) = &self.viewer {
            Some(Target::Connect(url.clone()))
        } else {
            Some(match &self.save {
                Some(path) => Target::Save(path.clone()),
                None => engine::recording::default_target(scenario),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_target_is_a_file_named_after_the_scenario() {
        let opts = RecordOpts::default();
        assert_eq!(
            opts.target("robotarium-5"),
            Some(Target::Save("robotarium-5.rrd".into()))
        );
        let none = RecordOpts {
            no_recording: true,
            ..RecordOpts::default()
        };
        assert_eq!(none.target("x"), None);
    }

    #[test]
    fn radio_flags_are_checked_by_name() {
        let bad = RadioOpts {
            loss: 1.5,
            ..RadioOpts::default()
        };
        assert!(bad.to_config(0).unwrap_err().contains("--loss"));
        let slow = RadioOpts {
            delay_min: 0.1,
            delay_max: Some(0.05),
            ..RadioOpts::default()
        };
        assert!(slow.to_config(0).unwrap_err().contains("--delay-max"));
    }
}
