//! Losses mid-run. `on_agent_lost = "abort"` (docs/deploy.md, "When a
//! host goes away"): robotarium-5's plan with that line, `baton world` and five `baton
//! agent` processes taking the world's plan; agent 3 is killed (SIGKILL)
//! once the world is past tick 300. The world takes no step after the
//! tick it noticed the loss at (every robot stands still from there: the
//! bound is the loss's detection, at once for a dead process, within the
//! 3 s lease for a cut link), exits 1 saying why, and its report says
//! `stopped: agent_lost` with the lost agent and its tick; no collision.
//!
//! `on_agent_lost = "drop"`: agent 3 killed the same way, the four left
//! close their pursuit's cycle, run the formation without it and finish;
//! the world exits 0 and reports the loss. The same on
//! securing-a-building with its eight agents and agent 4 killed.
//!
//! A restarted agent (the default, `continue`): agent 3 killed, a new
//! agent 3 process joins the running swarm in its neighbours' phase, the
//! world waits for it again and the five go on together into the
//! formation.
//!
//! And the other parts: the world killed mid-run ends its agents, and a
//! restarted swarm runs clean; a killed viz stops nothing.

use crate::common::{BATON, read_report, scratch, swarm};
use std::time::Duration;
use test_support::process::Part;

/// `baton agent --id k` for robots 1 to 5 of `swarm`, taking the world's
/// plan at `endpoint`; named `agent k{label}`.
fn agents_of(swarm: &str, endpoint: &str, label: &str) -> Vec<Part> {
    agents_up_to(5, swarm, endpoint, label)
}

/// The same for robots 1 to `n`.
fn agents_up_to(n: u32, swarm: &str, endpoint: &str, label: &str) -> Vec<Part> {
    (1..=n)
        .map(|k| {
            let id = k.to_string();
            let args = [
                "agent",
                "--swarm",
                swarm,
                "--id",
                &id,
                "--connect",
                endpoint,
            ];
            Part::spawn(BATON, &format!("agent {k}{label}"), &args)
        })
        .collect()
}

/// robotarium-5's shipped plan with `on_agent_lost = "{choice}"`, written
/// into `dir`.
fn plan_on_agent_lost(dir: &std::path::Path, choice: &str) -> std::path::PathBuf {
    shipped_plan_on_agent_lost(dir, "robotarium-5", choice)
}

/// Shipped plan `name` with `on_agent_lost = "{choice}"`, written into
/// `dir` (its map, if any, read from the shipped `missions/maps`).
fn shipped_plan_on_agent_lost(
    dir: &std::path::Path,
    name: &str,
    choice: &str,
) -> std::path::PathBuf {
    let missions = test_support::repo::path("missions");
    let shipped = std::fs::read_to_string(missions.join(format!("{name}.toml"))).unwrap();
    let line = format!("[mission]\non_agent_lost = \"{choice}\"\n");
    let maps = format!("map = \"{}/maps/", missions.display());
    let plan_text = (shipped.replacen("[mission]\n", &line, 1)).replace("map = \"maps/", &maps);
    assert_ne!(plan_text, shipped, "the plan has a [mission] table");
    let plan = dir.join(format!("{name}-{choice}.toml"));
    std::fs::write(&plan, plan_text).unwrap();
    plan
}

/// `baton world PLAN --swarm S --report FILE [extra]`, and the endpoint it
/// listens on.
fn world_of(
    plan: &std::path::Path,
    swarm: &str,
    report: &std::path::Path,
    extra: &[&str],
) -> (Part, String) {
    let mut args = vec![
        "world",
        plan.to_str().unwrap(),
        "--swarm",
        swarm,
        "--report",
        report.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let mut world = Part::spawn(BATON, "world", &args);
    let endpoint = world.wait_line("listening on", Duration::from_secs(20));
    (world, endpoint)
}

#[test]
fn abort_stops_every_robot_at_the_tick_an_agent_is_lost() {
    let dir = scratch("abort");
    let plan = plan_on_agent_lost(&dir, "abort");
    let report = dir.join("world.json");
    let swarm = swarm("abort");
    let (mut world, endpoint) = world_of(&plan, &swarm, &report, &[]);
    let mut agents = agents_of(&swarm, &endpoint, "");
    world.wait_line("tick 300", Duration::from_secs(60));
    agents[2].kill();
    let status = world.wait_exit(Duration::from_secs(30));
    assert_eq!(
        status.code(),
        Some(1),
        "world: {status}\n{}",
        world.transcript()
    );
    assert!(
        world
            .err
            .iter()
            .any(|l| l.contains("aborted: agent 3 was lost at tick")),
        "{}",
        world.transcript()
    );
    let r = read_report(&report);
    assert_eq!(r["stopped"], "agent_lost", "{r}");
    assert_eq!(r["lost"][0]["id"], 3);
    let lost_at = r["lost"][0]["tick"].as_u64().unwrap();
    let published = r["messages"]["world_ticks"].as_u64().unwrap();
    // `world_ticks` is the world's last tick (steps taken): the one the
    // loss was noticed at, so no step came after it.
    assert_eq!(published, lost_at, "the world stepped after the loss");
    assert_eq!(r["collision_ticks"], 0);
    for (k, a) in agents.iter_mut().enumerate() {
        if k == 2 {
            continue;
        }
        let s = a.wait_exit(Duration::from_secs(30));
        assert_eq!(s.code(), Some(1), "{}: {s}\n{}", a.name, a.transcript());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `on_agent_lost = "drop"`: agent 3 killed past tick 300 (mid-pursuit);
/// the four left finish the plan without it, no collision, exit 0.
#[test]
fn drop_goes_on_without_an_agent_killed_mid_pursuit() {
    let dir = scratch("drop");
    let plan = plan_on_agent_lost(&dir, "drop");
    let report = dir.join("world.json");
    let swarm = swarm("drop");
    let (mut world, endpoint) = world_of(&plan, &swarm, &report, &[]);
    let mut agents = agents_of(&swarm, &endpoint, "");
    world.wait_line("tick 300", Duration::from_secs(60));
    agents[2].kill();
    let status = world.wait_exit(Duration::from_secs(240));
    assert!(status.success(), "world: {status}\n{}", world.transcript());
    let r = read_report(&report);
    assert_eq!(
        (r["finished"].as_bool(), r["stopped"].as_str()),
        (Some(true), Some("finished")),
        "{r}"
    );
    assert_eq!(r["lost"][0]["id"], 3, "{r}");
    assert_eq!(r["collision_ticks"], 0, "{r}");
    assert_eq!(r["world"]["robot_robot"], 0, "{r}");
    assert!(
        (world.out.iter())
            .any(|l| l.contains("execute 1 (formation-with-leader)") && l.contains("all 4 agents")),
        "the four left run the formation:\n{}",
        world.transcript()
    );
    for (k, a) in agents.iter_mut().enumerate() {
        if k == 2 {
            continue;
        }
        let s = a.wait_exit(Duration::from_secs(30));
        assert!(s.success(), "{}: {s}\n{}", a.name, a.transcript());
        assert!(
            a.err
                .iter()
                .any(|l| l.contains("runs the plan without agent 3")),
            "{}",
            a.transcript()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `on_agent_lost = "drop"` on the flagship: agent 4 (the last of team
/// 1's file) killed once the world is past 32 s (tick 1600, team 1 on its
/// first lap); the seven left finish the mission, exit 0, no collision
/// (in the local transport agent 4 killed anywhere from 30.5 to 42 s
/// finishes).
#[test]
fn drop_finishes_securing_a_building_without_a_searcher_killed_on_its_lap() {
    let dir = scratch("drop-sab");
    let plan = shipped_plan_on_agent_lost(&dir, "securing-a-building", "drop");
    let report = dir.join("world.json");
    let swarm = swarm("drop-sab");
    let (mut world, endpoint) = world_of(&plan, &swarm, &report, &[]);
    let mut agents = agents_up_to(8, &swarm, &endpoint, "");
    world.wait_line("tick 1600", Duration::from_secs(240));
    agents[3].kill();
    let status = world.wait_exit(Duration::from_secs(900));
    assert!(status.success(), "world: {status}\n{}", world.transcript());
    let r = read_report(&report);
    assert_eq!(r["finished"], true, "{r}");
    assert_eq!(r["lost"][0]["id"], 4, "{r}");
    assert_eq!(r["collision_ticks"], 0, "{r}");
    assert_eq!(r["world"]["robot_robot"], 0, "{r}");
    assert_eq!(r["world"]["robot_wall"], 0, "{r}");
    for (k, a) in agents.iter_mut().enumerate() {
        if k != 3 {
            let s = a.wait_exit(Duration::from_secs(30));
            assert!(s.success(), "{}: {s}\n{}", a.name, a.transcript());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The default, `continue`: agent 3 killed past tick 300, then a new agent
/// 3 process started on the same swarm. It takes the world's plan, joins
/// its team in its neighbours' phase (it says so), the world waits for it
/// again, and the five enter the formation together: every agent's
/// consensus counted it. Whether the formation then finishes depends on
/// where in the pursuit it started (docs/deploy.md): the run is bounded
/// and no collision is allowed either way.
#[test]
fn a_restarted_agent_rejoins_the_running_swarm() {
    let dir = scratch("rejoin");
    let report = dir.join("world.json");
    let swarm = swarm("rejoin");
    let plan = std::path::Path::new("robotarium-5");
    let (mut world, endpoint) = world_of(plan, &swarm, &report, &["--max-time", "120"]);
    let mut agents = agents_of(&swarm, &endpoint, "");
    world.wait_line("tick 300", Duration::from_secs(60));
    agents[2].kill();
    world.wait_err_line("agent 3 lost", Duration::from_secs(20));
    let args = [
        "agent",
        "--swarm",
        &swarm,
        "--id",
        "3",
        "--connect",
        &endpoint,
    ];
    let mut again = Part::spawn(BATON, "agent 3 (restarted)", &args);
    let joined = again.wait_err_line("joins its running team in", Duration::from_secs(30));
    assert!(joined.contains("cyclic-pursuit"), "{joined}");
    world.wait_err_line("agent 3 is alive again", Duration::from_secs(30));
    let status = world.wait_exit(Duration::from_secs(240));
    let r = read_report(&report);
    // Whether the plan finishes after a rejoin depends on the behaviors
    // (docs/deploy.md); the exit code says which it was.
    let finished = r["finished"] == true;
    assert_eq!(status.code(), Some(if finished { 0 } else { 1 }), "{r}");
    assert_eq!(r["collision_ticks"], 0, "{r}");
    assert_eq!(r["world"]["robot_robot"], 0, "{r}");
    assert!(
        (world.out.iter())
            .any(|l| l.contains("execute 1 (formation-with-leader)") && l.contains("all 5 agents")),
        "the five enter the formation:\n{}",
        world.transcript()
    );
    again.wait_exit(Duration::from_secs(30));
    for (k, a) in agents.iter_mut().enumerate() {
        if k != 2 {
            a.wait_exit(Duration::from_secs(30));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The world killed mid-run (SIGKILL, no report): every agent sees its
/// token vanish, stops stepping (no world, no tick: nothing moves) and
/// exits 1 saying the world stopped; a new world and new agents on the
/// same swarm name then run robotarium-5 to the end, untroubled by the
/// first run (docs/deploy.md, "When the world goes away").
#[test]
fn a_killed_world_ends_its_agents_and_a_restarted_swarm_runs_clean() {
    let swarm = swarm("world-restart");
    let start = |label: &str| {
        let mut world = Part::spawn(
            BATON,
            &format!("world ({label})"),
            &["world", "robotarium-5", "--swarm", &swarm],
        );
        let endpoint = world.wait_line("listening on", Duration::from_secs(20));
        let agents = agents_of(&swarm, &endpoint, &format!(" ({label})"));
        (world, agents)
    };
    let (mut world, mut agents) = start("first");
    world.wait_line("tick 300", Duration::from_secs(60));
    world.kill();
    for a in &mut agents {
        let s = a.wait_exit(Duration::from_secs(20));
        assert_eq!(s.code(), Some(1), "{}: {s}\n{}", a.name, a.transcript());
        assert!(
            a.err.iter().any(|l| l.contains("the world stopped before")),
            "{}",
            a.transcript()
        );
    }

    let (mut world, mut agents) = start("second");
    let status = world.wait_exit(Duration::from_secs(180));
    assert!(status.success(), "{}", world.transcript());
    assert!(world.out.iter().any(|l| l.contains("collisions: 0 ticks")));
    for a in &mut agents {
        let s = a.wait_exit(Duration::from_secs(20));
        assert!(s.success(), "{}: {s}\n{}", a.name, a.transcript());
    }
}

/// A viz bridge is never needed by the swarm: one recording robotarium-5
/// and killed (SIGKILL) at tick 300 leaves the world and the agents to
/// finish the plan, exit 0.
#[test]
fn a_killed_viz_does_not_stop_the_swarm() {
    let dir = scratch("viz-kill");
    let swarm = swarm("viz-kill");
    let mut world = Part::spawn(
        BATON,
        "world",
        &["world", "robotarium-5", "--swarm", &swarm],
    );
    let endpoint = world.wait_line("listening on", Duration::from_secs(20));
    let rrd = dir.join("run.rrd");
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
            rrd.to_str().unwrap(),
        ],
    );
    let mut agents = agents_of(&swarm, &endpoint, "");
    world.wait_line("tick 300", Duration::from_secs(60));
    viz.kill();
    let status = world.wait_exit(Duration::from_secs(180));
    assert!(status.success(), "{}", world.transcript());
    for a in &mut agents {
        let s = a.wait_exit(Duration::from_secs(20));
        assert!(s.success(), "{}: {s}\n{}", a.name, a.transcript());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
