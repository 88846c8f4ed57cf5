//! A run's figures and a local run's recording, as a user gets them:
//! `baton run robotarium-5 --transport local --plots DIR --save r.rrd`.
//!
//! - the three PNGs decode, have the figure's size and are not blank
//!   (a good share of drawn pixels, several colours);
//! - `series.csv`, the figures' numbers, has a row per counted tick and
//!   gives back each robot's control effort of the report (∫‖u‖² dt,
//!   summed from its speeds);
//! - the local run's recording passes `rerun rrd verify` and has one
//!   transition line per phase switch of the report, with no state or
//!   telemetry missing, like a Zenoh run's.

use crate::common::{BATON, decode_png as decode, read_report, scratch};
use std::collections::BTreeSet;
use std::process::Command;
use test_support::python;

#[test]
fn a_local_run_writes_its_figures_and_numbers_and_records() {
    let dir = scratch("plots");
    let (figs, rrd, json) = (dir.join("figs"), dir.join("r.rrd"), dir.join("r.json"));
    let out = Command::new(BATON)
        .args(["run", "robotarium-5", "--transport", "local", "--plots"])
        .arg(&figs)
        .arg("--save")
        .arg(&rrd)
        .arg("--report")
        .arg(&json)
        .output()
        .unwrap();
    let said =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(said.contains("plots written to"), "{said}");
    let report = read_report(&json);

    for name in ["consensus.png", "control.png", "transitions.png"] {
        let (w, h, pixels) = decode(&figs.join(name));
        assert_eq!((w, h), (1000, 600), "{name}");
        let drawn = pixels.iter().filter(|p| **p != [255, 255, 255]).count();
        let colours: BTreeSet<[u8; 3]> = pixels.iter().copied().collect();
        let share = drawn as f64 / pixels.len() as f64;
        assert!(share > 0.02, "{name} is nearly blank: {share}");
        assert!(colours.len() > 8, "{name}: {} colours", colours.len());
    }

    let csv = std::fs::read_to_string(figs.join("series.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let ticks = report["ticks"].as_u64().unwrap();
    assert_eq!(lines.len() as u64, 1 + ticks, "a header and a row per tick");
    let header: Vec<&str> = lines[0].split(',').collect();
    let dt = report["dt"].as_f64().unwrap();
    for timeline in report["timelines"].as_array().unwrap() {
        let id = timeline["id"].as_u64().unwrap();
        let col = header.iter().position(|h| *h == format!("u_{id}")).unwrap();
        let effort: f64 = (lines[1..].iter())
            .map(|l| l.split(',').nth(col).unwrap().parse::<f64>().unwrap())
            .map(|u| u * u * dt)
            .sum();
        let reported = timeline["control_effort"].as_f64().unwrap();
        assert!(
            (effort - reported).abs() <= 1e-9 * reported.max(1.0),
            "agent {id}: {effort} from the series, {reported} in the report"
        );
    }
    // σ and η of the averaging rule stay in [0, 1].
    for line in &lines[1..] {
        for (h, cell) in header.iter().zip(line.split(',')) {
            if (h.starts_with("sigma_") || h.starts_with("eta_")) && !cell.is_empty() {
                let v: f64 = cell.parse().unwrap();
                assert!((0.0..=1.0).contains(&v), "{h} = {v}");
            }
        }
    }

    let rerun = python::rerun_cli().unwrap_or_else(|e| panic!("{e}"));
    let verify = Command::new(&rerun)
        .args(["rrd", "verify"])
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(verify.status.success(), "rerun rrd verify failed");
    let rec = &report["recording"];
    assert_eq!(rec["transitions"], report["switches"]);
    assert_eq!(rec["states_missing"], 0);
    assert_eq!(rec["telemetry_missing"], 0);
    assert!(rec["frames"].as_u64().unwrap() >= ticks, "{rec}");
}
