//! `baton bench`: how Baton's cost grows with the swarm, measured on this
//! machine and written down (docs/scale.md).
//!
//! It runs `swarm-N` for each N of the matrix (N × transport × agent
//! processes), each run a child process of its own (`baton run`, or
//! `baton world` and K `baton agent --ids` processes), so each run's peak
//! memory is its own; reads each run's report (wall time per tick with
//! p50 and p99, the control step's time) and the processes' peak resident
//! memory; writes `OUT/bench.json`, `OUT/runs/*.json` (every report) and
//! the figures `OUT/scale-*.png`. With `--robotarium` it also times the
//! Robotarium simulator's barrier certificate at `--robotarium-sizes` in a
//! venv it makes ([`robotarium`]) and Baton's whole-swarm control step at
//! the same N, and prints their ratio. Nothing is compared with a fixed
//! number: the figures are what this run measured.

mod child;
mod robotarium;

use crate::logging::say;
use crate::run::fail;
use engine::bench::{BenchResults, BenchRow, BenchTransport, CertificateRow};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Robot counts of the in-process (`--transport local`) runs of swarm-N.
    #[arg(long, value_delimiter = ',', default_value = "8,64,256,1024")]
    pub sizes: Vec<usize>,
    /// Robot counts of the Zenoh runs (`--zenoh-sizes` alone: none).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "8,64")]
    pub zenoh_sizes: Vec<usize>,
    /// Agent processes of the Zenoh runs, one run per value: 1 runs
    /// everything in one `baton run`; K > 1 a `baton world` and K `baton
    /// agent --ids` processes, each hosting N/K agents.
    #[arg(long, value_delimiter = ',', default_value = "1")]
    pub processes: Vec<usize>,
    /// Simulated seconds of each run.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 10.0,
        conflicts_with = "full"
    )]
    pub max_time: f64,
    /// Run each scenario to the end of its plan instead.
    #[arg(long)]
    pub full: bool,
    /// Where the results go (created if missing).
    #[arg(long, value_name = "DIR", default_value = "bench")]
    pub out: PathBuf,
    /// Also time the Robotarium simulator's barrier certificate against
    /// Baton's control step (needs python3 with venv and pip).
    #[arg(long)]
    pub robotarium: bool,
    /// The N of the certificate comparison.
    #[arg(long, value_delimiter = ',', default_value = "8,50,200")]
    pub robotarium_sizes: Vec<usize>,
    /// The venv for the comparison (made, and the simulator installed from
    /// PyPI, if it has no `rps`).
    #[arg(long, value_name = "DIR")]
    pub venv: Option<PathBuf>,
}

/// What one run of the matrix is.
#[derive(Clone, Copy, Debug)]
struct Case {
    n: usize,
    transport: BenchTransport,
    processes: usize,
}

pub fn main(args: BenchArgs) -> ExitCode {
    match bench(&args) {
        Ok(results) => {
            let failed = results.rows.iter().filter(|r| r.ticks == 0).count();
            if failed > 0 {
                return fail(format!("{failed} run(s) counted no tick"), 1);
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}

fn bench(args: &BenchArgs) -> Result<BenchResults, String> {
    let mut cases = Vec::new();
    for &n in &args.sizes {
        check_size(n)?;
        cases.push(Case {
            n,
            transport: BenchTransport::Local,
            processes: 1,
        });
    }
    for &n in &args.zenoh_sizes {
        check_size(n)?;
        for &processes in &args.processes {
            if processes == 0 || processes > n {
                return Err(format!(
                    "--processes {processes}: between 1 and N ({n}) agent processes"
                ));
            }
            cases.push(Case {
                n,
                transport: BenchTransport::Zenoh,
                processes,
            });
        }
    }
    for &n in args
        .robotarium
        .then_some(&args.robotarium_sizes)
        .into_iter()
        .flatten()
    {
        check_size(n)?;
    }
    let runs = args.out.join("runs");
    std::fs::create_dir_all(&runs).map_err(|e| format!("cannot create {}: {e}", runs.display()))?;
    let max_time = (!args.full).then_some(args.max_time);
    let mut results = BenchResults {
        max_time: max_time.unwrap_or(0.0),
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        command: std::env::args().collect::<Vec<_>>().join(" "),
        ..BenchResults::default()
    };
    for case in cases {
        let row = run_case(case, max_time, &runs)?;
        say(&describe(&row));
        results.rows.push(row);
        write_results(&args.out, &results)?;
    }
    if args.robotarium {
        results.certificate = compare_certificate(args, max_time, &runs)?;
        write_results(&args.out, &results)?;
    }
    let figures = plot::scale::scale_figures(&results.rows).map_err(|e| e.to_string())?;
    for f in figures {
        let path = f.write(&args.out).map_err(|e| e.to_string())?;
        say(&format!("wrote {}", path.display()));
    }
    say(&format!("wrote {}", args.out.join("bench.json").display()));
    Ok(results)
}

fn check_size(n: usize) -> Result<(), String> {
    match engine::swarm::size_of(&format!("swarm-{n}")) {
        Some(Ok(_)) => Ok(()),
        Some(Err(e)) => Err(e),
        None => Err(format!("{n} is not a swarm size")),
    }
}

fn run_case(case: Case, max_time: Option<f64>, runs: &Path) -> Result<BenchRow, String> {
    let name = match (case.transport, case.processes) {
        (BenchTransport::Local, _) => format!("local-{}.json", case.n),
        (BenchTransport::Zenoh, 1) => format!("zenoh-{}.json", case.n),
        (BenchTransport::Zenoh, k) => format!("zenoh-{}-{k}p.json", case.n),
    };
    let report_path = runs.join(name);
    let peak = match (case.transport, case.processes) {
        (BenchTransport::Local, _) => child::run(case.n, "local", max_time, &report_path)?,
        (BenchTransport::Zenoh, 1) => child::run(case.n, "zenoh", max_time, &report_path)?,
        (BenchTransport::Zenoh, k) => child::world_and_agents(case.n, k, max_time, &report_path)?,
    };
    let text = std::fs::read_to_string(&report_path)
        .map_err(|e| format!("cannot read {}: {e}", report_path.display()))?;
    let report: engine::bench::ReportTimes = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a run report: {e}", report_path.display()))?;
    Ok(BenchRow::of(
        &report,
        case.n,
        case.transport,
        case.processes,
        peak,
    ))
}

fn describe(r: &BenchRow) -> String {
    let ms = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    format!(
        "swarm-{} {} x{}: {} ticks in {:.2} s ({:.2}x real time), tick mean {:.3} ms p50 {} p99 {}, {:.2} us per agent-tick, control p50 {} ms, {:.0} KiB per agent{}",
        r.n,
        r.transport.name(),
        r.processes,
        r.ticks,
        r.wall_time,
        r.real_time_factor,
        r.tick_mean_ms,
        ms(r.tick_p50_ms),
        ms(r.tick_p99_ms),
        r.agent_tick_us,
        ms(r.control_p50_ms),
        r.memory_per_agent_kib,
        if r.finished { ", finished" } else { "" }
    )
}

fn compare_certificate(
    args: &BenchArgs,
    max_time: Option<f64>,
    runs: &Path,
) -> Result<Vec<CertificateRow>, String> {
    let theirs = robotarium::time_certificate(args.venv.as_deref(), &args.robotarium_sizes)?;
    let mut rows = Vec::new();
    for (n, robotarium_ms) in theirs {
        let path = runs.join(format!("control-{n}.json"));
        child::run(n, "local", max_time.or(Some(10.0)), &path)?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let report: engine::bench::ReportTimes = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a run report: {e}", path.display()))?;
        let median = |w: &Option<engine::report::WallTimes>, what: &str| {
            (w.as_ref().map(|w| w.p50_ms))
                .ok_or_else(|| format!("{}: no {what} timed", path.display()))
        };
        let baton_ms = median(&report.brain_time, "brain step")?;
        let agent_step_ms = median(&report.control_wall, "control step")?;
        let row = CertificateRow {
            n,
            robotarium_ms,
            baton_ms,
            ratio: robotarium_ms / baton_ms,
            agent_step_ms,
            agent_step_ratio: robotarium_ms / agent_step_ms,
        };
        say(&format!(
            "N = {n}: Robotarium barrier certificate {:.3} ms per call; Baton's brains (one core) {:.4} ms: {:.0}x; whole agent step with radio and messages {:.4} ms: {:.0}x",
            row.robotarium_ms, row.baton_ms, row.ratio, row.agent_step_ms, row.agent_step_ratio
        ));
        rows.push(row);
    }
    Ok(rows)
}

fn write_results(out: &Path, results: &BenchResults) -> Result<(), String> {
    let text = serde_json::to_string_pretty(results).map_err(|e| e.to_string())?;
    plot::canvas::write_atomically(&out.join("bench.json"), text.as_bytes())
        .map_err(|e| e.to_string())
}
