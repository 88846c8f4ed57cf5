//! `robotarium-5` end to end through the library (no subprocess): the run
//! finishes, nobody collides, no required edge of a running behavior leaves
//! Δ, and the formation starts only once (2,5) and (3,5) are within Δ.

use engine::books::{COLLISION_TOLERANCE, CONNECTIVITY_TOLERANCE};
use engine::report::Entry;
use engine::{RunEvent, RunOptions, RunReport, Transport, scenario};

fn run(seed: u64) -> RunReport {
    let scenario = scenario::build("robotarium-5", seed).expect("robotarium-5 builds");
    let mut events = Vec::new();
    let options = RunOptions::for_scenario(&scenario).with_transport(Transport::Kinematic);
    let report = engine::run(&scenario, &options, &mut |e| {
        if let RunEvent::Team(e) = e {
            events.push(e.clone())
        }
    })
    .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    assert_eq!(
        events, report.events,
        "every event is reported live and in the report"
    );
    report
}

#[test]
fn robotarium_5_is_safe_connected_and_assembles_the_formation_edges() {
    for seed in [0, 1, 2] {
        let r = run(seed);
        assert!(r.finished);
        assert!(r.sim_time < 120.0, "seed {seed}: took {} s", r.sim_time);

        // Safety: never closer than Dₐ (up to the discrete-time hair).
        assert_eq!(r.collision_ticks, 0, "seed {seed}");
        assert!(
            r.min_distance >= r.safety_distance - COLLISION_TOLERANCE,
            "seed {seed}: min distance {}",
            r.min_distance
        );
        // Connectivity: required edges stay within Δ while their behavior runs.
        assert_eq!(r.connectivity_violations, 0, "seed {seed}");
        assert!(r.max_required_edge <= r.delta + CONNECTIVITY_TOLERANCE);
        assert_eq!(r.braked, 0, "seed {seed}");

        // The formation's new edges: out of range when the transition
        // starts, within Δ when the formation starts.
        let t = r
            .transitions
            .iter()
            .find(|t| t.k == 1)
            .expect("transition to the formation");
        assert_eq!(t.behavior, "formation-with-leader");
        let pairs: Vec<(u32, u32)> = t.new_edges.iter().map(|e| (e.a, e.b)).collect();
        assert_eq!(pairs, vec![(2, 5), (3, 5)]);
        for e in &t.new_edges {
            assert!(e.distance_at_start > r.delta, "seed {seed}: {e:?}");
            assert!(e.bound > 0.0);
            let first = e.distance_at_first_execute.expect("formation started");
            let last = e.distance_at_last_execute.expect("every agent started it");
            assert!(
                first <= r.delta,
                "seed {seed}: ({}, {}) at {first}",
                e.a,
                e.b
            );
            assert!(last <= r.delta, "seed {seed}: ({}, {}) at {last}", e.a, e.b);
        }
        // The edges were in range before the finite-time bound ran out
        // (allowing two ticks of discrete-time lateness, docs/design.md §3).
        let assembled = t.assembled_at.expect("assembled") - t.start;
        assert!(
            assembled <= t.bound + 2.0 * r.dt,
            "seed {seed}: {assembled} > {}",
            t.bound
        );

        // Phases in plan order, ending with everyone finished.
        let last = r.events.last().expect("events");
        assert_eq!(last.mode, "finished");
        assert!(matches!(last.entry, Entry::All | Entry::Last));
        assert!(r.events.windows(2).all(|w| w[0].time <= w[1].time));
    }
}

#[test]
fn unknown_scenarios_are_refused_with_the_known_list() {
    let err = scenario::build("securing-a-city", 0)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("securing-a-city")
            && err.contains("robotarium-5")
            && err.contains("securing-a-building"),
        "{err}"
    );
}

#[test]
fn a_short_time_limit_fails_with_a_partial_report() {
    let scenario = scenario::build("robotarium-5", 0).unwrap();
    let options = RunOptions {
        dt: 0.01,
        max_time: 5.0,
        ..RunOptions::for_scenario(&scenario).with_transport(Transport::Kinematic)
    };
    let report = engine::run(&scenario, &options, &mut |_| {}).expect("the run starts");
    assert!(!report.finished);
    let where_ = report
        .unfinished
        .clone()
        .expect("an unfinished run says where");
    assert!(where_.contains("cyclic-pursuit"), "{where_}");
    assert!(report.to_json().contains("\"finished\": false"));
    let failure = report.failure(options.max_time).expect("a failure line");
    assert!(
        failure.contains("--max-time 5 s") && failure.contains(&where_),
        "{failure}"
    );
}
