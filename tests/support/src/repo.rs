//! Where the checkout under test is, found when the test runs.
//!
//! Cargo runs every test and benchmark with `CARGO_MANIFEST_DIR` set to
//! the package's folder *of the checkout being tested*. A path written
//! into the binary instead (`env!("CARGO_MANIFEST_DIR")`, fixed when it
//! was compiled) goes wrong twice over: a checkout that is moved still
//! reads the old place, and two checkouts sharing one target folder (as
//! `.ci/run` shares its cache with a session's) share the compiled test
//! too. Cargo names a workspace package's build by its path *relative to
//! the workspace*, and takes it as fresh when the other checkout's
//! sources are older than the build, so the second checkout's tests read,
//! and a blessing writes, the first checkout's files (seen failing with
//! `cannot read fixture <another clone>/…`). Everything a test reads or
//! writes in the repository goes through [`root`] or [`package`]; the
//! test `shared_target` in `baton-tests` builds from two checkouts into
//! one target folder and moves one, and checks each reads its own.

use std::path::{Path, PathBuf};

/// The folder of the package whose test or benchmark is running (cargo's
/// `CARGO_MANIFEST_DIR` at run time).
///
/// # Panics
/// When not run by cargo (`CARGO_MANIFEST_DIR` unset), naming the fix.
pub fn package() -> PathBuf {
    match std::env::var_os("CARGO_MANIFEST_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => panic!(
            "CARGO_MANIFEST_DIR is not set: run this test with cargo (cargo test, \
             cargo bench), which sets it to the package of the checkout under test"
        ),
    }
}

/// The workspace root of the checkout under test: the nearest folder at or
/// above [`package`] that holds `Cargo.lock`.
///
/// # Panics
/// When no such folder exists (not run by cargo from a checkout).
pub fn root() -> PathBuf {
    let start = package();
    root_above(&start).unwrap_or_else(|| {
        panic!(
            "no Cargo.lock at or above {}: not a checkout of the workspace",
            start.display()
        )
    })
}

/// The nearest folder at or above `dir` holding `Cargo.lock`.
pub fn root_above(dir: &Path) -> Option<PathBuf> {
    dir.ancestors()
        .find(|d| d.join("Cargo.lock").is_file())
        .map(Path::to_path_buf)
}

/// `relative` (e.g. `docs/report.md`) in the checkout under test.
pub fn path(relative: impl AsRef<Path>) -> PathBuf {
    root().join(relative)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_is_this_checkout() {
        let root = root();
        assert!(root.join("Cargo.lock").is_file());
        assert!(package().starts_with(&root));
        assert!(path("tests/support/src/repo.rs").is_file());
    }

    #[test]
    fn no_lock_file_no_root() {
        assert_eq!(root_above(Path::new("/")), None);
    }
}
