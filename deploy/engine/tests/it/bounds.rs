//! The finite-time bound against the input bound: robots 1 and 2, 2 m
//! apart (Δ = 0.6 m, u_max = 0.2 m/s), must assemble their edge; robots
//! 3, 4, 5 hold on an arc above them and relay their positions. At full
//! speed towards each other it takes (2 − 0.6)/(2 · 0.2) = 3.5 s. With
//! γ = 5 the paper's bound is 0.76 s: the report says it cannot hold
//! (`bound_reachable = false`, the summary says why) and the assembly
//! indeed takes at least the 3.5 s. With γ = 0.5 the bound (7.6 s) is
//! reachable and the report says so.

use engine::scenario::{self, PlanSource};
use engine::{RunOptions, RunReport, Transport};
use plan_file::Compiler;

fn run(gamma: f64) -> RunReport {
    let text = format!(
        r#"[mission]
name = "far-apart"
agents = [1, 2, 3, 4, 5]
arena = [6.0, 3.0]
dt = 0.02
[framework]
delta = 0.6
u_max = 0.2
gamma = {gamma}
[start]
positions = {{ 1 = [-1.0, 0.0], 2 = [1.0, 0.0], 3 = [-0.5, 0.3], 4 = [0.0, 0.3], 5 = [0.5, 0.3] }}
[[stage]]
name = "apart"
teams.all = {{ behavior = "hold", dwell = 0.5 }}
[[stage]]
name = "together"
teams.all = {{ behavior = "hold", graph = [[1, 2]], dwell = 0.5 }}
"#
    );
    let source = PlanSource {
        file: "far-apart.toml".into(),
        text,
        maps: Vec::new(),
    };
    let scenario =
        scenario::from_source(source, 0, &Compiler::new()).unwrap_or_else(|e| panic!("{e}"));
    let options = RunOptions {
        max_time: 30.0,
        ..RunOptions::for_scenario(&scenario).with_transport(Transport::Local)
    };
    engine::run(&scenario, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_bound_the_input_bound_cannot_meet_is_reported() {
    let r = run(5.0);
    assert!(r.finished, "{}", r.summary());
    let t = r
        .transitions
        .iter()
        .find(|t| t.k == 1)
        .expect("the assembly of stage 1");
    assert!((t.bound - 0.763).abs() < 0.01, "bound {}", t.bound);
    assert!(
        (t.input_limited_time - 3.5).abs() < 1e-9,
        "{}",
        t.input_limited_time
    );
    assert!(!t.bound_reachable);
    let took = t.assembled_at.expect("assembled") - t.start;
    assert!(took >= t.input_limited_time - r.dt, "assembled in {took} s");
    assert!(r.summary().contains("BOUND UNREACHABLE"), "{}", r.summary());

    let r = run(0.5);
    let t = r
        .transitions
        .iter()
        .find(|t| t.k == 1)
        .expect("the assembly of stage 1");
    assert!(t.bound > t.input_limited_time && t.bound_reachable, "{t:?}");
    assert!(!r.summary().contains("BOUND UNREACHABLE"));
}
