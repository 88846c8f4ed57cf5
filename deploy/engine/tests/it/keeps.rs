//! Section IV-B's extra constraints (`[[stage.keep]]`) in a run: the
//! rapier world and the agents' own code (`--transport local`).
//!
//! 1. Range of the base: a chain walks to goals 2 m out while its last
//!    robot must stay within 1 m of the base: the last robot stops on the
//!    1 m circle and relays, the chain stretches to Δ behind the leader,
//!    and nothing is broken (no keep, edge or distance violated).
//! 2. An unsafe area: a robot sent through a square stops `away` short of
//!    it and never gets closer.
//! 3. Keeps gate their behavior and arrive within the theorem's T (Section
//!    V-B): a relay whose last robot starts its stage out of the base's
//!    range, a robot that starts inside an unsafe area. Each stage starts
//!    only once its keep holds, no later than T after the transition
//!    opened, and the mission finishes.

use engine::scenario::{self, PlanSource};
use engine::{RunOptions, RunReport, Transport};
use plan_file::Compiler;

/// The theorem's bound T = |h₀|^(1−ρ)/(γ(1−ρ)).
fn bound(h0: f64, gamma: f64, rho: f64) -> f64 {
    h0.abs().powf(1.0 - rho) / (gamma * (1.0 - rho))
}

/// When the team first entered `mode` of behavior `k` (s).
fn entered(r: &RunReport, k: u32, mode: &str) -> f64 {
    (r.events.iter())
        .find(|e| e.k == k && e.mode == mode)
        .unwrap_or_else(|| panic!("no {mode} {k} in {:?}", r.events))
        .time
}

fn run(text: &str, max_time: f64) -> RunReport {
    let source = PlanSource {
        file: "keeps.toml".into(),
        text: text.into(),
        maps: Vec::new(),
    };
    let scenario = scenario::from_source(source, 0, &Compiler::new()).unwrap();
    let options = RunOptions {
        max_time,
        ..RunOptions::for_scenario(&scenario).with_transport(Transport::Local)
    };
    engine::run(&scenario, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_last_robot_keeps_the_base_in_range_and_the_chain_stretches() {
    let r = run(
        r#"[mission]
name = "relay"
agents = [1, 2, 3]
arena = [8.0, 4.0]
dt = 0.02
[framework]
delta = 0.6
[start]
positions = { 1 = [0.3, 0.0], 2 = [0.0, 0.0], 3 = [-0.3, 0.0] }
[[stage]]
name = "out"
teams.all = { behavior = "go-to-goal", graph = "line", goals = { 1 = [2.6, 0.0], 2 = [2.3, 0.0], 3 = [2.0, 0.0] } }
[[stage.keep]]
agent = 3
within = 1.0
of = [0.0, 0.0]
"#,
        40.0,
    );
    assert!(!r.finished, "the goals are out of reach with the keep");
    assert_eq!(r.keep_violations, 0);
    let excess = r.max_keep_excess.expect("the plan has a keep");
    // Kept, and active: robot 3 ends on the 1 m circle (within 1 cm).
    assert!(excess <= 1e-3 && excess > -0.01, "excess {excess}");
    // The chain stretched behind the leader to (nearly) Δ per edge.
    assert!(r.max_required_edge > 0.55, "{}", r.max_required_edge);
    assert_eq!(r.connectivity_violations, 0);
    assert_eq!(r.collision_ticks, 0);
}

#[test]
fn robots_keep_off_an_unsafe_area() {
    let r = run(
        r#"[mission]
name = "unsafe"
agents = [1]
arena = [6.0, 4.0]
dt = 0.02
[start]
positions = { 1 = [0.0, -1.2] }
[[stage]]
name = "through"
teams.all = { behavior = "go-to-goal", goals = { 1 = [0.0, 1.2] } }
[[stage.keep]]
away = 0.2
from = [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]]
"#,
        30.0,
    );
    assert!(!r.finished, "the way is blocked by the area");
    assert_eq!(r.keep_violations, 0);
    let excess = r.max_keep_excess.expect("the plan has a keep");
    // It came right up to 0.2 m from the square (within 1 cm) and no closer.
    assert!(excess <= 1e-3 && excess > -0.01, "excess {excess}");
}

#[test]
fn a_relay_stage_starts_once_its_last_robot_is_back_in_the_base_range() {
    // The chain walks out with robot 3 to 1.5 m from the base; the relay
    // stage needs it within 1 m. The line graph is already assembled (and
    // robot 3's way in shortens its edge), so only the keep holds the
    // stage back. γ is low enough for u_max to allow the barrier's rate
    // (γ|h₀|^ρ / 2d₀ = 0.09 m/s), so the bound holds.
    let (gamma, rho) = (0.25, 0.5);
    let r = run(
        &format!(
            r#"[mission]
name = "relay"
agents = [1, 2, 3]
arena = [8.0, 4.0]
dt = 0.02
[framework]
delta = 0.6
gamma = {gamma}
rho = {rho}
u_max = 0.2
[start]
positions = {{ 1 = [0.3, 0.0], 2 = [0.0, 0.0], 3 = [-0.3, 0.0] }}
[[stage]]
name = "out"
teams.all = {{ behavior = "go-to-goal", graph = "line", goals = {{ 1 = [0.9, 0.6], 2 = [1.2, 0.3], 3 = [1.5, 0.0] }}, epsilon = 0.01 }}
[[stage]]
name = "relay"
teams.all = {{ behavior = "hold", graph = "line", dwell = 2.0 }}
[[stage.keep]]
agent = 3
within = 1.0
of = [0.0, 0.0]
"#
        ),
        60.0,
    );
    assert!(r.finished, "{:?}", r.unfinished);
    assert_eq!(r.keep_violations, 0);
    assert!(r.max_keep_excess.expect("a keep") <= 1e-3);
    assert_eq!((r.collision_ticks, r.connectivity_violations), (0, 0));
    let waited = entered(&r, 1, "execute") - entered(&r, 1, "assemble");
    // Robot 3 starts the transition 1.5 ± 0.01 m out: h₀ = R² − d₀².
    let t = bound(1.0f64.powi(2) - 1.51f64.powi(2), gamma, rho);
    // It had 0.5 m to go at no more than u_max: the stage waited for it ...
    assert!(waited >= 0.49 / 0.2, "started after {waited:.2} s");
    // ... and no longer than the bound (plus the consensus' few ticks).
    assert!(waited <= t + 0.1, "{waited:.2} s against T = {t:.2} s");
}

#[test]
fn a_robot_inside_an_unsafe_area_is_out_before_its_stage_starts() {
    // Robot 1 starts 0.1 m inside a square it must keep 0.2 m from; the
    // barrier's rate at the start, γ|h₀|^ρ = 0.14 m/s, is within u_max.
    let (gamma, rho) = (0.25, 0.5);
    let r = run(
        &format!(
            r#"[mission]
name = "unsafe-start"
agents = [1]
arena = [6.0, 4.0]
dt = 0.02
[framework]
gamma = {gamma}
rho = {rho}
u_max = 0.2
[start]
positions = {{ 1 = [0.0, 0.2] }}
[[stage]]
name = "clear"
teams.all = {{ behavior = "hold", dwell = 1.0 }}
[[stage.keep]]
away = 0.2
from = [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]]
"#
        ),
        30.0,
    );
    assert!(r.finished, "{:?}", r.unfinished);
    assert_eq!(r.keep_violations, 0);
    let excess = r.max_keep_excess.expect("a keep");
    assert!(excess <= 1e-3, "excess {excess}");
    let waited = entered(&r, 0, "execute");
    // h₀ = −(depth + distance) = −0.3 m; it has 0.3 m to go.
    let t = bound(-0.3, gamma, rho);
    assert!(waited >= 0.29 / 0.2, "started after {waited:.2} s");
    assert!(waited <= t + 0.1, "{waited:.2} s against T = {t:.2} s");
}
