//! The Robotarium simulator's barrier certificate, timed in a venv: the
//! venv is made with `python3 -m venv` and `robotarium-python-simulator`
//! installed from PyPI when it has no `rps` module; then
//! `certificate.py` (next to this file, compiled in) times
//! `create_single_integrator_barrier_certificate()` at each N.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The timing script.
const SCRIPT: &str = include_str!("certificate.py");

/// Seconds of calls per N (at least three calls each).
const BUDGET: f64 = 5.0;

fn default_venv() -> PathBuf {
    let home = std::env::var_os("HOME").map_or_else(|| PathBuf::from("."), PathBuf::from);
    home.join(".cache/baton/robotarium-venv")
}

fn python_of(venv: &Path) -> PathBuf {
    venv.join("bin/python")
}

fn has_simulator(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", "import rps.utilities.barrier_certificates"])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn run(command: &mut Command, what: &str) -> Result<String, String> {
    let out = command
        .output()
        .map_err(|e| format!("{what}: cannot start: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{what} failed ({}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The median time of one certificate call (ms) at each of `sizes`.
pub fn time_certificate(venv: Option<&Path>, sizes: &[usize]) -> Result<Vec<(usize, f64)>, String> {
    let venv = venv.map_or_else(default_venv, Path::to_path_buf);
    let python = python_of(&venv);
    if !python.exists() {
        crate::logging::say(&format!("making a venv in {}", venv.display()));
        run(
            Command::new("python3").args(["-m", "venv"]).arg(&venv),
            "python3 -m venv",
        )?;
    }
    if !has_simulator(&python) {
        crate::logging::say("installing robotarium-python-simulator from PyPI");
        run(
            Command::new(&python).args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "robotarium-python-simulator",
            ]),
            "pip install robotarium-python-simulator",
        )?;
    }
    let script = venv.join("baton-certificate.py");
    std::fs::write(&script, SCRIPT)
        .map_err(|e| format!("cannot write {}: {e}", script.display()))?;
    let list: Vec<String> = sizes.iter().map(|n| n.to_string()).collect();
    let out = run(
        Command::new(&python)
            .arg(&script)
            .arg(list.join(","))
            .arg(BUDGET.to_string()),
        "the certificate's timing",
    )?;
    let rows: Vec<serde_json::Value> = serde_json::from_str(out.trim())
        .map_err(|e| format!("the certificate's timing printed no JSON list: {e}: {out}"))?;
    rows.iter()
        .map(|r| {
            let n = r["n"].as_u64().ok_or("a row without n")? as usize;
            let ms = r["median_ms"].as_f64().ok_or("a row without median_ms")?;
            Ok((n, ms))
        })
        .collect::<Result<_, &str>>()
        .map_err(|e| format!("the certificate's timing: {e}"))
}
