//! `baton run NAME --seeds A..B`: the same run for many seeds, one JSON
//! report each and a CSV summary with one row per seed, for the statistics
//! a study needs (with `--set` for the parameter under study).
//!
//! The summary is rewritten after every seed (to a `.partial` file, then
//! renamed), so an interrupted sweep (Ctrl-C, SIGTERM: the running seed
//! stops, its report says `interrupted`, no further seed starts) leaves the
//! rows of the seeds it ran, never a half-written line.

use crate::logging::say;
use crate::run::{RunArgs, fail, run_seed};
use engine::RunReport;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `0..10` (10 not included) or `0..=9`.
pub fn parse_seeds(text: &str) -> Result<Range<u64>, String> {
    crate::options::parse_span(text, "--seeds")
}

/// The CSV's columns, in order.
pub const COLUMNS: &[&str] = &[
    "seed",
    "finished",
    "stopped",
    "sim_time_s",
    "ticks",
    "switches",
    "min_distance_m",
    "collision_ticks",
    "connectivity_violations",
    "occluded_required_edges",
    "keep_violations",
    "relaxed",
    "braked",
    "solver_faults",
    "control_effort_m2_per_s",
    "wall_time_s",
    "report",
];

/// One row of the summary for `report`, written to `file`.
fn row(seed: u64, report: &RunReport, file: &str) -> String {
    let stopped = report.stopped.name().to_string();
    let effort: f64 = report.timelines.iter().map(|t| t.control_effort).sum();
    [
        seed.to_string(),
        report.finished.to_string(),
        stopped,
        report.sim_time.to_string(),
        report.ticks.to_string(),
        report.switches.to_string(),
        report.min_distance.to_string(),
        report.collision_ticks.to_string(),
        report.connectivity_violations.to_string(),
        report.occluded_required_edges.to_string(),
        report.keep_violations.to_string(),
        report.relaxed.to_string(),
        report.braked.to_string(),
        report.solver_faults.to_string(),
        effort.to_string(),
        report.wall_time.to_string(),
        format!("\"{}\"", file.replace('"', "\"\"")),
    ]
    .join(",")
}

fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    std::fs::write(&partial, text)
        .and_then(|()| std::fs::rename(&partial, path))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Runs every seed of `seeds`; exit 0 when every seed finished, 1 when one
/// did not or a file could not be written, 2 when a run could not start.
pub fn main(args: &RunArgs, seeds: Range<u64>) -> ExitCode {
    let name = Path::new(&args.scenario).file_stem().map_or_else(
        || args.scenario.clone(),
        |s| s.to_string_lossy().into_owned(),
    );
    let dir = (args.report_dir.clone()).unwrap_or_else(|| PathBuf::from(format!("{name}-seeds")));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return fail(format!("cannot make {}: {e}", dir.display()), 1);
    }
    let summary = dir.join("summary.csv");
    let mut csv = COLUMNS.join(",") + "\n";
    let (mut finished, total) = (0, seeds.end - seeds.start);
    let interrupt = crate::parts::interrupt_on_signals("baton run");
    for seed in seeds {
        let (report, _) = match run_seed(args, seed, false, interrupt.clone()) {
            Ok(done) => done,
            Err((msg, code)) => return fail(format!("seed {seed}: {msg}"), code),
        };
        let file = format!("{name}-seed-{seed}.json");
        if let Err(e) = report.write(&dir.join(&file)) {
            return fail(e, 1);
        }
        finished += u64::from(report.finished);
        csv += &row(seed, &report, &file);
        csv.push('\n');
        if let Err(e) = write_atomically(&summary, &csv) {
            return fail(e, 1);
        }
        if report.stopped == engine::Stopped::Interrupted {
            return fail(
                format!(
                    "interrupted at seed {seed}: {} has the seeds run so far",
                    summary.display()
                ),
                1,
            );
        }
    }
    say(&format!(
        "{finished} of {total} seeds finished; reports and {} in {}",
        summary.file_name().unwrap_or_default().to_string_lossy(),
        dir.display()
    ));
    if finished == total {
        ExitCode::SUCCESS
    } else {
        fail(
            format!("{} of {total} seeds did not finish", total - finished),
            1,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_ranges_exclude_or_include_the_end() {
        assert_eq!(parse_seeds("0..10"), Ok(0..10));
        assert_eq!(parse_seeds("3..=5"), Ok(3..6));
        assert!(parse_seeds("5..5").unwrap_err().contains("is empty"));
        assert!(parse_seeds("a..3").unwrap_err().contains("expected A..B"));
        assert!(parse_seeds("7").unwrap_err().contains("expected A..B"));
    }
}
