//! The paper's communication faults on both shipped missions: every
//! agent's radio delays each neighbour's state by U[0, 100 ms] and loses
//! 20 % of them, seeds 0..10, the local transport. Every run finishes,
//! with no collision and no contact.
//!
//! Before neighbours' late states were brought up to the previous tick
//! (`agent::HostedAgent`), securing-a-building dipped below Dₐ − 1 mm in
//! five of these ten seeds (4 to 21 ticks) and seed 5 did not finish.

use engine::{RunOptions, Transport, scenario};

#[test]
fn both_missions_finish_without_collision_under_delay_and_loss() {
    let mut failures = Vec::new();
    for name in ["robotarium-5", "securing-a-building"] {
        for seed in 0..10 {
            let s = scenario::build(name, seed).unwrap();
            let mut options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
            options.radio.delay_max = 0.1;
            options.radio.loss = 0.2;
            let r = engine::run(&s, &options, &mut |_| {}).unwrap();
            let contacts = r.world.as_ref().map_or(0, |w| w.robot_robot + w.robot_wall);
            if !r.finished || r.collision_ticks > 0 || contacts > 0 {
                failures.push(format!(
                    "{name} seed {seed}: finished {}, {} collision ticks, {contacts} contacts, {}",
                    r.finished,
                    r.collision_ticks,
                    r.unfinished.as_deref().unwrap_or("")
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
