//! The swarm across hosts: network namespaces on one switch (made and
//! removed by each test; root only, as CI runs), the parts started with
//! the commands of docs/deploy.md and nothing else:
//!
//! ```text
//! host 1 (10.77.0.1)  baton router --listen tcp/0.0.0.0:7447
//! host 1              baton world SCENARIO --connect tcp/10.77.0.1:7447 --report …
//! host 2 (10.77.0.2)  baton agent --connect tcp/10.77.0.1:7447 --ids 1..=3
//! host 3 (10.77.0.3)  baton agent --connect tcp/10.77.0.1:7447 --ids 4..=5
//! ```
//!
//! The agent hosts are given no plan: they fetch the world's.
//!
//! 1. robotarium-5 and securing-a-building finish with 0 collisions, 0
//!    contacts and 0 connectivity violations;
//! 2. the same with 20 ms added each way between the agent hosts and the
//!    router's host (a delaying TCP relay in host 1, which the agents
//!    connect to instead) and the radio's 5 % loss: finished, 0 collisions;
//! 3. host 3's cable cut mid-run: the world reports its agents lost within
//!    the Zenoh lease (3 s) plus a tick's deadline, nobody collides, the
//!    world runs on to its time limit (exit 1, `stopped: max_time`,
//!    `lost` naming agents 4 and 5), the cut-off agents stop when the
//!    world falls silent (exit 1), the others when the world stops (exit
//!    1: the plan did not finish); no process hangs.

use crate::common::{BATON, read_report, scratch};
use serde_json::Value;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use test_support::netns::{Hosts, spawn_in};
use test_support::process::Part;
use test_support::relay::DelayRelay;
const ROUTER_PORT: u16 = 7447;
const RELAY_PORT: u16 = 7448;

/// A run across three hosts: router and world on host 1, the agents split
/// over hosts 2 and 3.
struct Run {
    hosts: Hosts,
    /// Held so the relay lives as long as the run.
    _relay: Option<DelayRelay>,
    router: Part,
    world: Part,
    agents: Vec<Part>,
    report: PathBuf,
}

/// Where the parts of `scenario` run and how.
struct Setup<'a> {
    scenario: &'a str,
    /// The `--ids` of the agents on host 2 and on host 3.
    split: [&'a str; 2],
    /// Added each way between the agent hosts and host 1.
    delay: Option<Duration>,
    agent_args: &'a [&'a str],
    world_args: &'a [&'a str],
}

fn start(name: &str, setup: &Setup<'_>) -> Run {
    let hosts = Hosts::create(3).unwrap_or_else(|e| panic!("{e}"));
    let h1 = hosts.host(1).ip.clone();
    let listen = format!("tcp/0.0.0.0:{ROUTER_PORT}");
    let mut router = Part::spawn_command(
        "router",
        &mut hosts.command(1, BATON, &["router", "--listen", &listen]),
    );
    let line = router.wait_line("listening on", Duration::from_secs(20));
    // The router says where other hosts reach it.
    assert!(line.contains(&format!("tcp/{h1}:{ROUTER_PORT}")), "{line}");
    let relay = setup.delay.map(|delay| {
        let listen = format!("{h1}:{RELAY_PORT}").parse().unwrap();
        let target = format!("{h1}:{ROUTER_PORT}").parse().unwrap();
        spawn_in(&hosts.host(1).netns, move || {
            DelayRelay::start(listen, target, delay)
        })
        .unwrap()
        .join()
        .unwrap()
        .unwrap()
    });
    let direct = format!("tcp/{h1}:{ROUTER_PORT}");
    let for_agents = match setup.delay {
        Some(_) => format!("tcp/{h1}:{RELAY_PORT}"),
        None => direct.clone(),
    };
    let report = scratch(&format!("multi-host-{name}")).join("report.json");
    let report_arg = report.display().to_string();
    let mut args = vec![
        "world",
        setup.scenario,
        "--connect",
        &direct,
        "--report",
        &report_arg,
    ];
    args.extend_from_slice(setup.world_args);
    let world = Part::spawn_command("world", &mut hosts.command(1, BATON, &args));
    let agents = (setup.split.iter().enumerate())
        .map(|(i, ids)| {
            let mut args = vec!["agent", "--connect", &for_agents, "--ids", ids];
            args.extend_from_slice(setup.agent_args);
            Part::spawn_command(
                &format!("agents {ids} (host {})", i + 2),
                &mut hosts.command(i + 2, BATON, &args),
            )
        })
        .collect();
    Run {
        hosts,
        _relay: relay,
        router,
        world,
        agents,
        report,
    }
}

impl Run {
    fn report(&self) -> Value {
        read_report(&self.report)
    }

    /// Every part's transcript, for a failed assertion.
    fn transcripts(&self) -> String {
        let mut all = format!("== world\n{}\n", self.world.transcript());
        for a in &self.agents {
            all += &format!("== {}\n{}\n", a.name, a.transcript());
        }
        all + &format!("== router\n{}", self.router.transcript())
    }

    /// Waits for the world, then the agents; asserts their exit codes.
    fn wait(&mut self, within: Duration, world_code: i32, agent_code: i32) {
        let status = self.world.wait_exit(within);
        assert_eq!(
            status.code(),
            Some(world_code),
            "world: {status}\n{}",
            self.transcripts()
        );
        for i in 0..self.agents.len() {
            let status = self.agents[i].wait_exit(Duration::from_secs(30));
            assert_eq!(
                status.code(),
                Some(agent_code),
                "{}: {status}\n{}",
                self.agents[i].name,
                self.transcripts()
            );
        }
    }

    /// Stops the router (SIGTERM) and checks it exits cleanly.
    fn stop_router(&mut self) {
        self.router.terminate();
        let status = self.router.wait_exit(Duration::from_secs(10));
        assert!(
            status.success(),
            "router: {status}\n{}",
            self.router.transcript()
        );
    }
}

fn assert_safe_and_connected(run: &Run, r: &Value, connectivity: bool) {
    let ctx = || format!("{r:#}\n{}", run.transcripts());
    assert_eq!(r["finished"], true, "{}", ctx());
    assert_eq!(r["stopped"], "finished", "{}", ctx());
    assert_eq!(r["collision_ticks"], 0, "{}", ctx());
    assert_eq!(r["world"]["robot_robot"], 0, "{}", ctx());
    assert_eq!(r["world"]["robot_wall"], 0, "{}", ctx());
    if connectivity {
        assert_eq!(r["connectivity_violations"], 0, "{}", ctx());
    }
    assert_eq!(r["lost"].as_array().map(Vec::len), Some(0), "{}", ctx());
}

fn agents_fetched_the_plan(run: &Run, scenario: &str) {
    for a in &run.agents {
        assert!(
            a.out
                .iter()
                .any(|l| l.starts_with(&format!("plan {scenario} (sha256 "))),
            "{} did not take the world's plan\n{}",
            a.name,
            a.transcript()
        );
    }
}

fn plain(name: &str, scenario: &str, split: [&str; 2], within: Duration) {
    let wall = Instant::now();
    let mut run = start(
        name,
        &Setup {
            scenario,
            split,
            delay: None,
            agent_args: &[],
            world_args: &[],
        },
    );
    run.wait(within, 0, 0);
    let r = run.report();
    assert_safe_and_connected(&run, &r, true);
    agents_fetched_the_plan(&run, scenario);
    run.stop_router();
    eprintln!(
        "multi-host {scenario}: {} s simulated in {:.1} s",
        r["sim_time"],
        wall.elapsed().as_secs_f64()
    );
}

fn delayed(name: &str, scenario: &str, split: [&str; 2], within: Duration) {
    let wall = Instant::now();
    let mut run = start(
        name,
        &Setup {
            scenario,
            split,
            delay: Some(Duration::from_millis(20)),
            agent_args: &["--loss", "0.05"],
            world_args: &[],
        },
    );
    run.wait(within, 0, 0);
    let r = run.report();
    assert_safe_and_connected(&run, &r, false);
    run.stop_router();
    eprintln!(
        "multi-host {scenario}, 20 ms each way and 5 % loss: {} s simulated in {:.1} s, {} connectivity-violation ticks",
        r["sim_time"],
        wall.elapsed().as_secs_f64(),
        r["connectivity_violations"]
    );
}

#[test]
fn robotarium_5_on_three_hosts() {
    plain(
        "r5",
        "robotarium-5",
        ["1..=3", "4..=5"],
        Duration::from_secs(300),
    );
}

#[test]
fn securing_a_building_on_three_hosts() {
    plain(
        "sab",
        "securing-a-building",
        ["1..=4", "5..=8"],
        Duration::from_secs(900),
    );
}

#[test]
fn robotarium_5_on_three_hosts_with_20_ms_and_5_percent_loss() {
    delayed(
        "r5-slow",
        "robotarium-5",
        ["1..=3", "4..=5"],
        Duration::from_secs(1200),
    );
}

#[test]
fn securing_a_building_on_three_hosts_with_20_ms_and_5_percent_loss() {
    delayed(
        "sab-slow",
        "securing-a-building",
        ["1..=4", "5..=8"],
        Duration::from_secs(2400),
    );
}

/// The other two documented topologies on the same three hosts, with no
/// router: the world as the hub (agents its clients, `--listen
/// tcp/0.0.0.0:7447` on the world), and peers that meet by gossip
/// (`--mode peer` on the agents: they listen on every interface and
/// connect to each other directly). robotarium-5, agents without a plan.
#[test]
fn robotarium_5_on_three_hosts_without_a_router() {
    for peers in [false, true] {
        let hosts = Hosts::create(3).unwrap_or_else(|e| panic!("{e}"));
        let h1 = hosts.host(1).ip.clone();
        let listen = format!("tcp/0.0.0.0:{ROUTER_PORT}");
        let mut world = Part::spawn_command(
            "world",
            &mut hosts.command(1, BATON, &["world", "robotarium-5", "--listen", &listen]),
        );
        let line = world.wait_line("listening on", Duration::from_secs(20));
        assert!(line.contains(&format!("tcp/{h1}:{ROUTER_PORT}")), "{line}");
        let hub = format!("tcp/{h1}:{ROUTER_PORT}");
        let mut agents: Vec<Part> = [(2, "1..=3"), (3, "4..=5")]
            .into_iter()
            .map(|(host, ids)| {
                let mut args = vec!["agent", "--connect", &hub, "--ids", ids];
                if peers {
                    args.extend(["--mode", "peer"]);
                }
                Part::spawn_command(
                    &format!("agents {ids}"),
                    &mut hosts.command(host, BATON, &args),
                )
            })
            .collect();
        let status = world.wait_exit(Duration::from_secs(300));
        let all = || {
            let mut t = world.transcript();
            for a in &agents {
                t += &format!("\n== {}\n{}", a.name, a.transcript());
            }
            t
        };
        assert!(status.success(), "peers {peers}: world {status}\n{}", all());
        assert!(
            world.out.iter().any(|l| l.contains("collisions: 0 ticks")),
            "{}",
            all()
        );
        for a in &mut agents {
            let status = a.wait_exit(Duration::from_secs(30));
            assert!(status.success(), "peers {peers}: {}: {status}", a.name);
        }
    }
}

/// How long after the cut the world may take to report the agents lost:
/// Zenoh's lease (`net::LEASE_MS`, 3 s), one world deadline for the tick
/// in flight (4 s), and slack for a loaded machine.
const LOST_WITHIN: Duration = Duration::from_secs(15);

#[test]
fn a_host_cut_off_mid_run_is_reported_lost_and_nothing_hangs() {
    let mut run = start(
        "cut",
        &Setup {
            scenario: "robotarium-5",
            split: ["1..=3", "4..=5"],
            delay: None,
            agent_args: &[],
            // Uncut, robotarium-5 finishes in about 55 s.
            world_args: &["--max-time", "120"],
        },
    );
    // Mid-run: the pursuit is under way.
    run.world.wait_line("tick 1000", Duration::from_secs(120));
    run.hosts.cut(3).unwrap();
    let cut = Instant::now();
    for id in [4, 5] {
        let line = run
            .world
            .wait_err_line(&format!("agent {id} lost"), LOST_WITHIN);
        eprintln!(
            "cut: {:.1} s after the cut: {line}",
            cut.elapsed().as_secs_f64()
        );
    }
    // The cut-off host hears nothing more and stops; the world runs on.
    let status = run.agents[1].wait_exit(Duration::from_secs(60));
    assert_eq!(
        status.code(),
        Some(1),
        "host 3: {status}\n{}",
        run.transcripts()
    );
    run.wait(Duration::from_secs(300), 1, 1);
    let r = run.report();
    let ctx = || format!("{r:#}\n{}", run.transcripts());
    assert_eq!(r["finished"], false, "{}", ctx());
    assert_eq!(r["stopped"], "max_time", "{}", ctx());
    assert_eq!(r["collision_ticks"], 0, "{}", ctx());
    assert_eq!(r["world"]["robot_robot"], 0, "{}", ctx());
    let mut lost: Vec<u64> = (r["lost"].as_array().unwrap().iter())
        .map(|l| l["id"].as_u64().unwrap())
        .collect();
    lost.sort_unstable();
    assert_eq!(lost, vec![4, 5], "{}", ctx());
    // The survivors heard it too.
    let survivors = &run.agents[0];
    assert!(
        survivors
            .err
            .iter()
            .any(|l| l.contains("neighbour 4 lost") || l.contains("neighbour 5 lost")),
        "{}",
        ctx()
    );
    run.stop_router();
}
