//! The README's two commands share one build: every third-party crate that
//! `cargo run --release` (the `baton` binary and its dependencies) builds
//! is built with exactly the features `cargo test --workspace --release`
//! builds it with, so the tests compile no third-party crate again.
//! (Cargo unifies features over what one command builds; test-only crates
//! would otherwise switch features on for the tests alone, see
//! `deploy/Cargo.toml`.) Checked with `cargo tree`, offline, on the lock.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// Every package `cargo tree` lists, with the feature sets it is built with.
fn features(args: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = test_support::repo::path("Cargo.toml");
    let manifest = manifest.to_str().expect("a UTF-8 path");
    let out = Command::new(cargo)
        .args(["tree", "--offline", "--manifest-path", manifest])
        .args(["--prefix", "none", "--format", "{p}|{f}"])
        .args(args)
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let line = line.trim_end_matches(" (*)");
        let Some((package, features)) = line.split_once('|') else {
            continue;
        };
        // Path dependencies are the workspace's own crates: rebuilt anyway.
        if package.contains(" (/") {
            continue;
        }
        let features = features.trim_end_matches(" (*)").to_string();
        map.entry(package.to_string()).or_default().insert(features);
    }
    map
}

#[test]
fn the_run_and_the_tests_build_third_party_crates_alike() {
    let run = features(&["-p", "baton", "-e", "normal,build"]);
    let test = features(&["--workspace", "-e", "normal,build,dev"]);
    assert!(run.len() > 100, "cargo tree listed {} packages", run.len());
    let differ: Vec<String> = (run.iter())
        .filter(|(p, f)| test.get(*p).is_some_and(|t| t != *f))
        .map(|(p, f)| format!("{p}: run {f:?}, tests {:?}", test[p]))
        .collect();
    assert!(
        differ.is_empty(),
        "built twice, with other features:\n{}",
        differ.join("\n")
    );
}
