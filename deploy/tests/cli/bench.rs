//! `baton bench` as a user runs it, small: swarm-8 and swarm-16 in process
//! and swarm-8 over Zenoh, half a simulated second each.
//!
//! - `bench.json` has a row per run whose numbers are its report's (ticks,
//!   wall time, the tick's p50 and p99) and a positive peak memory;
//! - the three figures decode at the figure's size and are not blank;
//! - a size that is not a swarm size is refused (exit 2) before any run.
//!
//! Nothing about speed is asserted: the figures are what the run measured.

use crate::common::{BATON, decode_png, read_report, scratch};
use std::process::Command;

#[test]
fn bench_writes_its_rows_and_figures() {
    let out_dir = scratch("bench");
    let out = Command::new(BATON)
        .args([
            "bench",
            "--sizes",
            "8,16",
            "--zenoh-sizes",
            "8",
            "--max-time",
            "0.5",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    let said =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    let results = read_report(&out_dir.join("bench.json"));
    let rows = results["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "{results}");
    for (row, (n, transport, file)) in rows.iter().zip([
        (8, "local", "local-8.json"),
        (16, "local", "local-16.json"),
        (8, "zenoh", "zenoh-8.json"),
    ]) {
        assert_eq!(row["n"], n);
        assert_eq!(row["transport"], transport);
        let report = read_report(&out_dir.join("runs").join(file));
        assert_eq!(row["ticks"], report["ticks"], "{file}");
        assert_eq!(row["ticks"], 50, "{file}");
        assert_eq!(row["wall_time"], report["wall_time"], "{file}");
        assert_eq!(row["tick_p99_ms"], report["tick_wall"]["p99_ms"], "{file}");
        assert!(row["tick_p50_ms"].as_f64().unwrap() > 0.0, "{row}");
        assert!(row["peak_rss_mib"].as_f64().unwrap() > 1.0, "{row}");
        if transport == "local" {
            assert!(report["control_wall"]["p50_ms"].as_f64().unwrap() > 0.0);
            assert!(report["brain_time"]["p50_ms"].as_f64().unwrap() > 0.0);
        }
    }
    for name in ["scale-tick.png", "scale-real-time.png", "scale-memory.png"] {
        let (w, h, pixels) = decode_png(&out_dir.join(name));
        assert_eq!((w, h), (1000, 600), "{name}");
        let drawn = pixels.iter().filter(|p| **p != [255, 255, 255]).count();
        assert!(drawn > pixels.len() / 50, "{name} is nearly blank");
    }

    let bad = Command::new(BATON)
        .args(["bench", "--sizes", "7", "--out"])
        .arg(out_dir.join("bad"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("swarm-7") && err.contains("at least 8"),
        "{err}"
    );
    assert!(!out_dir.join("bad").join("bench.json").exists());
}
