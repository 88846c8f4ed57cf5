//! How fast the shipped scenarios run, in simulated seconds per wall
//! second (the report's `real_time_factor`), measured and reported, never
//! asserted (a loaded machine is slower, and that is not a fault).
//!
//! - securing-a-building with each of the six buildings as the target
//!   (`mission.target`), seeds 0..`BATON_SEEDS` (default 4), on the local
//!   transport (the world and the agents' code in one loop);
//! - robotarium-5, seed 3, on the local transport and over Zenoh lockstep,
//!   and their ratio within this run (the cost of the wire).
//!
//! Run: `cargo bench -p baton-engine --bench real_time`. Writes
//! `docs/speed.md` (and prints it): every run's simulated time, wall time
//! and real-time factor, and the medians.

use engine::{PlanSet, RunOptions, RunReport, Transport, scenario};
use std::fmt::Write as _;

fn run(name: &str, seed: u64, sets: &[PlanSet], transport: Transport) -> RunReport {
    let s = scenario::build_set(name, seed, sets).expect("a shipped scenario builds");
    let options = RunOptions::for_scenario(&s).with_transport(transport);
    let r = engine::run(&s, &options, &mut |_| {}).expect("the run starts");
    assert!(
        r.finished,
        "{name} seed {seed} did not finish: {}",
        r.summary()
    );
    r
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// securing-a-building's table rows (target, seed, simulated s, wall s,
/// factor) and the factors.
fn securing_a_building(seeds: u64) -> (String, Vec<f64>) {
    let (map, _) = scenario::build("securing-a-building", 0)
        .expect("the flagship builds")
        .map
        .expect("the flagship has a map");
    let mut rows = String::new();
    let mut factors = Vec::new();
    for &b in &map.target_candidates {
        let target = &map.buildings[b].name;
        let set: PlanSet = format!("mission.target={target}").parse().unwrap();
        for seed in 0..seeds {
            let r = run(
                "securing-a-building",
                seed,
                std::slice::from_ref(&set),
                Transport::Local,
            );
            println!(
                "securing-a-building {target} seed {seed}: {:.1} s simulated in {:.2} s, {:.0}x",
                r.sim_time, r.wall_time, r.real_time_factor
            );
            writeln!(
                rows,
                "| {target} | {seed} | {:.1} | {:.2} | {:.0}× |",
                r.sim_time, r.wall_time, r.real_time_factor
            )
            .unwrap();
            factors.push(r.real_time_factor);
        }
    }
    (rows, factors)
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` too: with
    // `--test` (a compile check) do nothing.
    if std::env::args().any(|a| a == "--test") {
        return;
    }
    let seeds: u64 = std::env::var("BATON_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let (rows, factors) = securing_a_building(seeds);
    let (slowest, fastest) = (
        factors.iter().copied().fold(f64::INFINITY, f64::min),
        factors.iter().copied().fold(0.0, f64::max),
    );
    let mut local = Vec::new();
    let mut zenoh = Vec::new();
    for _ in 0..3 {
        local.push(run("robotarium-5", 3, &[], Transport::Local).real_time_factor);
        zenoh.push(run("robotarium-5", 3, &[], Transport::Zenoh).real_time_factor);
    }
    let (l, z) = (median(local), median(zenoh));
    let n = factors.len();
    let md = format!(
        "# How fast the shipped missions run\n\n\
         Written by `cargo bench -p baton-engine --bench real_time` (seeds \
         0..{seeds}, `BATON_SEEDS` to change); every figure below is from one \
         run of it on one machine, in simulated seconds per wall second (the \
         report's `real_time_factor`). A loaded machine is slower: nothing \
         here is asserted by a test.\n\n\
         ## securing-a-building, in process\n\n\
         Each of the six buildings as the target (`--set mission.target=NAME`), \
         the local transport (the rapier world and the agents' own code in \
         one loop, lockstep, the books counting every tick).\n\n\
         Median of {n} runs: **{:.0}× real time** (slowest {slowest:.0}×, \
         fastest {fastest:.0}×).\n\n\
         | target | seed | simulated (s) | wall (s) | real-time factor |\n\
         |---|---|---|---|---|\n{rows}\n\
         ## The cost of the wire\n\n\
         robotarium-5, seed 3, median of 3 runs each: local {l:.0}×, Zenoh \
         lockstep in one process {z:.0}×; local / Zenoh = {:.1}.\n",
        median(factors),
        l / z
    );
    let path = test_support::repo::path("docs/speed.md");
    std::fs::write(path, &md).expect("docs/speed.md is writable");
    println!("\n{md}\nwritten to docs/speed.md");
}
