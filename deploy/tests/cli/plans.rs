//! Plan distribution and the consistency check: a part started with
//! another plan or seed than the world's is refused with a message naming
//! both sides' plan, hash and seed (exit 2, before it runs anything); an
//! agent given only the world's address fetches the plan, a custom plan
//! file on the world's host included, and completes it.

use crate::common::{BATON, scratch};
use std::time::Duration;
use test_support::process::Part;

fn swarm(test: &str) -> String {
    crate::common::swarm(&format!("plans-{test}"))
}

/// An agent process of `swarm` at `endpoint` with `args` in front.
fn agent(swarm: &str, endpoint: &str, args: &[&str]) -> Part {
    let mut all = vec!["agent"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--swarm", swarm, "--connect", endpoint]);
    Part::spawn(BATON, &format!("agent {args:?}"), &all)
}

#[test]
fn a_part_with_another_plan_or_seed_is_refused_naming_both() {
    let swarm = swarm("refused");
    let mut world = Part::spawn(
        BATON,
        "world",
        &["world", "robotarium-5", "--seed", "3", "--swarm", &swarm],
    );
    let endpoint = world.wait_line("listening on", Duration::from_secs(20));
    let cases: [(&[&str], &[&str]); 4] = [
        (
            &["securing-a-building", "--seed", "3", "--id", "1"],
            &[
                "runs plan securing-a-building",
                "the world runs plan robotarium-5",
                "seed 3",
            ],
        ),
        (
            &["robotarium-5", "--id", "1"],
            &["plan robotarium-5", "with seed 0", "with seed 3"],
        ),
        (
            &["--seed", "1", "--id", "1"],
            &["expects seed 1", "with seed 3"],
        ),
        (&["--id", "9"], &["has no agent 9"]),
    ];
    for (args, says) in cases {
        let mut a = agent(&swarm, &endpoint, args);
        let status = a.wait_exit(Duration::from_secs(60));
        assert_eq!(
            status.code(),
            Some(2),
            "{args:?}: {status}\n{}",
            a.transcript()
        );
        let err = a.err.join("\n");
        for s in says {
            assert!(err.contains(s), "{args:?}: no {s:?} in\n{err}");
        }
    }
    // A viz with another plan is refused the same way.
    let mut viz = Part::spawn(
        BATON,
        "viz",
        &[
            "viz",
            "securing-a-building",
            "--swarm",
            &swarm,
            "--connect",
            &endpoint,
        ],
    );
    let status = viz.wait_exit(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "{status}\n{}", viz.transcript());
    assert!(
        viz.err
            .join("\n")
            .contains("the world runs plan robotarium-5")
    );
    // The world logged whom it refused (both sides' hashes in one line).
    world.terminate();
    world.wait_exit(Duration::from_secs(10));
    let log = world.err.join("\n");
    assert!(
        log.contains("refused agents 1: agents 1 runs plan securing-a-building"),
        "{log}"
    );
}

#[test]
fn an_agent_given_only_the_address_runs_a_custom_plan_from_the_world() {
    // A plan file only the world's host has: robotarium-5 renamed.
    let dir = scratch("plans");
    let text =
        std::fs::read_to_string(test_support::repo::path("missions/robotarium-5.toml")).unwrap();
    let renamed = text.replacen("name = \"robotarium-5\"", "name = \"my-pursuit\"", 1);
    assert_ne!(renamed, text, "the plan names itself robotarium-5");
    let plan = dir.join("my-pursuit.toml");
    std::fs::write(&plan, renamed).unwrap();

    let swarm = swarm("fetch");
    let mut world = Part::spawn(
        BATON,
        "world",
        &[
            "world",
            &plan.display().to_string(),
            "--swarm",
            &swarm,
            "--seed",
            "2",
        ],
    );
    let endpoint = world.wait_line("listening on", Duration::from_secs(20));
    // Started elsewhere (another folder: the file is not there).
    let mut agents = Part::spawn_command(
        "agents",
        std::process::Command::new(BATON)
            .current_dir(std::env::temp_dir())
            .args(["agent", "--connect", &endpoint, "--ids", "1..=5"]),
    );
    let line = agents.wait_line("plan my-pursuit (sha256 ", Duration::from_secs(60));
    assert!(line.contains("seed 2"), "{line}");
    assert!(line.contains(&swarm), "{line}");
    let status = world.wait_exit(Duration::from_secs(180));
    assert!(status.success(), "{status}\n{}", world.transcript());
    let status = agents.wait_exit(Duration::from_secs(30));
    assert!(status.success(), "{status}\n{}", agents.transcript());
    assert!(world.out.iter().any(|l| l.contains("collisions: 0 ticks")));
}
