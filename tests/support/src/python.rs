//! A Python virtual environment with `eclipse-zenoh` (the official Python
//! Zenoh client, same 1.10 line as our zenoh crate), `cbor2` and
//! `rerun-sdk` (the Rerun viewer, CLI and reader of the version `viz`
//! links), for tests that check what a third-party client sees.
//!
//! The environment lives in `$BATON_VENV`, else `$HOME/.cache/baton-venv`.
//! If it is missing or lacks the packages it is made with
//! `python3 -m venv` and `pip install` from PyPI (`.ci/run` makes it
//! ahead of the tests). A file lock keeps parallel tests from building it
//! twice.

use std::path::PathBuf;
use std::process::Command;

/// The packages the tests need, pinned to our zenoh's minor version.
pub const REQUIREMENTS: &[&str] = &["eclipse-zenoh==1.10.*", "cbor2", "rerun-sdk==0.36.3"];

/// What `python -c` imports to check the venv is complete.
const IMPORTS: &str = "import zenoh, cbor2, rerun";

fn venv_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("BATON_VENV") {
        return PathBuf::from(dir);
    }
    let home = std::env::var_os("HOME")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    home.join(".cache").join("baton-venv")
}

fn has_packages(python: &PathBuf) -> bool {
    Command::new(python)
        .args(["-c", IMPORTS])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The venv's `python`, made (once) if needed. Errors say which step failed
/// and with what output.
pub fn python_with_zenoh() -> Result<PathBuf, String> {
    let dir = venv_dir();
    let python = dir.join("bin").join("python");
    if python.exists() && has_packages(&python) {
        return Ok(python);
    }
    std::fs::create_dir_all(dir.parent().unwrap_or(&dir))
        .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    // `flock` serialises parallel test binaries making the same venv.
    let lock = dir.with_extension("lock");
    let script = format!(
        "set -e; [ -x '{py}' ] || python3 -m venv '{dir}'; \
         '{py}' -c '{IMPORTS}' 2>/dev/null || '{py}' -m pip install -q {reqs}",
        py = python.display(),
        dir = dir.display(),
        reqs = REQUIREMENTS
            .iter()
            .map(|r| format!("'{r}'"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let out = Command::new("flock")
        .arg(&lock)
        .args(["sh", "-c", &script])
        .output()
        .map_err(|e| format!("cannot run flock/sh to make the venv: {e}"))?;
    if !out.status.success() || !has_packages(&python) {
        return Err(format!(
            "making the Python venv {} failed:\n{}{}",
            dir.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(python)
}

/// The venv's `rerun` command (the viewer and `rerun rrd …`), made with
/// the venv if needed.
pub fn rerun_cli() -> Result<PathBuf, String> {
    let python = python_with_zenoh()?;
    let rerun = python.with_file_name("rerun");
    if rerun.exists() {
        Ok(rerun)
    } else {
        Err(format!(
            "{} is missing (rerun-sdk not installed?)",
            rerun.display()
        ))
    }
}
