//! The paper's communication faults (Section V's robustness test) on both
//! shipped missions: every agent's radio delays each neighbour's state by
//! U[0, 100 ms] and loses 20 % of them, seeds 0..10, the local transport
//! (the agents' own code and the rapier world, no wire). Writes
//! `docs/reliability.md` (and prints it):
//!
//! ```sh
//! cargo bench -p baton-engine --bench reliability
//! ```
//!
//! The claims (every run finishes, no collision, no contact) are asserted
//! by the test `deploy/engine/tests/it/radio_faults.rs`; this measures the
//! figures, switch spreads per team of each stage included
//! (`RunReport::switch_spreads`).

use engine::{RunOptions, RunReport, Scenario, SwitchSpread, Transport, scenario};
use std::fmt::Write as _;
use std::time::Instant;

const MISSIONS: [&str; 2] = ["robotarium-5", "securing-a-building"];
const DELAY_MIN: f64 = 0.0;
const DELAY_MAX: f64 = 0.1;
const LOSS: f64 = 0.2;
const SEEDS: std::ops::Range<u64> = 0..10;
/// Team switches slower than this (s) are listed by phase.
const SLOW: f64 = 1.0;

/// `name`'s run of `seed` under the faults above.
fn run(name: &str, seed: u64) -> (Scenario, RunReport) {
    let s = scenario::build(name, seed).expect("a shipped scenario builds");
    let mut options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
    options.radio.delay_min = DELAY_MIN;
    options.radio.delay_max = DELAY_MAX;
    options.radio.loss = LOSS;
    let r = engine::run(&s, &options, &mut |_| {}).expect("the run starts");
    (s, r)
}

/// The median of `v` (the mean of the middle two for an even count).
fn median(v: &[f64]) -> Option<f64> {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

/// The largest spread, if any.
fn widest(spreads: &[SwitchSpread]) -> Option<&SwitchSpread> {
    spreads.iter().max_by(|a, b| a.spread.total_cmp(&b.spread))
}

/// The largest gap between the first and the last agent of the *whole*
/// team entering a phase (the report's team events), the start left out:
/// what the spread would be if every stage had one team.
fn team_wide_max(r: &RunReport) -> f64 {
    let mut firsts = Vec::new();
    let mut max = 0.0f64;
    for e in r.events.iter().filter(|e| e.tick > 0) {
        match e.entry {
            engine::report::Entry::First => firsts.push((e.k, e.mode.clone(), e.time)),
            engine::report::Entry::Last => {
                if let Some(&(_, _, t)) = firsts.iter().find(|f| f.0 == e.k && f.1 == e.mode) {
                    max = max.max(e.time - t);
                }
            }
            engine::report::Entry::All => {}
        }
    }
    max
}

fn secs(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), |t| format!("{t:.3}"))
}

/// A team switch of one run: its seed, its spread and whether the graph
/// in force held the team together (`SwitchSpread::held_together`).
struct Measured {
    seed: u64,
    spread: SwitchSpread,
    held: bool,
    /// The name of the stage the switch belongs to.
    stage: String,
}

/// Median and largest spread of `switches` ("—" if none), and where the
/// largest was.
fn spread_figures(switches: &[&Measured]) -> (String, String, String) {
    let values: Vec<f64> = switches.iter().map(|m| m.spread.spread).collect();
    let max = (switches.iter()).max_by(|a, b| a.spread.spread.total_cmp(&b.spread.spread));
    (
        secs(median(&values)),
        secs(max.map(|m| m.spread.spread)),
        max.map_or_else(String::new, |m| {
            format!(
                "seed {}, {}, team {}",
                m.seed, m.spread.label, m.spread.team
            )
        }),
    )
}

/// The team switches slower than [`SLOW`], grouped by phase and team:
/// `label: team T of stage k (name), held together or not: n runs, a–b s`.
fn slow_switches(all: &[Measured]) -> Vec<String> {
    let mut groups: Vec<(&Measured, Vec<f64>)> = Vec::new();
    for m in all.iter().filter(|m| m.spread.spread > SLOW) {
        let s = &m.spread;
        let same = |g: &&mut (&Measured, Vec<f64>)| {
            g.0.spread.label == s.label && g.0.spread.team == s.team
        };
        match groups.iter_mut().find(same) {
            Some(g) => g.1.push(s.spread),
            None => groups.push((m, vec![s.spread])),
        }
    }
    (groups.iter())
        .map(|(m, v)| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let joined = if m.held {
                "held together"
            } else {
                "not joined by the graph in force"
            };
            let s = &m.spread;
            format!(
                "{}: team {} of stage {} ({}), {joined}: {} runs, {lo:.2}–{hi:.2} s",
                s.label,
                s.team,
                s.stage,
                m.stage,
                v.len()
            )
        })
        .collect()
}

/// One mission's section of the document: the table and its summary.
fn mission_section(name: &str, md: &mut String) {
    let started = Instant::now();
    let _ = write!(
        md,
        "\n## {name}\n\n\
         | seed | finished | sim time (s) | collision ticks | contacts | min distance (m) | agent switches | team switches | median spread (s) | max spread (s) | where the max was | max spread, held together (s) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    let (mut finished, mut collision_ticks, mut contacts) = (0, 0, 0);
    let mut min_distance = f64::INFINITY;
    let (mut safety_distance, mut tolerance) = (0.0, 0.0);
    let mut team_wide = 0.0f64;
    let mut all: Vec<Measured> = Vec::new();
    for seed in SEEDS {
        let (s, r) = run(name, seed);
        let spreads = r.switch_spreads(&s.stage_teams);
        let values: Vec<f64> = spreads.iter().map(|s| s.spread).collect();
        let max = widest(&spreads);
        let held: Vec<f64> = (spreads.iter())
            .filter(|m| m.held_together(&s.plan))
            .map(|m| m.spread)
            .collect();
        let max_held = held.iter().copied().reduce(f64::max);
        let touching = r.world.as_ref().map(|w| w.robot_robot + w.robot_wall);
        let _ = writeln!(
            md,
            "| {seed} | {} | {:.2} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} |",
            if r.finished { "yes" } else { "**no**" },
            r.sim_time,
            r.collision_ticks,
            touching.map_or_else(|| "—".to_string(), |c| c.to_string()),
            r.min_distance,
            r.switches,
            spreads.len(),
            secs(median(&values)),
            secs(max.map(|m| m.spread)),
            max.map_or_else(|| "—".to_string(), |m| format!("{}, {}", m.label, m.team)),
            secs(max_held),
        );
        println!(
            "{name} seed {seed}: finished {}, {:.1} s, {} collision ticks, {} team switches, max spread {} s ({} s held together; {:.1} s wall)",
            r.finished,
            r.sim_time,
            r.collision_ticks,
            spreads.len(),
            secs(max.map(|m| m.spread)),
            secs(max_held),
            r.wall_time
        );
        finished += usize::from(r.finished);
        collision_ticks += r.collision_ticks;
        contacts += touching.unwrap_or(0);
        min_distance = min_distance.min(r.min_distance);
        (safety_distance, tolerance) = (r.safety_distance, r.collision_tolerance);
        team_wide = team_wide.max(team_wide_max(&r));
        all.extend(spreads.into_iter().map(|spread| {
            Measured {
                seed,
                held: spread.held_together(&s.plan),
                stage: (s.plan.behavior(spread.stage as usize))
                    .map_or("?", |b| b.name())
                    .to_string(),
                spread,
            }
        }));
    }
    let every: Vec<&Measured> = all.iter().collect();
    let (held, apart): (Vec<&Measured>, Vec<&Measured>) = every.iter().partition(|m| m.held);
    let (median_all, max_all, where_all) = spread_figures(&every);
    let (median_held, max_held, where_held) = spread_figures(&held);
    let (median_apart, max_apart, where_apart) = spread_figures(&apart);
    let held_together = if apart.is_empty() {
        format!(
            "All {} were of a team the graph in force held together.",
            held.len()
        )
    } else {
        format!(
            "Of these, {} were of a team the graph in force held together: median \
             {median_held} s, largest {max_held} s ({where_held}); the {} others: median \
             {median_apart} s, largest {max_apart} s ({where_apart}).",
            held.len(),
            apart.len()
        )
    };
    let _ = writeln!(
        md,
        "\n**Summary:** {finished} of {runs} runs finished; {collision_ticks} collision ticks \
         and {contacts} contacts in all; smallest distance {min_distance:.4} m \
         (Dₐ = {safety_distance} m; a collision is below Dₐ − {tolerance_mm:.0} mm). \
         Over the {n} team switches: median spread {median_all} s, largest {max_all} s \
         ({where_all}). {held_together} Measured over the whole team instead, the \
         largest gap would be {team_wide:.3} s. Wall time of the ten runs: {:.1} s.",
        started.elapsed().as_secs_f64(),
        runs = SEEDS.count(),
        n = all.len(),
        tolerance_mm = tolerance * 1e3,
    );
    let slow = slow_switches(&all);
    if !slow.is_empty() {
        let _ = writeln!(md, "\nTeam switches slower than {SLOW} s:\n");
        for line in slow {
            let _ = writeln!(md, "- {line}");
        }
    }
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes
    // `--test` (a compile check): then do nothing.
    if std::env::args().any(|a| a == "--test") {
        return;
    }
    let started = Instant::now();
    let mut md = format!(
        "# Reliability: Baton under the paper's communication faults\n\n\
         Written by `cargo bench -p baton-engine --bench reliability`\n\
         (`deploy/engine/benches/reliability.rs`); do not edit by hand. The test\n\
         `deploy/engine/tests/it/radio_faults.rs` asserts what this measures: every\n\
         run finishes with no collision tick and no contact.\n\n\
         **Radio.** Every agent's radio delays each neighbour's state by a delay\n\
         drawn uniformly in [{DELAY_MIN}, {DELAY_MAX}] s (U[0, 100 ms]) and loses {loss:.0} %\n\
         of them, independently per message and seeded by the run's seed\n\
         (`RadioConfig {{ delay_min: {DELAY_MIN:?}, delay_max: {DELAY_MAX:?}, loss: {LOSS:?} }}`),\n\
         on top of the range Δ and walls blocking the radio. **Runs.** Both\n\
         shipped missions, seeds {first}..{end} (the seed moves the start, and the\n\
         target in securing-a-building), the local transport (the agents' own\n\
         code and the rapier world in one loop, no wire), each mission's own tick\n\
         and time limit.\n\n\
         **Columns.** *Collision ticks*: ticks with two robots closer than\n\
         Dₐ − 1 mm. *Contacts*: robot–robot and robot–wall contacts the rapier\n\
         world saw start. *Min distance*: the smallest distance between two\n\
         robots' centres over the run. *Agent switches*: the report's `switches`\n\
         (each agent entering a new phase counts once). *Team switches*: the\n\
         phase switches measured, one per phase and team (below).\n\n\
         **Switch spread.** For each phase switch, the time from the first to the\n\
         last agent entering the phase, among the members of each team of the\n\
         stage it belongs to (the plan file's `teams.NAME` of that `[[stage]]`):\n\
         executing behavior k belongs to stage k; assembling graph k to stage\n\
         k − 1, which keeps running until the graph is assembled and whose end\n\
         the switch marks; finishing the plan to the last stage (it ends the\n\
         last behavior like any other switch, so it is counted). Left out: the\n\
         start (every agent is in it from t = 0, nothing switches), agents in\n\
         none of a stage's teams (they hold still through it) and teams of one\n\
         robot. Per team, because the teams of one stage may enter a phase far\n\
         apart by design: out of each other's range each team runs its\n\
         consensus alone (securing-a-building's security team rings the building\n\
         while the maneuvering team searches its rooms), so one figure for the whole team\n\
         would measure the plan, not the switching; each summary gives that\n\
         figure for comparison.\n\n\
         *Held together*: the graph the framework kept up to the switch (the\n\
         constrained graph of the phase before it: 𝒢ₖ₋₁ before assembling graph\n\
         k, 𝒢ₖ₋₁ ∪ 𝒢ₖ before executing behavior k) joins the whole team, so its\n\
         members stayed within Δ of each other while they decided. Parts of a\n\
         team that graph does not join may be out of each other's range too\n\
         (walls block the radio as well) and then decide alone, as whole teams\n\
         do; under each summary, the switches slower than {SLOW} s, by phase and\n\
         team, say whether their team was held together.\n",
        loss = LOSS * 100.0,
        first = SEEDS.start,
        end = SEEDS.end,
    );
    for name in MISSIONS {
        mission_section(name, &mut md);
    }
    let _ = writeln!(
        md,
        "\nThe bench took {:.1} s of wall time on the machine that wrote this file\n\
         (runs one after another).",
        started.elapsed().as_secs_f64()
    );
    let path = test_support::repo::path("docs/reliability.md");
    std::fs::write(path, &md).expect("docs/reliability.md is writable");
    println!("\n{md}\nwritten to docs/reliability.md");
}
