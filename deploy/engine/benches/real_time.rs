//! How fast the shipped scenarios run, in simulated seconds per wall
//! second (the report's `real_time_factor`), measured and reported, never
//! asserted (a loaded machine is slower, and that is not a fault).
//!
//! - securing-a-building, seeds 0..`BATON_SEEDS` (default 10), on the
//!   local transport (the world and the agents' code in one loop);
//! - robotarium-5, seed 3, on the local transport and over Zenoh lockstep,
//!   and their ratio within this run (the cost of the wire).
//!
//! Run: `cargo bench -p baton-engine --bench real_time`. Each line gives
//! the run's simulated time, wall time and real-time factor; the last
//! lines give medians.

use engine::{RunOptions, RunReport, Transport, scenario};

fn run(name: &str, seed: u64, transport: Transport) -> RunReport {
    let s = scenario::build(name, seed).expect("a shipped scenario builds");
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

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` too: with
    // `--test` (a compile check) do nothing.
    if std::env::args().any(|a| a == "--test") {
        return;
    }
    let seeds: u64 = std::env::var("BATON_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let mut factors = Vec::new();
    for seed in 0..seeds {
        let r = run("securing-a-building", seed, Transport::Local);
        println!(
            "securing-a-building seed {seed} (local): {:.1} s simulated in {:.2} s, {:.1}x real time",
            r.sim_time, r.wall_time, r.real_time_factor
        );
        factors.push(r.real_time_factor);
    }
    let mut local = Vec::new();
    let mut zenoh = Vec::new();
    for _ in 0..3 {
        local.push(run("robotarium-5", 3, Transport::Local).real_time_factor);
        zenoh.push(run("robotarium-5", 3, Transport::Zenoh).real_time_factor);
    }
    println!(
        "securing-a-building (local), median of {seeds} seeds: {:.1}x real time",
        median(factors)
    );
    let (l, z) = (median(local), median(zenoh));
    println!(
        "robotarium-5 seed 3, median of 3: local {l:.1}x, zenoh lockstep {z:.1}x real time; local/zenoh = {:.1}",
        l / z
    );
}
