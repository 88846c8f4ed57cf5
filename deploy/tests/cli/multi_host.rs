//! The swarm across hosts: network namespaces on one switch (made and
//! removed by each test; root only, as CI runs, and skipped with a message
//! otherwise), the parts started with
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
//!
//! The same cut in real time, with the world beside the router or on a
//! host of its own, open and secure, is `cut` ([`start`] and [`Run`] are
//! shared with it).

use crate::common::{BATON, read_report, scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Duration;
use test_support::netns::{Hosts, may_make_hosts, spawn_in};
use test_support::process::Part;
use test_support::relay::DelayRelay;
const ROUTER_PORT: u16 = 7447;
const RELAY_PORT: u16 = 7448;

/// A run across hosts: the router on host 1, the world on host 1 (or on a
/// host of its own, 2), the agents split over the next two hosts.
pub(crate) struct Run {
    pub hosts: Hosts,
    /// Held so the relay lives as long as the run.
    _relay: Option<DelayRelay>,
    pub router: Part,
    pub world: Part,
    pub agents: Vec<Part>,
    report: PathBuf,
    /// The hosts of `agents`, in order.
    pub agent_hosts: [usize; 2],
}

/// Where the parts of `scenario` run and how.
pub(crate) struct Setup<'a> {
    pub scenario: &'a str,
    /// The `--ids` of the agents on the two agent hosts.
    pub split: [&'a str; 2],
    /// Added each way between the agent hosts and host 1.
    pub delay: Option<Duration>,
    pub agent_args: &'a [&'a str],
    pub world_args: &'a [&'a str],
    /// The world on a host of its own (host 2, the agents on 3 and 4),
    /// not beside the router on host 1.
    pub world_apart: bool,
    /// Secure mode: `baton certs` made here, QUIC with mutual TLS on
    /// every link (docs/security.md).
    pub secure: Option<&'a Path>,
}

impl Setup<'_> {
    /// Robotarium-5 on three hosts, agents 1..=3 and 4..=5, nothing added.
    pub(crate) fn plain(scenario: &str) -> Setup<'_> {
        Setup {
            scenario,
            split: ["1..=3", "4..=5"],
            delay: None,
            agent_args: &[],
            world_args: &[],
            world_apart: false,
            secure: None,
        }
    }
}

pub(crate) fn start(name: &str, setup: &Setup<'_>) -> Run {
    let world_host = if setup.world_apart { 2 } else { 1 };
    let agent_hosts = [world_host + 1, world_host + 2];
    let hosts = Hosts::create(world_host + 2).unwrap_or_else(|e| panic!("{e}"));
    let h1 = hosts.host(1).ip.clone();
    let scheme = if setup.secure.is_some() {
        "quic"
    } else {
        "tcp"
    };
    let listen = format!("{scheme}/0.0.0.0:{ROUTER_PORT}");
    let certs = setup.secure.map(|d| d.display().to_string());
    let secure: Vec<&str> = match &certs {
        Some(dir) => vec!["--secure", dir],
        None => vec![],
    };
    let mut router_args = vec!["router", "--listen", &listen];
    router_args.extend(&secure);
    let mut router = Part::spawn_command("router", &mut hosts.command(1, BATON, &router_args));
    let line = router.wait_line("listening on", Duration::from_secs(20));
    // The router says where other hosts reach it.
    assert!(
        line.contains(&format!("{scheme}/{h1}:{ROUTER_PORT}")),
        "{line}"
    );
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
    let direct = format!("{scheme}/{h1}:{ROUTER_PORT}");
    let for_agents = match setup.delay {
        Some(_) => format!("{scheme}/{h1}:{RELAY_PORT}"),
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
    args.extend(&secure);
    let world = Part::spawn_command("world", &mut hosts.command(world_host, BATON, &args));
    let agents = (setup.split.iter().zip(agent_hosts))
        .map(|(ids, host)| {
            let mut args = vec!["agent", "--connect", &for_agents, "--ids", ids];
            args.extend_from_slice(setup.agent_args);
            args.extend(&secure);
            Part::spawn_command(
                &format!("agents {ids} (host {host})"),
                &mut hosts.command(host, BATON, &args),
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
        agent_hosts,
    }
}

impl Run {
    pub(crate) fn report(&self) -> Value {
        read_report(&self.report)
    }

    /// Every part's transcript, for a failed assertion.
    pub(crate) fn transcripts(&self) -> String {
        let mut all = format!("== world\n{}\n", self.world.transcript());
        for a in &self.agents {
            all += &format!("== {}\n{}\n", a.name, a.transcript());
        }
        all + &format!("== router\n{}", self.router.transcript())
    }

    /// Waits for the world, then the agents; asserts their exit codes.
    pub(crate) fn wait(&mut self, within: Duration, world_code: i32, agent_code: i32) {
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
    pub(crate) fn stop_router(&mut self) {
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
    let mut run = start(
        name,
        &Setup {
            split,
            ..Setup::plain(scenario)
        },
    );
    run.wait(within, 0, 0);
    let r = run.report();
    assert_safe_and_connected(&run, &r, true);
    agents_fetched_the_plan(&run, scenario);
    run.stop_router();
}

fn delayed(name: &str, scenario: &str, split: [&str; 2], within: Duration) {
    delayed_with(name, scenario, split, &[], within);
}

/// [`delayed`] with the world given `world_args` too.
fn delayed_with(
    name: &str,
    scenario: &str,
    split: [&str; 2],
    world_args: &[&str],
    within: Duration,
) {
    let mut run = start(
        name,
        &Setup {
            split,
            delay: Some(Duration::from_millis(20)),
            agent_args: &["--loss", "0.05"],
            world_args,
            ..Setup::plain(scenario)
        },
    );
    run.wait(within, 0, 0);
    let r = run.report();
    assert_safe_and_connected(&run, &r, false);
    run.stop_router();
}

#[test]
fn robotarium_5_on_three_hosts() {
    if !may_make_hosts("multi_host::robotarium_5_on_three_hosts") {
        return;
    }
    plain(
        "r5",
        "robotarium-5",
        ["1..=3", "4..=5"],
        Duration::from_secs(300),
    );
}

#[test]
fn securing_a_building_on_three_hosts() {
    if !may_make_hosts("multi_host::securing_a_building_on_three_hosts") {
        return;
    }
    plain(
        "sab",
        "securing-a-building",
        ["1..=4", "5..=8"],
        Duration::from_secs(900),
    );
}

#[test]
fn robotarium_5_on_three_hosts_with_20_ms_and_5_percent_loss() {
    if !may_make_hosts("multi_host::robotarium_5_on_three_hosts_with_20_ms_and_5_percent_loss") {
        return;
    }
    delayed(
        "r5-slow",
        "robotarium-5",
        ["1..=3", "4..=5"],
        Duration::from_secs(1200),
    );
}

#[test]
fn securing_a_building_on_three_hosts_with_20_ms_and_5_percent_loss() {
    if !may_make_hosts(
        "multi_host::securing_a_building_on_three_hosts_with_20_ms_and_5_percent_loss",
    ) {
        return;
    }
    // The target found in FIND's first round: the shortest mission (every
    // tick waits out the 20 ms links).
    delayed_with(
        "sab-slow",
        "securing-a-building",
        ["1..=4", "5..=8"],
        &["--set", "mission.target=south-west"],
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
    if !may_make_hosts("multi_host::robotarium_5_on_three_hosts_without_a_router") {
        return;
    }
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
pub(crate) const LOST_WITHIN: Duration = Duration::from_secs(15);

#[test]
fn a_host_cut_off_mid_run_is_reported_lost_and_nothing_hangs() {
    if !may_make_hosts("multi_host::a_host_cut_off_mid_run_is_reported_lost_and_nothing_hangs") {
        return;
    }
    let mut run = start(
        "cut",
        &Setup {
            // Uncut, robotarium-5 finishes in about 55 s.
            world_args: &["--max-time", "120"],
            ..Setup::plain("robotarium-5")
        },
    );
    // Mid-run: the pursuit is under way.
    run.world.wait_line("tick 1000", Duration::from_secs(120));
    run.hosts.cut(3).unwrap();
    for id in [4, 5] {
        run.world
            .wait_err_line(&format!("agent {id} lost"), LOST_WITHIN);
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
