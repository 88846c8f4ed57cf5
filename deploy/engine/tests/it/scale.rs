//! The swarm's work per tick grows linearly in N (issue 13's complexity
//! guard, counted, never timed): swarm-64 and swarm-1024 run 0.3 s each on
//! the local transport, and per robot and tick the world measures no more
//! candidate pairs for its link graph and casts no more rays, each agent's
//! radio is handed no more states and its QP gets no more rows at 1024
//! than at 64 (to within 25 %: a bigger grid has fewer robots on its
//! edge, so its robots see a little more of their neighbours). Before the
//! spatial grid the pairs grew as N (N − 1)/2 per tick, and before states
//! went only to linked neighbours every agent was handed N − 1 of them.
//!
//! And the faster loop is the same loop: swarm-64 gives the same report
//! run after run (bit for bit).

use engine::report::LoopWork;
use engine::{RunOptions, Transport, scenario};

fn run(n: usize, max_time: f64) -> (engine::RunReport, LoopWork) {
    let s = scenario::build(&format!("swarm-{n}"), 0).unwrap();
    let mut options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
    options.max_time = max_time;
    let r = engine::run(&s, &options, &mut |_| {}).unwrap();
    let work = r.work.expect("the local transport counts its work");
    (r, work)
}

/// One of the counts of [`LoopWork`].
type Count = fn(&LoopWork) -> u64;

/// Per robot and tick.
fn per_robot_tick(count: u64, w: &LoopWork, n: usize) -> f64 {
    count as f64 / (w.ticks as f64 * n as f64)
}

#[test]
fn work_per_robot_and_tick_does_not_grow_with_n() {
    let (_, small) = run(64, 0.3);
    let (big_report, big) = run(1024, 0.3);
    // Ticks 0 to 30, every agent stepping each.
    assert_eq!((small.ticks, big.ticks), (31, 31));
    assert_eq!(small.agent_steps, 64 * 31);
    assert_eq!(big.agent_steps, 1024 * 31);
    assert_eq!(big_report.collision_ticks, 0);
    assert!(big_report.min_distance >= big_report.safety_distance);
    let measures: [(&str, Count); 4] = [
        ("link pairs examined", |w| w.link_pairs_examined),
        ("ray casts", |w| w.ray_casts),
        ("states heard", |w| w.states_heard),
        ("QP rows", |w| w.rows),
    ];
    for (what, count) in measures {
        let (at_64, at_1024) = (
            per_robot_tick(count(&small), &small, 64),
            per_robot_tick(count(&big), &big, 1024),
        );
        assert!(at_64 > 0.0, "{what}: nothing counted at N = 64");
        assert!(
            at_1024 <= 1.25 * at_64,
            "{what} per robot-tick grew from {at_64:.3} (N = 64) to {at_1024:.3} (N = 1024)"
        );
    }
    // The all-pairs loop would have measured N (N − 1)/2 pairs per tick.
    let all_pairs = 1024.0 * 1023.0 / 2.0;
    let measured = big.link_pairs_examined as f64 / big.ticks as f64;
    assert!(
        measured < all_pairs / 20.0,
        "{measured} of {all_pairs} pairs"
    );
}

#[test]
fn the_parallel_loop_is_deterministic() {
    let (a, _) = run(64, 2.0);
    let (b, _) = run(64, 2.0);
    assert_eq!(a.deterministic_part(), b.deterministic_part());
}
