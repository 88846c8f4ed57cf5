//! robotarium-5 on unicycle robots (`mission.robots = "unicycle"`): the
//! world integrates differential-drive GRITSbot-like bodies (v ≤ u_max,
//! |ω| ≤ 3.6 rad/s, wheel speeds), the agents control the point 0.05 m
//! ahead of the axle through the near-identity map, with Δ − 2d and
//! Dₐ + 2d on the points (local transport, seeds 0..10).
//!
//! The pursuit's gain is 0.2 here (the shipped plan has 0.4): on unicycles
//! the pentagon the relative pursuit settles on shrinks with the gain
//! (a turning heading moves the point off ṗ·dt within a tick), and at 0.4
//! its diagonals end inside Δ, leaving the formation's transition nothing
//! to assemble; at 0.2 they end 0.60–0.67 m apart.

use engine::{PlanSet, RunOptions, Transport, scenario};

#[test]
fn robotarium_5_runs_on_unicycles_and_assembles_2_5_and_3_5_within_their_bound() {
    let sets: Vec<PlanSet> = ["mission.robots=unicycle", "stage.0.teams.all.gain=0.2"]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    let mut beyond = 0;
    for seed in 0..10 {
        let s = scenario::build_set("robotarium-5", seed, &sets).unwrap();
        let options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
        let r = engine::run(&s, &options, &mut |_| {}).unwrap();
        assert!(r.finished, "seed {seed}: {:?}", r.unfinished);
        assert_eq!(r.provenance.framework.robots, "unicycle(d = 0.05)");
        assert_eq!(r.collision_ticks, 0, "seed {seed}");
        assert!(r.min_distance >= r.safety_distance, "seed {seed}");
        let w = r.world.expect("a world");
        assert_eq!((w.robot_robot, w.robot_wall), (0, 0), "seed {seed}");
        assert_eq!(r.connectivity_violations, 0, "seed {seed}");
        let t = &r.transitions[1];
        assert_eq!(t.behavior, "formation-with-leader");
        let ends: Vec<(u32, u32)> = t.new_edges.iter().map(|e| (e.a, e.b)).collect();
        assert_eq!(ends, [(2, 5), (3, 5)]);
        let assembled = t.assembled_at.expect("assembled") - t.start;
        let end = t.end.expect("the formation started") - t.start;
        assert!(assembled <= end, "seed {seed}: the formation started first");
        assert!(
            assembled <= t.bound + 1e-9,
            "seed {seed}: {assembled} s > {} s",
            t.bound
        );
        beyond += usize::from(t.new_edges.iter().any(|e| e.distance_at_start > r.delta));
    }
    // The transition has work to do in most seeds (seed 5's pentagon ends
    // with its diagonals just inside Δ).
    assert!(
        beyond >= 8,
        "{beyond} of 10 seeds had (2,5) or (3,5) beyond Δ"
    );
}
