//! `glue-7` under both transition policies (`framework.transition`), in
//! the local transport, seed 0: what makes it the paper's comparison.
//!
//! - both finish, with 0 collision ticks, the minimum distance at Dₐ
//!   (within 1 µm) and no required edge beyond Δ while a behavior runs;
//! - every transition after the first assembly has a new edge beyond Δ at
//!   its start (the scenario's point: every transition has work to do);
//! - the policy is in the report's provenance, and under glue the robots
//!   move more during every transition (rendezvous at up to u_max against
//!   the minimally invasive bend: the paper's claim, measured in full by
//!   `cargo bench --workspace --bench glue`, docs/glue.md).

use engine::{PlanSet, RunOptions, RunReport, Transport, scenario};

fn run(policy: &str) -> RunReport {
    let set: PlanSet = format!("framework.transition={policy}").parse().unwrap();
    let s = scenario::build_set("glue-7", 0, &[set]).unwrap();
    let options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
    engine::run(&s, &options, &mut |_| {}).unwrap()
}

#[test]
fn both_policies_finish_glue_7_and_fcbf_moves_the_robots_less_in_every_transition() {
    let (fcbf, glue) = (run("fcbf"), run("rendezvous-glue"));
    for (r, policy) in [(&fcbf, "fcbf"), (&glue, "rendezvous-glue")] {
        assert!(r.finished, "{policy}: {:?}", r.unfinished);
        assert_eq!(r.provenance.framework.transition, policy);
        assert_eq!(r.collision_ticks, 0, "{policy}");
        // Glue's rendezvous drives robots at each other at up to u_max: a
        // neighbour's command changing within the tick (each robot sees
        // the other's previous one) dipped 1.7e-7 m inside Dₐ (seed 0).
        let dip = r.safety_distance - r.min_distance;
        assert!(dip <= 1e-6, "{policy}: {} m", r.min_distance);
        assert_eq!(r.connectivity_violations, 0, "{policy}");
        assert_eq!(r.transitions.len(), 7, "{policy}");
        for t in &r.transitions[1..] {
            let farthest = (t.new_edges.iter())
                .map(|e| e.distance_at_start)
                .fold(0.0, f64::max);
            assert!(
                farthest > r.delta,
                "{policy}: transition to {} starts with every new edge in range",
                t.k
            );
        }
    }
    for (f, g) in fcbf.transitions.iter().zip(&glue.transitions).skip(1) {
        let (uf, ug) = (f.mean_speed.unwrap(), g.mean_speed.unwrap());
        assert!(uf < ug, "transition to {}: fcbf {uf}, glue {ug}", f.k);
    }
}
