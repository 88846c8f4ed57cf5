//! What `baton bench` measures, as data: one [`BenchRow`] per run of the
//! matrix (N × transport × processes), one [`CertificateRow`] per N of the
//! comparison with the Robotarium simulator's barrier certificate, and the
//! whole [`BenchResults`] written as JSON (and drawn by `plot::scale`).
//!
//! Every figure is a measurement of this run on this machine: nothing is
//! compared against a fixed number, and the ratios are taken between rows
//! of one run.

use crate::report::WallTimes;
use serde::{Deserialize, Serialize};

/// What the bench reads of a run's JSON report (its other fields are
/// ignored).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct ReportTimes {
    pub finished: bool,
    pub ticks: u64,
    pub sim_time: f64,
    pub wall_time: f64,
    pub real_time_factor: f64,
    #[serde(default)]
    pub tick_wall: Option<WallTimes>,
    #[serde(default)]
    pub control_wall: Option<WallTimes>,
    #[serde(default)]
    pub brain_time: Option<WallTimes>,
}

/// How the swarm's parts ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BenchTransport {
    /// `baton run --transport local`: one loop, no wire.
    Local,
    /// `baton run` (Zenoh lockstep, every part in one process), or with
    /// more processes `baton world` and `baton agent --ids` processes.
    Zenoh,
}

impl BenchTransport {
    pub fn name(self) -> &'static str {
        match self {
            BenchTransport::Local => "local",
            BenchTransport::Zenoh => "zenoh",
        }
    }
}

/// One run of `swarm-N`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchRow {
    pub n: usize,
    pub transport: BenchTransport,
    /// Agent processes (1: one process for everything).
    pub processes: usize,
    pub finished: bool,
    pub ticks: u64,
    pub sim_time: f64,
    pub wall_time: f64,
    pub real_time_factor: f64,
    /// wall_time / ticks (ms).
    pub tick_mean_ms: f64,
    pub tick_p50_ms: Option<f64>,
    pub tick_p99_ms: Option<f64>,
    /// wall_time / (ticks · N) (µs).
    pub agent_tick_us: f64,
    /// The agents' control step per tick (in-process runs).
    pub control_p50_ms: Option<f64>,
    pub control_p99_ms: Option<f64>,
    /// Peak resident memory of every process of the run, summed (MiB).
    pub peak_rss_mib: f64,
    /// peak_rss_mib / N, in KiB.
    pub memory_per_agent_kib: f64,
}

impl BenchRow {
    /// The row of a run from its report and the processes' peak memory.
    pub fn of(
        report: &ReportTimes,
        n: usize,
        transport: BenchTransport,
        processes: usize,
        peak_rss_mib: f64,
    ) -> BenchRow {
        let ticks = report.ticks.max(1);
        BenchRow {
            n,
            transport,
            processes,
            finished: report.finished,
            ticks: report.ticks,
            sim_time: report.sim_time,
            wall_time: report.wall_time,
            real_time_factor: report.real_time_factor,
            tick_mean_ms: report.wall_time / ticks as f64 * 1e3,
            tick_p50_ms: report.tick_wall.as_ref().map(|w| w.p50_ms),
            tick_p99_ms: report.tick_wall.as_ref().map(|w| w.p99_ms),
            agent_tick_us: report.wall_time / (ticks as f64 * n.max(1) as f64) * 1e6,
            control_p50_ms: report.control_wall.as_ref().map(|w| w.p50_ms),
            control_p99_ms: report.control_wall.as_ref().map(|w| w.p99_ms),
            peak_rss_mib,
            memory_per_agent_kib: peak_rss_mib * 1024.0 / n.max(1) as f64,
        }
    }
}

/// The Robotarium certificate against Baton's control step at one N.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CertificateRow {
    pub n: usize,
    /// Median time of one call of the Robotarium simulator's
    /// `create_single_integrator_barrier_certificate()` filter (ms).
    pub robotarium_ms: f64,
    /// Median time of Baton's whole-swarm control law at the same N: every
    /// agent's brain (behavior, consensus, rows and QP) for one tick,
    /// summed over the agents, i.e. on one core (ms).
    pub baton_ms: f64,
    /// robotarium_ms / baton_ms.
    pub ratio: f64,
    /// Median wall time of the whole agent step at the same N (brains plus
    /// the radio model and the messages, on every core) (ms).
    pub agent_step_ms: f64,
    /// robotarium_ms / agent_step_ms.
    pub agent_step_ratio: f64,
}

/// Everything one `baton bench` measured.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BenchResults {
    /// The sim time each run was given (s).
    pub max_time: f64,
    pub rows: Vec<BenchRow>,
    pub certificate: Vec<CertificateRow>,
    /// What the machine was: cores, and the command line.
    pub cores: usize,
    pub command: String,
}
