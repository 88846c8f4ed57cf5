//! `swarm-N` (a plan generated from N): teams of five and four on a grid,
//! each running robotarium-5's pursuit and formation in its own cell, in
//! the local transport. N = 8 (two teams of four) and 13 (four, four,
//! five): every robot runs both behaviors, nobody collides, no required
//! edge breaks, and the teams, whose graphs are disjoint, switch on their
//! own (averaging per connected component).

use engine::{RunOptions, Transport, scenario};

#[test]
fn every_team_of_swarm_n_runs_pursuit_then_formation() {
    for n in [8, 13] {
        let s = scenario::build(&format!("swarm-{n}"), 0).unwrap();
        assert_eq!(s.start.len(), n);
        let options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
        let r = engine::run(&s, &options, &mut |_| {}).unwrap();
        assert!(r.finished, "swarm-{n}: {:?}", r.unfinished);
        assert_eq!(r.collision_ticks, 0, "swarm-{n}");
        assert!(r.min_distance >= r.safety_distance, "swarm-{n}");
        assert_eq!(r.connectivity_violations, 0, "swarm-{n}");
        for t in &r.timelines {
            let ran: Vec<&str> = t.behaviors.iter().map(|b| b.behavior.as_str()).collect();
            assert_eq!(
                ran,
                ["cyclic-pursuit", "formation-with-leader"],
                "swarm-{n}, robot {}",
                t.id
            );
        }
    }
    let bad = scenario::build("swarm-7", 0).unwrap_err().to_string();
    assert!(bad.contains("at least 8"), "{bad}");
}
