//! A required edge cut by a wall is a broken edge: two robots 0.5 m apart
//! (Δ = 0.6 m) driving on either side of a slab cannot hear each other, and
//! the books count the ticks of it as a connectivity violation and as an
//! occluded required edge. The same two robots with the slab moved aside:
//! nothing counted, and the hold finishes. `--transport local` (the rapier world's own link graph).

use engine::scenario::{self, PlanSource};
use engine::{RunOptions, RunReport, Transport};
use plan_file::Compiler;
use wire::PlanMap;

const PLAN: &str = r#"[mission]
name = "behind-a-wall"
agents = [1, 2]
map = "hut.toml"
dt = 0.02
[framework]
delta = 0.6
[start]
positions = { 1 = [-1.0, 0.25], 2 = [-1.0, 0.75] }
[[stage]]
name = "east"
teams.all = { behavior = "go-to-goal", graph = [[1, 2]], goals = { 1 = [0.0, 0.25], 2 = [0.0, 0.75] } }
"#;

/// The map: a hut far off (the map's target, which a map must have) and a
/// slab 0.1 m thick from x = `x0` to `x0 + 1.2` along y = 0.45..0.55.
fn slab_at(x0: f64) -> String {
    format!(
        r#"name = "slab"
target_candidates = ["hut"]
[arena]
min = [-2.0, -1.5]
max = [2.0, 1.5]
[base]
center = [-1.5, -1.0]
radius = 0.3
[safe_zone]
polygon = [[1.5, -1.4], [1.9, -1.4], [1.9, -1.0], [1.5, -1.0]]
[[buildings]]
name = "hut"
outline = [[0.8, -1.4], [1.3, -1.4], [1.3, -0.9], [0.8, -0.9]]
entrance = [[0.95, -0.9], [1.15, -0.9]]
[[markers]]
building = "hut"
position = [1.3, -1.0]
[[subject_spots]]
building = "hut"
position = [1.05, -1.15]
[[buildings]]
name = "slab"
outline = [[{x0}, 0.45], [{x1}, 0.45], [{x1}, 0.55], [{x0}, 0.55]]
"#,
        x1 = x0 + 1.2
    )
}

fn run(map: String) -> RunReport {
    let source = PlanSource {
        file: "behind-a-wall.toml".into(),
        text: PLAN.into(),
        maps: vec![PlanMap {
            name: "hut.toml".into(),
            text: map,
        }],
    };
    let scenario =
        scenario::from_source(source, 0, &Compiler::new()).unwrap_or_else(|e| panic!("{e}"));
    let options = RunOptions {
        max_time: 10.0,
        ..RunOptions::for_scenario(&scenario).with_transport(Transport::Local)
    };
    engine::run(&scenario, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_required_edge_cut_by_a_wall_is_counted_broken() {
    // Robots at y = 0.25 and 0.75 drive east from x = -1 to 0, side by
    // side (0.5 m apart, in range all along); from x = -0.6 on the slab is
    // between them. Their QPs know nothing of walls between robots: they
    // drive on and reach their goals with the edge cut (before, the books
    // counted none of it: distance only).
    let r = run(slab_at(-0.6));
    assert!(
        r.max_required_edge < r.delta,
        "in range: {}",
        r.max_required_edge
    );
    assert!(r.occluded_required_edges > 0, "{}", r.summary());
    assert_eq!(r.connectivity_violations, r.occluded_required_edges);

    // The slab moved off to the side: the same edge, heard, is not broken.
    let r = run(slab_at(0.5));
    assert_eq!(
        (r.connectivity_violations, r.occluded_required_edges),
        (0, 0)
    );
    assert!(r.finished, "{}", r.summary());
}
