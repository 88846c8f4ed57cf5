//! Trust in the open mode from the command line (docs/security.md, "Open
//! mode"): `baton router`, `baton world` and one `baton agent --ids 1..=5`
//! process on loopback TCP, no certificates.
//!
//! While robotarium-5 runs, two rogue sessions join the router: one claims
//! agent 3's `alive` token under its own session key and, right after every
//! tick, puts agent 3's command (full speed at its nearest neighbour) and
//! state (moved 3 m) tagged with that key; the other puts the same without
//! any tag. Without the trust checks this attack caused 16 robot–robot
//! contacts (issue 12). Asserted: the run finishes with 0 collisions; at
//! most one command per robot per tick reaches the world, every missing one
//! a counted missed answer; the world counts the rogues' commands and the
//! agents their states as refused by source; the rogue's token is refused
//! and agent 3 is never taken for lost.

use crate::common::{BATON, read_report, scratch, swarm};
use crate::rogue::Rogue;
use mission_kit::AgentId;
use net::{NetConfig, Party, open_session};
use std::time::Duration;
use test_support::process::Part;
use wire::Keys;

#[test]
fn an_open_swarm_refuses_a_spoofing_peer_by_source() {
    let dir = scratch("trust-cli");
    let swarm = swarm("trust");
    let report = dir.join("world.json");
    let mut router = Part::spawn(BATON, "router", &["router"]);
    let hub = router.wait_line("listening on", Duration::from_secs(20));
    let mut world = Part::spawn(
        BATON,
        "world",
        &[
            "world",
            "robotarium-5",
            "--swarm",
            &swarm,
            "--connect",
            &hub,
            "--report",
            report.to_str().unwrap(),
        ],
    );
    let mut agents = Part::spawn(
        BATON,
        "agents",
        &[
            "agent",
            "--swarm",
            &swarm,
            "--ids",
            "1..=5",
            "--connect",
            &hub,
        ],
    );
    // The rogues join once the swarm runs (trust on first use: a part's
    // first token binds it).
    world.wait_line("tick 100", Duration::from_secs(60));

    let runtime = tokio::runtime::Runtime::new().unwrap();
    let keys = Keys::new(&swarm).unwrap();
    let (tagged, plain) = runtime.block_on(async {
        let one = open_session(&NetConfig::client_of(&hub)).await.unwrap();
        let voice = Party::join(&one, &keys).await.unwrap();
        let tagged = Rogue::start(one, keys.clone(), AgentId(3), Some(voice)).await;
        let two = open_session(&NetConfig::client_of(&hub)).await.unwrap();
        let plain = Rogue::start(two, keys.clone(), AgentId(3), None).await;
        (tagged, plain)
    });

    let status = world.wait_exit(Duration::from_secs(240));
    let sent = tagged.stop() + plain.stop();
    assert!(status.success(), "world: {status}\n{}", world.transcript());
    let agents_status = agents.wait_exit(Duration::from_secs(30));
    assert!(
        agents_status.success(),
        "agents: {agents_status}\n{}",
        agents.transcript()
    );
    router.terminate();
    router.wait_exit(Duration::from_secs(10));

    let r = read_report(&report);
    let m = &r["messages"];
    let n = |field: &str| {
        m[field]
            .as_u64()
            .unwrap_or_else(|| panic!("{field} in {m}"))
    };
    let (ticks, accepted, missed) = (
        n("world_ticks"),
        n("world_commands_accepted"),
        n("world_missed_answers"),
    );
    let refused = n("world_refused_source");
    let agents_out = agents.out.join("\n");
    let host_refused: u64 = (agents_out.lines())
        .find_map(|l| l.split("refused by source: ").nth(1))
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the agents say what they refused\n{agents_out}"));
    assert!(sent > 1000, "the rogues attacked ({sent} messages)");
    assert_eq!(r["finished"], true, "{r}");
    assert_eq!(r["collision_ticks"], 0, "{r}");
    assert!(
        accepted <= 5 * ticks,
        "{accepted} commands for {ticks} ticks"
    );
    assert!(
        accepted + missed >= 5 * ticks,
        "{accepted} + {missed} for {ticks} ticks"
    );
    // Half of what the rogues sent are commands, half states. A rogue's
    // answer to the last tick may reach a world that has already ended.
    let commands_sent = sent / 2;
    assert!(
        refused <= commands_sent && refused + 4 >= commands_sent,
        "the world refused {refused} of the rogues' {commands_sent} commands"
    );
    assert!(
        host_refused + 4 >= commands_sent,
        "the agents refused {host_refused} of the rogues' {commands_sent} states"
    );
    assert!(
        n("world_tokens_refused") >= 1,
        "the rogue's claim on agent 3"
    );
    assert_eq!(
        r["lost"].as_array().map(Vec::len),
        Some(0),
        "agent 3 taken for lost: {r}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
