//! Decisions taken at run time, end to end (docs/design.md §7, "Decided at
//! run time"): the shipped Securing a Building
//! (missions/securing-a-building.toml), with each of the six buildings as
//! the target. Every
//! agent decides FIND's rounds and ISOLATE's roles for itself, the books
//! decide them again from the world's sightings, and the report says what
//! was decided: here asserted against the rules (the finder's team
//! maneuvers; the rounds give out every building once), and local
//! against Zenoh, which must agree. Every run finishes with no collision
//! and no contact, keeps every required edge (0 connectivity-violation
//! ticks, walls blocking the radio: the line-of-sight rows, docs/design.md
//! §3), brings the subject to the safe zone, leaves the maneuvering
//! team's last two robots inside and the six others at the base.

use engine::scenario::{self, Scenario};
use engine::{RunOptions, RunReport, Transport};
use std::collections::BTreeSet;

fn scenario(target: &str, seed: u64) -> Scenario {
    let target: engine::PlanSet = format!("mission.target={target}").parse().unwrap();
    scenario::build_set("securing-a-building", seed, &[target]).unwrap_or_else(|e| panic!("{e}"))
}

fn run(target: &str, seed: u64, transport: Transport) -> RunReport {
    let scenario = scenario(target, seed);
    let options = RunOptions::for_scenario(&scenario).with_transport(transport);
    engine::run(&scenario, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

const TEAMS: [(&str, [u32; 4]); 2] = [("team-1", [1, 2, 3, 4]), ("team-2", [5, 6, 7, 8])];

fn assert_decided_by_the_rules(r: &RunReport, target: &str) {
    assert!(r.finished, "{}", r.summary());
    assert_eq!(r.collision_ticks, 0, "{}", r.summary());
    assert_eq!(r.connectivity_violations, 0, "{}", r.summary());
    let world = r.world.as_ref().unwrap();
    assert_eq!(
        (world.robot_robot, world.robot_wall, world.hand_overs),
        (0, 0, 2),
        "{world:?}"
    );
    let m = r.mission.as_ref().unwrap();
    assert_eq!(m.target, target);
    // The finder's team maneuvers, the other secures.
    let finder = m.first_sighted_by["target"];
    let (maneuvering, team) = TEAMS.iter().find(|(_, t)| t.contains(&finder)).unwrap();
    let (security, _) = TEAMS.iter().find(|(n, _)| n != maneuvering).unwrap();
    assert_eq!(
        m.decided["roles"],
        format!("{maneuvering} {security}"),
        "{:?}",
        m.decided
    );
    // Three rounds give out the six buildings, each once, one per team.
    let mut given = BTreeSet::new();
    for r in 1..=3 {
        for (t, _) in TEAMS {
            assert!(
                given.insert(m.decided[&format!("search-{r}.{t}")].clone()),
                "{:?}",
                m.decided
            );
        }
    }
    assert_eq!(given.len(), 6);
    // The maneuvering team went in: the subject is safe and its last two
    // robots stay inside as beacons; the other six are home.
    assert!(m.subject_in_safe_zone, "{}", r.summary());
    assert_eq!(m.robots_in_target, team[2..].to_vec(), "{}", r.summary());
    let home: Vec<u32> = (1..=8).filter(|i| !team[2..].contains(i)).collect();
    assert_eq!(m.robots_at_base, home, "{}", r.summary());
    assert!(m.robots_elsewhere.is_empty(), "{}", r.summary());
    assert_the_chart_runs(r, team, security);
}

/// The paper's chart, from the report's timelines: the target first seen
/// by a robot patrolling a building's perimeter in FIND, and every
/// behavior of the chart run, the two cyclic pursuits by the teams and
/// in the phases the paper gives them.
fn assert_the_chart_runs(r: &RunReport, maneuvering: &[u32; 4], security: &str) {
    let m = r.mission.as_ref().unwrap();
    let phase = |name: &str| -> &[u32] {
        let p = m.phases.iter().find(|p| p.name == name);
        &p.unwrap_or_else(|| panic!("no phase {name}: {:?}", m.phases))
            .stages
    };
    let timeline = |id: u32| r.timelines.iter().find(|t| t.id == id).unwrap();
    let (finder, seen) = (m.first_sighted_by["target"], m.first_sighting["target"]);
    let patrolling = timeline(finder).behaviors.iter().find(|b| {
        b.ran == "perimeter-patrol" && b.start <= seen && b.end.is_none_or(|end| seen <= end)
    });
    let patrolling = patrolling.unwrap_or_else(|| {
        panic!(
            "robot {finder} saw the target at {seen} s not patrolling: {:?}",
            timeline(finder)
        )
    });
    assert!(phase("FIND").contains(&patrolling.k), "{patrolling:?}");
    let ran: BTreeSet<&str> = (r.timelines.iter())
        .flat_map(|t| t.behaviors.iter().map(|b| b.ran.as_str()))
        .collect();
    for behavior in [
        "rendezvous",
        "task-allocation",
        "leader-follower",
        "perimeter-patrol",
        "go-to-goal",
        "cyclic-pursuit",
        "formation-with-leader",
        "voronoi-coverage",
        "containment",
        "scatter",
        "persistent-coverage",
    ] {
        assert!(ran.contains(behavior), "{behavior} never ran: {ran:?}");
    }
    // Round the building by the security team in ISOLATE, round the
    // subject by the maneuvering team in RESCUE.
    let ringed = |ids: &[u32], stages: &[u32]| {
        ids.iter().all(|&id| {
            (timeline(id).behaviors.iter())
                .any(|b| b.ran == "cyclic-pursuit" && stages.contains(&b.k))
        })
    };
    let guards = TEAMS.iter().find(|(n, _)| *n == security).unwrap().1;
    assert!(ringed(&guards, phase("ISOLATE")), "{:?}", r.timelines);
    assert!(ringed(maneuvering, phase("RESCUE")), "{:?}", r.timelines);
    // Beyond round 1 the buildings are out of the base link's reach: each
    // team leaves its chain's last robot at the base as a relay, which
    // waits there, in the stage that brings the team home, while the
    // others still patrol.
    let stayed = |relay: u32, peer: u32| {
        (timeline(relay).behaviors.iter())
            .filter(|b| b.ran == "persistent-coverage" && phase("FIND").contains(&b.k))
            .any(|b| {
                // Waiting in the chain home while the peer still patrols
                // in the stage before it.
                (timeline(peer).behaviors.iter()).any(|p| {
                    let during = p.start >= b.start && b.end.is_none_or(|e| p.start < e);
                    p.ran == "perimeter-patrol" && p.k + 1 == b.k && during
                })
            })
    };
    let first_round = m.decided["search-1"]
        .split(' ')
        .filter_map(|kv| kv.split_once('='));
    let later = !first_round.into_iter().any(|(_, b)| b == m.target);
    for (_, team) in TEAMS {
        let (relay, peer) = (team[3], team[2]);
        assert_eq!(
            stayed(relay, peer),
            later,
            "robot {relay}: {:?}",
            timeline(relay)
        );
    }
}

const TARGETS: [&str; 6] = [
    "north-west",
    "north",
    "north-east",
    "south-west",
    "south",
    "south-east",
];

/// Every target, seed 0, on the local transport and over Zenoh in
/// lockstep: decided by the rules, and the two transports agree.
#[test]
fn rounds_and_roles_are_decided_by_every_robot_alike_on_local_and_zenoh() {
    for target in TARGETS {
        let local = run(target, 0, Transport::Local);
        assert_decided_by_the_rules(&local, target);
        let zenoh = run(target, 0, Transport::Zenoh);
        assert_decided_by_the_rules(&zenoh, target);
        assert_eq!(local.sim_time, zenoh.sim_time, "{target}");
        assert_eq!(local.mission, zenoh.mission, "{target}");
    }
}

/// Seeds 1..3 (the seed picks the subject's room and the start's
/// jitter), each target, in process.
#[test]
fn every_target_and_seed_is_secured_by_the_same_rules() {
    for seed in 1..=3 {
        for target in TARGETS {
            let r = run(target, seed, Transport::Local);
            assert_decided_by_the_rules(&r, target);
        }
    }
}
