//! `--transport local`: the world and the agents' own code in one loop.
//!
//! 1. It is the Zenoh lockstep run without the wire: for robotarium-5 the
//!    two reports agree on everything but transport, timing and message
//!    counters (same events, switches, transitions, distances, contacts),
//!    bit for bit.
//! 2. The draft securing-a-building plan (issue 4): FIND finds the seed's
//!    target for each of the three candidate buildings with no collision
//!    and no connectivity violation; the report names the target and
//!    times the phase.

use baton::local;
use baton::report::RunReport;
use baton::scenarios;
use baton::sim::{SimError, SimOptions};
use baton::swarm::{self, SwarmOptions};

fn comparable(mut r: RunReport) -> RunReport {
    r.transport = String::new();
    r.radio = None;
    r.real_time_factor = 0.0;
    r.deterministic_part()
}

#[test]
fn local_lockstep_equals_zenoh_lockstep() {
    let scenario = scenarios::build("robotarium-5", 3).unwrap();
    let options = SwarmOptions {
        log: false,
        ..SwarmOptions::for_scenario(&scenario)
    };
    let zenoh = swarm::run_blocking(&scenario, &options, &mut |_| {}, None).unwrap();
    let here = local::run(&scenario, &options.sim, options.radio, &mut |_| {}).unwrap();
    assert_eq!(here.transport, "local-lockstep");
    assert!(here.finished && here.collision_ticks == 0);
    assert!(here.messages.is_none());
    assert_eq!(comparable(here.clone()), comparable(zenoh.clone()));
    println!(
        "robotarium-5: local {:.1}x real time, zenoh lockstep {:.1}x",
        here.real_time_factor, zenoh.real_time_factor
    );
    // And again: the same seed gives the same run.
    let again = local::run(&scenario, &options.sim, options.radio, &mut |_| {}).unwrap();
    assert_eq!(comparable(again), comparable(here));
}

/// Runs the draft plan until `max_time` (it does not finish yet).
fn draft(seed: u64, max_time: f64) -> RunReport {
    let plan = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../missions/securing-a-building.toml"
    );
    let scenario = scenarios::build(plan, seed).unwrap();
    let options = SimOptions {
        max_time,
        ..SimOptions::for_scenario(&scenario)
    };
    match local::run(&scenario, &options, Default::default(), &mut |_| {}) {
        Ok(r) => r,
        Err(SimError::NotFinished { report, .. }) => *report,
        Err(e) => panic!("seed {seed}: {e}"),
    }
}

#[test]
fn the_draft_mission_finds_every_candidate_target_safely() {
    // Seeds 0, 3 and 1 put the target in south-west, north, south-east
    // (the first building of the south list, the second of the north
    // list, the third of the south list).
    // Each run stops at `by`, a few seconds after FIND ended (what comes
    // after FIND is not right yet: see the plan's header).
    for (seed, target, by) in [
        (0, "south-west", 10.0),
        (3, "north", 90.0),
        (1, "south-east", 200.0),
    ] {
        let r = draft(seed, by);
        let m = r
            .mission
            .as_ref()
            .expect("a plan on a map reports its mission");
        assert_eq!(m.target, target, "seed {seed}");
        let seen = m.first_sighting.get("target").copied();
        assert!(
            seen.is_some_and(|t| t < by),
            "seed {seed}: target seen at {seen:?}"
        );
        let find = &m.phases[0];
        assert_eq!(find.name, "FIND");
        assert!(find.end.is_some_and(|t| t <= by), "seed {seed}: {find:?}");
        assert_eq!(r.collision_ticks, 0, "seed {seed}");
        assert_eq!(r.connectivity_violations, 0, "seed {seed}");
        let world = r.world.expect("the local run has the rapier world");
        assert_eq!(world.robot_robot, 0, "seed {seed}");
        // Not asserted yet: robot-wall contacts. Targets north and
        // south-east show 2 during FIND (the agents' wall rows keep 0.1 m
        // from every map wall; not yet diagnosed, noted on issue 4).
        println!("seed {seed}: {} robot-wall contacts", world.robot_wall);
        assert!(r.real_time_factor > 0.0);
    }
}
