//! What a run reports: the team's phase changes as they happen, and a final
//! summary (times, transitions against their finite-time bounds, safety and
//! connectivity, filter counters), printable and serialisable as JSON;
//! from it, each team's switch spreads ([`RunReport::switch_spreads`]).
//!
//! Behaviors are numbered from 0 here, as in the code (`Phase::k`); the
//! text adds each behavior's name so nobody has to count.

mod mission;
mod recording;
mod series;
mod spread;
mod timing;
mod work;

pub use mission::{MissionOutcome, PhaseSpan};
pub use recording::RecordingSummary;
pub use series::{ConsensusSample, Series, SeriesRow, Spread};
pub use spread::{SwitchSpread, switch_spreads};
pub use timing::{TickClock, WallTimes};
pub use work::LoopWork;

use serde::Serialize;
use std::fmt::Write as _;

/// The report's layout version: raised when a field changes meaning or
/// goes away (added fields do not raise it). See `docs/report.md`.
pub const REPORT_SCHEMA_VERSION: u32 = 2;

/// What produced a report: Baton's version, the plan and the framework's
/// parameters, so a report read later says how to run it again.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Provenance {
    /// [`REPORT_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The `baton-engine` crate's version (Cargo's).
    pub baton_version: String,
    /// The plan's name (`mission.name`) and the SHA-256 of its file's text.
    pub plan: String,
    pub plan_hash: String,
    pub framework: FrameworkParameters,
}

/// The framework's parameters of a run (docs/design.md, "The maths").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameworkParameters {
    /// Δ, the radio range that defines an edge (m).
    pub delta: f64,
    /// Dₐ, the safety distance between robots (m).
    pub safety_distance: f64,
    /// u_max (m/s), `null` when unbounded.
    pub u_max: Option<f64>,
    /// ᾱ(h) = γ·sign(h)·|h|^ρ of the connectivity rows.
    pub gamma: f64,
    pub rho: f64,
    /// The collision rows' class-K function, e.g. `linear(10)`.
    pub collision: String,
    /// `min-plus(n = 5)` or `averaging(sigma_bar = …, eta_bar = …)`.
    pub consensus: String,
    /// `fcbf` or `rendezvous-glue` (how transitions move the robots).
    pub transition: String,
    /// `single-integrator`, or `unicycle(d = 0.05)` with the near-identity
    /// map's projection distance (the rows then use Δ − 2d and Dₐ + 2d on
    /// the controlled points; `delta` and `safety_distance` above are the
    /// robots' own).
    pub robots: String,
}

/// Why a run stopped (the report's `stopped`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stopped {
    /// Every agent finished the plan.
    Finished,
    /// The time limit (`--max-time`) came first.
    #[default]
    MaxTime,
    /// Every agent left (or was lost) before the plan finished.
    EveryoneLeft,
    /// Interrupted from outside (Ctrl-C, SIGTERM).
    Interrupted,
    /// An agent was lost and the plan says `on_agent_lost = "abort"`.
    AgentLost,
}

impl Stopped {
    /// The name the JSON report gives it (`"max_time"`, …).
    pub fn name(self) -> &'static str {
        match self {
            Stopped::Finished => "finished",
            Stopped::MaxTime => "max_time",
            Stopped::EveryoneLeft => "everyone_left",
            Stopped::Interrupted => "interrupted",
            Stopped::AgentLost => "agent_lost",
        }
    }
}

/// An agent the world lost during a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LostAgent {
    pub id: u32,
    /// The tick and simulated time at which the world noticed.
    pub tick: u64,
    pub time: f64,
}

/// Whether a team event marks the first agent entering a phase or the last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Entry {
    First,
    Last,
    /// The first is also the last (the start, or a one-robot team).
    All,
}

/// A phase change of the team: an agent entering a phase, reported for
/// the first agent to enter it and for the last.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamEvent {
    pub time: f64,
    pub tick: u64,
    /// Behavior index (from 0); equal to the plan length once finished.
    pub k: u32,
    /// `"assemble"` or `"execute"` (or `"finished"` past the last behavior).
    pub mode: String,
    /// What the phase is, e.g. `assemble graph of 1 (formation-with-leader)`.
    pub label: String,
    pub entry: Entry,
    /// The agent whose step made the event.
    pub agent: u32,
    /// Agents in this phase or later, and the team size.
    pub entered: usize,
    pub team: usize,
}

impl TeamEvent {
    /// One line for the terminal.
    pub fn line(&self) -> String {
        let who = match self.entry {
            Entry::All if self.tick == 0 => format!("all {} agents", self.team),
            Entry::All => format!("all {} agents in the same tick", self.team),
            Entry::First => format!("first agent: {}", self.agent),
            Entry::Last => format!("all {} agents (last: {})", self.team, self.agent),
        };
        format!("[{:8.3} s] {:<46} {}", self.time, self.label, who)
    }
}

/// What a run says while it runs (`on_event` of the transports).
#[derive(Clone, Copy, Debug)]
pub enum RunEvent<'a> {
    /// A team phase change (the first or the last agent entering a phase).
    Team(&'a TeamEvent),
    /// Simulated time counted so far (s), once per counted tick.
    Progress { time: f64 },
    /// Zenoh runs, before the first tick: the swarm's name and the world's
    /// endpoint, for `baton viz --swarm NAME --connect ENDPOINT` or any
    /// Zenoh client to attach.
    Swarm { name: &'a str, endpoint: &'a str },
}

/// One required edge that a transition had to build.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeReport {
    pub a: u32,
    pub b: u32,
    /// Distance when the first agent entered the assembly phase (m).
    pub distance_at_start: f64,
    /// h₀ = Δ² − d² at that moment.
    pub h0: f64,
    /// FiniteTimeAlpha::time_bound(h₀) (s): the paper's bound, which
    /// assumes unbounded inputs.
    pub bound: f64,
    /// The least time the input bound allows: both ends at u_max straight
    /// towards each other, (d − Δ)/(2·u_max) (s; 0 when already within Δ
    /// or without u_max).
    pub input_limited_time: f64,
    /// Distance when the first / the last agent entered execution (m).
    pub distance_at_first_execute: Option<f64>,
    pub distance_at_last_execute: Option<f64>,
}

/// One transition: from the first agent entering Assemble(k) to the last
/// agent entering Execute(k).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransitionReport {
    pub k: u32,
    pub behavior: String,
    pub start: f64,
    /// When the last agent entered Execute(k), if it did.
    pub end: Option<f64>,
    pub duration: Option<f64>,
    /// The first time every new edge was within Δ (what the bound bounds).
    pub assembled_at: Option<f64>,
    /// Max over new edges of the finite-time bound at the start (s).
    pub bound: f64,
    /// Max over new edges of [`EdgeReport::input_limited_time`] (s).
    pub input_limited_time: f64,
    /// Whether the bound can hold at all: `false` when u_max makes some
    /// edge take longer than its bound even at full speed (the bound is
    /// then meaningless for this transition; the run warns).
    pub bound_reachable: bool,
    pub new_edges: Vec<EdgeReport>,
    /// Agent-steps of the transition whose QP needed slack on connectivity
    /// rows, or had to brake (summed over agents).
    pub relaxed_steps: u64,
    pub braked_steps: u64,
    /// Whether any agent needed slack during the transition: the
    /// finite-time bound is only guaranteed without it.
    pub needed_slack: bool,
    /// Over the transition's ticks (start to end, or to the run's end):
    /// the mean of the robots' mean speed ‖u‖ (m/s), and the largest speed
    /// of a robot; `null` before a tick of it is counted.
    pub mean_speed: Option<f64>,
    pub max_speed: Option<f64>,
}

/// One agent's safety-filter counters (agent::safety::FilterCounters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct AgentCounters {
    pub id: u32,
    pub steps: u64,
    pub relaxed: u64,
    pub braked: u64,
    pub solver_faults: u64,
}

/// One behavior as one agent ran it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BehaviorSpan {
    pub k: u32,
    pub behavior: String,
    /// The behavior this agent ran in it: in a stage of teams, its team's
    /// (e.g. `perimeter-patrol`); otherwise `behavior` again.
    pub ran: String,
    /// When the agent entered Execute(k) (s).
    pub start: f64,
    /// When it left: entered Assemble(k+1), or finished the plan (s);
    /// `null` if it was still running at the end.
    pub end: Option<f64>,
}

/// One agent's run: the behaviors it executed and its control effort.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgentTimeline {
    pub id: u32,
    /// ∫‖u‖² dt over the run (m²/s), u the velocity the robot executed.
    pub control_effort: f64,
    pub behaviors: Vec<BehaviorSpan>,
}

/// The first required edge seen in range but cut by a wall: which pair,
/// when, and in which behavior (so a plan's author can find the corner).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OccludedEdge {
    pub a: u32,
    pub b: u32,
    pub time: f64,
    pub behavior: String,
    /// Centre-to-centre distance then (m, within Δ).
    pub distance: f64,
}

/// Contacts the rapier world saw up to the run's last tick, and its
/// hand-overs (runs with a world).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WorldContacts {
    /// Robot–robot / robot–wall pairs that started touching.
    pub robot_robot: u64,
    pub robot_wall: u64,
    /// Sum over ticks of pairs touching.
    pub robot_robot_ticks: u64,
    pub robot_wall_ticks: u64,
    /// Commands the world clipped to the speed limit.
    pub clipped_commands: u64,
    /// Teams the world handed over between a building and its inset
    /// (two-scale maps, docs/design.md §6; not written when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub hand_overs: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// What went over Zenoh in a run, and how it was timed. These numbers
/// depend on scheduling (the world runs on after the team finishes until
/// it is stopped), so two runs of one seed may differ here only.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MessageCounters {
    /// Ticks the world published in all (≥ the report's `ticks`).
    pub world_ticks: u64,
    /// Payloads the agent hosts received (ticks and states) and dropped.
    pub host_received: u64,
    pub host_dropped: u64,
    /// Radio: states offered, delivered, lost, dropped as out of range.
    pub radio_sent: u64,
    pub radio_delivered: u64,
    pub radio_lost: u64,
    pub radio_out_of_range: u64,
    /// Commands the world received, used, and ignored (late, duplicate…).
    pub world_commands_received: u64,
    pub world_commands_accepted: u64,
    pub world_commands_ignored: u64,
    pub world_commands_dropped: u64,
    /// Lockstep steps the world took at its deadline, and the answers
    /// missing then; agent steps taken at the host's wait deadline.
    pub world_deadline_steps: u64,
    pub world_missed_answers: u64,
    pub host_deadline_waits: u64,
    /// Real-time steps skipped because the world fell behind.
    pub realtime_skipped: u64,
    /// States and telemetry the run's monitor decoded and dropped.
    pub monitor_received: u64,
    pub monitor_dropped: u64,
    /// Refused by source (`net::trust`, docs/security.md): commands the
    /// world refused, ticks and states the hosts refused, and `alive`
    /// tokens of a part already bound to another session's key.
    pub world_refused_source: u64,
    pub world_tokens_refused: u64,
    pub host_refused_source: u64,
    pub host_tokens_refused: u64,
    /// Trusted messages dropped at a full inbox (a flood from a part's
    /// own session): the world's commands, the hosts' ticks and states.
    pub world_inbox_full: u64,
    pub host_inbox_full: u64,
    /// Per robot (by id): its agent's commands the world used, the steps
    /// its robot took on a fresh or an older command or held still with
    /// none while the agent was alive, and its longest silence (s, wall).
    pub world_answers: std::collections::BTreeMap<u32, world::node::AgentAnswers>,
}

/// The summary of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunReport {
    /// What produced this report.
    pub provenance: Provenance,
    /// `zenoh-lockstep`, `zenoh-realtime`, `local-lockstep` or `kinematic`
    /// (`… (world process)` from `baton world`); see `docs/report.md`.
    pub transport: String,
    pub scenario: String,
    pub seed: u64,
    pub dt: f64,
    pub team: usize,
    /// Every agent finished the plan.
    pub finished: bool,
    /// Where the agents were when an unfinished run stopped, e.g.
    /// `agent(s) 1, 2 in execute 1 (formation-with-leader)`; `null` when
    /// the run finished.
    pub unfinished: Option<String>,
    /// Why the run stopped.
    pub stopped: Stopped,
    /// Agents the world lost during the run (their liveliness token went:
    /// a process that died or a host cut off), in the order lost.
    pub lost: Vec<LostAgent>,
    /// Under `on_agent_lost = "drop"`, why the plan could not go on
    /// without the agents lost (the run then stopped: `agent_lost`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drop_refused: Option<String>,
    pub sim_time: f64,
    pub ticks: u64,
    pub wall_time: f64,
    pub events: Vec<TeamEvent>,
    /// Agent phase switches: each agent entering a new phase counts once
    /// (each is one `PhaseEntered` event on `baton/S/events`).
    pub switches: u64,
    pub transitions: Vec<TransitionReport>,
    /// Δ and Dₐ of the run (m).
    pub delta: f64,
    pub safety_distance: f64,
    /// Smallest distance between two robots over the run (m), its pair and time.
    pub min_distance: f64,
    pub min_distance_pair: (u32, u32),
    pub min_distance_time: f64,
    /// Ticks with two robots closer than Dₐ − `collision_tolerance`.
    pub collision_ticks: u64,
    pub collision_tolerance: f64,
    /// Ticks with an edge of a running behavior's graph longer than
    /// Δ + `connectivity_tolerance`, and the longest such edge seen (m).
    pub connectivity_violations: u64,
    /// Of those, ticks with a required edge in range but cut by a wall
    /// (not in the world's link graph; 0 without a world).
    pub occluded_required_edges: u64,
    pub first_occluded_edge: Option<OccludedEdge>,
    pub connectivity_tolerance: f64,
    pub max_required_edge: f64,
    /// Ticks with an extra constraint (Section V-B: a `keep` of an
    /// executing stage) broken by more than `connectivity_tolerance`, and
    /// the largest excess seen (m; negative: always kept with that margin;
    /// `null` if the plan has none).
    pub keep_violations: u64,
    pub max_keep_excess: Option<f64>,
    pub relaxed: u64,
    pub braked: u64,
    pub solver_faults: u64,
    pub agents: Vec<AgentCounters>,
    /// Per agent: behaviors with start and end, control effort.
    pub timelines: Vec<AgentTimeline>,
    /// The rapier world's contacts (Zenoh runs only).
    pub world: Option<WorldContacts>,
    /// Message counters (Zenoh runs only).
    pub messages: Option<MessageCounters>,
    /// The agents' radio imperfections (Zenoh runs only).
    pub radio: Option<RadioSettings>,
    /// What the Rerun bridge recorded (recorded runs only).
    pub recording: Option<RecordingSummary>,
    /// Simulated seconds per wall-clock second (sim_time / wall_time).
    pub real_time_factor: f64,
    /// Wall-clock time from one tick to the next, as the books saw the
    /// ticks arrive (measured, not deterministic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tick_wall: Option<WallTimes>,
    /// Wall-clock time of one tick's control step: every agent's radio,
    /// brain and QP (in-process runs only; measured, not deterministic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_wall: Option<WallTimes>,
    /// Per tick, every agent's brain step (behavior, consensus, rows and
    /// QP; no radio, no messages) summed over the agents: the swarm's
    /// control law on one core (in-process runs only; measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brain_time: Option<WallTimes>,
    /// What the local transport's loop did, counted (for complexity tests;
    /// not written: it differs from a Zenoh run's by design).
    #[serde(skip)]
    pub work: Option<LoopWork>,
    /// The mission's outcome on its map (scenarios with a map only).
    pub mission: Option<MissionOutcome>,
    /// Tick by tick, when asked for (`RunOptions::series`); not written to
    /// the JSON report (see [`Series`]).
    #[serde(skip)]
    pub series: Option<Series>,
}

/// The radio's added delay (uniform, s) and loss probability.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RadioSettings {
    pub delay_min: f64,
    pub delay_max: f64,
    pub loss: f64,
}

fn secs(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), |t| format!("{t:.3} s"))
}

impl RunReport {
    /// The human summary printed at the end of `baton run`.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let status = if self.finished {
            "finished"
        } else {
            "NOT finished"
        };
        let _ = writeln!(
            s,
            "== {} (seed {}, {}): {status} ==",
            self.scenario, self.seed, self.transport
        );
        let _ = writeln!(
            s,
            "sim time {:.3} s ({} ticks of {} s), wall time {:.3} s ({:.1}x real time)",
            self.sim_time, self.ticks, self.dt, self.wall_time, self.real_time_factor
        );
        if let Some(w) = &self.tick_wall {
            let control = (self.control_wall.as_ref())
                .map(|c| {
                    format!(
                        "; control step p50 {:.3} ms, p99 {:.3} ms",
                        c.p50_ms, c.p99_ms
                    )
                })
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "tick wall time p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms{control}",
                w.p50_ms, w.p99_ms, w.max_ms
            );
        }
        if let Some(m) = &self.mission {
            m.summarise(&mut s);
        }
        for t in &self.transitions {
            let _ = writeln!(
                s,
                "transition to {} {}: {} (edges assembled after {}; finite-time bound {:.3} s)",
                t.k,
                t.behavior,
                secs(t.duration),
                secs(t.assembled_at.map(|a| a - t.start)),
                t.bound
            );
            if !t.bound_reachable {
                let _ = writeln!(
                    s,
                    "  BOUND UNREACHABLE: u_max needs at least {:.3} s to close the longest new edge (the bound assumes unbounded inputs)",
                    t.input_limited_time
                );
            } else if let Some(late) = t.assembled_at.map(|a| a - t.start - t.bound)
                && late > self.dt + 1e-9
            {
                let _ = writeln!(
                    s,
                    "  assembled {late:.3} s past its bound: u_max alone allowed it ({:.3} s at full speed), so other rows (walls, robots in the way, keeps) slowed it; the bound counts the connectivity rows alone",
                    t.input_limited_time
                );
            }
            if t.needed_slack || t.braked_steps > 0 {
                let _ = writeln!(
                    s,
                    "  NEEDED SLACK: {} relaxed and {} braked agent-steps (the bound assumes none)",
                    t.relaxed_steps, t.braked_steps
                );
            }
            let in_range = t.new_edges.iter().filter(|e| e.h0 >= 0.0).count();
            if in_range > 0 {
                let _ = writeln!(
                    s,
                    "  {in_range} new edge(s) already within Delta at the start"
                );
            }
            for e in t.new_edges.iter().filter(|e| e.h0 < 0.0) {
                let _ = writeln!(
                    s,
                    "  new edge ({}, {}): {:.3} m at start (h0 {:.4}, bound {:.3} s), {} m when execution began",
                    e.a,
                    e.b,
                    e.distance_at_start,
                    e.h0,
                    e.bound,
                    e.distance_at_first_execute
                        .map_or_else(|| "—".to_string(), |d| format!("{d:.4}"))
                );
            }
        }
        let _ = writeln!(
            s,
            "min inter-robot distance {:.4} m (agents {} and {} at {:.3} s; D_a = {} m), collisions: {} ticks",
            self.min_distance,
            self.min_distance_pair.0,
            self.min_distance_pair.1,
            self.min_distance_time,
            self.safety_distance,
            self.collision_ticks
        );
        if let Some(w) = &self.world {
            let _ = writeln!(
                s,
                "world contacts: {} robot-robot, {} robot-wall ({} and {} contact ticks), {} commands clipped",
                w.robot_robot,
                w.robot_wall,
                w.robot_robot_ticks,
                w.robot_wall_ticks,
                w.clipped_commands
            );
        }
        let _ = writeln!(
            s,
            "connectivity violations while executing: {} ticks, {} of them with a required edge cut by a wall (longest required edge {:.5} m, Delta = {} m)",
            self.connectivity_violations,
            self.occluded_required_edges,
            self.max_required_edge,
            self.delta
        );
        if let Some(e) = &self.first_occluded_edge {
            let _ = writeln!(
                s,
                "  first cut by a wall: edge ({}, {}) at {:.2} s in {} ({:.3} m apart)",
                e.a, e.b, e.time, e.behavior, e.distance
            );
        }
        if let Some(excess) = self.max_keep_excess {
            let _ = writeln!(
                s,
                "extra constraints (keep) broken while executing: {} ticks (largest excess {excess:.5} m)",
                self.keep_violations
            );
        }
        let total: f64 = self.timelines.iter().map(|a| a.control_effort).sum();
        if let Some(max) =
            (self.timelines.iter()).max_by(|a, b| a.control_effort.total_cmp(&b.control_effort))
        {
            let _ = writeln!(
                s,
                "control effort (integral of |u|^2 dt): {total:.4} m^2/s in all, most {:.4} (agent {})",
                max.control_effort, max.id
            );
        }
        let _ = write!(
            s,
            "safety filter: {} relaxed, {} braked, {} solver faults",
            self.relaxed, self.braked, self.solver_faults
        );
        if let Some(m) = &self.messages {
            // A world process hosts no agents: their counters are theirs.
            let hosts = if m.host_received == 0 && m.radio_sent == 0 {
                String::new()
            } else {
                format!(
                    "hosts received {} ({} dropped); radio {} sent, {} delivered, {} lost, {} out of range; ",
                    m.host_received,
                    m.host_dropped,
                    m.radio_sent,
                    m.radio_delivered,
                    m.radio_lost,
                    m.radio_out_of_range,
                )
            };
            let _ = write!(
                s,
                "\nmessages: {hosts}world commands {} received, {} accepted, {} ignored, {} dropped; \
                 deadline steps: world {} ({} answers missing), hosts {}; {} world ticks published",
                m.world_commands_received,
                m.world_commands_accepted,
                m.world_commands_ignored,
                m.world_commands_dropped,
                m.world_deadline_steps,
                m.world_missed_answers,
                m.host_deadline_waits,
                m.world_ticks
            );
            let refused = m.world_refused_source + m.host_refused_source;
            let tokens = m.world_tokens_refused + m.host_tokens_refused;
            if refused + tokens > 0 {
                let _ = write!(
                    s,
                    "\nrefused by source: world {} commands, hosts {} ticks and states; \
                     {tokens} alive tokens of parts bound to another session",
                    m.world_refused_source, m.host_refused_source
                );
            }
        }
        s
    }

    /// The report without what depends on timing (wall time and message
    /// counters), for comparing two runs of one seed.
    pub fn deterministic_part(&self) -> RunReport {
        RunReport {
            wall_time: 0.0,
            real_time_factor: 0.0,
            tick_wall: None,
            control_wall: None,
            brain_time: None,
            work: None,
            messages: None,
            recording: None,
            ..self.clone()
        }
    }

    /// The line `baton run` ends with when the run did not finish.
    pub fn failure(&self, max_time: f64) -> Option<String> {
        let at = self.unfinished.as_deref().unwrap_or("no tick was counted");
        (!self.finished).then(|| match self.stopped {
            Stopped::Interrupted => format!("interrupted at t = {:.2} s: {at}", self.sim_time),
            Stopped::EveryoneLeft => {
                format!("every agent left before the plan finished: {at}")
            }
            Stopped::AgentLost => {
                format!(
                    "aborted at t = {:.2} s (an agent was lost): {at}",
                    self.sim_time
                )
            }
            _ => format!("the run did not finish within --max-time {max_time} s: {at}"),
        })
    }

    /// Writes the report as JSON to `path`: beside it first, then renamed,
    /// so a reader never sees half a report.
    pub fn write(&self, path: &std::path::Path) -> Result<(), String> {
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = std::path::PathBuf::from(partial);
        std::fs::write(&partial, self.to_json())
            .and_then(|()| std::fs::rename(&partial, path))
            .map_err(|e| format!("cannot write the report to {}: {e}", path.display()))
    }

    /// The report as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self)
            .expect("a report of plain numbers and strings serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::Stopped;

    #[test]
    fn stopped_names_are_the_json_reports_own() {
        for s in [
            Stopped::Finished,
            Stopped::MaxTime,
            Stopped::EveryoneLeft,
            Stopped::Interrupted,
            Stopped::AgentLost,
        ] {
            assert_eq!(serde_json::to_value(s).unwrap(), s.name());
        }
    }
}
