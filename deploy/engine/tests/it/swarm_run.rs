//! `baton run robotarium-5` over Zenoh in one process (the engine's Zenoh
//! transport): the rapier world node and five agent hosts, each on its own
//! loopback session, in lockstep and in real time.

use engine::transport::zenoh;
use engine::{Clock, RunEvent, RunOptions, RunReport, scenario};

/// Runs robotarium-5 with `seed` over Zenoh; returns the report whether
/// or not the plan finished, and the lines printed for team events.
async fn run(
    seed: u64,
    clock: Clock,
    dt: Option<f64>,
    max_time: Option<f64>,
) -> (RunReport, Vec<String>) {
    let scenario = scenario::build("robotarium-5", seed).unwrap();
    let mut options = RunOptions::for_scenario(&scenario);
    options.clock = clock;
    options.dt = dt.unwrap_or(options.dt);
    options.max_time = max_time.unwrap_or(options.max_time);
    let mut lines = Vec::new();
    let outcome = zenoh::run(&scenario, &options, &mut |e| {
        if let RunEvent::Team(e) = e {
            lines.push(e.line())
        }
    })
    .await;
    let report = outcome.unwrap_or_else(|e| panic!("the run failed: {e}"));
    (report, lines)
}

#[tokio::test(flavor = "multi_thread")]
async fn lockstep_run_is_safe_connected_and_reproducible() {
    let (a, lines) = run(3, Clock::Lockstep, None, None).await;
    assert!(lines.iter().any(|l| l.contains("finished")), "{lines:?}");
    assert!(a.finished, "{}", a.summary());
    assert_eq!(a.transport, "zenoh-lockstep");
    let world = a.world.expect("a Zenoh run reports the world's contacts");
    assert_eq!((world.robot_robot, world.robot_wall), (0, 0), "{world:?}");
    assert_eq!(a.collision_ticks, 0);
    assert!(a.min_distance >= a.safety_distance - 1e-3);
    assert_eq!(a.connectivity_violations, 0, "{}", a.summary());
    // With the scenario's γ, ρ and u_max no transition needs slack, and
    // each assembles its new edges within its finite-time bound (+1 tick).
    for t in &a.transitions {
        assert!(!t.needed_slack, "transition to {} needed slack", t.k);
        if let Some(at) = t.assembled_at {
            assert!(
                at - t.start <= t.bound + a.dt + 1e-9,
                "transition to {} late",
                t.k
            );
        }
    }
    // The formation starts only once (2,5) and (3,5) are within Δ.
    let formation = a
        .transitions
        .iter()
        .find(|t| t.k == 1)
        .expect("transition to 1");
    let pairs: Vec<(u32, u32)> = formation.new_edges.iter().map(|e| (e.a, e.b)).collect();
    assert_eq!(pairs, vec![(2, 5), (3, 5)]);
    for e in &formation.new_edges {
        let d = e.distance_at_first_execute.expect("formation started");
        assert!(
            d <= a.delta,
            "edge ({}, {}) {d} m when formation began",
            e.a,
            e.b
        );
    }
    let m = a.messages.clone().expect("a Zenoh run counts messages");
    assert_eq!(
        (m.host_dropped, m.world_commands_dropped, m.monitor_dropped),
        (0, 0, 0)
    );
    assert!(m.world_ticks >= a.ticks);

    // Per agent: both behaviors with start ≤ end, and the effort spent.
    assert_eq!(a.timelines.len(), 5);
    for t in &a.timelines {
        let ks: Vec<u32> = t.behaviors.iter().map(|b| b.k).collect();
        assert_eq!(ks, vec![0, 1], "agent {}", t.id);
        for b in &t.behaviors {
            let end = b.end.expect("finished runs close every behavior");
            assert!(
                b.start <= end && end <= a.sim_time + 1e-9,
                "agent {}: {b:?}",
                t.id
            );
        }
        assert!(t.control_effort > 0.0 && t.control_effort.is_finite());
    }
    // Every key the report writes is documented in docs/report.md.
    let doc = std::fs::read_to_string(test_support::repo::path("docs/report.md"))
        .expect("docs/report.md");
    let json: serde_json::Value = serde_json::from_str(&a.to_json()).unwrap();
    let mut keys = std::collections::BTreeSet::new();
    collect_keys(&json, &mut keys);
    let missing: Vec<&String> = keys
        .iter()
        .filter(|k| !doc.contains(&format!("`{k}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "keys not in docs/report.md: {missing:?}"
    );

    // Same seed, same books: everything but wall time and message counts.
    let (b, _) = run(3, Clock::Lockstep, None, None).await;
    assert_eq!(a.deterministic_part(), b.deterministic_part());
}

fn collect_keys(v: &serde_json::Value, keys: &mut std::collections::BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                // A map keyed by robot id (`world_answers`) is documented
                // by its entries' keys.
                if k.parse::<u32>().is_err() {
                    keys.insert(k.clone());
                }
                collect_keys(v, keys);
            }
        }
        serde_json::Value::Array(a) => a.iter().for_each(|v| collect_keys(v, keys)),
        _ => {}
    }
}

/// The paper's robustness test: the agents' radios delay every
/// neighbour's state by U[0.02, 0.1] s and lose 10 % of them. The run
/// still finishes, safely and connected; losses are counted.
#[tokio::test(flavor = "multi_thread")]
async fn lockstep_run_with_radio_delay_and_loss_finishes_safely() {
    let scenario = scenario::build("robotarium-5", 5).unwrap();
    let mut options = RunOptions::for_scenario(&scenario);
    options.radio.delay_min = 0.02;
    options.radio.delay_max = 0.1;
    options.radio.loss = 0.1;
    let r = zenoh::run(&scenario, &options, &mut |_| {})
        .await
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(r.finished);
    assert_eq!(r.collision_ticks, 0);
    assert_eq!(r.connectivity_violations, 0, "{}", r.summary());
    let m = r.messages.unwrap();
    let lost = m.radio_lost as f64 / m.radio_sent as f64;
    assert!(
        (0.07..0.13).contains(&lost),
        "lost {lost} of states, asked 0.1"
    );
    assert_eq!(r.radio.unwrap().loss, 0.1);
}

#[tokio::test(flavor = "multi_thread")]
async fn realtime_run_steps_on_the_wall_clock() {
    // 3 s of sim time at dt = 0.05 s: 60 steps, about 3 s of wall time.
    let (r, lines) = run(0, Clock::Realtime, Some(0.05), Some(3.0)).await;
    assert_eq!(r.transport, "zenoh-realtime");
    assert!(!r.finished, "the plan takes about a minute");
    let m = r.messages.expect("message counters");
    assert_eq!(m.world_ticks, 60, "{m:?}");
    // Real time: the world's 60 steps took about 3 s, never much less.
    assert!(r.wall_time >= 2.9, "{} s", r.wall_time);
    assert!(r.ticks >= 55, "{} ticks counted", r.ticks);
    assert!(lines.iter().any(|l| l.contains("execute 0")), "{lines:?}");
    let world = r.world.expect("contacts");
    assert_eq!((world.robot_robot, world.robot_wall), (0, 0));
}
