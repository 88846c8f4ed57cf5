//! Test data is found in the checkout under test, even when the test was
//! compiled from another checkout sharing the target folder, and after the
//! checkout moved (`test_support::repo`).
//!
//! The test makes two small checkouts, A and B, each a workspace holding a
//! copy of `tests/support` and a probe crate whose test reads
//! `tests/fixtures/marker.txt` through `test_support::fixtures` (A's says
//! `A`, B's says `B`) and prints where its binary was compiled from
//! (`env!("CARGO_MANIFEST_DIR")`, what the fixtures used to rely on). It
//! builds and runs A's test, then B's with B's files older than A's build
//! and the same target folder: cargo names a workspace package's build by
//! its path relative to the workspace, takes A's as fresh and runs it for
//! B (asserted: this is the hazard, seen in CI as `cannot read fixture
//! <another clone>/…`), and the test must still read B's marker. Then A
//! is moved and its test run from the new place: it reads there.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, SystemTime};

const PROBE_TEST: &str = r#"
#[test]
fn reads_its_own_fixture() {
    let path = test_support::fixtures::path("marker.txt");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!("READ {} {}", path.display(), text.trim());
    println!("COMPILED {}", env!("CARGO_MANIFEST_DIR"));
}
"#;

/// The `rand = …` line of the real workspace's dependencies.
fn rand_line() -> String {
    let root = std::fs::read_to_string(test_support::repo::path("Cargo.toml")).unwrap();
    root.lines()
        .find(|l| l.starts_with("rand ="))
        .expect("the workspace names rand")
        .to_string()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// A checkout at `dir` whose marker says `marker`.
fn checkout(dir: &Path, marker: &str) {
    let repo = test_support::repo::root();
    copy_dir(&repo.join("tests/support"), &dir.join("tests/support"));
    std::fs::copy(repo.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    std::fs::create_dir_all(dir.join("tests/fixtures")).unwrap();
    std::fs::write(dir.join("tests/fixtures/marker.txt"), marker).unwrap();
    let workspace = format!(
        "[workspace]\nresolver = \"3\"\nmembers = [\"tests/support\", \"probe\"]\n\n\
         [workspace.package]\nversion = \"0.1.0\"\nedition = \"2024\"\n\
         license = \"MIT OR Apache-2.0\"\n\n[workspace.dependencies]\n{}\n",
        rand_line()
    );
    std::fs::write(dir.join("Cargo.toml"), workspace).unwrap();
    std::fs::create_dir_all(dir.join("probe/src")).unwrap();
    std::fs::create_dir_all(dir.join("probe/tests")).unwrap();
    std::fs::write(
        dir.join("probe/Cargo.toml"),
        "[package]\nname = \"probe\"\nversion = \"0.1.0\"\nedition = \"2024\"\npublish = false\n\n\
         [dev-dependencies]\nbaton-test-support = { path = \"../tests/support\" }\n",
    )
    .unwrap();
    std::fs::write(dir.join("probe/src/lib.rs"), "").unwrap();
    std::fs::write(dir.join("probe/tests/reads.rs"), PROBE_TEST).unwrap();
}

/// Sets every file's modification time below `dir` to `when`.
fn age(dir: &Path, when: SystemTime) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_dir() {
            age(&entry.path(), when);
        } else {
            let file = std::fs::File::options()
                .write(true)
                .open(entry.path())
                .unwrap();
            file.set_modified(when).unwrap();
        }
    }
}

/// What the probe's test printed, run by cargo in `dir` into `target`:
/// (the marker file it read, its text, where it was compiled from).
fn probe(dir: &Path, target: &Path) -> (PathBuf, String, PathBuf) {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "test",
            "--offline",
            "-q",
            "-p",
            "probe",
            "--",
            "--nocapture",
        ])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target)
        .env("CARGO_TERM_COLOR", "never")
        .env_remove("BATON_FIXTURES")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "cargo test in {}:\n{stdout}\n{stderr}",
        dir.display()
    );
    let field = |tag: &str| {
        (stdout.lines())
            .find_map(|l| l.strip_prefix(tag))
            .unwrap_or_else(|| panic!("no {tag:?} line:\n{stdout}"))
            .to_string()
    };
    let read = field("READ ");
    let (path, text) = read.rsplit_once(' ').expect("a path and the marker");
    (
        PathBuf::from(path),
        text.to_string(),
        PathBuf::from(field("COMPILED ")),
    )
}

#[test]
fn fixtures_are_read_from_the_checkout_under_test() {
    let top = std::env::temp_dir().join(format!("baton-shared-target-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&top);
    let (a, b, target) = (top.join("a"), top.join("b"), top.join("target"));
    checkout(&a, "A");
    checkout(&b, "B");
    // B's files predate A's build.
    age(&b, SystemTime::now() - Duration::from_secs(3600));

    let (path, text, _) = probe(&a, &target);
    assert_eq!((path.starts_with(&a), text.as_str()), (true, "A"));

    let (path, text, compiled) = probe(&b, &target);
    assert!(
        compiled.starts_with(&a),
        "cargo rebuilt the probe for B (compiled from {}): the shared-target \
         hazard this test guards against did not occur; cargo's behaviour changed",
        compiled.display()
    );
    assert!(path.starts_with(&b), "B's test read {}", path.display());
    assert_eq!(text, "B");

    let moved = top.join("a-moved");
    std::fs::rename(&a, &moved).unwrap();
    let (path, text, _) = probe(&moved, &target);
    assert!(
        path.starts_with(&moved),
        "the moved checkout read {}",
        path.display()
    );
    assert_eq!(text, "A");
    let _ = std::fs::remove_dir_all(&top);
}
