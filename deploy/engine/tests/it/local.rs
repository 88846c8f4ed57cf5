//! `--transport local`: the world and the agents' own code in one loop.
//!
//! 1. It is the Zenoh lockstep run without the wire: for robotarium-5 the
//!    two reports agree on everything but transport, timing and message
//!    counters (same events, switches, transitions, distances, contacts),
//!    bit for bit.
//! 2. securing-a-building runs to the end for ten seeds: no collision, no
//!    contact, no connectivity violation, the subject in the safe zone,
//!    two robots in the target building and six at the base. (How fast it
//!    runs is measured by the `real_time` benchmark, not asserted here.)
//! 3. Both missions under the exact min-plus consensus, the plan option
//!    beside the paper's averaging (`--set framework.consensus=min-plus`),
//!    ten seeds each: finished, no robot ever closer than Dₐ.

use engine::{RunOptions, RunReport, Transport, scenario};

/// How far the world's f32 positions (rapier2d) may round a distance of
/// a few metres' scale (m): a few f32 ulps at 4 m.
const F32_ROUNDING: f64 = 1e-6;

/// A report without what differs between transports by design
/// (transport name, radio settings, timing, message counters).
pub fn comparable(mut r: RunReport) -> RunReport {
    r.transport = String::new();
    r.radio = None;
    r.real_time_factor = 0.0;
    r.deterministic_part()
}

#[test]
fn local_lockstep_equals_zenoh_lockstep() {
    let scenario = scenario::build("robotarium-5", 3).unwrap();
    let options = RunOptions::for_scenario(&scenario);
    let zenoh = engine::run(&scenario, &options, &mut |_| {}).unwrap();
    let local = options.clone().with_transport(Transport::Local);
    let here = engine::run(&scenario, &local, &mut |_| {}).unwrap();
    assert_eq!(here.transport, "local-lockstep");
    assert!(here.finished && here.collision_ticks == 0);
    assert!(here.messages.is_none());
    assert_eq!(comparable(here.clone()), comparable(zenoh.clone()));
    // And again: the same seed gives the same run.
    let again = engine::run(&scenario, &local, &mut |_| {}).unwrap();
    assert_eq!(comparable(again), comparable(here));
}

/// securing-a-building for ten seeds, which choose among all six
/// buildings (decided.rs runs each target by name).
#[test]
fn securing_a_building_completes_for_ten_seeds() {
    let mut targets = std::collections::BTreeSet::new();
    for seed in 0..10 {
        let scenario = scenario::build("securing-a-building", seed).unwrap();
        let options = RunOptions::for_scenario(&scenario).with_transport(Transport::Local);
        let r = engine::run(&scenario, &options, &mut |_| {})
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert!(r.finished, "seed {seed}");
        assert_eq!(r.collision_ticks, 0, "seed {seed}");
        // The sampled system keeps D_a itself (agents see their
        // neighbours as of the tick: agent/src/hosted.rs), up to the
        // rounding of the world's f32 bodies (rapier2d's default float):
        // seed 0's closest pair comes within 4e-8 m of D_a.
        assert!(
            r.min_distance >= r.safety_distance - F32_ROUNDING,
            "seed {seed}: min distance {} < D_a {}",
            r.min_distance,
            r.safety_distance
        );
        // No required edge too long or cut by a wall (the line-of-sight
        // rows, docs/design.md §3).
        assert_eq!(r.connectivity_violations, 0, "seed {seed}");
        // Slack on connectivity rows is allowed (a handful of agent-steps
        // where the team is inside the inset's rooms), braking and solver
        // faults are not.
        assert_eq!((r.braked, r.solver_faults), (0, 0), "seed {seed}");
        let world = r.world.expect("the local run has the rapier world");
        assert_eq!((world.robot_robot, world.robot_wall), (0, 0), "seed {seed}");
        let m = r
            .mission
            .as_ref()
            .expect("a plan on a map reports its mission");
        targets.insert(m.target.clone());
        assert!(m.first_sighting.contains_key("target"), "seed {seed}");
        assert!(m.first_sighting.contains_key("subject"), "seed {seed}");
        assert!(
            m.subject_in_safe_zone,
            "seed {seed}: subject at {:?}",
            m.subject_final
        );
        assert_eq!(m.robots_in_target.len(), 2, "seed {seed}: {m:?}");
        assert_eq!(m.robots_at_base.len(), 6, "seed {seed}: {m:?}");
        let names: Vec<&str> = m.phases.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["FIND", "ISOLATE", "RESCUE", "FOLLOW-THROUGH"]);
        for p in &m.phases {
            let (Some(a), Some(b)) = (p.start, p.end) else {
                panic!("seed {seed}: phase {} has no start or end", p.name)
            };
            assert!(a <= b && b <= r.sim_time + 1e-9, "seed {seed}: {p:?}");
        }
        // Each agent ran every stage (its timeline has a span per stage).
        for t in &r.timelines {
            assert_eq!(
                t.behaviors.len(),
                scenario.plan.len(),
                "seed {seed}, agent {}",
                t.id
            );
        }
    }
    assert!(
        targets.len() >= 4,
        "the seeds choose among the candidates: {targets:?}"
    );
}

/// Both shipped missions under the min-plus rule (they ship with the
/// paper's averaging, Algorithm 1), seeds 0..10: every run finishes, no
/// collision, the minimum distance at least Dₐ, no required edge too long.
#[test]
fn both_missions_finish_under_min_plus_consensus_for_ten_seeds() {
    let min_plus: engine::PlanSet = "framework.consensus=min-plus".parse().unwrap();
    for name in ["robotarium-5", "securing-a-building"] {
        for seed in 0..10 {
            let scenario =
                scenario::build_set(name, seed, std::slice::from_ref(&min_plus)).unwrap();
            assert!(
                matches!(
                    scenario.config.consensus,
                    agent::consensus::ConsensusRule::MinPlus { .. }
                ),
                "{name}: {:?}",
                scenario.config.consensus
            );
            let options = RunOptions::for_scenario(&scenario).with_transport(Transport::Local);
            let r = engine::run(&scenario, &options, &mut |_| {})
                .unwrap_or_else(|e| panic!("{name} seed {seed}: {e}"));
            assert!(r.finished, "{name} seed {seed}: {}", r.summary());
            assert_eq!(r.collision_ticks, 0, "{name} seed {seed}");
            assert!(
                r.min_distance >= r.safety_distance - F32_ROUNDING,
                "{name} seed {seed}: {}",
                r.min_distance
            );
            assert_eq!(
                r.connectivity_violations - r.occluded_required_edges,
                0,
                "{name} seed {seed}"
            );
        }
    }
}
