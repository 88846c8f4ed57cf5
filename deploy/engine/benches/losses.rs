//! Agents killed mid-mission, and started again: what each choice of
//! `on_agent_lost` gives on both shipped missions, over every agent, a
//! spread of kill times and a few seeds, in the local transport (the
//! agents' own code and the rapier world in one loop, `RunOptions::kills`
//! and `restarts`). Writes `docs/losses.md` (and prints it):
//!
//! ```sh
//! cargo bench -p baton-engine --bench losses
//! ```
//!
//! What must hold whatever the outcome (no collision, no contact) and the
//! cases that must finish are asserted by `deploy/engine/tests/it/losses.rs`;
//! this measures how often the plan finishes and where it stalls when not.

use engine::{RunOptions, RunReport, Transport, scenario};
use mission_kit::{AgentId, OnAgentLost};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

/// One sweep: a mission, a choice, the agents killed, when, the seeds,
/// and (for restarts) how long after the kill the agent starts again.
struct Sweep {
    mission: &'static str,
    on_agent_lost: OnAgentLost,
    agents: std::ops::RangeInclusive<u32>,
    kill_at: &'static [f64],
    restart_after: &'static [f64],
    seeds: std::ops::Range<u64>,
}

const SWEEPS: [Sweep; 3] = [
    Sweep {
        mission: "robotarium-5",
        on_agent_lost: OnAgentLost::Drop,
        agents: 1..=5,
        kill_at: &[1.0, 5.0, 9.27, 16.0, 25.0, 35.0],
        restart_after: &[],
        seeds: 0..3,
    },
    Sweep {
        mission: "securing-a-building",
        on_agent_lost: OnAgentLost::Drop,
        agents: 1..=8,
        // In seed 0: FIND's first lap and second round, ISOLATE, RESCUE,
        // FOLLOW-THROUGH (seed 1 finds its target in the third round).
        kill_at: &[30.0, 100.0, 200.0, 300.0, 400.0],
        restart_after: &[],
        seeds: 0..2,
    },
    Sweep {
        mission: "robotarium-5",
        on_agent_lost: OnAgentLost::Continue,
        agents: 2..=5,
        kill_at: &[3.0, 9.0, 15.0],
        restart_after: &[1.0, 2.0, 5.0],
        seeds: 0..1,
    },
];

/// One run's outcome, for the tables.
struct Outcome {
    finished: bool,
    refused: bool,
    collision_ticks: u64,
    contacts: u64,
    min_distance: f64,
    stalled: Option<String>,
    label: String,
}

fn run(sweep: &Sweep, seed: u64, id: u32, at: f64, restart: Option<f64>) -> Outcome {
    let mut s = scenario::build(sweep.mission, seed).expect("a shipped scenario builds");
    s.config.on_agent_lost = sweep.on_agent_lost;
    let mut options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
    options.kills = vec![(AgentId(id), at)];
    if let Some(after) = restart {
        options.restarts = vec![(AgentId(id), at + after)];
    }
    let r: RunReport = engine::run(&s, &options, &mut |_| {}).expect("the run starts");
    let contacts = r.world.as_ref().map_or(0, |w| w.robot_robot + w.robot_wall);
    let label = match restart {
        Some(after) => format!("seed {seed}, agent {id} killed at {at} s, back {after} s later"),
        None => format!("seed {seed}, agent {id} killed at {at} s"),
    };
    Outcome {
        finished: r.finished,
        refused: r.drop_refused.is_some(),
        collision_ticks: r.collision_ticks,
        contacts,
        min_distance: r.min_distance,
        stalled: r.drop_refused.clone().or(r.unfinished.clone()),
        label,
    }
}

fn section(sweep: &Sweep, md: &mut String) {
    let restarts: Vec<Option<f64>> = if sweep.restart_after.is_empty() {
        vec![None]
    } else {
        sweep.restart_after.iter().map(|&a| Some(a)).collect()
    };
    let mut by_agent: BTreeMap<u32, Vec<Outcome>> = BTreeMap::new();
    for seed in sweep.seeds.clone() {
        for id in sweep.agents.clone() {
            for &at in sweep.kill_at {
                for &restart in &restarts {
                    by_agent
                        .entry(id)
                        .or_default()
                        .push(run(sweep, seed, id, at, restart));
                }
            }
        }
    }
    let what = match sweep.restart_after {
        [] => String::new(),
        after => format!(
            ", started again {} s after the kill",
            after
                .iter()
                .map(|a| a.to_string())
                .collect::<Vec<_>>()
                .join(" / ")
        ),
    };
    let _ = writeln!(
        md,
        "\n## {}, `on_agent_lost = \"{}\"`\n\n\
         Agents {}..={} killed at {} s{what}; seeds {}..{}.\n\n\
         | agent | runs | finished | refused (cannot drop) | stalled | collision ticks | contacts | min distance (m) |\n\
         |---|---|---|---|---|---|---|---|",
        sweep.mission,
        sweep.on_agent_lost.as_str(),
        sweep.agents.start(),
        sweep.agents.end(),
        (sweep.kill_at.iter())
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        sweep.seeds.start,
        sweep.seeds.end,
    );
    let all: Vec<&Outcome> = by_agent.values().flatten().collect();
    for (id, runs) in &by_agent {
        row(md, &id.to_string(), &runs.iter().collect::<Vec<_>>());
    }
    row(md, "all", &all);
    let mut refusals: Vec<&str> = (all.iter())
        .filter(|o| o.refused)
        .filter_map(|o| o.stalled.as_deref())
        .collect();
    refusals.dedup();
    for why in refusals {
        let _ = writeln!(md, "\nRefused: {why}.");
    }
    let stalled: Vec<&&Outcome> = all.iter().filter(|o| !o.finished && !o.refused).collect();
    if !stalled.is_empty() {
        let _ = writeln!(md, "\nWhere the stalled runs stood at the time limit:\n");
        for o in stalled {
            let _ = writeln!(md, "- {}: {}", o.label, o.stalled.as_deref().unwrap_or("?"));
        }
    }
}

fn row(md: &mut String, name: &str, runs: &[&Outcome]) {
    let count = |f: &dyn Fn(&Outcome) -> bool| runs.iter().filter(|o| f(o)).count();
    let finished = count(&|o| o.finished);
    let refused = count(&|o| o.refused);
    let _ = writeln!(
        md,
        "| {name} | {} | {finished} | {refused} | {} | {} | {} | {:.4} |",
        runs.len(),
        runs.len() - finished - refused,
        runs.iter().map(|o| o.collision_ticks).sum::<u64>(),
        runs.iter().map(|o| o.contacts).sum::<u64>(),
        runs.iter()
            .map(|o| o.min_distance)
            .fold(f64::INFINITY, f64::min),
    );
}

fn main() {
    // `cargo test --benches` passes `--test` (a compile check).
    if std::env::args().any(|a| a == "--test") {
        return;
    }
    let started = Instant::now();
    let mut md = String::from(
        "# Losses: agents killed mid-mission, and started again\n\n\
         Written by `cargo bench -p baton-engine --bench losses`\n\
         (`deploy/engine/benches/losses.rs`); do not edit by hand. What a plan's\n\
         `on_agent_lost` does is in `docs/deploy.md` (\"When a host goes away\");\n\
         the test `deploy/engine/tests/it/losses.rs` asserts that no kill brings a\n\
         collision and that the cases named there finish.\n\n\
         **Runs.** The local transport (the agents' own code and the rapier\n\
         world in one loop): an agent killed at a simulated time takes no step\n\
         from that tick, its robot stands still, the others and the books see it\n\
         lost (`baton run --transport local --kill-agent ID@SECONDS`, and\n\
         `--restart-agent ID@SECONDS` for a new process of it). Each mission's\n\
         own tick and time limit.\n\n\
         **Columns.** *Finished*: every agent left finished the plan.\n\
         *Refused*: the plan cannot go on without the agent (e.g. a cyclic pursuit\n\
         left with two); the run stops at the loss, no robot moves after it. *Stalled*:\n\
         the time limit came first (where the agents stood is listed below).\n\
         *Collision ticks*: ticks with two robots closer than Dₐ − 1 mm, summed.\n\
         *Contacts*: robot–robot and robot–wall contacts the world saw start.\n",
    );
    for sweep in &SWEEPS {
        section(sweep, &mut md);
    }
    let _ = writeln!(
        md,
        "\nThe bench took {:.1} s of wall time on the machine that wrote this file.",
        started.elapsed().as_secs_f64()
    );
    let path = test_support::repo::path("docs/losses.md");
    std::fs::write(path, &md).expect("docs/losses.md is writable");
    println!("\n{md}\nwritten to docs/losses.md");
}
