//! Recorded fixtures the tests compare against, kept in the repository
//! (`tests/fixtures/`), so a clone anywhere runs its tests.

use std::path::PathBuf;

/// The fixtures folder: `$BATON_FIXTURES` when set, else the repository's
/// `tests/fixtures`.
pub fn dir() -> PathBuf {
    std::env::var_os("BATON_FIXTURES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fixtures"))
}

/// The path of fixture `name`.
pub fn path(name: &str) -> PathBuf {
    dir().join(name)
}
