//! Secure mode from the command line (docs/security.md): `baton certs`,
//! then `baton router --secure`, `baton world --secure` and one `baton
//! agent --ids 1..=5 --secure` process (five sessions, each with its
//! agent's certificate) on loopback QUIC.
//!
//! While robotarium-5 runs:
//! - a stranger that trusts the CA but has no certificate cannot open a
//!   session through the router, and the router logs the refused
//!   handshake;
//! - a rogue holding agent 2's certificate publishes agent 3's commands
//!   (full speed at its nearest neighbour) and states (moved 3 m) right
//!   after every tick; the router's access control drops them: a viz
//!   session subscribed to agent 3's keys never hears a spoofed state,
//!   and the world's report counts exactly one command per robot per
//!   tick, every one accepted (a spoofed one arriving first would have
//!   been applied, arriving second counted as a duplicate);
//! - the run finishes with 0 collisions.

use crate::common::{BATON, read_report, scratch, swarm};
use crate::rogue::{Rogue, SPOOF_OFFSET};
use mission_kit::AgentId;
use net::{Identity, NetConfig, Secure, decode_sample, open_session};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use test_support::process::Part;
use wire::{AgentState, DecodeCounters, Keys, WorldTick};

fn client(dir: &std::path::Path, who: Identity, hub: &str) -> NetConfig {
    NetConfig::client_of(hub).with_secure(Some(Secure::new(dir, who)))
}

#[test]
fn a_secure_swarm_keeps_strangers_out_and_denies_a_spoofing_agent() {
    let dir = scratch("secure-cli");
    let certs = dir.join("certs");
    let mut make = Part::spawn(
        BATON,
        "certs",
        &["certs", certs.to_str().unwrap(), "--agents", "1..=5"],
    );
    assert!(
        make.wait_exit(Duration::from_secs(30)).success(),
        "{}",
        make.transcript()
    );
    let certs_arg = certs.to_str().unwrap();
    let swarm = swarm("secure");
    let report = dir.join("world.json");

    let mut router = Part::spawn(BATON, "router", &["router", "--secure", certs_arg]);
    let hub = router.wait_line("listening on", Duration::from_secs(20));
    assert!(hub.starts_with("quic/127.0.0.1:"), "{hub}");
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
            "--secure",
            certs_arg,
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
            "--secure",
            certs_arg,
        ],
    );

    let runtime = tokio::runtime::Runtime::new().unwrap();
    let keys = Keys::new(&swarm).unwrap();
    let spoofed_heard = Arc::new(AtomicU64::new(0));
    let states_heard = Arc::new(AtomicU64::new(0));
    let stranger_refused = Arc::new(Mutex::new(None));
    let (rogue, watcher, _sub) = runtime.block_on(async {
        // No certificate: the router refuses the handshake.
        // The open client of the hub, trusting the CA (so its only fault is
        // having no certificate of its own).
        let mut stranger = NetConfig::client_of(&hub).to_zenoh().unwrap();
        let ca = format!("{:?}", certs.join("ca.pem").display().to_string());
        stranger
            .insert_json5("transport/link/tls/root_ca_certificate", &ca)
            .unwrap();
        stranger
            .insert_json5("transport/link/tls/verify_name_on_connect", "false")
            .unwrap();
        // One try, not a client's minute of retries.
        stranger.insert_json5("connect/timeout_ms", "0").unwrap();
        *stranger_refused.lock().unwrap() = Some(zenoh::open(stranger).await.is_err());

        // Agent 3's states next to where the world has its robot: a
        // spoofed one is SPOOF_OFFSET off, a real one within a tick's move.
        let watcher = open_session(&client(&certs, Identity::Viz, &hub))
            .await
            .unwrap();
        let (spoofed, all) = (spoofed_heard.clone(), states_heard.clone());
        let at = Arc::new(Mutex::new(None::<f64>));
        let at_tick = at.clone();
        let ticks = watcher
            .declare_subscriber(keys.world_tick())
            .callback(move |s| {
                let mut c = DecodeCounters::default();
                if let Some(t) = decode_sample::<WorldTick>(&s, &mut c) {
                    let x = t.poses.iter().find(|p| p.id == AgentId(3));
                    *at_tick.lock().unwrap() = x.map(|p| p.pose.position.x);
                }
            })
            .await
            .unwrap();
        let states = watcher
            .declare_subscriber(keys.agent_state(AgentId(3)))
            .callback(move |s| {
                let mut c = DecodeCounters::default();
                if let Some(st) = decode_sample::<AgentState>(&s, &mut c) {
                    all.fetch_add(1, Ordering::Relaxed);
                    let real = *at.lock().unwrap();
                    if real.is_some_and(|x| (st.pose.position.x - x).abs() > SPOOF_OFFSET / 2.0) {
                        spoofed.fetch_add(1, Ordering::Relaxed);
                    }
                }
            })
            .await
            .unwrap();
        let sub = (ticks, states);
        let rogue_session = open_session(&client(&certs, Identity::Agent(AgentId(2)), &hub))
            .await
            .unwrap();
        let rogue = Rogue::start(rogue_session, keys.clone(), AgentId(3), None).await;
        (rogue, watcher, sub)
    });
    assert_eq!(
        *stranger_refused.lock().unwrap(),
        Some(true),
        "a client without a certificate got a session"
    );

    let status = world.wait_exit(Duration::from_secs(240));
    let sent = rogue.stop();
    assert!(status.success(), "world: {status}\n{}", world.transcript());
    let agents_status = agents.wait_exit(Duration::from_secs(30));
    assert!(
        agents_status.success(),
        "agents: {agents_status}\n{}",
        agents.transcript()
    );
    router.terminate();
    router.wait_exit(Duration::from_secs(10));
    assert!(
        router
            .err
            .iter()
            .any(|l| l.contains("QUIC") && l.contains("fail")),
        "the router logs the refused handshake\n{}",
        router.transcript()
    );

    let r = read_report(&report);
    let m = &r["messages"];
    let ticks = m["world_ticks"].as_u64().unwrap();
    let received = m["world_commands_received"].as_u64().unwrap();
    assert!(sent > 1000, "the rogue attacked ({sent} messages)");
    assert_eq!(r["finished"], true);
    assert_eq!(r["collision_ticks"], 0, "{r}");
    assert_eq!(m["world_commands_accepted"].as_u64(), Some(received));
    // At most one command per robot per stepped tick reaches the world
    // (the rogue's 5,000-odd for agent 3 would break this); fewer only if a
    // step was taken at its deadline, and then the shortfall is counted.
    let missed = m["world_missed_answers"].as_u64().unwrap();
    assert!(
        received <= 5 * ticks,
        "one command per robot per tick, no more: {received} for {ticks} ticks"
    );
    assert!(
        received + missed >= 5 * ticks,
        "every missing command is a counted missed answer: {received} + {missed} for {ticks} ticks"
    );
    assert!(states_heard.load(Ordering::Relaxed) >= ticks / 2);
    assert_eq!(
        spoofed_heard.load(Ordering::Relaxed),
        0,
        "a spoofed state got through"
    );
    // The router is gone already: closing may report the dead link.
    runtime.block_on(async { drop(watcher.close().await) });
    let _ = std::fs::remove_dir_all(&dir);
}
