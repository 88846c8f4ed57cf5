//! The paper's comparison of transition "glue", measured: `glue-7` (seven
//! behaviors, every transition with new edges beyond Δ) under the paper's
//! minimally invasive FCBF transitions and under rendezvous as glue, with
//! the same behaviors and gains, seeds 0..10, in the local transport (the
//! agents' own code and the rapier world in one loop). Writes
//! `docs/glue.md` and its figures under `docs/figures/` (and prints the
//! tables):
//!
//! ```sh
//! cargo bench --workspace --bench glue
//! ```
//!
//! Per transition and seed the report gives its duration (first agent
//! assembling to last agent executing) and the mean over its ticks of the
//! robots' mean ‖u‖ (`TransitionReport::mean_speed`); this compares them.
//! What must hold (both policies finish, 0 collisions, every transition
//! with an edge beyond Δ) is asserted by `deploy/engine/tests/it/glue.rs`.

use engine::report::RunReport;
use engine::{PlanSet, RunOptions, Transport, scenario};
use plot::compare::{OverSeeds, PolicyTransitions, control_by_policy, transitions_by_policy};
use std::fmt::Write as _;
use std::time::Instant;

const SEEDS: std::ops::Range<u64> = 0..10;
const POLICIES: [&str; 2] = ["fcbf", "rendezvous-glue"];

fn run(policy: &str, seed: u64) -> RunReport {
    let set: PlanSet = format!("framework.transition={policy}").parse().unwrap();
    let s = scenario::build_set("glue-7", seed, &[set]).unwrap();
    let mut options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
    options.series = seed == SEEDS.start;
    engine::run(&s, &options, &mut |_| {}).unwrap()
}

/// (mean, min, max) of `values` (NaN when empty).
fn over(values: &[f64]) -> OverSeeds {
    if values.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, min, max)
}

fn main() {
    let wall = Instant::now();
    let runs: Vec<Vec<RunReport>> = (POLICIES.iter())
        .map(|p| SEEDS.map(|seed| run(p, seed)).collect())
        .collect();
    let elapsed = wall.elapsed().as_secs_f64();
    let transitions = runs[0][0].transitions.len();
    // Transition 0 is the first assembly, from the start: the same under
    // both policies (always FCBF). The comparison is over 1..7.
    let ks: Vec<usize> = (1..transitions).collect();
    let names: Vec<String> = (ks.iter())
        .map(|&k| format!("to {} {}", k, runs[0][0].transitions[k].behavior))
        .collect();
    let pick = |p: usize, k: usize, f: fn(&engine::report::TransitionReport) -> Option<f64>| {
        let v: Vec<f64> = (runs[p].iter())
            .filter_map(|r| r.transitions.get(k).and_then(f))
            .collect();
        v
    };
    let duration = |t: &engine::report::TransitionReport| t.duration;
    let speed = |t: &engine::report::TransitionReport| t.mean_speed;

    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Transition glue: FCBF against rendezvous (`glue-7`)\n\n\
         Written by `cargo bench --workspace --bench glue` ({} runs, {elapsed:.1} s \
         of wall time on this machine). `glue-7` (`missions/glue-7.toml`): five \
         robots, seven behaviors, every transition with at least one new edge \
         beyond Δ = 0.6 m when the behavior before it ends; u_max = 0.2 m/s, \
         γ = 0.5, ρ = 0.5, the paper's averaging consensus; the local \
         transport, seeds {}..{}. The two policies (`framework.transition`) \
         share every behavior and gain:\n\n\
         - `fcbf`, the paper's: while 𝒢ₖ is assembled the robots keep running \
         bₖ₋₁, bent only as far as the FCBF rows of the new edges require;\n\
         - `rendezvous-glue`, the baseline: rendezvous over 𝒢ₖ₋₁, ûᵢ = Σⱼ (xⱼ − xᵢ) \
         (gain 1/s, the rendezvous behavior's default), until 𝒢ₖ is assembled, \
         with no rows for the new edges.\n\n\
         A transition runs from the first agent assembling 𝒢ₖ to the last \
         executing bₖ; its ‖u‖ is the mean over its ticks of the robots' mean \
         speed (the report's `transitions[k].duration` and `mean_speed`).\n",
        2 * (SEEDS.end - SEEDS.start),
        SEEDS.start,
        SEEDS.end
    );
    let _ = writeln!(
        md,
        "## Runs\n\n| policy | finished | sim time (s), mean | collision ticks | min distance (m) | control effort ∫‖u‖²dt (m²/s), mean |\n|---|---|---|---|---|---|"
    );
    for (p, policy) in POLICIES.iter().enumerate() {
        let r = &runs[p];
        let finished = r.iter().filter(|r| r.finished).count();
        let sim = over(&r.iter().map(|r| r.sim_time).collect::<Vec<_>>());
        let collisions: u64 = r.iter().map(|r| r.collision_ticks).sum();
        let min_d = r
            .iter()
            .map(|r| r.min_distance)
            .fold(f64::INFINITY, f64::min);
        let effort = over(
            &(r.iter())
                .map(|r| r.timelines.iter().map(|t| t.control_effort).sum())
                .collect::<Vec<f64>>(),
        );
        let _ = writeln!(
            md,
            "| `{policy}` | {finished} of {} | {:.2} ({:.2}–{:.2}) | {collisions} | {min_d:.4} | {:.3} ({:.3}–{:.3}) |",
            r.len(),
            sim.0,
            sim.1,
            sim.2,
            effort.0,
            effort.1,
            effort.2
        );
    }
    let _ = writeln!(
        md,
        "\n## Per transition (mean over the seeds, range in brackets)\n\n\
         | transition | duration fcbf (s) | duration glue (s) | fcbf / glue | mean ‖u‖ fcbf (m/s) | mean ‖u‖ glue (m/s) | fcbf / glue | seeds with fcbf ‖u‖ lower | seeds with fcbf faster |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    let mut lower_all = 0;
    let mut faster_all = 0;
    let mut pairs = 0;
    let mut per_policy: Vec<(Vec<OverSeeds>, Vec<OverSeeds>)> = vec![(vec![], vec![]); 2];
    for (name, &k) in names.iter().zip(&ks) {
        let d: Vec<Vec<f64>> = (0..2).map(|p| pick(p, k, duration)).collect();
        let u: Vec<Vec<f64>> = (0..2).map(|p| pick(p, k, speed)).collect();
        let (df, dg, uf, ug) = (over(&d[0]), over(&d[1]), over(&u[0]), over(&u[1]));
        // Seed by seed, where both runs have the transition.
        let (mut lower, mut faster, mut both) = (0, 0, 0);
        for (fcbf, glue) in runs[0].iter().zip(&runs[1]) {
            if let (Some(a), Some(b)) = (fcbf.transitions.get(k), glue.transitions.get(k))
                && let (Some(da), Some(db), Some(ua), Some(ub)) =
                    (a.duration, b.duration, a.mean_speed, b.mean_speed)
            {
                both += 1;
                lower += usize::from(ua < ub);
                faster += usize::from(da < db);
            }
        }
        lower_all += lower;
        faster_all += faster;
        pairs += both;
        let _ = writeln!(
            md,
            "| {name} | {:.3} ({:.3}–{:.3}) | {:.3} ({:.3}–{:.3}) | {:.2} | {:.4} ({:.4}–{:.4}) | {:.4} ({:.4}–{:.4}) | {:.2} | {lower} of {both} | {faster} of {both} |",
            df.0,
            df.1,
            df.2,
            dg.0,
            dg.1,
            dg.2,
            df.0 / dg.0,
            uf.0,
            uf.1,
            uf.2,
            ug.0,
            ug.1,
            ug.2,
            uf.0 / ug.0
        );
        for p in 0..2 {
            per_policy[p].0.push(over(&d[p]));
            per_policy[p].1.push(over(&u[p]));
        }
    }
    let _ = writeln!(
        md,
        "\nOver all {pairs} transitions run under both policies (seed by seed): \
         FCBF's mean ‖u‖ is the lower in {lower_all}, FCBF's transition the \
         shorter in {faster_all}.\n"
    );
    let figures = test_support::repo::path("docs/figures");
    let seed0: Vec<(&str, &RunReport)> =
        vec![("fcbf", &runs[0][0]), ("rendezvous-glue", &runs[1][0])];
    let control = control_by_policy(
        "glue-7-control.png",
        "glue-7 (seed 0): |u| across robots, FCBF against rendezvous glue",
        &seed0,
    )
    .unwrap();
    let policies: Vec<PolicyTransitions<'_>> = (POLICIES.iter().zip(per_policy))
        .map(|(label, (duration, mean_speed))| PolicyTransitions {
            label,
            duration,
            mean_speed,
        })
        .collect();
    let per = transitions_by_policy(
        "glue-7-transitions.png",
        "glue-7: each transition, mean over seeds 0..10 (whiskers: the seeds' range)",
        &names,
        &policies,
    )
    .unwrap();
    for f in [&control, &per] {
        f.write(&figures).unwrap();
    }
    let _ = writeln!(
        md,
        "## Figures\n\n\
         ![|u| across robots, seed 0](figures/glue-7-control.png)\n\n\
         ![each transition, both policies](figures/glue-7-transitions.png)\n"
    );
    print!("{md}");
    let doc = test_support::repo::path("docs/glue.md");
    let mut old = std::fs::read_to_string(&doc).unwrap_or_default();
    // What the doc says about the figures is kept below this line.
    let kept = old
        .find("## What it shows")
        .map(|i| old.split_off(i))
        .unwrap_or_default();
    std::fs::write(doc, md + &kept).unwrap();
}
