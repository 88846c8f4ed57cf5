//! `baton run`: a scenario to the end of its plan, with a summary.

use crate::logging::{Progress, say};
use crate::options::{RadioOpts, RecordOpts, build_scenario};
use clap::{Args, ValueEnum};
use engine::recording::how_to_open;
use engine::report::Entry;
use engine::{Clock, RunEvent, RunOptions, TeamEvent, Transport};
use std::path::PathBuf;
use std::process::ExitCode;

/// What carries the swarm (see `engine::Transport`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TransportArg {
    /// The world node and one agent host per agent as Zenoh peers on
    /// 127.0.0.1, all in this process (recorded by default).
    Zenoh,
    /// No network: the same world (rapier2d, walls, sensors, subject) and
    /// agent code stepped in one loop in lockstep; the fastest faithful
    /// run; no message counters; recorded when given --save, --spawn or
    /// --viewer.
    Local,
    /// No network, no physics: the agents' brains in one loop with Euler
    /// integration and a range radio (no walls, sensors or contacts).
    #[value(alias = "inproc")]
    Kinematic,
}

impl From<TransportArg> for Transport {
    fn from(t: TransportArg) -> Transport {
        match t {
            TransportArg::Zenoh => Transport::Zenoh,
            TransportArg::Local => Transport::Local,
            TransportArg::Kinematic => Transport::Kinematic,
        }
    }
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// The scenario's name (e.g. robotarium-5) or a plan file (.toml).
    pub scenario: String,
    /// Seed of the scenario's random start.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run seeds A to B − 1 one after another (e.g. `--seeds 0..10`;
    /// `0..=9` includes 9): one JSON report per seed and `summary.csv`, one
    /// row per seed, in --report-dir. Nothing is recorded.
    #[arg(long, value_name = "A..B", value_parser = crate::sweep::parse_seeds, conflicts_with_all = ["seed", "report"])]
    pub seeds: Option<std::ops::Range<u64>>,
    /// With --seeds: the folder for the reports and summary.csv (default:
    /// <scenario>-seeds).
    #[arg(long, value_name = "DIR", requires = "seeds")]
    pub report_dir: Option<PathBuf>,
    /// Change a plan field before the run, e.g. `--set framework.gamma=1.0`
    /// or `--set stage.3.teams.all.speed=0.1` (repeatable; the dotted path
    /// as the plan file nests it, `[[stage]]` entries counted from 0).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<engine::PlanSet>,
    /// Write the run's figures (consensus.png: σ and η; control.png: mean
    /// ‖u‖ with its min–max band; transitions.png: assembly against the
    /// bound) and their numbers (series.csv) into DIR; with --seeds, one
    /// folder per seed, DIR/seed-N.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Also write the report as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
    /// Time step in seconds (default: the scenario's).
    #[arg(long, value_name = "SECONDS")]
    pub dt: Option<f64>,
    /// Give up after this much simulated time (default: the scenario's).
    #[arg(long, value_name = "SECONDS")]
    pub max_time: Option<f64>,
    /// What carries the swarm.
    #[arg(long, value_enum, default_value_t = TransportArg::Zenoh)]
    pub transport: TransportArg,
    /// Zenoh: step the world when every agent answered (the default).
    #[arg(long, conflicts_with = "realtime")]
    pub lockstep: bool,
    /// Zenoh: step the world every dt of wall time (sim time = wall time).
    #[arg(long)]
    pub realtime: bool,
    #[command(flatten)]
    pub radio: RadioOpts,
    /// Zenoh: secure mode with the certificates `baton certs DIR` wrote
    /// (mutual TLS on every link, access control by certificate).
    #[arg(long, value_name = "DIR")]
    pub secure: Option<PathBuf>,
    /// Rerun recording: a Zenoh run saves to <scenario>.rrd by default; a
    /// local run records when given --save, --spawn or --viewer.
    #[command(flatten)]
    pub record: RecordOpts,
    /// Local transport: kill agent ID's process at SECONDS of simulated
    /// time (repeatable), e.g. `--kill-agent 3@12.5`; the plan's
    /// `on_agent_lost` decides what follows.
    #[arg(long, value_name = "ID@SECONDS", value_parser = parse_kill)]
    pub kill_agent: Vec<(mission_kit::AgentId, f64)>,
    /// Local transport: start agent ID again at SECONDS, after its
    /// --kill-agent (a new process that joins the running team).
    #[arg(long, value_name = "ID@SECONDS", value_parser = parse_kill)]
    pub restart_agent: Vec<(mission_kit::AgentId, f64)>,
}

/// `3@12.5` → (agent 3, 12.5 s).
fn parse_kill(text: &str) -> Result<(mission_kit::AgentId, f64), String> {
    let (id, at) = (text.split_once('@'))
        .ok_or_else(|| format!("`{text}`: expected ID@SECONDS, e.g. 3@12.5"))?;
    let id: u32 = (id.trim().parse())
        .map_err(|_| format!("`{text}`: `{id}` is not an agent id (a whole number)"))?;
    let at: f64 =
        (at.trim().parse()).map_err(|_| format!("`{text}`: `{at}` is not a number of seconds"))?;
    Ok((mission_kit::AgentId(id), at))
}

/// Runs `baton run`; returns the exit code (0 finished, 1 not finished or
/// the report could not be written, 2 bad arguments or set-up failure).
pub fn main(args: RunArgs) -> ExitCode {
    if let Some(seeds) = args.seeds.clone() {
        return crate::sweep::main(&args, seeds);
    }
    let interrupt = crate::parts::interrupt_on_signals("baton run");
    let (report, options) = match run_seed(&args, args.seed, true, interrupt) {
        Ok(done) => done,
        Err((msg, code)) => return fail(msg, code),
    };
    if let Some(path) = &args.report {
        if let Err(e) = report.write(path) {
            return fail(e, 1);
        }
        say(&format!("report written to {}", path.display()));
    }
    match report.failure(options.max_time) {
        Some(msg) => fail(msg, 1),
        None => ExitCode::SUCCESS,
    }
}

/// Prints `baton: msg` and gives exit code `code`.
pub fn fail(msg: String, code: u8) -> ExitCode {
    eprintln!("baton: {msg}");
    ExitCode::from(code)
}

/// One run of `args`' scenario with `seed` (recorded if `record` and the
/// transport records), its summary printed, stopped early by `interrupt`;
/// the report and the options it ran with, or the message and exit code of
/// a failure to start.
pub fn run_seed(
    args: &RunArgs,
    seed: u64,
    record: bool,
    interrupt: engine::Interrupt,
) -> Result<(engine::RunReport, RunOptions), (String, u8)> {
    let scenario = build_scenario(&args.scenario, seed, &args.set).map_err(|e| (e, 2))?;
    let radio = args.radio.to_config(seed).map_err(|e| (e, 2))?;
    let transport = Transport::from(args.transport);
    let mut options = RunOptions::for_scenario(&scenario)
        .with_transport(transport)
        .with_interrupt(interrupt);
    options.dt = args.dt.unwrap_or(options.dt);
    options.max_time = args.max_time.unwrap_or(options.max_time);
    options.radio = radio;
    options.secure = args.secure.clone();
    options.kills = args.kill_agent.clone();
    options.restarts = args.restart_agent.clone();
    options.series = args.plots.is_some();
    if args.realtime {
        options.clock = Clock::Realtime;
    }
    let target = args.record.target(&scenario.name).filter(|_| record);
    options.recording = match transport {
        Transport::Zenoh => target,
        // The fast mode records only when asked to (`--save` and the like).
        Transport::Local => target.filter(|_| args.record.named()),
        Transport::Kinematic => {
            if args.record.named() {
                say("(the kinematic transport is not recorded: it has no world to show)");
            }
            None
        }
    };
    options.check().map_err(|e| (e.to_string(), 2))?;
    let how = match (transport, options.clock) {
        (Transport::Kinematic, _) => "kinematic, in one loop",
        (Transport::Local, _) => "world and agents in one loop, lockstep",
        (Transport::Zenoh, Clock::Lockstep) => "zenoh on 127.0.0.1, lockstep",
        (Transport::Zenoh, Clock::Realtime) => "zenoh on 127.0.0.1, real time",
    };
    let r = &options.radio;
    let radio_note = if r.delay_max > 0.0 || r.loss > 0.0 {
        format!(
            ", radio delay U[{}, {}] s, loss {}",
            r.delay_min, r.delay_max, r.loss
        )
    } else {
        String::new()
    };
    say(&format!(
        "baton run {} (seed {}, dt {} s, max time {} s, {} robots, {how}{radio_note})",
        scenario.name,
        scenario.seed,
        options.dt,
        options.max_time,
        scenario.start.len()
    ));
    let mut shown = Shown {
        progress: Progress::new(options.max_time),
        scenario: &scenario,
    };
    let outcome = engine::run(&scenario, &options, &mut |event| shown.event(event));
    let progress = shown.progress;
    progress.finish();
    let report = outcome.map_err(|e| (e.to_string(), 2))?;
    say(&report.summary());
    if let (Some(target), Some(r)) = (&options.recording, &report.recording) {
        say(&format!(
            "recording: {} frames, {} transitions; missing {} ticks, {} states, {} telemetry",
            r.frames, r.transitions, r.ticks_missing, r.states_missing, r.telemetry_missing
        ));
        if let Some(e) = &r.flush_error {
            eprintln!("baton: flushing the recording failed: {e}");
        }
        say(&how_to_open(target));
    }
    if let Some(dir) = &args.plots {
        let dir = match args.seeds {
            Some(_) => dir.join(format!("seed-{seed}")),
            None => dir.clone(),
        };
        let thresholds = match scenario.config.consensus {
            agent::consensus::ConsensusRule::Averaging { sigma_bar, eta_bar } => {
                Some(plot::Thresholds { sigma_bar, eta_bar })
            }
            agent::consensus::ConsensusRule::MinPlus { .. } => None,
        };
        // A figure that cannot be written does not cost the run its
        // report: said here, the report is still written.
        match plot::write_run_plots(&report, thresholds, &dir) {
            Ok(written) => say(&format!(
                "plots written to {}: {}",
                dir.display(),
                (written.iter())
                    .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            Err(e) => eprintln!("baton: the plots were not written: {e}"),
        }
    }
    Ok((report, options))
}

/// What `baton run` shows as the run goes: the team's phase changes (with
/// a banner when a mission phase starts), the swarm's address, and the
/// progress line (sim time, and the phase every agent has reached).
struct Shown<'a> {
    progress: Progress,
    scenario: &'a engine::Scenario,
}

impl Shown<'_> {
    fn event(&mut self, event: RunEvent<'_>) {
        match event {
            RunEvent::Team(e) => self.team(e),
            RunEvent::Progress { time } => self.progress.time(time),
            RunEvent::Swarm { name, endpoint } => {
                let s = self.scenario;
                self.progress.println(&format!(
                    "swarm {name} on {endpoint} (attach: baton viz {} --seed {} \
                     --swarm {name} --connect {endpoint})",
                    s.name, s.seed
                ));
            }
        }
    }

    fn team(&mut self, e: &TeamEvent) {
        if e.mode == "assemble"
            && e.entry != Entry::Last
            && let Some(phase) = self.scenario.phase_starting_at(e.k)
        {
            let banner = format!("[{:8.3} s] ===== phase {phase} =====", e.time);
            self.progress.println(&banner);
        }
        if e.entered == e.team {
            // The line shows how far the whole team is.
            self.progress.phase(&match self.scenario.phase_of(e.k) {
                Some(p) => format!("{p}: {}", e.label),
                None => e.label.clone(),
            });
        }
        self.progress.println(&e.line());
    }
}
