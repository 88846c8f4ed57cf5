//! Section IV-B's extra constraints (`[[stage.keep]]`) in a run: the
//! rapier world and the agents' own code (`--transport local`).
//!
//! 1. Range of the base: a chain walks to goals 2 m out while its last
//!    robot must stay within 1 m of the base: the last robot stops on the
//!    1 m circle and relays, the chain stretches to Δ behind the leader,
//!    and nothing is broken (no keep, edge or distance violated).
//! 2. An unsafe area: a robot sent through a square stops `away` short of
//!    it and never gets closer.

use engine::scenario::{self, PlanSource};
use engine::{RunOptions, RunReport, Transport};
use plan_file::Compiler;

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
