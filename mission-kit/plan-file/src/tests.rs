//! Plan files: the shipped robotarium-5 plan, and one test per kind of
//! mistake, each asserting the message and the line it points at.

use super::*;
use mission_kit::graph::Graph;

const ROBOTARIUM_5: &str = include_str!("../../../missions/robotarium-5.toml");

const SMALL: &str = r#"[mission]
name = "small"
agents = [1, 2, 3]

[teams]
red = [1, 2]
blue = [3]

[start]
positions = { 1 = [0.0, 0.0], 2 = [0.3, 0.0], 3 = [0.0, 0.3] }

[[stage]]
name = "meet"
teams.red = { behavior = "rendezvous" }
teams.blue = { behavior = "hold", dwell = 1.0 }
"#;

/// The error of `text`, and its line.
fn error(text: &str) -> (String, usize) {
    let e = MissionPlan::from_toml_str("bad.toml", text).unwrap_err();
    let s = e.to_string();
    assert!(
        s.starts_with(&format!("bad.toml:{}:", e.location.line)),
        "{s}"
    );
    (s, e.location.line)
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in text")
        + 1
}

#[test]
fn the_shipped_robotarium_5_plan_loads() {
    let m = MissionPlan::from_toml_str("robotarium-5.toml", ROBOTARIUM_5).unwrap();
    assert_eq!(m.name, "robotarium-5");
    assert_eq!(m.agents, (1..=5).map(AgentId).collect::<Vec<_>>());
    assert_eq!(m.plan.len(), 2);
    assert_eq!(m.plan.behavior(0).unwrap().name(), "cyclic-pursuit");
    assert_eq!(m.framework.delta, 0.6);
    assert_eq!(m.framework.consensus, ConsensusSpec::Averaging);
    assert_eq!(m.arena, Some((3.2, 2.0)));
    let pursuit = m.plan.required_graph(0);
    assert_eq!(pursuit, &Graph::cycle(&m.agents));
    let new: Vec<(u32, u32)> = (m.plan.required_graph(1).edges_missing_from(pursuit))
        .iter()
        .map(|e| (e.ends().0.0, e.ends().1.0))
        .collect();
    assert_eq!(new, vec![(2, 5), (3, 5)]);
    let a = m.start.poses(&m.agents, 7);
    assert_eq!(a, m.start.poses(&m.agents, 7), "a seed gives one start");
    assert_ne!(a, m.start.poses(&m.agents, 8));
}

#[test]
fn a_small_two_team_plan_loads() {
    let m = MissionPlan::from_toml_str("small.toml", SMALL).unwrap();
    assert_eq!(m.teams["red"], vec![AgentId(1), AgentId(2)]);
    assert_eq!(
        m.plan.required_graph(0),
        &Graph::from_pairs([(1, 2)]).union(&Graph::empty([AgentId(3)]))
    );
    assert_eq!(m.start.poses(&m.agents, 0).len(), 3);
    // Which team runs which part of each stage.
    let team = |name: &str, ids: &[u32]| StageTeam {
        name: name.into(),
        members: ids.iter().copied().map(AgentId).collect(),
    };
    assert_eq!(
        m.stage_teams,
        vec![vec![team("blue", &[3]), team("red", &[1, 2])]]
    );
}

#[test]
fn syntax_errors_name_the_line() {
    let text = SMALL.replace("blue = [3]", "blue = [3");
    let (msg, line) = error(&text);
    assert!(line >= line_of(&text, "blue = [3"), "{msg}");
}

#[test]
fn unknown_behaviors_list_the_known_ones() {
    let text = SMALL.replace("\"hold\", dwell = 1.0", "\"dance\"");
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "dance"), "{msg}");
    assert!(
        msg.contains("unknown variant `dance`") && msg.contains("rendezvous"),
        "{msg}"
    );
}

#[test]
fn unknown_teams_list_the_defined_ones() {
    let text = SMALL.replace("teams.blue", "teams.green");
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "teams.green"), "{msg}");
    assert!(
        msg.contains("team `green`, which is not defined; teams: blue, red"),
        "{msg}"
    );
}

#[test]
fn edges_to_missing_agents_are_refused() {
    let text = SMALL.replace(
        "{ behavior = \"rendezvous\" }",
        "{ behavior = \"rendezvous\", graph = [[1, 2], [2, 7]] }",
    );
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "[2, 7]"), "{msg}");
    assert!(
        msg.contains("agent 7 is not in the team (members: 1, 2)"),
        "{msg}"
    );
    // A team listing an agent the mission does not have.
    let text = SMALL.replace("blue = [3]", "blue = [3, 9]");
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "blue = [3, 9]"), "{msg}");
    assert!(
        msg.contains("agent 9, which is not in the mission (agents: 1, 2, 3)"),
        "{msg}"
    );
}

#[test]
fn empty_teams_are_refused() {
    let text = SMALL.replace("blue = [3]", "blue = []");
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "blue = []"), "{msg}");
    assert!(msg.contains("team `blue` is empty"), "{msg}");
}

#[test]
fn missing_required_fields_are_named() {
    let text = SMALL.replace("name = \"meet\"\n", "");
    let (msg, _) = error(&text);
    assert!(msg.contains("missing field `name`"), "{msg}");
    let text = ROBOTARIUM_5.replace("goal = [0.9, 0.0]\n", "");
    let (msg, line) = error(&text);
    assert!(msg.contains("missing field `goal`"), "{msg}");
    // The formation's table (serde buffers the behavior, so not the exact key).
    assert!(
        line > line_of(&text, "name = \"formation-with-leader\""),
        "{msg}"
    );
}

#[test]
fn unknown_fields_and_bad_numbers_are_refused() {
    let text = SMALL.replace("dwell = 1.0", "dwel = 1.0");
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "dwel"), "{msg}");
    assert!(msg.contains("unknown field `dwel`"), "{msg}");
    let text = ROBOTARIUM_5.replace("delta = 0.6 ", "delta = -0.6");
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "delta = -0.6"), "{msg}");
    assert!(
        msg.contains("framework.delta must be a positive distance"),
        "{msg}"
    );
}

#[test]
fn a_plan_without_stages_or_start_is_refused() {
    let no_stages = &SMALL[..SMALL.find("[[stage]]").unwrap()];
    let (msg, _) = error(no_stages);
    assert!(msg.contains("no stages"), "{msg}");
    let no_start = SMALL.replace(
        "[start]\npositions = { 1 = [0.0, 0.0], 2 = [0.3, 0.0], 3 = [0.0, 0.3] }\n",
        "",
    );
    let (msg, _) = error(&no_start);
    assert!(msg.contains("no [start]"), "{msg}");
    let missing = SMALL.replace(", 3 = [0.0, 0.3]", "");
    let (msg, _) = error(&missing);
    assert!(msg.contains("no position for agent 3"), "{msg}");
}

const LIBRARY: &str = r#"[mission]
name = "library"
agents = [1, 2, 3, 4]

[start]
positions = { 1 = [0.0, 0.0], 2 = [0.3, 0.0], 3 = [0.0, 0.3], 4 = [0.3, 0.3] }

[[stage]]
name = "go"
teams.all = { behavior = "go-to-goal", goals = { 1 = [1.0, 0.0], 2 = [1.3, 0.0] } }

[[stage]]
name = "follow"
teams.all = { behavior = "leader-follower", goal = [2.0, 0.0], spacing = 0.3, leader_speed = 0.1 }

[[stage]]
name = "patrol"
until = "target"
teams.all = { behavior = "perimeter-patrol", outline = [[3.0, -0.5], [4.0, -0.5], [4.0, 0.5], [3.0, 0.5]], offset = 0.3, start = [2.7, 0.0], spacing = 0.35, speed = 0.1 }

[[stage]]
name = "surround"
teams.all = { behavior = "pursuit-around-building", outline = [[3.0, -0.2], [3.3, -0.2], [3.3, 0.1], [3.0, 0.1]], clearance = 0.15 }

[[stage]]
name = "escort"
teams.all = { behavior = "containment", subject = "subject.position", goal = [0.0, 0.0], radius = 0.25, escort_speed = 0.05 }

[[stage]]
name = "spread"
teams.all = { behavior = "scatter", distance = 0.4, region = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]] }

[[stage]]
name = "cover"
teams.all = { behavior = "coverage", domain = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]], holes = [[[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]]] }
"#;

#[test]
fn every_library_behavior_can_be_written_in_a_plan() {
    let m = MissionPlan::from_toml_str("library.toml", LIBRARY).unwrap();
    let names: Vec<&str> = (0..m.plan.len())
        .map(|k| m.plan.behavior(k).unwrap().name())
        .collect();
    assert_eq!(
        names,
        [
            "go", "follow", "patrol", "surround", "escort", "spread", "cover"
        ]
    );
}

#[test]
fn non_simple_polygons_are_refused() {
    let text = LIBRARY.replace(
        "region = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]",
        "region = [[-1.0, -1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, 1.0]]",
    );
    let (msg, line) = error(&text);
    assert_eq!(line, line_of(&text, "behavior = \"scatter\""), "{msg}");
    assert!(msg.contains("region is not a simple polygon"), "{msg}");
}

/// A plan on the one-scale map, as if it sat in `tests/fixtures/`.
fn on_map(stages: &str) -> Result<MissionPlan, SourceError> {
    let text = format!(
        r#"[mission]
name = "on-map"
agents = [1, 2, 3]
map = "maps/one-scale.toml"

[start]
base_spacing = 0.2

{stages}"#
    );
    let file = test_support::fixtures::path("on-map.toml");
    MissionPlan::from_toml_str(&file.to_string_lossy(), &text)
}

#[test]
fn the_securing_a_building_plan_decides_at_run_time() {
    let file = test_support::repo::path("missions/securing-a-building.toml");
    let plan = MissionPlan::load(&file).unwrap();
    let map = plan.map.as_ref().expect("the plan names its map");
    assert_eq!(map.buildings.len(), 6);
    assert_eq!(map.target_candidates.len(), 6);
    assert_eq!(plan.agents.len(), 8);
    assert_eq!(plan.target, None, "the seed chooses the target");
    assert_eq!(plan.phase_of(0), Some("FIND"));
    let phases: Vec<&str> = (0..plan.plan.len())
        .filter_map(|k| plan.phase_of(k))
        .collect();
    for phase in ["FIND", "ISOLATE", "RESCUE", "FOLLOW-THROUGH"] {
        assert!(phases.contains(&phase), "{phase}");
    }
    // Roles and the three rounds' searches are decided while it runs.
    assert_eq!(plan.plan.decisions().len(), 4);
    // ISOLATE's move to the target names $target and the roles: before an
    // agent knows them it holds still and is not done.
    let k = (0..plan.plan.len())
        .find(|&k| plan.phase_of(k) == Some("ISOLATE"))
        .unwrap()
        + 1;
    let stage = plan.plan.behavior(k).unwrap();
    let ctx = mission_kit::BehaviorContext {
        me: AgentId(5),
        position: map.base.center(),
        heading: 0.0,
        elapsed: 0.0,
        neighbors: &[],
        facts: mission_kit::Facts::none(),
    };
    assert_eq!(stage.nominal_control(&ctx), mission_kit::Vec2::zeros());
    assert!(!stage.is_complete(&ctx));
}

#[test]
fn places_on_the_map_resolve_and_target_makes_variants() {
    let plan = on_map(
        r#"[[stage]]
name = "go"
teams.all = { behavior = "go-to-goal", goals = { 1 = "base", 2 = "north.entrance", 3 = { at = "$target.entrance", offset = [0.0, 0.3] } } }

[[stage]]
name = "lap"
teams.all = { behavior = "perimeter-patrol", building = "$target", offset = 0.25, start = [0.2, 0.15], spacing = 0.3, speed = 0.15 }
"#,
    )
    .unwrap();
    assert_eq!(plan.plan.len(), 2);
    assert_eq!(plan.start.poses(&plan.agents, 0).len(), 3);
    let mut facts = mission_kit::Facts::new();
    facts.learn(
        mission_kit::map::FACT_TARGET,
        mission_kit::Fact {
            value: mission_kit::FactValue::Name("south-east".into()),
            learned_at: 0.0,
            by: AgentId(1),
            tracking: false,
        },
    );
    // Agent 3 heads for 0.3 m out of the south-east door, (2.2, -0.1).
    let at = mission_kit::Vec2::new(2.2, -1.0);
    let ctx = mission_kit::BehaviorContext {
        me: AgentId(3),
        position: at,
        heading: 0.0,
        elapsed: 0.0,
        neighbors: &[],
        facts: &facts,
    };
    let u = plan.plan.behavior(0).unwrap().nominal_control(&ctx);
    assert!(u.x.abs() < 1e-9 && u.y > 0.0, "{u:?}");
}

#[test]
fn bad_map_references_name_the_place() {
    let e = on_map(
        r#"[[stage]]
name = "go"
teams.all = { behavior = "perimeter-patrol", building = "town-hall", offset = 0.25, start = [0.2, 0.15], spacing = 0.3, speed = 0.15 }
"#,
    )
    .unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("no building `town-hall`") && s.contains("north-west"),
        "{s}"
    );
    assert!(s.contains("on-map.toml:"), "{s}");
    let e = on_map(
        r#"[[stage]]
name = "go"
teams.all = { behavior = "go-to-goal", goals = { 1 = "south.entrance" } }
"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("has no entrance"), "{e}");
    // A hand-over needs an inset; this map has none.
    let e = on_map(
        r#"[[stage]]
name = "in"
teams.all = { behavior = "hand-over", building = "north", direction = "in" }
"#,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("building `north` has no inset"),
        "{e}"
    );
    let e = on_map(
        r#"[[stage]]
name = "in"
teams.all = { behavior = "hand-over", building = "north", direction = "inside" }
"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("unknown variant `inside`"), "{e}");
    // `$target` without a map, and a map that is not there.
    let (s, _) = error(
        r#"[mission]
name = "x"
agents = [1]
[start]
positions = { 1 = [0.0, 0.0] }
[[stage]]
name = "go"
teams.all = { behavior = "go-to-goal", goals = { 1 = "$target.entrance" } }
"#,
    );
    assert!(s.contains("mission.map"), "{s}");
    let (s, line) = error(
        r#"[mission]
name = "x"
agents = [1]
map = "no-such-map.toml"
[start]
positions = { 1 = [0.0, 0.0] }
[[stage]]
name = "go"
teams.all = { behavior = "hold" }
"#,
    );
    assert!(
        s.contains("no-such-map.toml") && s.contains("cannot read"),
        "{s}"
    );
    assert_eq!(line, 4);
}

#[test]
fn stage_keeps_are_built_and_checked() {
    let plan = on_map(
        r#"[[stage]]
name = "go"
teams.all = { behavior = "hold" }
[[stage.keep]]
agent = 1
within = 0.5
of = "base"
[[stage.keep]]
away = 0.3
from = "north"
"#,
    )
    .unwrap();
    let keeps = plan.plan.behavior(0).unwrap().keeps();
    assert_eq!(keeps.len(), 2);
    let base = plan.map.as_ref().unwrap().base.center();
    assert!(
        matches!(&keeps[0], mission_kit::Keep::Near { agent, point, range }
        if *agent == AgentId(1) && *point == base && *range == 0.5)
    );
    // `away` binds every agent of the stage by default.
    assert!(
        matches!(&keeps[1], mission_kit::Keep::Away { agents, distance, .. }
        if agents.len() == 3 && *distance == 0.3)
    );
    let bad = |keep: &str| {
        on_map(&format!(
            "[[stage]]\nname = \"go\"\nteams.all = {{ behavior = \"hold\" }}\n[[stage.keep]]\n{keep}\n"
        ))
        .unwrap_err()
        .to_string()
    };
    let e = bad("agent = 1\nwithin = 0.5\nof = \"base\"\naway = 0.2");
    assert!(e.contains("keep: give `agent`, `within` and `of`"), "{e}");
    assert!(e.contains("on-map.toml:"), "{e}");
    let e = bad("agent = 9\nwithin = 0.5\nof = \"base\"");
    assert!(e.contains("agent 9 is not in the mission"), "{e}");
    let e = bad("agent = 1\nwithin = -1.0\nof = \"base\"");
    assert!(e.contains("`within` must be a positive distance"), "{e}");
    let e = bad("away = 0.2\nfrom = \"$target\"");
    assert!(e.contains("cannot depend on `$target`"), "{e}");
}
