//! Recorded fixtures the tests compare against, kept in the repository
//! (`tests/fixtures/`), so a clone anywhere runs its tests: found when
//! the test runs, in the checkout under test ([`crate::repo`]).

use std::path::PathBuf;

/// The fixtures folder: `$BATON_FIXTURES` when set, else the checkout's
/// `tests/fixtures` ([`crate::repo::root`]).
pub fn dir() -> PathBuf {
    std::env::var_os("BATON_FIXTURES")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate::repo::path("tests/fixtures"))
}

/// The path of fixture `name`.
pub fn path(name: &str) -> PathBuf {
    dir().join(name)
}
