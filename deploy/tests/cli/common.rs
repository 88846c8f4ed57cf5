//! What the command-line tests share: the binary, swarm names and scratch
//! folders no other test (or run) uses, and reading a report back.

use std::path::{Path, PathBuf};

pub const BATON: &str = env!("CARGO_BIN_EXE_baton");

/// A swarm name no other test run uses.
pub fn swarm(test: &str) -> String {
    format!("{test}-{}", std::process::id())
}

/// A fresh folder of this test process under the temp dir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("baton-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A report file written by `baton world|run --report`, as JSON.
pub fn read_report(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}
