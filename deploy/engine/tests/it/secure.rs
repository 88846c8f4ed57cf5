//! Secure mode end to end (`baton run --secure DIR`, docs/security.md):
//! a router session as the hub, the world and every agent its clients
//! over QUIC with mutual TLS, each with its own certificate, and the
//! access control on. Both shipped missions finish with 0 collisions, and
//! (unless a lockstep deadline passed) the run is the local transport's
//! bit for bit: secure mode changes the links, never the mission.

use crate::local::comparable;
use engine::{RunOptions, Transport, scenario};
use mission_kit::AgentId;

#[test]
fn both_missions_run_secure_and_equal_the_local_run() {
    let dir = std::env::temp_dir().join(format!("baton-secure-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ids: Vec<AgentId> = (1..=8).map(AgentId).collect();
    net::secure::certs::issue(&dir, &ids, false).unwrap();
    for name in ["robotarium-5", "securing-a-building"] {
        let s = scenario::build(name, 0).unwrap();
        let mut secure = RunOptions::for_scenario(&s);
        secure.secure = Some(dir.clone());
        let r = engine::run(&s, &secure, &mut |_| {}).unwrap();
        assert!(r.finished, "{name}: {}", r.summary());
        assert_eq!(r.collision_ticks, 0, "{name}");
        let m = r.messages.clone().expect("a zenoh run counts messages");
        let local = RunOptions::for_scenario(&s).with_transport(Transport::Local);
        let l = engine::run(&s, &local, &mut |_| {}).unwrap();
        // A deadline step (an answer later than the lockstep's deadline,
        // seen once with every test running at once on 2 cores) makes the
        // run take another path; without one it must be the local run.
        if m.world_deadline_steps == 0 && m.host_deadline_waits == 0 {
            assert_eq!(comparable(r), comparable(l), "{name}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
