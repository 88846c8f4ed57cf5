//! SIGTERM (what `docker stop` and systemd send) and Ctrl-C end every part
//! cleanly within 2 s: the world and `baton run` write their report
//! (`stopped: interrupted`), agents leave (the world stops their robots),
//! a viz bridge flushes its recording, the router closes.

use crate::common::{BATON, read_report, scratch, swarm};
use std::time::Duration;
use test_support::process::Part;

/// The promise: a clean exit within this long of the signal.
const CLEAN_EXIT: Duration = Duration::from_secs(2);

/// A world of robotarium-5 on loopback (extra flags after the swarm), its
/// endpoint, and five agents (one process, no plan: the world's).
fn swarm_of(name: &str, world_extra: &[&str]) -> (Part, String, Part) {
    let swarm = swarm(&format!("sig-{name}"));
    let mut args = vec!["world", "robotarium-5", "--swarm", &swarm];
    args.extend_from_slice(world_extra);
    let mut world = Part::spawn(BATON, "world", &args);
    let endpoint = world.wait_line("listening on", Duration::from_secs(20));
    let agents = Part::spawn(
        BATON,
        "agents",
        &[
            "agent",
            "--swarm",
            &swarm,
            "--connect",
            &endpoint,
            "--ids",
            "1..=5",
        ],
    );
    (world, endpoint, agents)
}

/// Sends SIGTERM and waits for the exit, at most [`CLEAN_EXIT`].
fn terminate(part: &mut Part) -> std::process::ExitStatus {
    part.terminate();
    part.wait_exit(CLEAN_EXIT)
}

#[test]
fn sigterm_stops_the_world_with_its_report_written() {
    let report = scratch("signals-world").join("report.json");
    let (mut world, _, mut agents) =
        swarm_of("world", &["--report", &report.display().to_string()]);
    world.wait_line("tick 300", Duration::from_secs(120));
    let status = terminate(&mut world);
    assert_eq!(status.code(), Some(1), "{status}\n{}", world.transcript());
    let r = read_report(&report);
    assert_eq!(r["stopped"], "interrupted", "{r:#}");
    assert_eq!(r["finished"], false);
    assert!(r["ticks"].as_u64().unwrap() >= 300, "{r:#}");
    assert!(world.out.iter().any(|l| l.starts_with("report written to")));
    // The agents see the world go and stop (not finished: exit 1).
    let status = agents.wait_exit(Duration::from_secs(20));
    assert_eq!(status.code(), Some(1), "{status}\n{}", agents.transcript());
}

#[test]
fn sigterm_stops_an_agent_host_and_the_world_stops_its_robots() {
    let (mut world, _, mut agents) = swarm_of("agent", &["--max-time", "30"]);
    world.wait_line("tick 300", Duration::from_secs(120));
    let status = terminate(&mut agents);
    assert_eq!(status.code(), Some(1), "{status}\n{}", agents.transcript());
    assert!(
        agents.err.iter().any(|l| l.contains("interrupted")),
        "{}",
        agents.transcript()
    );
    // Every agent gone: the world stops early (exit 1, not finished).
    let status = world.wait_exit(Duration::from_secs(30));
    assert_eq!(status.code(), Some(1), "{status}\n{}", world.transcript());
    assert!(
        world.err.iter().any(|l| l.contains("every agent left")),
        "{}",
        world.transcript()
    );
}

#[test]
fn sigterm_stops_a_viz_bridge_with_its_recording_flushed() {
    let rrd = scratch("signals-viz").join("r.rrd");
    // The world waits for the viz, which declares itself ready once it
    // hears the world and every agent.
    let (mut world, endpoint, _agents) =
        swarm_of("viz", &["--wait-for-viz", "1", "--max-time", "30"]);
    let swarm = swarm("sig-viz");
    let mut viz = Part::spawn(
        BATON,
        "viz",
        &[
            "viz",
            "--swarm",
            &swarm,
            "--connect",
            &endpoint,
            "--save",
            &rrd.display().to_string(),
        ],
    );
    viz.wait_line("ready", Duration::from_secs(60));
    world.wait_line("tick 300", Duration::from_secs(120));
    let status = terminate(&mut viz);
    // Interrupted: the recording is flushed, the bridge says so, exit 1
    // (it did not record the whole run).
    assert_eq!(status.code(), Some(1), "{status}\n{}", viz.transcript());
    assert!(
        viz.out.iter().any(|l| l.contains("frames")),
        "{}",
        viz.transcript()
    );
    let size = std::fs::metadata(&rrd).map(|m| m.len()).unwrap_or(0);
    assert!(
        size > 1000,
        "{}: {size} bytes\n{}",
        rrd.display(),
        viz.transcript()
    );
}

#[test]
fn sigterm_stops_the_router() {
    let mut router = Part::spawn(BATON, "router", &["router"]);
    router.wait_line("listening on", Duration::from_secs(20));
    let status = terminate(&mut router);
    assert!(status.success(), "{status}\n{}", router.transcript());
}

#[test]
fn sigterm_and_ctrl_c_stop_baton_run_with_its_report_written() {
    for (signal, name) in [(true, "term"), (false, "int")] {
        let report = scratch(&format!("signals-run-{name}")).join("report.json");
        let mut run = Part::spawn(
            BATON,
            "baton run",
            &[
                "run",
                "robotarium-5",
                "--no-recording",
                "--report",
                &report.display().to_string(),
            ],
        );
        // The swarm is up and the world ticks: the progress line is not
        // on a terminal here, so wait for the first phase event.
        run.wait_line("swarm ", Duration::from_secs(60));
        run.wait_line("[", Duration::from_secs(60));
        if signal {
            run.terminate();
        } else {
            run.interrupt();
        }
        let status = run.wait_exit(CLEAN_EXIT);
        assert_eq!(
            status.code(),
            Some(1),
            "{name}: {status}\n{}",
            run.transcript()
        );
        let r = read_report(&report);
        assert_eq!(r["stopped"], "interrupted", "{name}: {r:#}");
        assert!(
            run.err.iter().any(|l| l.contains("interrupted at t =")),
            "{}",
            run.transcript()
        );
    }
}
