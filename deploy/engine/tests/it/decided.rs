//! Decisions taken at run time, end to end (docs/design.md §7, "Decided at
//! run time"): Securing a Building on the two-scale map as far as its plan
//! is written (decided.toml, beside this file), the target in the
//! north-west building. Every agent decides FIND's rounds and ISOLATE's
//! roles for itself, the books decide them again from the world's
//! sightings, and the report says what was decided: here asserted
//! against the rules (the finder's team maneuvers; the rounds give out
//! every building once), and local against Zenoh, which must agree.
//! Every run keeps every required edge: 0 connectivity-violation ticks,
//! walls blocking the radio (the line-of-sight rows, docs/design.md §3).

use engine::scenario::{self, PlanSource, Scenario};
use engine::{RunOptions, RunReport, Transport};
use plan_file::Compiler;
use std::collections::BTreeSet;
use wire::PlanMap;

fn scenario(target: &str) -> Scenario {
    let map =
        std::fs::read_to_string(test_support::repo::path("missions/maps/two-scales.toml")).unwrap();
    let plan = include_str!("decided.toml").replace(
        "max_time = 600.0",
        &format!("max_time = 600.0\ntarget = \"{target}\""),
    );
    let source = PlanSource {
        file: "decided.toml".into(),
        text: plan,
        // As `mission.map` names it, from this folder.
        maps: vec![PlanMap {
            name: "../../../../missions/maps/two-scales.toml".into(),
            text: map,
        }],
    };
    scenario::from_source(source, 0, &Compiler::new()).unwrap_or_else(|e| panic!("{e}"))
}

fn run(target: &str, transport: Transport) -> RunReport {
    let scenario = scenario(target);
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
    // robots stay inside as beacons.
    assert!(m.subject_in_safe_zone, "{}", r.summary());
    assert_eq!(m.robots_in_target, team[2..].to_vec(), "{}", r.summary());
}

#[test]
fn rounds_and_roles_are_decided_by_every_robot_alike_on_local_and_zenoh() {
    let local = run("north-west", Transport::Local);
    assert_decided_by_the_rules(&local, "north-west");
    let zenoh = run("north-west", Transport::Zenoh);
    assert_decided_by_the_rules(&zenoh, "north-west");
    assert_eq!(local.sim_time, zenoh.sim_time);
    assert_eq!(local.mission, zenoh.mission);
}

/// The other five buildings: found in later rounds, or by the other team
/// in the mirrored row, by the same rules.
#[test]
fn a_target_anywhere_is_decided_alike() {
    for target in ["north", "north-east", "south-west", "south", "south-east"] {
        assert_decided_by_the_rules(&run(target, Transport::Local), target);
    }
}
