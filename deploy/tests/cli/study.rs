//! A study from the command line: `--set` changes a plan field, `--seeds`
//! runs many seeds with one report each and a CSV summary.
//!
//! - `baton run robotarium-5 --transport local --seeds 0..3 --set
//!   framework.gamma=1.0`: exit 0, three reports whose framework has
//!   γ = 1.0, and `summary.csv` with a header and one row per seed whose
//!   numbers are the reports' own; with `--plots`, a folder of figures
//!   per seed;
//! - a `--set` of a field the plan does not have, or with a value of the
//!   wrong type, exits 2 naming it, and writes nothing.

use crate::common::{BATON, read_report, scratch};
use std::process::Command;

#[test]
fn seeds_and_set_write_a_report_per_seed_and_a_csv_row_each() {
    let dir = scratch("study-seeds");
    let out = Command::new(BATON)
        .args([
            "run",
            "robotarium-5",
            "--transport",
            "local",
            "--seeds",
            "0..3",
        ])
        .args(["--set", "framework.gamma=1.0", "--report-dir"])
        .arg(&dir)
        .arg("--plots")
        .arg(dir.join("plots"))
        .output()
        .unwrap();
    let said =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(said.contains("3 of 3 seeds finished"), "{said}");
    let csv = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    for seed in 0..3 {
        let figures = dir.join(format!("plots/seed-{seed}"));
        for name in [
            "series.csv",
            "consensus.png",
            "control.png",
            "transitions.png",
        ] {
            assert!(figures.join(name).is_file(), "{}/{name}", figures.display());
        }
    }
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 3, "a header and one row per seed");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut sim_times = Vec::new();
    for (seed, line) in lines[1..].iter().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len(), "{line}");
        assert_eq!(cells[col("seed")], seed.to_string());
        let file = cells[col("report")].trim_matches('"');
        let report = read_report(&dir.join(file));
        assert_eq!(report["seed"], seed as u64);
        assert_eq!(report["provenance"]["framework"]["gamma"], 1.0);
        for (column, field) in [
            ("sim_time_s", "sim_time"),
            ("min_distance_m", "min_distance"),
        ] {
            let cell: f64 = cells[col(column)].parse().unwrap();
            assert_eq!(
                cell,
                report[field].as_f64().unwrap(),
                "{column}, seed {seed}"
            );
        }
        assert_eq!(cells[col("finished")], "true");
        sim_times.push(report["sim_time"].as_f64().unwrap());
    }
    // γ = 1.0 is not the plan's 0.5: the run differs from the plain one.
    let plain = dir.join("plain.json");
    let status = Command::new(BATON)
        .args(["run", "robotarium-5", "--transport", "local", "--report"])
        .arg(&plain)
        .output()
        .unwrap()
        .status;
    assert!(status.success());
    let plain = read_report(&plain);
    assert_eq!(plain["provenance"]["framework"]["gamma"], 0.5);
    assert_ne!(
        plain["provenance"]["plan_hash"],
        read_report(&dir.join("robotarium-5-seed-0.json"))["provenance"]["plan_hash"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_set_the_plan_cannot_take_is_refused_naming_it() {
    let dir = scratch("study-refused");
    for (set, says) in [
        ("framework.nonsense=1.0", "nonsense"),
        (
            "framework.gamma=\"fast\"",
            "(the plan as changed by --set framework.gamma=\"fast\")",
        ),
        ("stage.9.name=x", "--set stage.9.name=x"),
    ] {
        let out = Command::new(BATON)
            .args(["run", "robotarium-5", "--transport", "local", "--set", set])
            .arg("--report")
            .arg(dir.join("r.json"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--set {set}: {stderr}");
        assert!(stderr.contains(says), "--set {set}: {stderr}");
        assert!(!dir.join("r.json").exists(), "--set {set} wrote a report");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
