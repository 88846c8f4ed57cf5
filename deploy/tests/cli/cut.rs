//! A host cut off in real time (issue: one robot's Wi-Fi drops and the
//! whole mission ended). The parts run as in `multi_host` (router, world
//! and two agent hosts in network namespaces, the agents without a plan),
//! the world with `--realtime` and `on_agent_lost = "drop"`, and the cable
//! of the second agent host is pulled at the switch mid-run. Each run
//! checks what a user needs:
//!
//! - the cut-off agents are reported lost within Zenoh's lease (3 s) plus
//!   1 s of the cut (wall time, measured here), and no one else is;
//! - the others' commands keep arriving: the report's per-robot answers
//!   (`messages.world_answers`) count no step at which their robots were
//!   held still for want of a command, and the world named the cut-off
//!   agents' silence in a warning before their loss;
//! - the run goes on under `drop`: it finishes without them, stops with
//!   the plan's stated reason (`drop_refused`), or, for the flagship,
//!   which runs for minutes of wall time, reaches the time limit the test
//!   gives it a minute after the cut with the survivors served all along;
//!   0 collision ticks and 0 robot-robot contacts.
//!
//! Before the fix, a router pushing blocking puts into the dead link
//! stalled for Zenoh's `wait_before_close` (5 s): the world heard no
//! command from anyone after the cut and stopped 7.9 s later with every
//! agent "lost" (docs/deploy.md, "When a link dies").
//!
//! Root only (network namespaces), as CI runs; skipped with a message
//! otherwise.

use crate::multi_host::{Run, Setup, start};
use serde_json::Value;
use std::time::{Duration, Instant};
use test_support::netns::may_make_hosts;
use test_support::process::Part;

/// Zenoh's lease (`net::LEASE_MS`) plus 1 s.
const LOST_WITHIN: Duration = Duration::from_millis(net::LEASE_MS + 1000);

/// What one cut run is.
struct Cut<'a> {
    name: &'a str,
    setup: Setup<'a>,
    /// Cut when the world says `tick <this> (t = …)`.
    at_tick: u64,
    /// The agents on the host that is cut, and those on the other.
    cut_off: &'a [u64],
    survivors: &'a [u64],
    /// How long the whole run may take.
    within: Duration,
    /// The world's `--max-time` is among its arguments: the run may end
    /// there instead of finishing.
    time_limited: bool,
}

/// `baton certs DIR --agents 1..=N` into a fresh folder of `name`.
fn certs(name: &str, agents: &str) -> std::path::PathBuf {
    let dir = crate::common::scratch(name).join("certs");
    let mut make = Part::spawn(
        crate::common::BATON,
        "certs",
        &["certs", dir.to_str().unwrap(), "--agents", agents],
    );
    assert!(
        make.wait_exit(Duration::from_secs(30)).success(),
        "{}",
        make.transcript()
    );
    dir
}

fn run_cut(cut: &Cut<'_>) {
    let mut run = start(cut.name, &cut.setup);
    let line = format!("tick {} (t = ", cut.at_tick);
    run.world.wait_line(&line, cut.within);
    let cut_host = run.agent_hosts[1];
    run.hosts.cut(cut_host).unwrap();
    let at = Instant::now();
    for id in cut.cut_off {
        let lost = format!("agent {id} lost");
        run.world.wait_err_line(&lost, LOST_WITHIN);
        let after = at.elapsed();
        eprintln!(
            "{}: agent {id} reported lost {:.2} s after the cut",
            cut.name,
            after.as_secs_f64()
        );
        assert!(
            after <= LOST_WITHIN,
            "{}: agent {id} lost {after:?} after the cut\n{}",
            cut.name,
            run.transcripts()
        );
    }
    // The cut-off host stops when its world falls silent; the world runs
    // on to its end.
    let status = run.agents[1].wait_exit(Duration::from_secs(60));
    assert_eq!(status.code(), Some(1), "{}", run.transcripts());
    let status = run.world.wait_exit(cut.within);
    let r = run.report();
    check(cut, &run, &r, status.code());
    let status = run.agents[0].wait_exit(Duration::from_secs(30));
    assert_eq!(
        status.code(),
        Some(if r["finished"] == true { 0 } else { 1 }),
        "{}",
        run.transcripts()
    );
    run.stop_router();
}

fn check(cut: &Cut<'_>, run: &Run, r: &Value, world_code: Option<i32>) {
    let ctx = || format!("{}: {r:#}\n{}", cut.name, run.transcripts());
    assert_eq!(
        r["transport"],
        "zenoh-realtime (world process)",
        "{}",
        ctx()
    );
    let mut lost: Vec<u64> = (r["lost"].as_array().unwrap().iter())
        .map(|l| l["id"].as_u64().unwrap())
        .collect();
    lost.sort_unstable();
    assert_eq!(lost, cut.cut_off, "{}", ctx());
    match r["stopped"].as_str() {
        Some("finished") => assert_eq!(world_code, Some(0), "{}", ctx()),
        Some("agent_lost") => {
            assert!(r["drop_refused"].is_string(), "{}", ctx());
            assert_eq!(world_code, Some(1), "{}", ctx());
        }
        Some("max_time") if cut.time_limited => assert_eq!(world_code, Some(1), "{}", ctx()),
        other => panic!("stopped {other:?}: neither finished nor refused\n{}", ctx()),
    }
    assert_eq!(r["collision_ticks"], 0, "{}", ctx());
    assert_eq!(r["world"]["robot_robot"], 0, "{}", ctx());
    let answers = &r["messages"]["world_answers"];
    let count = |id: u64, key: &str| answers[id.to_string()][key].as_u64().unwrap();
    for &id in cut.survivors {
        assert_eq!(count(id, "held_steps"), 0, "agent {id}\n{}", ctx());
        assert!(count(id, "accepted") > 0, "agent {id}\n{}", ctx());
    }
    for &id in cut.cut_off {
        // Held still from the cut (once its last command was too old)
        // until it was lost, and named in a warning on the way.
        assert!(count(id, "held_steps") > 0, "agent {id}\n{}", ctx());
        let warned = format!("no command from agent {id} for");
        assert!(
            run.world.err.iter().any(|l| l.contains(&warned)),
            "agent {id}\n{}",
            ctx()
        );
    }
}

const REALTIME_DROP: &[&str] = &["--realtime", "--set", "mission.on_agent_lost=drop"];
const REALTIME_DROP_160: &[&str] = &[
    "--realtime",
    "--set",
    "mission.on_agent_lost=drop",
    "--max-time",
    "160",
];

/// robotarium-5, agents 4 and 5 cut at 10 s: the three others finish the
/// formation without them.
fn robotarium_5(name: &str, world_apart: bool) {
    run_cut(&Cut {
        name,
        setup: Setup {
            world_args: REALTIME_DROP,
            world_apart,
            ..Setup::plain("robotarium-5")
        },
        at_tick: 1000,
        cut_off: &[4, 5],
        survivors: &[1, 2, 3],
        within: Duration::from_secs(300),
        time_limited: false,
    });
}

/// securing-a-building, agent 8 alone on the cut host, cut at 100 s
/// (tick 5000, FIND's second round), the world stopped at 160 s: the
/// seven others are served for the minute after the cut (the flagship
/// takes about eight minutes of wall time; whether it finishes without
/// agent 8 is docs/losses.md's, in the local transport).
fn securing_a_building(name: &str, world_apart: bool, secure: bool) {
    let certs = secure.then(|| certs(name, "1..=8"));
    run_cut(&Cut {
        name,
        setup: Setup {
            split: ["1..=7", "8..=8"],
            world_args: REALTIME_DROP_160,
            world_apart,
            secure: certs.as_deref(),
            ..Setup::plain("securing-a-building")
        },
        at_tick: 5000,
        cut_off: &[8],
        survivors: &[1, 2, 3, 4, 5, 6, 7],
        within: Duration::from_secs(300),
        time_limited: true,
    });
}

#[test]
fn realtime_robotarium_5_goes_on_without_a_cut_off_host() {
    if !may_make_hosts("cut::realtime_robotarium_5_goes_on_without_a_cut_off_host") {
        return;
    }
    robotarium_5("cut-rt-r5", false);
}

#[test]
fn realtime_robotarium_5_goes_on_without_a_cut_off_host_world_apart() {
    if !may_make_hosts("cut::realtime_robotarium_5_goes_on_without_a_cut_off_host_world_apart") {
        return;
    }
    robotarium_5("cut-rt-r5-apart", true);
}

#[test]
fn realtime_securing_a_building_goes_on_without_a_cut_off_host() {
    if !may_make_hosts("cut::realtime_securing_a_building_goes_on_without_a_cut_off_host") {
        return;
    }
    securing_a_building("cut-rt-sab", false, false);
}

#[test]
fn realtime_securing_a_building_goes_on_without_a_cut_off_host_secure() {
    if !may_make_hosts("cut::realtime_securing_a_building_goes_on_without_a_cut_off_host_secure") {
        return;
    }
    securing_a_building("cut-rt-sab-secure", false, true);
}

#[test]
fn realtime_securing_a_building_goes_on_without_a_cut_off_host_world_apart() {
    if !may_make_hosts(
        "cut::realtime_securing_a_building_goes_on_without_a_cut_off_host_world_apart",
    ) {
        return;
    }
    securing_a_building("cut-rt-sab-apart", true, false);
}

#[test]
fn realtime_securing_a_building_goes_on_without_a_cut_off_host_world_apart_secure() {
    if !may_make_hosts(
        "cut::realtime_securing_a_building_goes_on_without_a_cut_off_host_world_apart_secure",
    ) {
        return;
    }
    securing_a_building("cut-rt-sab-apart-secure", true, true);
}
