//! A required edge cut by a wall is a broken edge, and the robots' QPs
//! keep their required edges in sight (line-of-sight rows, docs/design.md
//! §3). Two robots 0.5 m apart (Δ = 0.6 m) driving east side by side
//! towards a slab that would come between them stop short of it: the edge
//! is never cut, nothing is counted, and they do not reach their goals.
//! Agents not told of the slab drive on: the books count every tick of
//! the edge cut as a connectivity violation and as an occluded required
//! edge. Two robots cut off from the start near the slab's end are driven
//! round it into sight. The slab moved aside: nothing counted, and the
//! drive finishes. `--transport local`
//! (the rapier world's own link graph).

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

/// Robots 1 and 2 cut off by the slab from the start, 0.1 m from its
/// east end, and robot 3 past that end, in sight of both (so the three
/// agree to start).
const CUT_FROM_THE_START: &str = r#"[mission]
name = "cut-from-the-start"
agents = [1, 2, 3]
map = "hut.toml"
dt = 0.02
[framework]
delta = 0.6
[start]
positions = { 1 = [0.35, 0.25], 2 = [0.35, 0.75], 3 = [0.75, 0.5] }
[[stage]]
name = "stay"
teams.all = { behavior = "go-to-goal", graph = [[1, 2]], goals = { 1 = [0.35, 0.25], 2 = [0.35, 0.75], 3 = [0.75, 0.5] } }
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

fn run(map: String, plan: &str) -> RunReport {
    run_with(map, plan, |_| {})
}

/// [`run`], the scenario changed by `edit` first.
fn run_with(map: String, plan: &str, edit: impl FnOnce(&mut scenario::Scenario)) -> RunReport {
    let source = PlanSource {
        file: "behind-a-wall.toml".into(),
        text: plan.into(),
        maps: vec![PlanMap {
            name: "hut.toml".into(),
            text: map,
        }],
    };
    let mut scenario =
        scenario::from_source(source, 0, &Compiler::new()).unwrap_or_else(|e| panic!("{e}"));
    edit(&mut scenario);
    let options = RunOptions {
        max_time: 10.0,
        ..RunOptions::for_scenario(&scenario).with_transport(Transport::Local)
    };
    engine::run(&scenario, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_required_edge_is_kept_in_sight_and_one_cut_by_a_wall_is_counted_broken() {
    // Robots at y = 0.25 and 0.75 drive east from x = -1 to 0, side by
    // side (0.5 m apart, in range all along); from x = -0.6 on the slab
    // would be between them. Their line-of-sight rows stop them before
    // the segment between them sweeps over the slab's west end.
    let r = run(slab_at(-0.6), PLAN);
    assert_eq!(
        (r.connectivity_violations, r.occluded_required_edges),
        (0, 0),
        "{}",
        r.summary()
    );
    assert!(!r.finished, "{}", r.summary());
    let stopped = &r
        .mission
        .as_ref()
        .expect("a mission section")
        .final_positions;
    assert_eq!(stopped.len(), 2);
    for (id, p) in stopped {
        assert!(p[0] < -0.6, "robot {id} passed the slab's end: {p:?}");
    }

    // Agents whose map lacks the slab (their QPs know no wall): they
    // drive on, and every tick of the edge cut is counted.
    let r = run_with(slab_at(-0.6), PLAN, |s| s.config.walls.clear());
    assert!(
        r.max_required_edge < r.delta,
        "in range: {}",
        r.max_required_edge
    );
    assert!(r.occluded_required_edges > 0, "{}", r.summary());
    assert_eq!(r.connectivity_violations, r.occluded_required_edges);

    // Cut off by it from the start, near its east end: the rows drive
    // the two round that end into sight before the stage begins.
    let r = run(slab_at(-0.75), CUT_FROM_THE_START);
    let end = &r
        .mission
        .as_ref()
        .expect("a mission section")
        .final_positions;
    for id in [1, 2] {
        assert!(
            end[&id][0] > 0.45 + 0.01,
            "robot {id} still cut off: {:?}",
            end[&id]
        );
    }
    assert_eq!(r.connectivity_violations, 0, "{}", r.summary());

    // The slab moved off to the side: the same edge, heard, is not broken.
    let r = run(slab_at(0.5), PLAN);
    assert_eq!(
        (r.connectivity_violations, r.occluded_required_edges),
        (0, 0)
    );
    assert!(r.finished, "{}", r.summary());
}
